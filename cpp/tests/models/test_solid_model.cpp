// The solid spring: mesh geometry and node sets, mass, rigid-body modes, static stiffness against
// the classical rate, constrained modes with their labels, convergence, stress.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/spring/classical.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/models/solid/solid_model.hpp"
#include "tolerances.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;

SolidMeshOptions mesh_options(int divisions, int segments) {
    SolidMeshOptions o;
    o.section_divisions = divisions;
    o.segments_per_coil = segments;
    return o;
}

const SolidModel& coarse_paper() {
    static const SolidModel model(paper_spring(), mesh_options(12, 16));
    return model;
}
}  // namespace

TEST_CASE("Solid mesh: nodes on the true wire surface, positive Jacobians, seats by the canonical rule", "[solid]") {
    const SpringSpec spec = paper_spring();
    const SolidMesh mesh = build_solid_mesh(spec, mesh_options(12, 12));
    const Centerline line(spec);
    const double a = 0.5 * spec.wire_diameter;
    CHECK(mesh.statistics.min_jacobian_ratio > 0.0);
    CHECK(mesh.statistics.dofs == 3 * mesh.node_count());
    REQUIRE(!mesh.surface.empty());
    double worst = 0.0;
    for (int i : mesh.surface) {
        // Mitre sections where the pitch changes are checked below.
        if (std::abs(mesh.theta(i) - line.bottom_end_zone_end()) < 1e-12 ||
            std::abs(mesh.theta(i) - line.top_end_zone_begin()) < 1e-12)
            continue;
        const Eigen::Vector3d p = mesh.nodes.row(i).transpose();
        worst = std::max(worst, std::abs((p - line.position(line.nearest_theta(p))).norm() / a - 1.0));
    }
    CHECK(worst < 1e-9);  // mid-edge nodes too: the surface is exact at the nodes
    // A mitre section lies on both zones' tubes: distance a from the tangent line of each zone.
    for (int i : mesh.surface)
        for (double kink : {line.bottom_end_zone_end(), line.top_end_zone_begin()})
            if (std::abs(mesh.theta(i) - kink) < 1e-12) {
                const Eigen::Vector3d d = mesh.nodes.row(i).transpose() - line.position(kink);
                for (double side : {-1e-6, 1e-6}) {
                    const Eigen::Vector3d t = line.tangent(kink + side);
                    CHECK((d - d.dot(t) * t).norm() == Approx(a).epsilon(1e-7));
                }
            }
    // Seats: the canonical rule, non-empty, and whole sections well inside the end zones.
    REQUIRE(!mesh.bottom_seat.empty());
    REQUIRE(!mesh.top_seat.empty());
    for (int i : mesh.bottom_seat) CHECK(line.nearest_theta(mesh.nodes.row(i).transpose()) <= line.bottom_end_zone_end() + 1e-9);
    for (int i : mesh.top_seat) CHECK(line.nearest_theta(mesh.nodes.row(i).transpose()) >= line.top_end_zone_begin() - 1e-9);
    int inside = 0;
    for (int i = 0; i < mesh.node_count(); ++i)
        if (mesh.theta(i) < line.bottom_end_zone_end() - 0.05) ++inside;
    int seat_inside = 0;
    for (int i : mesh.bottom_seat)
        if (mesh.theta(i) < line.bottom_end_zone_end() - 0.05) ++seat_inside;
    CHECK(seat_inside == inside);
    CHECK(mesh.top_master.z() == Approx(spec.free_height));
}

