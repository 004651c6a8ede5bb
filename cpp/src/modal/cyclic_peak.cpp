#include "modal/cyclic_peak.hpp"

#include <algorithm>
#include <cmath>

namespace coilspring::cyclic_peak {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoBySqrt3 = 1.15470053837925152902;

// Largest root of x^3 - 3x - 2r = 0, r in [-1, 1] (the roots are 2 cos((acos r + 2 pi j) / 3)),
// with no trigonometric call: x = 1 + t w with t = sqrt((1 + r) / 2), where w in [1, 2 / sqrt 3]
// solves h(w) = w^2 (3 + t w) - 4 = 0. h' = 3 w (2 + t w) >= 6 and h'' / (2 h') <= 0.72 on that
// range, so Newton's method from the chord w = 2 / sqrt 3 - (2 / sqrt 3 - 1) t (error < 0.01)
// reaches rounding in three steps (errors below 7e-5, 4e-9, 1e-17). h is convex and increasing,
// so every Newton iterate after the first lies above the root: 1 + t w bounds x from above.
[[gnu::always_inline]] inline double chord(double t) { return kTwoBySqrt3 - (kTwoBySqrt3 - 1.0) * t; }
[[gnu::always_inline]] inline double newton_step(double w, double t) {
    const double tw = t * w;
    return w - (w * w * (3.0 + tw) - 4.0) / (3.0 * w * (2.0 + tw));
}
[[gnu::always_inline]] inline double top_root(double r) {
    const double t = std::sqrt(0.5 + 0.5 * r);
    const double w = newton_step(newton_step(newton_step(chord(t), t), t), t);
    return 1.0 + t * w;
}
// After one step the bound on x exceeds it by at most 7e-5 t <= 1e-4 (relative to p).
constexpr double kOneStepError = 1e-4;

// Mean stress q, deviatoric size p = sqrt(tr(dev^2) / 6) and r = det(dev / p) / 2 in [-1, 1]:
// the eigenvalues are q + p x for the roots x of x^3 - 3x - 2r. (dev / p keeps det in range.)
[[gnu::always_inline]] inline void invariants(const double* s, double& q, double& p, double& r) {
    q = (s[0] + s[1] + s[2]) * (1.0 / 3.0);
    const double a = s[0] - q, b = s[1] - q, c = s[2] - q;
    p = std::sqrt((a * a + b * b + c * c + 2.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5])) * (1.0 / 6.0));
    if (!(p > 0.0)) {
        p = r = 0.0;
        return;
    }
    const double i = 1.0 / p;
    const double A = a * i, B = b * i, C = c * i, X = s[3] * i, Y = s[4] * i, Z = s[5] * i;
    r = std::clamp(0.5 * (A * (B * C - Y * Y) - X * (X * C - Y * Z) + Z * (X * Y - B * Z)), -1.0, 1.0);
}

[[gnu::always_inline]] inline void extremes(const double* s, double& largest, double& smallest) {
    double q, p, r;
    invariants(s, q, p, r);
    largest = q + p * top_root(r);
    smallest = q - p * top_root(-r);  // the roots of x^3 - 3x + 2r are minus those for r
}

[[gnu::always_inline]] inline double largest_principal(const double* s) {
    double q, p, r;
    invariants(s, q, p, r);
    return q + p * top_root(r);
}

// Brent's maximisation of f on [a, b] (golden section with parabolic steps) from the interior
// point x (value fx), with two more known points w, v (so the first step can be parabolic); to
// |dx| <= tol. Returns the largest value seen.
template <class F>
double brent_max(F f, double a, double b, double x, double fx, double w, double fw, double v, double fv, double tol) {
    constexpr double golden = 0.3819660112501051;
    double d = 0.0, e = b - a;
    for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (a + b);
        if (std::abs(x - m) <= 2.0 * tol - 0.5 * (b - a)) break;
        bool golden_step = true;
        if (std::abs(e) > tol) {  // parabola through x, w, v (maximising f = minimising -f)
            double r = (x - w) * (fv - fx), q = (x - v) * (fw - fx), p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if (q > 0.0) p = -p;
            q = std::abs(q);
            const double e_old = e;
            e = d;
            if (std::abs(p) < std::abs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
                d = p / q;
                const double u = x + d;
                if (u - a < 2.0 * tol || b - u < 2.0 * tol) d = x < m ? tol : -tol;
                golden_step = false;
            }
        }
        if (golden_step) {
            e = (x < m ? b : a) - x;
            d = golden * e;
        }
        const double u = std::abs(d) >= tol ? x + d : x + (d > 0 ? tol : -tol);
        const double fu = f(u);
        if (fu >= fx) {
            (u < x ? b : a) = x;
            v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
        } else {
            (u < x ? a : b) = u;
            if (fu >= fw || w == x) {
                v = w, fv = fw, w = u, fw = fu;
            } else if (fu >= fv || v == x || v == w) {
                v = u, fv = fu;
            }
        }
    }
    return fx;
}

