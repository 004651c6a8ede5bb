// Stress recovery helpers and the reduced vs full-order harmonic solve.
#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <vector>

#include "coilspring/modal/craig_bampton.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/modal/modal_stress.hpp"
#include "coilspring/modal/reduced_harmonic.hpp"
#include "modal/spring_mass_chain.hpp"

using namespace coilspring;
using cd = std::complex<double>;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

TEST_CASE("von Mises and principal stresses of known states", "[modal-stress]") {
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(12, 1);
    c(0, 0) = 100.0;  // point 0: uniaxial
    c(9, 0) = 50.0;   // point 1: pure shear xy
    const Eigen::MatrixXd vm = recovered_von_mises(c);
    CHECK(vm(0, 0) == Approx(100.0));
    CHECK(vm(1, 0) == Approx(50.0 * std::sqrt(3.0)));
    const Eigen::MatrixXd p = recovered_principal(c);
    CHECK(p(0, 0) == Approx(100.0));
    CHECK(p(2, 0) == Approx(0.0).margin(1e-12));
    CHECK(p(3, 0) == Approx(50.0));
    CHECK(p(5, 0) == Approx(-50.0));
    CHECK_THROWS_WITH(recovered_von_mises(Eigen::MatrixXd::Zero(5, 1)), Catch::Matchers::Contains("components"));
}

TEST_CASE("cyclic von Mises peak is exact for out-of-phase components", "[modal-stress]") {
    Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(6, 2);
    a(0, 0) = 10.0;                  // in phase: peak = amplitude
    a(0, 1) = 10.0;                  // xx = 10 cos, yy = 10 sin (90 deg apart)
    a(1, 1) = cd(0.0, 10.0);
    const CyclicStress s = cyclic_stress(a);
    CHECK(s.von_mises(0, 0) == Approx(10.0));
    CHECK(s.von_mises(0, 1) == Approx(10.0 * std::sqrt(1.5)));
    // Brute force over the cycle as an independent check.
    double best = 0.0, s1 = -1e9;
    for (int k = 0; k < 20000; ++k) {
        const double phi = 2 * kPi * k / 20000.0;
        const double xx = (a(0, 1) * std::polar(1.0, phi)).real(), yy = (a(1, 1) * std::polar(1.0, phi)).real();
        best = std::max(best, std::sqrt(xx * xx - xx * yy + yy * yy));
        s1 = std::max(s1, std::max(xx, yy));
    }
    CHECK(s.von_mises(0, 1) == Approx(best).epsilon(1e-6));
    CHECK(s.max_principal(0, 1) == Approx(s1).epsilon(1e-5));
    CHECK(s.min_principal(0, 1) == Approx(-10.0).epsilon(1e-5));
}

TEST_CASE("stress modes and recovery are linear maps", "[modal-stress]") {
    // A 'stress operator' of 2 points on 3 DOFs.
    SparseMatrix S(12, 3);
    S.insert(0, 0) = 2.0;
    S.insert(7, 1) = -1.0;
    S.insert(11, 2) = 4.0;
    Eigen::MatrixXd basis(3, 2);
    basis << 1, 0, 0, 1, 1, 1;
    const Eigen::MatrixXd modes = stress_modes(S, basis);
    const Eigen::MatrixXd sel = select_points(modes, (Eigen::VectorXi(1) << 1).finished());
    Eigen::MatrixXd states(2, 1);
    states << 0.5, 2.0;
    const Eigen::MatrixXd sig = recover_stress(sel, states);
    CHECK(sig(1, 0) == Approx(-2.0));   // yy of point 1 = -1 * u1 = -(0 * 0.5 + 1 * 2)
    CHECK(sig(5, 0) == Approx(10.0));   // zx of point 1 = 4 * u2 = 4 * 2.5
    CHECK_THROWS_AS(select_points(modes, (Eigen::VectorXi(1) << 2).finished()), InvalidParameter);
    CHECK_THROWS_AS(stress_modes(S, Eigen::MatrixXd::Zero(4, 1)), InvalidParameter);
}

