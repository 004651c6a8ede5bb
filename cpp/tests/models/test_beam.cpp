// Beam finite elements of the helix: element matrices against closed forms, the assembled
// model against Castigliano's theorem and against the exact dynamic stiffness (wave model).
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>

#include "coilspring/models/beam/beam_model.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/models/wave/wave_model.hpp"
#include "models/helix_references.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("beam: one Timoshenko element gives the exact cantilever tip deflection", "[beam]") {
    const RodSection s = RodSection::of(helix_spring());
    const double L = 0.3;
    const Matrix12 k = timoshenko_element_stiffness(s, L);
    // Clamp node 1, unit tip force along v (local y): tip DOFs 6..11.
    const Eigen::Matrix<double, 6, 6> kt = k.block<6, 6>(6, 6);
    Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
    f(1) = 1.0;
    const Eigen::Matrix<double, 6, 1> u = kt.ldlt().solve(f);
    CHECK(u(1) == Approx(L * L * L / (3 * s.EI()) + L / s.GAs()).epsilon(1e-10));
    CHECK(u(5) == Approx(L * L / (2 * s.EI())).epsilon(1e-10));   // rz = dv/dx
    f.setZero();
    f(2) = 1.0;                                                   // along w
    const Eigen::Matrix<double, 6, 1> w = kt.ldlt().solve(f);
    CHECK(w(2) == Approx(L * L * L / (3 * s.EI()) + L / s.GAs()).epsilon(1e-10));
    CHECK(w(4) == Approx(-L * L / (2 * s.EI())).epsilon(1e-10));  // ry = -dw/dx
}

TEST_CASE("beam: element mass carries the rigid-body mass and rotary inertia", "[beam]") {
    const RodSection s = RodSection::of(helix_spring());
    const double L = 0.05;
    const Matrix12 m = timoshenko_element_mass(s, L);
    CHECK((m - m.transpose()).norm() <= 1e-14 * m.norm());
    for (int dir = 0; dir < 3; ++dir) {
        Eigen::Matrix<double, 12, 1> u = Eigen::Matrix<double, 12, 1>::Zero();
        u(dir) = u(dir + 6) = 1.0;
        CHECK(u.dot(m * u) == Approx(s.rho * s.area * L).epsilon(1e-12));
    }
    // Rigid rotation about the element's z axis through node 1: v = x, rz = 1.
    Eigen::Matrix<double, 12, 1> r = Eigen::Matrix<double, 12, 1>::Zero();
    r(5) = r(11) = 1.0;
    r(7) = L;
    const double expected = s.rho * s.area * L * L * L / 3.0 + s.rho * s.inertia * L;
    CHECK(r.dot(m * r) == Approx(expected).epsilon(1e-12));
    // Eigenvalues positive (consistent mass is positive definite).
    CHECK(Eigen::SelfAdjointEigenSolver<Matrix12>(m).eigenvalues().minCoeff() > 0.0);
}

TEST_CASE("beam: static stiffness converges to Castigliano's closed forms", "[beam]") {
    // Chord elements shorten the moment arms by O((2 pi / n)^2): second-order convergence.
    const SpringSpec spec = helix_spring();
    const helix_refs::Castigliano ref = helix_refs::castigliano(spec);
    double prev_axial = 0.0, prev_lat = 0.0;
    for (int n : {20, 40, 80, 160}) {
        const BeamModel model(spec, n);
        const Eigen::Matrix<double, 6, 6> c = helix_refs::axis_top_stiffness(model.master_static_stiffness(), model).inverse();
        const double err_axial = std::abs(1.0 / c(2, 2) / ref.axial - 1.0);
        const double err_lat = std::abs(1.0 / c(0, 0) / ref.lateral_x - 1.0);
        INFO("n = " << n << " axial error " << err_axial << " lateral error " << err_lat);
        if (prev_axial > 0.0) {
            CHECK(prev_axial / err_axial == Approx(4.0).epsilon(0.1));
            CHECK(prev_lat / err_lat == Approx(4.0).epsilon(0.1));
        }
        prev_axial = err_axial;
        prev_lat = err_lat;
        if (n == 160) {
            CHECK(err_axial < 1e-3);
            CHECK(err_lat < 1e-3);
        }
    }
}

