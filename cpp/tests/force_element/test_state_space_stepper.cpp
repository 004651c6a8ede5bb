// The fitted state-space element (kind "fitted"): its exact per-pole propagation against the
// closed-form response of x' = p x + u to a cubic, the file round trip, rollback, the static
// stiffness and bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <cstdio>

#include "coilspring/common/errors.hpp"
#include "coilspring/force_element/spring_element.hpp"
#include "coilspring/force_element/state_space_stepper.hpp"
#include "coilspring/io/reduced_model_file.hpp"

using namespace coilspring;
using cd = std::complex<double>;
using Catch::Matchers::Contains;

namespace {

// Two seat DOFs, one real pole and one pair, the seats coupled through different inputs.
ReducedModel fitted_model() {
    ReducedModel rm;
    rm.kind = "fitted";
    rm.seat_dofs = {"bottom_uz", "top_uz"};
    const Eigen::Index m = 2;
    rm.system.M_ff = rm.system.C_ff = rm.system.K_ff = Eigen::MatrixXd(0, 0);
    rm.system.M_fp = rm.system.C_fp = rm.system.K_fp = Eigen::MatrixXd(0, m);
    rm.system.K_pp = (Eigen::MatrixXd(2, 2) << 3e5, -1e5, -1e5, 3e5).finished();
    rm.system.C_pp = (Eigen::MatrixXd(2, 2) << 20.0, 0.0, 0.0, 20.0).finished();
    rm.system.M_pp = Eigen::MatrixXd::Zero(2, 2);
    rm.state_space.poles.resize(2);
    rm.state_space.poles << cd(-900.0, 0.0), cd(-4.0, 2 * M_PI * 64.0);
    rm.state_space.input = (Eigen::MatrixXd(2, 2) << 1.0, 1.0, 0.7, -0.7).finished();
    rm.state_space.output.resize(2, 2);
    rm.state_space.output << cd(-2e7, 0.0), cd(3e6, -1e5), cd(-2e7, 0.0), cd(-3e6, 1e5);
    return rm;
}

// u(t) = sum a_k t^k per seat DOF (a cubic), its derivatives.
struct Cubic {
    Eigen::Vector2d a0{1e-3, -2e-3}, a1{0.05, 0.08}, a2{-3.0, 2.0}, a3{40.0, -25.0};
    Eigen::Vector2d u(double t) const { return a0 + t * (a1 + t * (a2 + t * a3)); }
    Eigen::Vector2d du(double t) const { return a1 + t * (2 * a2 + t * 3 * a3); }
    Eigen::Vector2d ddu(double t) const { return 2 * a2 + 6 * t * a3; }
    Eigen::Vector2d dddu() const { return 6 * a3; }
};

// Closed form of x' = p x + b.u(t), x(0) = x0: x_p = -sum_k (b.u^(k)) / p^(k+1) (exact for a
// polynomial), plus (x0 - x_p(0)) e^(p t).
cd closed_form(cd p, const Eigen::Vector2d& b, const Cubic& c, cd x0, double t) {
    const auto xp = [&](double s) {
        return -(b.dot(c.u(s)) / p + b.dot(c.du(s)) / (p * p) + b.dot(c.ddu(s)) / (p * p * p) +
                 b.dot(c.dddu()) / (p * p * p * p));
    };
    return xp(t) + (x0 - xp(0.0)) * std::exp(p * t);
}

}  // namespace