TEST_CASE("reduced harmonic matches the full-order solve of a chain", "[modal-stress][harmonic]") {
    const int n = 60;
    const double k = 5e7, m = 0.01;
    const auto [K, M] = spring_mass_chain(n, k, m);
    const double eta = 0.01;
    // Full order: bottom = DOF 0, drive = DOF n-1.
    HarmonicDrive full_drive{{0, n - 1}, n - 1, 0};
    const double f1 = std::sqrt(k / m) * std::sin(kPi / (2.0 * (n - 1))) / kPi;  // first fixed-fixed mode
    Eigen::VectorXd f(5);
    f << 1.0, 0.5 * f1, 0.98 * f1, f1, 1.6 * f1;
    const HarmonicSolution full = harmonic_full(M, K, eta, full_drive, f);
    // Low frequency: K_p = K_t = k_static (1 + i eta).
    CHECK(full.point(0).real() == Approx(k / (n - 1)).epsilon(1e-4));
    CHECK(full.point(0).imag() == Approx(eta * k / (n - 1)).epsilon(1e-3));
    CHECK(full.transfer(0).real() == Approx(k / (n - 1)).epsilon(1e-4));
    // Reduced with modes up to 4 f1: within 0.5 % below 2 f1, including at the resonance.
    CraigBamptonOptions o;
    o.max_frequency_hz = 4 * f1;
    const auto r = craig_bampton(K, M, {0, n - 1}, o);
    HarmonicDrive red_drive{{0, 1}, 1, 0};
    const HarmonicSolution red = harmonic_reduced(r.mass, r.stiffness, Eigen::MatrixXd(), eta, red_drive, f);
    // CB truncation leaves an error ~ (f / f_cut)^2 times the missing modes' mass share: small
    // up to the first resonance (f_cut / 4), a few % at 0.4 f_cut. Relative to max(|K|, k_s),
    // since K_p passes through zero near f1 / 2.
    const double ks = k / (n - 1);
    for (int j = 0; j < f.size(); ++j) {
        const double tol = f(j) <= f1 ? 1e-2 : 5e-2;
        INFO("f = " << f(j) << " red " << red.point(j) << " full " << full.point(j));
        CHECK(std::abs(red.point(j) - full.point(j)) < tol * std::max(std::abs(full.point(j)), ks));
        CHECK(std::abs(red.transfer(j) - full.transfer(j)) < tol * std::max(std::abs(full.transfer(j)), ks));
    }
    // More modes, smaller error (the reduction converges to the full model).
    o.max_frequency_hz = 12 * f1;
    const auto r2 = craig_bampton(K, M, {0, n - 1}, o);
    const HarmonicSolution red2 = harmonic_reduced(r2.mass, r2.stiffness, Eigen::MatrixXd(), eta, red_drive, f);
    CHECK(std::abs(red2.point(4) - full.point(4)) < 0.2 * std::abs(red.point(4) - full.point(4)));
    // Reduced states expand to the full displacement field.
    const Eigen::VectorXcd u = r.basis.cast<cd>() * red.states.col(3);
    CHECK((u - full.states.col(3)).norm() < 1e-2 * full.states.col(3).norm());
    // Resonance: the peak at f1 is about 1/eta times the static value (modal participation).
    CHECK(std::abs(full.point(3)) > 20 * k / (n - 1));
    CHECK_THROWS_WITH(harmonic_reduced(r.mass, r.stiffness, Eigen::MatrixXd(), -1.0, red_drive, f),
                      Catch::Matchers::Contains("loss_factor"));
    CHECK_THROWS_WITH(harmonic_reduced(r.mass, r.stiffness, Eigen::MatrixXd(), eta, HarmonicDrive{{0}, 1, 0}, f),
                      Catch::Matchers::Contains("drive"));
}

