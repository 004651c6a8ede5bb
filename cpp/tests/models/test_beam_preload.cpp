// Preload of the beam model: the Timoshenko element's geometric (initial-stress) stiffness
// against the closed-form buckling load of a pinned column, and the preloaded helix (force
// target, small-preload linearity, frequencies moved by the preload).
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/beam/beam_model.hpp"
#include "models/helix_references.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Lowest buckling load of a pinned-pinned straight column of n elements along x (local = global
// axes), compressive N = -P at every section: K phi = P (-K_G(N = -1)) phi.
double column_buckling_load(const RodSection& s, double length, int n) {
    const int nd = 6 * (n + 1);
    Eigen::MatrixXd k = Eigen::MatrixXd::Zero(nd, nd), kg = Eigen::MatrixXd::Zero(nd, nd);
    BeamResultants unit = BeamResultants::Zero();
    unit.col(0).setConstant(-1.0);
    const double le = length / n;
    const Matrix12 ke = timoshenko_element_stiffness(s, le), kge = timoshenko_geometric_stiffness(s, le, unit);
    for (int e = 0; e < n; ++e) {
        k.block<12, 12>(6 * e, 6 * e) += ke;
        kg.block<12, 12>(6 * e, 6 * e) += kge;
    }
    // Pinned ends: u, v, w, rx held at node 0; v, w, rx at node n (u free: axial shortening).
    std::vector<int> keep;
    for (int i = 0; i < nd; ++i) {
        const int node = i / 6, dof = i % 6;
        const bool held = (node == 0 && dof <= 3) || (node == n && dof >= 1 && dof <= 3);
        if (!held) keep.push_back(i);
    }
    const int nk = static_cast<int>(keep.size());
    Eigen::MatrixXd kr(nk, nk), gr(nk, nk);
    for (int a = 0; a < nk; ++a)
        for (int b = 0; b < nk; ++b) kr(a, b) = k(keep[a], keep[b]), gr(a, b) = -kg(keep[a], keep[b]);
    // (-K_G) phi = mu K phi with K positive definite: P = 1 / mu_max.
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(gr, kr);
    return 1.0 / eig.eigenvalues().maxCoeff();
}
}  // namespace

TEST_CASE("beam preload: geometric stiffness gives the Timoshenko column's closed-form buckling load",
          "[beam][beam-preload]") {
    const RodSection s = RodSection::of(helix_spring());
    const double L = 0.5;  // P_E / kGA = 1 %: shear and the rotary term both matter
    // Closed form of the same continuum: v = a sin(kx), theta_z = b cos(kx), k = pi/L in
    // int EI theta'^2 + kGA (v' - theta)^2 - P v'^2 - P (I/A) theta'^2:
    // (kGA - P)(EI k^2 + kGA - P r^2 k^2) = kGA^2, the smaller root (r^2 = 0: Engesser).
    const double kk = kPi / L, S = s.GAs(), E = s.EI() * kk * kk, c = s.inertia / s.area * kk * kk;
    const double b = c * S + E + S;
    const double exact = (b - std::sqrt(b * b - 4.0 * c * S * E)) / (2.0 * c);
    CHECK(exact < kPi * kPi * s.EI() / (L * L));  // below Euler: shear softens
    double e[4];
    for (int i = 0; i < 4; ++i) e[i] = column_buckling_load(s, L, 4 << i) / exact - 1.0;  // 4, 8, 16, 32
    INFO("buckling error at 4, 8, 16, 32 elements: " << e[0] << " " << e[1] << " " << e[2] << " " << e[3]);
    // Rayleigh-Ritz: an upper bound that converges to the closed form at O(h^2) (measured
    // 1.06e-3, 1.75e-4, 3.8e-5, 9.2e-6: ratios 6.1, 4.6, 4.2 per halving, tending to 4); each
    // halving must cut the error by at least 3.3, and 32 elements must be within 1e-4.
    for (int i = 0; i < 4; ++i) CHECK(e[i] > -1e-12);
    for (int i = 1; i < 4; ++i) CHECK(e[i] <= 0.3 * e[i - 1]);
    CHECK(e[3] < 1e-4);
}

TEST_CASE("beam preload: geometric stiffness is symmetric and linear in the resultants", "[beam][beam-preload]") {
    const RodSection s = RodSection::of(helix_spring());
    BeamResultants r1 = BeamResultants::Random(), r2 = BeamResultants::Random();
    const Matrix12 a = timoshenko_geometric_stiffness(s, 0.05, r1), b = timoshenko_geometric_stiffness(s, 0.05, r2);
    const Matrix12 ab = timoshenko_geometric_stiffness(s, 0.05, r1 + 2.0 * r2);
    CHECK((a - a.transpose()).norm() <= 1e-14 * a.norm());
    CHECK((ab - a - 2.0 * b).norm() <= 1e-12 * ab.norm());
    // Resultants of the element's own deformation: a pure axial stretch gives N only.
    Eigen::Matrix<double, 12, 1> q = Eigen::Matrix<double, 12, 1>::Zero();
    q(6) = 1e-5;
    const BeamResultants n = timoshenko_resultants(s, 0.05, q);
    CHECK(n.col(0).minCoeff() == Approx(s.EA() * 1e-5 / 0.05).epsilon(1e-12));
    CHECK(n.rightCols(5).norm() <= 1e-12 * n.norm());
}

TEST_CASE("beam preload: force target, small-preload linearity and the installed tangent", "[beam][beam-preload]") {
    const SpringSpec spec = paper_spring();
    const BeamModel free(spec, 12);
    const double k0 = free.static_stiffness();
    const Eigen::VectorXd f0 = free.modes(6).frequencies_hz;

    BeamModel a(spec, 12), half(spec, 12), by_force(spec, 12);
    const BeamPreload& p = a.apply_preload("displacement", 0.05, 16);
    CHECK(p.displacement == Approx(0.05).epsilon(1e-12));
    CHECK(p.force == Approx(k0 * 0.05).epsilon(0.05));
    CHECK((p.path_force.tail(15) - p.path_force.head(15)).minCoeff() > 0.0);
    // The same state reached by its force: the incremental scheme is the same path.
    by_force.apply_preload("force", p.force, 16);
    CHECK(by_force.preload().displacement == Approx(0.05).epsilon(2e-3));
    // Frequency shifts are first order in the preload: half the preload, half the shift to
    // within the second-order term (bounded by the shift's own size times the 16 % compression).
    half.apply_preload("displacement", 0.025, 16);
    const Eigen::VectorXd fa = a.modes(6).frequencies_hz, fh = half.modes(6).frequencies_hz;
    for (int i = 0; i < 6; ++i) {
        const double da = fa(i) - f0(i), dh = fh(i) - f0(i);
        CHECK(std::abs(dh - 0.5 * da) <= 0.25 * std::abs(da) + 1e-9 * f0(i));
    }
    CHECK(((fa - f0).cwiseQuotient(f0)).cwiseAbs().maxCoeff() > 5e-3);  // the preload moves them
    CHECK_THROWS_AS(a.apply_preload("displacement", 0.01), InvalidParameter);
    BeamModel bad(spec, 12);
    CHECK_THROWS_AS(bad.apply_preload("weight", 0.01), InvalidParameter);
    CHECK_THROWS_AS(bad.apply_preload("displacement", -0.01), InvalidParameter);
    CHECK_THROWS_AS(bad.apply_preload("displacement", 1.0), InvalidParameter);
}