TEST_CASE("beam: first 8 constrained frequencies converge to the exact dynamic stiffness", "[beam]") {
    const SpringSpec spec = helix_spring();
    const WaveModel wave(spec);
    const Eigen::VectorXd exact = wave.natural_frequencies(8);
    Eigen::VectorXd err_prev = Eigen::VectorXd::Constant(8, 1.0);
    for (int n : {40, 80, 160}) {
        const BeamModel model(spec, n);
        const BeamModes m = model.modes(8);
        REQUIRE(m.frequencies_hz.size() == 8);
        const Eigen::VectorXd err = (m.frequencies_hz.array() / exact.array() - 1.0).abs();
        INFO("n = " << n << " max relative error " << err.maxCoeff());
        CHECK((err.array() < err_prev.array()).all());
        err_prev = err;
        if (n == 160) CHECK(err.maxCoeff() < 1e-3);  // the criterion: within 0.1 %
        // Sturm count of the FE model = Wittrick-Williams count of the exact model, between roots.
        const double mid = 2 * kPi * 0.5 * (exact(6) + exact(7));
        CHECK(model.count_below(mid) == wave.count_below(mid));
        CHECK(m.energies[0].label == "expansion");
    }
}

TEST_CASE("beam: harmonic K_p, K_t agree with the wave model (paper spring, seat ties)", "[beam]") {
    const SpringSpec spec = paper_spring();
    const BeamModel model(spec, 160);
    const WaveModel wave(spec);
    Eigen::VectorXd f(3);
    f << 5.0, 40.0, 100.0;
    Eigen::VectorXcd bp, bt, wp, wt;
    model.harmonic(f, bp, bt);
    wave.harmonic(f, wp, wt);
    for (int i = 0; i < 3; ++i) {
        INFO("f = " << f(i));
        CHECK(std::abs(bp(i) / wp(i) - 1.0) < 3e-3);
        CHECK(std::abs(bt(i) / wt(i) - 1.0) < 3e-3);
    }
    CHECK(model.static_stiffness() == Approx(wave.static_stiffness()).epsilon(1e-3));
}

TEST_CASE("beam: coil contact pairs one turn apart with the geometric gap", "[beam]") {
    const SpringSpec spec = helix_spring();
    const BeamModel model(spec, 20);  // 76 elements: nodes one turn apart coincide in angle
    const auto contacts = model.contacts();
    REQUIRE(!contacts.empty());
    for (const auto& c : contacts) {
        CHECK(model.node_theta()(c.node_b) - model.node_theta()(c.node_a) == Approx(2 * kPi));
        CHECK(c.gap0 == Approx(spec.active_pitch - spec.wire_diameter).epsilon(1e-12));
        CHECK(c.gradient.size() == model.reduced_dof_count());
    }
    // Moving the top master down by the pitch closes gaps linearly: a rigid axial shift of
    // the top seat changes the end pair's gap by the shift times the axial direction cosine.
    const auto& last = contacts.back();
    CHECK(last.gradient(model.master_dof(8)) == Approx(last.direction.z()));
}

TEST_CASE("beam: bad input is rejected with the parameter name", "[beam]") {
    CHECK_THROWS_AS(BeamModel(helix_spring(), 2), InvalidParameter);
    const BeamModel model(helix_spring(), 8);
    CHECK_THROWS_AS(model.modes(0, 0.0), InvalidParameter);
    CHECK_THROWS_AS(model.modes(100000), InvalidParameter);
    Eigen::VectorXd f(1);
    f << -1.0;
    Eigen::VectorXcd a, b;
    CHECK_THROWS_AS(model.harmonic(f, a, b), InvalidParameter);
}