TEST_CASE("Solid mesh: nearest surface node by (theta, angle around the wire)", "[solid]") {
    const SpringSpec spec = paper_spring();
    const SolidMesh mesh = build_solid_mesh(spec, mesh_options(12, 12));
    const Centerline line(spec);
    const double th = 0.5 * line.theta_max();
    const int inner = mesh.nearest_surface_node(th, 0.0), outer = mesh.nearest_surface_node(th, kPi);
    const auto radial = [&](int i) { return std::hypot(mesh.nodes(i, 0), mesh.nodes(i, 1)); };
    CHECK(radial(inner) == Approx(line.radius() - 0.5 * spec.wire_diameter).epsilon(1e-3));  // facing the axis
    CHECK(radial(outer) == Approx(line.radius() + 0.5 * spec.wire_diameter).epsilon(1e-3));
    CHECK(std::abs(mesh.theta(inner) - th) < 2 * kPi / 12);
    CHECK_THROWS_AS(mesh.nearest_surface_node(-1.0, 0.0), InvalidParameter);
}

TEST_CASE("Solid mesh options are validated", "[solid]") {
    const SpringSpec spec = paper_spring();
    CHECK_THROWS_AS(build_solid_mesh(spec, mesh_options(10, 12)), InvalidParameter);
    CHECK_THROWS_AS(build_solid_mesh(spec, mesh_options(12, 2)), InvalidParameter);
    SolidMeshOptions o;
    o.outer_ring_fraction = 0.7;
    CHECK_THROWS_AS(build_solid_mesh(spec, o), InvalidParameter);
    o = SolidMeshOptions{};
    o.element_size = -1.0;
    CHECK_THROWS_AS(build_solid_mesh(spec, o), InvalidParameter);
    o.element_size = 0.02;  // one size: 6 ceil(pi 40 / 120) = 12 divisions, ceil(2 pi 120 / 20) = 38 segments
    const SolidMesh m = build_solid_mesh(spec, o);
    CHECK(m.stations.size() == size_t(1 + std::lround(0.4 * 38) * 2 + std::lround(3.8 * 38)));
    // Valid options whose elements fold (long along the wire against thin outer-ring layers,
    // found by fuzzing): a parameter error that names the mesh, not a solver failure.
    o = mesh_options(6, 6);
    o.outer_ring_layers = 2;
    CHECK_THROWS_WITH(build_solid_mesh(spec, o), Catch::Contains("mesh: too coarse for this spring") &&
                                                     Catch::Contains("more segments_per_coil"));
    CHECK_THROWS_AS(build_solid_mesh(spec, o), InvalidParameter);
}

TEST_CASE("Solid model: mass of the wire and rigid-body modes of the free K", "[solid]") {
    const SpringSpec spec = paper_spring();
    const SolidModel& model = coarse_paper();
    const Centerline line(spec);
    const double exact_mass = spec.material.density * spec.wire_area() * line.total_length();
    CHECK(model.total_mass() == Approx(exact_mass).epsilon(1e-3));
    CHECK((model.nodal_masses().array() > 0).all());
    const int n = model.mesh().node_count();
    Eigen::VectorXd rigid(3 * n);
    const Eigen::Vector3d t(0.1, -0.2, 0.3), w(0.5, 0.2, -0.4);
    for (int i = 0; i < n; ++i) rigid.segment<3>(3 * i) = t + w.cross(Eigen::Vector3d(model.mesh().nodes.row(i).transpose()));
    const Eigen::VectorXd f = model.stiffness() * rigid;
    CHECK(f.norm() < 1e-9 * (model.stiffness() * Eigen::VectorXd::Ones(3 * n).cwiseProduct(rigid.cwiseAbs())).norm() + 1e-6);
    CHECK(f.cwiseAbs().maxCoeff() < 1e-6 * model.stiffness().coeffs().cwiseAbs().maxCoeff() * rigid.cwiseAbs().maxCoeff());
    // Reduced matrices: T^T K T, masters last.
    CHECK(model.reduced_stiffness().rows() == model.free_dof_count() + 12);
    CHECK(model.master_dofs().front() == model.free_dof_count());
}