// The bound U^2 of an interval of length h (1 - cos h = omc, sin h) with end values fa, fb, or
// -1 when the sinusoid through both peaks outside it (then U <= max(fa, fb)) or an end is <= 0
// (then phi* is over pi / 2 away from that end, outside the interval). tan_alpha: the bound's
// peak lies at phi_a + alpha.
double bound2(double fa, double fb, double omc, double sin_h, double& tan_alpha) {
    const double cos_h = 1.0 - omc;
    if (!(fa > 0.0) || !(fb > 0.0) || fb < fa * cos_h || fa < fb * cos_h) return -1.0;
    tan_alpha = ((fb - fa) + fa * omc) / (fa * sin_h);
    return fa * fa * (1.0 + tan_alpha * tan_alpha);
}

}  // namespace

void extreme_principal(const double* s, double& largest, double& smallest) { extremes(s, largest, smallest); }

PeakSearch::PeakSearch(int phases, double rtol, int budget)
    : half_((phases + 1) / 2), n_(2 * half_), rtol_(rtol), budget_(budget) {
    const double step = 2.0 * kPi / n_;
    tan_half_step_ = std::tan(0.5 * step);
    cos_step_ = std::cos(step);
    sin_step_ = std::sin(step);
    cos_half_step_ = std::cos(0.5 * step);
    cos_.resize(half_);
    sin_.resize(half_);
    for (int k = 0; k < half_; ++k) cos_[k] = std::cos(step * k), sin_[k] = std::sin(step * k);
    v_.resize(n_);
    t_.resize(n_);
    w_.resize(n_);
    exact_.resize(n_);
    q_.resize(half_);
    p_.resize(half_);
    open_.reserve(n_ + 2 * budget_ + 2);
}

void PeakSearch::set_reference(int k) {
    if (k == ref_) return;
    ref_ = k;
    const double c = k < half_ ? cos_[k] : -cos_[k - half_], sn = k < half_ ? sin_[k] : -sin_[k - half_];
    for (int i = 0; i < 6; ++i) S_[i] = P_[i] * c - Q_[i] * sn, D_[i] = -P_[i] * sn - Q_[i] * c;
}

// f at phi_ref + d, tau = tan(d / 2): s = S cos d + D sin d = (S (1 - tau^2) + 2 tau D) / (1 + tau^2),
// and s1 is positively homogeneous, so no sine or cosine is needed.
double PeakSearch::evaluate(int ref, double tau) {
    set_reference(ref);
    ++evaluations_;
    const double c = 1.0 - tau * tau, sn = 2.0 * tau;
    double s[6];
    for (int i = 0; i < 6; ++i) s[i] = S_[i] * c + D_[i] * sn;
    return largest_principal(s) / (1.0 + tau * tau);
}

// Sample j's value exactly: the two Newton steps that the samples skipped (the same arithmetic
// as top_root, so the same bits).
double PeakSearch::polish(int j) {
    if (!exact_[j]) {
        const double t = t_[j], w = newton_step(newton_step(w_[j], t), t);
        const int k = j < half_ ? j : j - half_;
        v_[j] = (j < half_ ? q_[k] : -q_[k]) + p_[k] * (1.0 + t * w);
        exact_[j] = 1;
    }
    return v_[j];
}

