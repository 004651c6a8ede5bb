// The flexible spring (Craig-Bampton of the solid model) against the full solid model.
#include <catch2/catch.hpp>

#include <cmath>
#include <Eigen/Dense>
#include <memory>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/flexible/flexible_spring.hpp"
#include "coilspring/modal/modal_stress.hpp"
#include "coilspring/modal/reduced_harmonic.hpp"
#include "coilspring/models/solid/solid_model.hpp"

using namespace coilspring;

namespace {
// A coarse paper spring shared by the tests of this file (built once).
const SolidModel& coarse_solid() {
    static std::unique_ptr<SolidModel> solid = [] {
        SolidMeshOptions o;
        o.section_divisions = 6;
        o.segments_per_coil = 10;
        o.outer_ring_layers = 0;
        return std::make_unique<SolidModel>(paper_spring(), o);
    }();
    return *solid;
}
const FlexibleSpring& coarse_flexible() {
    static std::unique_ptr<FlexibleSpring> f = [] {
        FlexibleOptions o;
        o.max_frequency_hz = 1000.0;
        return std::make_unique<FlexibleSpring>(coarse_solid(), o);
    }();
    return *f;
}
}  // namespace

TEST_CASE("flexible spring: reduced static stiffness equals the full model's", "[flexible]") {
    const SolidModel& solid = coarse_solid();
    const FlexibleSpring& flex = coarse_flexible();
    const StaticStiffness k = solid.static_stiffness();
    const int top_uz = flex.master_coordinate(8), top_ux = flex.master_coordinate(6);
    CHECK(flex.stiffness()(top_uz, top_uz) == Approx(k.axial).epsilon(1e-9));
    CHECK(flex.stiffness()(top_ux, top_ux) == Approx(k.lateral).epsilon(1e-9));
    // The whole 12 x 12 block is the full model's master reaction matrix.
    for (int j = 0; j < 12; ++j) {
        MasterVector x = MasterVector::Zero();
        x(j) = 1.0;
        const StaticSolution s = solid.static_response(x);
        for (int i = 0; i < 12; ++i)
            CHECK(flex.stiffness()(flex.master_coordinate(i), flex.master_coordinate(j)) ==
                  Approx(s.reactions(i)).margin(1e-9 * k.axial * 1e3).epsilon(1e-8));
    }
}

TEST_CASE("flexible spring: constrained frequencies equal the full model's below the cutoff", "[flexible]") {
    const SolidModel& solid = coarse_solid();
    const FlexibleSpring& flex = coarse_flexible();
    EigenRequest r;
    r.max_frequency_hz = 1000.0;
    const SolidModes full = solid.modes(r);
    REQUIRE(full.eigen.frequencies_hz.size() == flex.frequencies_hz().size());
    REQUIRE(flex.frequencies_hz().size() >= 6);
    for (int j = 0; j < flex.frequencies_hz().size(); ++j)
        CHECK(flex.frequencies_hz()(j) == Approx(full.eigen.frequencies_hz(j)).epsilon(1e-8));
}

TEST_CASE("flexible spring: top seat free within 1 % of the full model up to half the cutoff", "[flexible]") {
    const FlexibleSpring& flex = coarse_flexible();
    const FrequencyComparison c = compare_frequencies(coarse_solid(), flex, {0, 1, 2, 3, 4, 5}, 500.0);
    REQUIRE(c.full_hz.size() >= 4);
    for (int j = 0; j < c.full_hz.size(); ++j) {
        CHECK(std::abs(c.reduced_hz(j) / c.full_hz(j) - 1.0) < 0.01);
        CHECK(c.reduced_hz(j) >= c.full_hz(j) * (1.0 - 1e-8));  // reduction only stiffens
    }
    CHECK_THROWS_AS(compare_frequencies(coarse_solid(), flex, {12}, 500.0), InvalidParameter);
}

TEST_CASE("flexible spring: recovered static stress equals the full model's", "[flexible]") {
    const SolidModel& solid = coarse_solid();
    const FlexibleSpring& flex = coarse_flexible();
    MasterVector x = MasterVector::Zero();
    x(8) = -0.01;  // 10 mm axial compression of the top seat
    const StaticSolution s = solid.static_response(x);
    const StressRows full = solid.nodal_stress(s.displacement);
    Eigen::VectorXd state = Eigen::VectorXd::Zero(flex.size());
    state(flex.master_coordinate(8)) = -0.01;  // static: constraint modes only
    const Eigen::MatrixXd rec = recover_stress(flex.stress_modes(), state);
    const double scale = full.cwiseAbs().maxCoeff();
    double err = 0.0;
    for (int n = 0; n < full.rows(); ++n)
        for (int c = 0; c < 6; ++c) err = std::max(err, std::abs(rec(6 * n + c, 0) - full(n, c)));
    CHECK(err < 1e-9 * scale);
    // Reduced displacement basis reproduces the static field as well.
    const Eigen::VectorXd u = flex.displacement_basis() * state;
    CHECK((u - s.displacement).norm() < 1e-9 * s.displacement.norm());
}