TEST_CASE("Solid model: seat ties by blocks equal the sparse products T^T K T and T^T M T", "[solid]") {
    const SolidModel& model = coarse_paper();
    const SparseMatrix& T = model.tie_transformation();
    const SparseMatrix Tt = T.transpose();
    const int nf = model.free_dof_count();
    for (int which = 0; which < 2; ++which) {
        const SparseMatrix& A = which == 0 ? model.stiffness() : model.mass();
        const SparseMatrix& R = which == 0 ? model.reduced_stiffness() : model.reduced_mass();
        const SparseMatrix& F = which == 0 ? model.free_stiffness() : model.free_mass();
        const SparseMatrix ref = Tt * (A * T);
        REQUIRE(R.rows() == ref.rows());
        REQUIRE(R.nonZeros() == ref.nonZeros());
        double scale = 0.0, worst = 0.0;
        bool same_pattern = true;
        for (int c = 0; c < ref.outerSize(); ++c) {
            SparseMatrix::InnerIterator a(R, c), b(ref, c);
            for (; a && b; ++a, ++b) {
                same_pattern = same_pattern && a.row() == b.row();
                scale = std::max(scale, std::abs(b.value()));
                worst = std::max(worst, std::abs(a.value() - b.value()));
            }
            same_pattern = same_pattern && !a && !b;
        }
        CHECK(same_pattern);
        CHECK(worst <= 1e-13 * scale);
        // The free block is a renumbered copy: bit for bit the product's.
        const SparseMatrix ref_free = ref.topLeftCorner(nf, nf);
        CHECK(F.nonZeros() == ref_free.nonZeros());
        CHECK((Eigen::MatrixXd(F.col(0)) - Eigen::MatrixXd(ref_free.col(0))).cwiseAbs().maxCoeff() == 0.0);
        CHECK(SparseMatrix(F - ref_free).coeffs().cwiseAbs().maxCoeff() == 0.0);
    }
}

TEST_CASE("Solid model: static axial stiffness within 3 % of the classical rate, equilibrium of reactions", "[solid]") {
    const SpringSpec spec = paper_spring();
    const SolidModel& model = coarse_paper();
    const StaticStiffness k = model.static_stiffness();
    const double textbook = classical_figures(spec).rate_textbook;  // 478.19 N/mm
    CHECK(k.axial == Approx(textbook).epsilon(0.03));
    CHECK(k.lateral > 0.0);
    // Forces balance between the two masters; moments balance about the origin.
    const MasterVector& R = k.axial_case.reactions;
    CHECK((R.segment<3>(0) + R.segment<3>(6)).norm() < 1e-6 * k.axial);
    const Eigen::Vector3d moment = R.segment<3>(3) + R.segment<3>(9) +
                                   model.mesh().top_master.cross(Eigen::Vector3d(R.segment<3>(6)));
    CHECK(moment.norm() < 1e-6 * k.axial * spec.free_height);
    // The top seat moved rigidly by (0, 0, 1).
    for (int i : model.mesh().top_seat) CHECK(k.axial_case.displacement(3 * i + 2) == Approx(1.0));
}

TEST_CASE("Solid model: constrained modes, labels, surge frequency", "[solid]") {
    const SpringSpec spec = paper_spring();
    const SolidModel& model = coarse_paper();
    EigenRequest r;
    r.count = 4;
    const SolidModes m = model.modes(r);
    REQUIRE(m.labels.size() == 4);
    // Known types of the paper spring's first modes: first expansion, then twist, then the bending pair.
    CHECK(m.labels[0] == "expansion");
    CHECK(m.labels[1] == "twist");
    CHECK(m.labels[2] == "bending");
    CHECK(m.labels[3] == "bending");
    CHECK(m.eigen.frequencies_hz(0) == Approx(classical_figures(spec).surge_frequency).epsilon(0.05));
    CHECK(m.eigen.residuals.maxCoeff() < 1e-6);
    // Seats at rest in the shapes.
    for (int i : model.mesh().bottom_seat) CHECK(m.shapes.block<3, 1>(3 * i, 0).norm() == 0.0);
    // Every mode below a frequency.
    EigenRequest below;
    below.max_frequency_hz = 0.5 * (m.eigen.frequencies_hz(1) + m.eigen.frequencies_hz(2));
    CHECK(model.modes(below).eigen.frequencies_hz.size() == 2);
}