double PeakSearch::max_principal(const double* P, const double* Q) {
    P_ = P, Q_ = Q, ref_ = -1;
    // Samples, first as upper bounds (one Newton step; exact - 0 <= v - f <= 1e-4 p): most of them
    // only show that an interval cannot hold the peak, and only the others are made exact.
    for (int k = 0; k < half_; ++k) {
        double s[6], r;
        for (int c = 0; c < 6; ++c) s[c] = P[c] * cos_[k] - Q[c] * sin_[k];
        invariants(s, q_[k], p_[k], r);
        for (int j : {k, k + half_}) {
            const double t = std::sqrt(0.5 + (j == k ? 0.5 : -0.5) * r);  // s1(phi + pi) = -s3(phi)
            t_[j] = t;
            w_[j] = newton_step(chord(t), t);
            v_[j] = (j == k ? q_[k] : -q_[k]) + p_[k] * (1.0 + t * w_[j]);
            exact_[j] = 0;
        }
    }
    const int top = static_cast<int>(std::max_element(v_.begin(), v_.end()) - v_.begin());
    double best = polish(top);
    if (!(best > 0.0)) {  // no stress at all (the peak is >= 0): check every sample
        for (int j = 0; j < n_; ++j) best = std::max(best, polish(j));
        if (!(best > 0.0)) return std::max(best, 0.0);
    }
    const double grow = (1.0 + rtol_) * (1.0 + rtol_);
    double limit = best * best * grow;
    open_.clear();
    const double omc = 1.0 - cos_step_;
    // The bound of a sample interval (U^2, or max(fa, fb)^2 when the sinusoid peaks outside it).
    auto sample_bound = [&](Interval& iv) {
        iv.u2 = bound2(iv.fa, iv.fb, omc, sin_step_, iv.tan_alpha);
        const double m = std::max(iv.fa, iv.fb);
        return iv.u2 < 0.0 ? (m > 0.0 ? m * m : -1.0) : iv.u2;
    };
    for (int k = 0; k < n_; ++k) {
        const int k1 = (k + 1) % n_;
        Interval iv{k, 0.0, v_[k], tan_half_step_, v_[k1], 0.0, 0.0};
        if (!(sample_bound(iv) > limit)) continue;  // the bound is increasing in fa, fb
        if (!exact_[k] || !exact_[k1]) {
            iv.fa = polish(k), iv.fb = polish(k1);
            best = std::max(best, std::max(iv.fa, iv.fb));
            limit = best * best * grow;
            sample_bound(iv);
        }
        if (iv.u2 > limit) open_.push_back(iv);
    }
    open_.erase(std::remove_if(open_.begin(), open_.end(), [&](const Interval& i) { return !(i.u2 > limit); }),
                open_.end());
    for (int used = 0; !open_.empty(); ++used) {
        if (used == budget_) {
            ++fallbacks_;
            for (int j = 0; j < n_; ++j) best = std::max(best, polish(j));
            return std::max(best, refine_local_maxima(best));
        }
        std::size_t worst = 0;
        for (std::size_t i = 1; i < open_.size(); ++i)
            if (open_[i].u2 > open_[worst].u2) worst = i;
        const Interval iv = open_[worst];
        // Split at the bound's peak phi_a + alpha: tau = tan(d_a / 2 + alpha / 2).
        const double th = iv.tan_alpha / (1.0 + std::sqrt(1.0 + iv.tan_alpha * iv.tan_alpha));
        const double margin = 1e-6 * (iv.tb - iv.ta);
        const double tc = std::clamp((iv.ta + th) / (1.0 - iv.ta * th), iv.ta + margin, iv.tb - margin);
        const double fc = evaluate(iv.ref, tc);
        best = std::max(best, fc);
        limit = best * best * grow;
        auto part = [&](double ta, double fa, double tb, double fb) {
            // Length h of [d_a, d_b] from the taus: 1 - cos h = 2 dt^2 / D, sin h = 2 dt (1 + ta tb) / D.
            const double D = (1.0 + ta * ta) * (1.0 + tb * tb), dt = tb - ta;
            Interval out{iv.ref, ta, fa, tb, fb, 0.0, 0.0};
            out.u2 = bound2(fa, fb, 2.0 * dt * dt / D, 2.0 * dt * (1.0 + ta * tb) / D, out.tan_alpha);
            return out;
        };
        open_[worst] = part(iv.ta, iv.fa, tc, fc);
        open_.push_back(part(tc, fc, iv.tb, iv.fb));
        open_.erase(std::remove_if(open_.begin(), open_.end(), [&](const Interval& i) { return !(i.u2 > limit); }),
                    open_.end());
    }
    return best;
}

// The fallback: Brent's method on every sampled local maximum that could beat `best` (its own
// peak is at most v_k / cos(pi / n) when it lies between the two neighbours), over the phases
// between its neighbours (tau in [-tan(pi / n), tan(pi / n)]), to 1e-6 rad (d phi <= 2 d tau).
double PeakSearch::refine_local_maxima(double best) {
    const double T = tan_half_step_;
    for (int k = 0; k < n_; ++k) {
        const double here = v_[k], left = v_[(k + n_ - 1) % n_], right = v_[(k + 1) % n_];
        if (here < left || here < right || here <= best * cos_half_step_) continue;
        auto f = [&](double tau) { return evaluate(k, tau); };
        const double peak = left >= right ? brent_max(f, -T, T, 0.0, here, -T, left, T, right, 5e-7)
                                          : brent_max(f, -T, T, 0.0, here, T, right, -T, left, 5e-7);
        best = std::max(best, peak);
    }
    return best;
}

}  // namespace coilspring::cyclic_peak