TEST_CASE("fitted: each state is propagated exactly for a cubic seat motion", "[state-space]") {
    const ReducedModel rm = fitted_model();
    StateSpaceStepper s(rm);
    const Cubic c;
    s.start(0.0, c.u(0.0), c.du(0.0));
    const StepperState s0 = s.state();
    const double steps[] = {1e-3, 2.5e-4, 4e-3, 1e-3, 1e-3, 7.3e-4};
    double t = 0.0;
    for (double h : steps) {
        t += h;
        s.step(h, c.u(t), c.du(t));
        const StepperState st = s.state();
        for (Eigen::Index j = 0; j < 2; ++j) {
            const cd ref = closed_form(rm.state_space.poles(j), rm.state_space.input.row(j).transpose(), c, s0.modal(j), t);
            REQUIRE(std::abs(st.modal(j) - ref) <= 1e-12 * std::abs(ref));
        }
        // Reactions: the states' output, the direct terms, the cubic's velocity at the end.
        Eigen::Vector2d R = (rm.state_space.output * st.modal).real() + rm.system.K_pp * c.u(t) + rm.system.C_pp * c.du(t);
        REQUIRE((s.reactions() - R).norm() <= 1e-12 * R.norm());
    }
    REQUIRE(s.time() == Approx(t).epsilon(1e-14));
}

TEST_CASE("fitted: static stiffness, file round trip, rollback through the SpringElement", "[state-space]") {
    const ReducedModel rm = fitted_model();
    const std::string path = "state_space_roundtrip.csrm";
    write_reduced_model(path, rm);
    const ReducedModel back = read_reduced_model(path);
    std::remove(path.c_str());
    REQUIRE(back.kind == "fitted");
    REQUIRE(back.state_space.poles == rm.state_space.poles);
    REQUIRE(back.state_space.output == rm.state_space.output);
    REQUIRE(back.state_space.input == rm.state_space.input);
    REQUIRE(back.system.K_pp == rm.system.K_pp);

    SpringElement e(back);
    // At rest under a constant seat displacement the element gives K(0) u with
    // K(0) = K_pp + C (-A)^-1 B = K_pp - Re sum c_j b_j^T / p_j.
    Eigen::MatrixXd k0 = rm.system.K_pp;
    for (Eigen::Index j = 0; j < 2; ++j)
        k0 -= (rm.state_space.output.col(j) * rm.state_space.input.row(j).cast<cd>() / rm.state_space.poles(j)).real();
    REQUIRE((e.force_jacobian() + k0).norm() <= 1e-12 * k0.norm());
    const Eigen::Vector2d x(1e-3, -4e-3), zero(0.0, 0.0);
    e.set_seat_motion(x, zero);
    e.reset(0.0);
    REQUIRE((e.seat_forces() + k0 * x).norm() <= 1e-12 * (k0 * x).norm());
    // preload force: the top deflection whose static force is the given one
    e.set_preload_force(500.0);
    REQUIRE(e.preload_deflection() * k0(1, 1) == Approx(500.0).epsilon(1e-12));

    e.set_preload_deflection(0.0);
    e.reset(0.0);
    const Cubic c;
    for (int k = 1; k <= 5; ++k) e.set_seat_motion(c.u(1e-3 * k), c.du(1e-3 * k)), e.do_step(e.time(), 1e-3);
    const std::vector<double> saved = e.serialize();
    e.set_seat_motion(c.u(6e-3), c.du(6e-3)), e.do_step(e.time(), 1e-3);
    const Eigen::VectorXd F1 = e.seat_forces();
    e.deserialize(saved);
    e.set_seat_motion(c.u(6e-3), c.du(6e-3)), e.do_step(e.time(), 1e-3);
    REQUIRE(e.seat_forces() == F1);
    REQUIRE(e.closed_contacts() == 0);
}

TEST_CASE("fitted: an unstable or inconsistent realisation is refused", "[state-space]") {
    ReducedModel rm = fitted_model();
    rm.state_space.poles(0) = cd(10.0, 0.0);
    REQUIRE_THROWS_AS(SpringElement(rm), InvalidParameter);
    rm = fitted_model();
    rm.state_space.input.resize(1, 2);
    REQUIRE_THROWS_WITH(SpringElement(rm), Contains("state_space.input"));
    rm = fitted_model();
    StateSpaceStepper s(rm);
    REQUIRE_THROWS_AS(s.step(-1e-3, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()), InvalidParameter);
}