TEST_CASE("Solid model: K_ff's two-domain LL^T, cut at a cross-section of the wire, gives the whole factor's modes", "[solid]") {
    const SolidModel& model = coarse_paper();
    REQUIRE(model.free_dof_count() >= CholmodSolver::kTwoDomainMinRows);
    EigenRequest r;
    r.count = 8;
    const SolidModes split = model.modes(r);
    CHECK_THAT(split.eigen.method, Catch::Contains("two-domain"));
    const CholmodSolver whole(model.free_stiffness(), CholmodSolver::Kind::llt, CholmodSolver::Ordering::automatic,
                              CholmodSolver::Domains::one);
    const EigenSolution reference = solve_eigen(model.free_stiffness(), model.free_mass(), whole, 0.0, r);
    REQUIRE(split.eigen.frequencies_hz.size() == 8);
    for (int k = 0; k < 8; ++k)
        CHECK(split.eigen.frequencies_hz(k) == Approx(reference.frequencies_hz(k)).epsilon(test::frequency_agreement(r.tolerance)));
}

TEST_CASE("Solid model: first 8 frequencies decrease monotonically under refinement", "[solid]") {
    const SpringSpec spec = paper_spring();
    EigenRequest r;
    r.count = 8;
    Eigen::VectorXd previous;
    for (auto [div, seg] : {std::pair{6, 16}, std::pair{12, 16}, std::pair{12, 24}}) {
        const SolidModel model(spec, mesh_options(div, seg));
        const Eigen::VectorXd f = model.modes(r).eigen.frequencies_hz;
        if (previous.size()) {
            for (int k = 0; k < 8; ++k) CHECK(f(k) < previous(k));
            CHECK(((previous - f).array() / f.array()).maxCoeff() < 0.02);
        }
        previous = f;
    }
}

TEST_CASE("Solid model: torsion stress on the inner side against the Bergstrasser-corrected formula", "[solid]") {
    // Nodal-averaged TET10 stress on the surface converges slowly with the sweep length of the
    // elements (inner-side factor 1.36 at 16 segments per coil, 1.28-1.30 at 32-48): use 32.
    const SpringSpec spec = paper_spring();
    const SolidModel model(spec, mesh_options(12, 32));
    const StaticStiffness k = model.static_stiffness();
    const double force = k.axial;  // the unit-displacement case
    const double th = 0.5 * Centerline(spec).theta_max();
    const auto inner = model.surface_stress(th, 0.0, k.axial_case.displacement);
    const auto outer = model.surface_stress(th, kPi, k.axial_case.displacement);
    const double tau_corrected = classical_figures(spec).shear_stress_per_force * force;
    // Von Mises of pure shear is sqrt(3) tau; the inner side carries more than the outer.
    CHECK(von_mises(inner) / std::sqrt(3.0) == Approx(tau_corrected).epsilon(0.05));
    CHECK(von_mises(inner) > 1.2 * von_mises(outer));
    CHECK_THROWS_AS(model.surface_stress(-1.0, 0.0, k.axial_case.displacement), InvalidParameter);
    CHECK_THROWS_AS(model.nodal_stress(Eigen::VectorXd::Zero(5)), InvalidParameter);
}

