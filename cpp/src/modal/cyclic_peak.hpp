#pragma once
// Peak over one cycle of the largest principal stress of a harmonic stress state (private to
// modal_stress.cpp; docs/flexible.md, "Stress recovery").
//
// s(phi) = P cos(phi) - Q sin(phi) (6 components xx yy zz xy yz zx), f(phi) = s1(s(phi)).
// f is the upper envelope of the sinusoids n^T s(phi) n (|n| = 1), so with V its peak at phi*,
// f(phi) >= V cos(phi - phi*) everywhere. Hence a value f_i at phi_i bounds V <= f_i / cos(phi_i -
// phi*), and two values f_a, f_b at the ends of a phase interval of length h that holds phi* give
//   V <= U_ab = sqrt(f_a^2 + f_b^2 - 2 f_a f_b cos h) / sin h
// (the amplitude of the unit-frequency sinusoid through both; U_ab <= max(f_a, f_b) when that
// sinusoid peaks outside the interval). The search samples `phases` (even) phases, then splits
// the interval of the largest bound at that bound's peak (a branch and bound in the spirit of
// Piyavskii's method) until every interval's bound is <= best (1 + rtol): the result R is a
// value of f (so R <= V up to the eigenvalue rounding) and V <= R (1 + rtol), with no assumption
// on the number of peaks. One closed-form eigen solve gives two samples (s1(phi + pi) = -s3(phi)).
// An envelope that stays within ~rtol of its peak over a wide phase range (rotating principal axes
// with nearly constant principal values) would need many splits: after `budget` evaluations
// each sampled local maximum within cos(pi / phases) of the best is refined by Brent's method
// to 1e-6 rad instead (the earlier method: exact unless two peaks lie between two samples). In
// all cases R >= V cos(pi / phases) (the sample nearest phi*).
#include <vector>

namespace coilspring::cyclic_peak {

// Largest and smallest eigenvalue of the symmetric tensor s (xx yy zz xy yz zx) in closed form,
// without trigonometric calls (see the .cpp). Accurate to rounding relative to the deviatoric
// size p, except for nearly equal eigenvalues: there the cubic's conditioning makes the error
// ~ eps p^2 / (gap) (up to ~1e-8 p), as for every invariant-based formula.
void extreme_principal(const double* s, double& largest, double& smallest);

class PeakSearch {
public:
    // phases: samples per cycle (even, >= 8); rtol: the certified relative accuracy; budget:
    // evaluations after the samples before the Brent fallback.
    explicit PeakSearch(int phases, double rtol = 1e-12, int budget = 64);
    // max over phi of s1(P cos phi - Q sin phi) (>= 0, since s1(phi + pi) = -s3(phi)).
    double max_principal(const double* P, const double* Q);
    // Evaluations after the samples in all calls so far, and the calls that ran out of budget.
    long long evaluations() const { return evaluations_; }
    long long fallbacks() const { return fallbacks_; }

private:
    struct Interval {
        int ref;               // sample k whose phase phi_k is the origin: phi = phi_k + 2 atan(tau)
        double ta, fa, tb, fb;  // ends (tau, f)
        double u2;             // the bound U^2 (< 0: cannot exceed max(fa, fb))
        double tan_alpha;      // where it peaks: phi_a + alpha
    };
    double evaluate(int ref, double tau);
    void set_reference(int ref);
    double refine_local_maxima(double best);
    double polish(int sample);

    int half_, n_;
    double rtol_, tan_half_step_, cos_step_, sin_step_, cos_half_step_;
    int budget_;
    std::vector<double> cos_, sin_;   // sample phases of the first half cycle
    std::vector<double> v_;           // f at the n_ samples (upper bounds until exact_)
    std::vector<double> t_, w_;       // their roots' t and Newton iterate w (top_root)
    std::vector<char> exact_;
    std::vector<double> q_, p_;       // invariants of the first half cycle's samples
    std::vector<Interval> open_;      // intervals whose bound exceeds best (1 + rtol)
    const double* P_ = nullptr;
    const double* Q_ = nullptr;
    int ref_ = -1;
    double S_[6] = {}, D_[6] = {};    // s(phi_ref) and s'(phi_ref)
    long long evaluations_ = 0, fallbacks_ = 0;
};

}  // namespace coilspring::cyclic_peak