TEST_CASE("cyclic principal peak against a brute-force scan of the cycle", "[modal-stress]") {
    // Random complex amplitudes (fixed seed), some with two separate peaks of s1 over the cycle.
    const int points = 40;
    Eigen::MatrixXcd a(6 * points, 1);
    std::srand(20261217);
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        a(i, 0) = cd(std::rand() / double(RAND_MAX) - 0.5, std::rand() / double(RAND_MAX) - 0.5);
    for (int phases : {8, 24, 72}) {
        const CyclicStress s = cyclic_stress(a, phases);
        for (int p = 0; p < points; ++p) {
            // Independent reference: 20 000 phases, Eigen's iterative 3 x 3 eigen solver. Its
            // samples lie within pi / 20000 of the peak: below it by at most ~1.3e-8 relative.
            double s1 = -1e300, s3 = 1e300;
            for (int k = 0; k < 20000; ++k) {
                const double phi = 2 * kPi * k / 20000.0;
                const Eigen::Matrix<double, 6, 1> t = (a.block<6, 1>(6 * p, 0) * std::polar(1.0, phi)).real();
                Eigen::Matrix3d m;
                m << t(0), t(3), t(5), t(3), t(1), t(4), t(5), t(4), t(2);
                const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m, Eigen::EigenvaluesOnly).eigenvalues();
                s1 = std::max(s1, e(2));
                s3 = std::min(s3, e(0));
            }
            INFO("point " << p << ", " << phases << " phases");
            CHECK(s.min_principal(p, 0) == -s.max_principal(p, 0));  // s(phi + pi) = -s(phi)
            CHECK(s.max_principal(p, 0) <= s1 * (1.0 + 1e-7));
            CHECK(-s.min_principal(p, 0) <= -s3 * (1.0 + 1e-7));
            if (phases >= 24) {
                CHECK(s.max_principal(p, 0) == Approx(s1).epsilon(1e-7));
                CHECK(s.min_principal(p, 0) == Approx(s3).epsilon(1e-7));
            } else {  // the guaranteed bound
                CHECK(s.max_principal(p, 0) >= s1 * std::cos(kPi / phases));
            }
        }
    }
    CHECK_THROWS_WITH(cyclic_stress(a, 4), Catch::Matchers::Contains("phases"));
}

TEST_CASE("reduced harmonic: the modal (elementwise) solve equals a dense LU per frequency", "[modal-stress][harmonic]") {
    // A dense symmetric model that is not in modal form: M, K SPD, coupled, 8 coordinates, two
    // prescribed. Damping: none and Rayleigh (both diagonalise with M, K: modal solve), and a
    // general damping matrix (LU path). Reference: Eigen's LU of D_ff at every frequency.
    const int n = 8;
    std::srand(7);
    auto random_spd = [&](double scale) {
        Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
        return Eigen::MatrixXd(scale * (A * A.transpose() + n * Eigen::MatrixXd::Identity(n, n)));
    };
    const Eigen::MatrixXd M = random_spd(1.0), K = random_spd(1e4), G = random_spd(3.0);
    const HarmonicDrive drive{{0, 5}, 5, 0};
    Eigen::VectorXd f(6);
    f << 0.0, 1.0, 3.0, 7.5, 11.0, 30.0;
    for (int c = 0; c < 3; ++c) {
        const Eigen::MatrixXd C = c == 0 ? Eigen::MatrixXd() : c == 1 ? Eigen::MatrixXd(0.01 * M + 1e-4 * K) : G;
        const double eta = c == 0 ? 0.02 : 0.0;
        const HarmonicSolution h = harmonic_reduced(M, K, C, eta, drive, f);
        const Eigen::MatrixXd Cz = C.size() ? C : Eigen::MatrixXd::Zero(n, n);
        const std::vector<int> fr = {1, 2, 3, 4, 6, 7};
        for (int k = 0; k < f.size(); ++k) {
            const double w = 2 * kPi * f(k);
            const Eigen::MatrixXcd D = cd(1.0, eta) * K.cast<cd>() + cd(0.0, w) * Cz.cast<cd>() - (w * w) * M.cast<cd>();
            Eigen::MatrixXcd Dff(6, 6);
            Eigen::VectorXcd rhs(6);
            for (int a = 0; a < 6; ++a) {
                for (int b = 0; b < 6; ++b) Dff(a, b) = D(fr[a], fr[b]);
                rhs(a) = -D(fr[a], 5);
            }
            const Eigen::VectorXcd sf = Dff.partialPivLu().solve(rhs);
            Eigen::VectorXcd s = Eigen::VectorXcd::Zero(n);
            for (int a = 0; a < 6; ++a) s(fr[a]) = sf(a);
            s(5) = 1.0;
            const cd kp = (D.row(5) * s).value(), kt = -(D.row(0) * s).value();
            INFO("damping case " << c << ", f = " << f(k));
            CHECK(std::abs(h.point(k) - kp) < 1e-10 * std::abs(kp));
            CHECK(std::abs(h.transfer(k) - kt) < 1e-10 * std::abs(kt));
            CHECK((h.states.col(k) - s).norm() < 1e-10 * s.norm());
        }
    }
}