TEST_CASE("flexible spring: options (released DOFs, extra nodes) and errors", "[flexible]") {
    const SolidModel& solid = coarse_solid();
    FlexibleOptions o;
    o.max_frequency_hz = 0.0;
    o.mode_count = 4;
    o.stress_modes = false;
    o.interface_master_dofs = {0, 1, 2, 3, 4, 5, 8};  // top: only uz kept, the rest released
    const int node = solid.mesh().nearest_surface_node(2 * 3.14159265358979 * 2.3, 0.0);
    o.extra_nodes = {node};
    const FlexibleSpring f(solid, o);
    CHECK(f.interface_count() == 7 + 3);
    CHECK(f.master_coordinate(6) == -1);
    CHECK(f.master_coordinate(8) == 6);
    // Extra interface node: its displacement rows are unit rows on its own coordinates.
    const Eigen::MatrixXd rows = f.displacement_rows({node});
    CHECK(rows(0, 7) == Approx(1.0));
    CHECK(rows(1, 8) == Approx(1.0));
    CHECK(std::abs(rows(0, 8)) < 1e-14);
    // The top seat guided only axially (extra node condensed out, i.e. free) is softer than
    // fully guided, and its stiffness is the full model's static value with those DOFs free.
    const Eigen::MatrixXd& K = f.stiffness();
    const Eigen::Matrix3d Kee = K.block<3, 3>(7, 7);
    const double axial_free_top = K(6, 6) - K.block<1, 3>(6, 7) * Kee.inverse() * K.block<3, 1>(7, 6);
    const double guided = coarse_flexible().stiffness()(8, 8);
    CHECK(axial_free_top < guided);
    CHECK(axial_free_top > 0.3 * guided);
    o.interface_master_dofs = {13};
    CHECK_THROWS_WITH(FlexibleSpring(solid, o), Catch::Matchers::Contains("interface_master_dofs"));
    o.interface_master_dofs = {};
    o.extra_nodes = {solid.mesh().bottom_seat.front()};
    CHECK_THROWS_WITH(FlexibleSpring(solid, o), Catch::Matchers::Contains("seat"));
}

TEST_CASE("flexible spring: stress modes at chosen nodes, and all of them on first use", "[flexible]") {
    const SolidModel& solid = coarse_solid();
    FlexibleOptions o;
    o.max_frequency_hz = 0.0;
    o.mode_count = 3;
    o.stress_modes = false;  // none at construction
    const FlexibleSpring f(solid, o);
    const std::vector<int> nodes = {solid.mesh().nearest_surface_node(7.0, 0.0), 0, solid.mesh().node_count() - 1};
    const Eigen::MatrixXd at = f.point_stress_modes(nodes);
    const Eigen::MatrixXd& all = f.stress_modes();  // computed now
    REQUIRE(all.rows() == 6 * solid.mesh().node_count());
    REQUIRE(at.rows() == 18);
    const double scale = all.cwiseAbs().maxCoeff();
    for (std::size_t p = 0; p < nodes.size(); ++p)
        CHECK((at.middleRows(6 * p, 6) - all.middleRows(6 * nodes[p], 6)).cwiseAbs().maxCoeff() <= 1e-12 * scale);
    CHECK_THROWS_WITH(f.point_stress_modes({-1}), Catch::Matchers::Contains("nodes"));
}

TEST_CASE("flexible spring: K_ii factorized once, on the cross-section split when two domains pay", "[flexible]") {
    // A mesh above CholmodSolver::kTwoDomainMinRows free DOFs; with two OpenMP threads the
    // factorization splits, and the split must be the cross-section (METIS only if it failed).
    SolidMeshOptions mo;
    mo.section_divisions = 6;
    mo.segments_per_coil = 24;
    mo.outer_ring_layers = 0;
    const SolidModel solid(paper_spring(), mo);
    REQUIRE(solid.free_dof_count() >= CholmodSolver::kTwoDomainMinRows);
    FlexibleOptions o;
    o.max_frequency_hz = 0.0;
    o.mode_count = 4;
    o.stress_modes = false;
    const FlexibleSpring f(solid, o);
    if (f.reduction().factor_domains == 2) CHECK(f.reduction().partition_used);
    EigenRequest r;
    r.count = 4;
    const SolidModes full = solid.modes(r);
    for (int j = 0; j < 4; ++j) CHECK(f.frequencies_hz()(j) == Approx(full.eigen.frequencies_hz(j)).epsilon(1e-8));
    // Released top DOFs (the general path on the whole tied matrices): the released master
    // DOFs are interior DOFs on the top side of the split, which must still separate.
    o.interface_master_dofs = {0, 1, 2, 3, 4, 5, 8};
    const FlexibleSpring g(solid, o);
    if (g.reduction().factor_domains == 2) CHECK(g.reduction().partition_used);
}
