// The cycle's principal-stress peak (src/modal/cyclic_peak.hpp) against independent references:
// Eigen's iterative 3 x 3 eigen solver and a two-level brute-force scan of the cycle.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <limits>
#include <vector>

#include "coilspring/common/errors.hpp"
#include "coilspring/modal/modal_stress.hpp"
#include "modal/cyclic_peak.hpp"

using namespace coilspring;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

Eigen::Vector3d eigen_reference(const double* s) {  // ascending
    Eigen::Matrix3d m;
    m << s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2];
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m, Eigen::EigenvaluesOnly).eigenvalues();
}

// Rounding allowance of the closed-form extremes (cyclic_peak.hpp): eps-sized relative to the
// largest eigenvalue, and eps p^2 / gap for a nearly double extreme (p: deviatoric size).
double closed_form_allowance(const Eigen::Vector3d& e) {
    const double scale = e.cwiseAbs().maxCoeff(), p = 0.5 * (e(2) - e(0));
    const double gap = std::min(e(2) - e(1), e(1) - e(0));
    return 16.0 * kEps * (scale + (gap > 0.0 ? p * p / gap : 1e300));
}

double random_unit() { return std::rand() / double(RAND_MAX) - 0.5; }

// s1 of Re(a e^{i phi}) for the 6 complex components a (Eigen's solver).
double s1_at(const cd* a, double phi) {
    double s[6];
    for (int c = 0; c < 6; ++c) s[c] = (a[c] * std::polar(1.0, phi)).real();
    return eigen_reference(s)(2);
}

}  // namespace