TEST_CASE("Solid model: a surface point is located in its element, with the gauge frame", "[solid]") {
    const SolidModel& model = coarse_paper();
    const SolidMesh& mesh = model.mesh();
    for (double coils : {1.2, 2.3, 3.4}) {
        for (double psi : {0.0, 0.7, kPi}) {
            const SurfacePoint sp = model.surface_point(2 * kPi * coils, psi);
            // The shape functions reproduce the point (isoparametric map inverted by Newton).
            Eigen::Vector3d x = Eigen::Vector3d::Zero();
            for (int k = 0; k < 10; ++k) x += sp.weights(k) * mesh.nodes.row(sp.nodes(k)).transpose();
            CHECK((x - sp.position).norm() < 1e-10 * mesh.radius);
            CHECK(sp.weights.sum() == Approx(1.0).epsilon(1e-12));
            // The point is on the wire surface, the frame orthonormal and right-handed.
            const Eigen::Vector3d c = Centerline(model.spec()).position(sp.theta);
            CHECK((sp.position - c).norm() == Approx(mesh.radius).epsilon(1e-12));
            CHECK(std::abs(sp.axis.dot(sp.normal)) < 1e-12);
            CHECK(sp.axis.cross(sp.hoop).dot(sp.normal) == Approx(1.0).epsilon(1e-12));
            CHECK((sp.position - c).normalized().dot(sp.normal) == Approx(1.0).epsilon(1e-12));
        }
    }
    // The interpolated stress is the weighted nodal stress of the element's nodes.
    const StaticStiffness k = model.static_stiffness();
    const SurfacePoint sp = model.surface_point(2 * kPi * 1.2, 0.0);
    const StressRows s = model.nodal_stress(k.axial_case.displacement);
    Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero();
    for (int q = 0; q < 10; ++q) sum += sp.weights(q) * s.row(sp.nodes(q)).transpose();
    const auto direct = model.surface_stress(sp.theta, 0.0, k.axial_case.displacement);
    CHECK((sum - direct).norm() < 1e-10 * direct.norm());
    CHECK_THROWS_AS(model.surface_point(-1.0, 0.0), InvalidParameter);
    CHECK_THROWS_AS(model.surface_point(1.0, NAN), InvalidParameter);
}

TEST_CASE("Solid model: preload by nonlinear statics, its small-deflection limit and force target", "[solid][preload]") {
    const SpringSpec spec = paper_spring();
    const SolidMeshOptions o = mesh_options(6, 16);
    const double k = SolidModel(spec, o).static_stiffness().axial;
    // A tiny deflection: the geometric terms are of relative size delta / (coil radius), so
    // F / (k delta) = 1 to that order.
    SolidModel tiny(spec, o);
    const double delta = 1e-6;
    PreloadRequest r;
    r.value = delta;
    r.steps = 1;
    const PreloadResult& p = tiny.apply_preload(r);
    CHECK(p.displacement == delta);
    CHECK(p.force / (k * delta) == Approx(1.0).epsilon(1e-3));
    CHECK(tiny.static_stiffness().axial == Approx(k).epsilon(1e-3));  // tangent ~ linear K
    CHECK_THROWS_AS(tiny.apply_preload(r), InvalidParameter);          // once per model
    // A real preload (30 mm) by deflection, then by its force: the same state.
    SolidModel by_deflection(spec, o), by_force(spec, o);
    r.value = 0.03;
    r.steps = 3;
    const PreloadResult& a = by_deflection.apply_preload(r);
    CHECK(a.steps == 3);
    CHECK(a.path_force.size() == 3);
    CHECK(a.path_force[0] < a.path_force[1]);
    CHECK(a.force == Approx(k * 0.03).epsilon(0.05));
    PreloadRequest rf;
    rf.target = PreloadRequest::Target::force;
    rf.value = a.force;
    const PreloadResult& b = by_force.apply_preload(rf);
    CHECK(std::abs(b.force - a.force) <= 1e-9 * a.force * 10);
    CHECK(b.displacement == Approx(a.displacement).epsilon(1e-7));
    PreloadRequest bad;
    bad.value = -1.0;
    SolidModel other(spec, o);
    CHECK_THROWS_AS(other.apply_preload(bad), InvalidParameter);
}