TEST_CASE("closed-form extreme principal stresses equal Eigen's solver", "[modal-stress]") {
    std::srand(20261217);
    for (int i = 0; i < 20000; ++i) {
        double s[6];
        for (double& x : s) x = random_unit() * (i % 3 == 0 ? 1e9 : 1.0);
        if (i % 5 == 0) s[3] = s[4] = s[5] = 0.0;  // diagonal: eigenvalues known exactly
        const Eigen::Vector3d e = eigen_reference(s);
        double largest, smallest;
        cyclic_peak::extreme_principal(s, largest, smallest);
        const double tol = closed_form_allowance(e);
        INFO("tensor " << i);
        CHECK(std::abs(largest - e(2)) <= tol);
        CHECK(std::abs(smallest - e(0)) <= tol);
    }
    // Exact double and triple eigenvalues, and the zero tensor.
    const double doubled[6] = {2.0, 2.0, -1.0, 0.0, 0.0, 0.0}, iso[6] = {3.0, 3.0, 3.0, 0.0, 0.0, 0.0},
                 zero[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double l, m;
    cyclic_peak::extreme_principal(doubled, l, m);
    CHECK(l == Approx(2.0).epsilon(4 * kEps));
    CHECK(m == Approx(-1.0).epsilon(4 * kEps));
    cyclic_peak::extreme_principal(iso, l, m);
    CHECK((l == 3.0 && m == 3.0));
    cyclic_peak::extreme_principal(zero, l, m);
    CHECK((l == 0.0 && m == 0.0));
}

TEST_CASE("cyclic principal peak is certified against a two-level brute-force scan", "[modal-stress]") {
    // Random complex amplitudes (fixed seed; some have two separate peaks of s1 over the cycle).
    // Reference B: 20 000 phases, then 801 phases over the coarse step either side of every
    // coarse peak within cos(pi / 20000) of the best: the finest spacing is
    // d = 2 pi / 20000 / 400, so V cos(d / 2) <= B <= V (V: the true peak, Eigen's rounding
    // aside). The search promises R <= V and V <= R (1 + 1e-12), for any number of phases.
    const int points = 40, coarse = 20000, fine = 400;
    const double rtol = 1e-12, half_fine = kPi / coarse / fine;
    Eigen::MatrixXcd a(6 * points, 1);
    std::srand(20261218);
    for (Eigen::Index i = 0; i < a.rows(); ++i) a(i, 0) = cd(random_unit(), random_unit());
    std::vector<double> B(points), allow(points);
    for (int p = 0; p < points; ++p) {
        const cd* ap = &a(6 * p, 0);
        std::vector<double> f(coarse);
        for (int k = 0; k < coarse; ++k) f[k] = s1_at(ap, 2 * kPi * k / coarse);
        const double top = *std::max_element(f.begin(), f.end());
        double best = top, best_phi = 0.0;
        for (int k = 0; k < coarse; ++k) {
            if (f[k] < top * std::cos(kPi / coarse) || f[k] < f[(k + coarse - 1) % coarse] || f[k] < f[(k + 1) % coarse])
                continue;
            for (int j = -fine; j <= fine; ++j) {
                const double phi = 2 * kPi * (k + j / double(fine)) / coarse, v = s1_at(ap, phi);
                if (v > best) best = v, best_phi = phi;
            }
        }
        B[p] = best;
        double s[6];
        for (int c = 0; c < 6; ++c) s[c] = (ap[c] * std::polar(1.0, best_phi)).real();
        allow[p] = closed_form_allowance(eigen_reference(s));
    }
    for (int phases : {8, 24, 72}) {
        const CyclicStress s = cyclic_stress(a, phases);
        for (int p = 0; p < points; ++p) {
            INFO("point " << p << ", " << phases << " phases, R / B - 1 = " << s.max_principal(p, 0) / B[p] - 1.0);
            const double R = s.max_principal(p, 0);
            CHECK(s.min_principal(p, 0) == -R);  // s(phi + pi) = -s(phi)
            CHECK(R <= (B[p] + allow[p]) / std::cos(half_fine) + allow[p]);
            CHECK(R >= B[p] / (1.0 + rtol) - 2.0 * allow[p]);
        }
    }
    CHECK_THROWS_WITH(cyclic_stress(a, 4), Catch::Matchers::Contains("phases"));
}

TEST_CASE("cyclic peak: a flat envelope takes the Brent fallback and stays exact", "[modal-stress]") {
    // Rotating pure shear: xx = tau cos phi, yy = -tau cos phi, xy = tau sin phi has principal
    // stresses tau, 0, -tau at every phase. No bound can certify 1e-12 from a few samples
    // (every interval's bound is tau / cos(h / 2)), so the budget runs out and Brent's method
    // refines the sampled peaks: the result is still tau.
    const double tau = 7.0e6;
    const double P[6] = {tau, -tau, 0.0, 0.0, 0.0, 0.0}, Q[6] = {0.0, 0.0, 0.0, -tau, 0.0, 0.0};
    cyclic_peak::PeakSearch search(24);
    const double R = search.max_principal(P, Q);
    CHECK(search.fallbacks() == 1);
    CHECK(R == Approx(tau).epsilon(16 * kEps));
    // A state in phase (Q = 0): s1 over the cycle is max(s1(P) cos, -s3(P) cos), the peak is
    // s1(P) or -s3(P) at a sample; certified without the fallback.
    const double P2[6] = {3.0, -1.0, 0.5, 0.7, -0.2, 0.4}, Q2[6] = {0, 0, 0, 0, 0, 0};
    double l, m;
    cyclic_peak::extreme_principal(P2, l, m);
    CHECK(search.max_principal(P2, Q2) == Approx(std::max(l, -m)).epsilon(4 * kEps));
    CHECK(search.fallbacks() == 1);
}

TEST_CASE("cyclic stress of stress modes times states equals that of the product", "[modal-stress]") {
    std::srand(5);
    const Eigen::MatrixXd modes = Eigen::MatrixXd::Random(18, 7);
    const Eigen::MatrixXcd states = Eigen::MatrixXcd::Random(7, 30);
    const CyclicStress a = cyclic_stress_of_states(modes, states, 24);
    const CyclicStress b = cyclic_stress(modes.cast<cd>() * states, 24);
    // The two products round differently (a few eps of the amplitudes); the peaks are
    // Lipschitz in the amplitudes with constant ~1.
    const double tol = 1e-13 * b.von_mises.maxCoeff();
    CHECK((a.von_mises - b.von_mises).cwiseAbs().maxCoeff() <= tol);
    CHECK((a.max_principal - b.max_principal).cwiseAbs().maxCoeff() <= tol);
    CHECK((a.min_principal - b.min_principal).cwiseAbs().maxCoeff() <= tol);
    CHECK_THROWS_AS(cyclic_stress_of_states(modes, Eigen::MatrixXcd::Zero(6, 3), 24), InvalidParameter);
    CHECK_THROWS_WITH(cyclic_stress_of_states(modes, Eigen::MatrixXcd::Zero(6, 3), 24),
                      Catch::Matchers::Contains("states"));
    CHECK_THROWS_WITH(cyclic_stress_of_states(Eigen::MatrixXd::Zero(5, 7), states, 24),
                      Catch::Matchers::Contains("stress_modes"));
    CHECK_THROWS_WITH(cyclic_stress_of_states(modes, states, 6), Catch::Matchers::Contains("phases"));
    // Non-finite input: a clear error, not a peak that silently skips the bad samples.
    Eigen::MatrixXcd bad = states;
    bad(3, 4) = cd(std::numeric_limits<double>::quiet_NaN(), 0.0);
    CHECK_THROWS_WITH(cyclic_stress_of_states(modes, bad, 24), Catch::Matchers::Contains("states"));
    Eigen::MatrixXd bad_modes = modes;
    bad_modes(2, 1) = std::numeric_limits<double>::infinity();
    CHECK_THROWS_WITH(cyclic_stress_of_states(bad_modes, states, 24), Catch::Matchers::Contains("stress_modes"));
    CHECK_THROWS_WITH(cyclic_stress(modes.cast<cd>() * bad, 24), Catch::Matchers::Contains("amplitudes"));
}
