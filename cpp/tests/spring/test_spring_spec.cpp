#include <catch2/catch.hpp>
#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/spring/classical.hpp"
#include "coilspring/common/dependencies.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/spring/spring_spec.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;
constexpr double kPi = 3.14159265358979323846;

TEST_CASE("paper preset matches the canonical definition") {
    const SpringSpec s = paper_spring();
    REQUIRE_NOTHROW(s.validate());
    CHECK(s.material.youngs_modulus == Approx(204.1e9));
    CHECK(s.end_coils() == Approx(0.4));
    CHECK(s.end_pitch() == Approx(11.25e-3));
    const Centerline line(s);
    CHECK(line.z(0.0) == Approx(0.020));
    CHECK(line.z(line.theta_max()) == Approx(0.295));
    CHECK(line.theta_max() == Approx(2 * kPi * 4.6));
    CHECK(line.bottom_end_zone_end() == Approx(2 * kPi * 0.4));
    CHECK(line.top_end_zone_begin() == Approx(2 * kPi * 4.2));
    // z at the end of the bottom end zone: 20 + 0.4 * 11.25
    CHECK(line.z(2 * kPi * 0.4) == Approx(0.0245));
}

TEST_CASE("centerline geometry is a helix") {
    const Centerline line(helix_spring());
    const double t = 1.3;
    const Frame f = line.frame(t);
    CHECK(f.tangent.norm() == Approx(1.0));
    CHECK(std::abs(f.tangent.dot(f.normal)) < 1e-14);
    CHECK(f.binormal.norm() == Approx(1.0));
    const double alpha = std::atan(0.070 / (kPi * 0.240));
    CHECK(line.helix_angle(t) == Approx(alpha));
    CHECK(line.curvature(t) == Approx(std::cos(alpha) * std::cos(alpha) / 0.12));
    CHECK(line.total_length() == Approx(3.8 * std::hypot(kPi * 0.24, 0.07)));
    // arc length and its inverse
    CHECK(line.theta_at_arc_length(line.arc_length(5.0)) == Approx(5.0));
    // numerical derivative of position along arc length is the tangent
    const double h = 1e-6;
    const Eigen::Vector3d dp = (line.position(t + h) - line.position(t - h)) / (line.arc_length(t + h) - line.arc_length(t - h));
    CHECK((dp - f.tangent).norm() < 1e-8);
}

TEST_CASE("nearest centerline parameter of a point") {
    const Centerline line(paper_spring());
    for (double t : {0.0, 0.7, 2.5, 9.0, 20.0, line.theta_max()}) {
        const Frame f = line.frame(t);
        const Eigen::Vector3d p = line.position(t) + 0.015 * f.normal - 0.01 * f.binormal;
        CHECK(line.nearest_theta(p) == Approx(t).margin(1e-6));
    }
}

TEST_CASE("classical figures of the paper spring by hand") {
    const ClassicalFigures f = classical_figures(paper_spring());
    // G d^4 / (8 D^3 n_a) = 78500 * 40^4 / (8 * 240^3 * 3.8) N/mm = 478.19 N/mm
    CHECK(f.rate_textbook == Approx(478.19e3).epsilon(1e-4));
    CHECK(f.spring_index == Approx(6.0));
    CHECK(f.wahl_factor == Approx(23.0 / 20.0 + 0.615 / 6.0));
    CHECK(f.bergstrasser_factor == Approx(26.0 / 21.0));
    // active wire: 3.8 * hypot(pi 0.24, 0.07) = 2.8784 m; mass = 7850 * pi 0.02^2 * L
    const double L = 3.8 * std::hypot(kPi * 0.24, 0.07);
    CHECK(f.wire_length_active == Approx(L));
    CHECK(f.mass_active == Approx(7850 * kPi * 4e-4 * L));
    CHECK(f.surge_frequency == Approx(0.5 * std::sqrt(478.19e3 / (7850 * kPi * 4e-4 * L))).epsilon(1e-4));
    CHECK(f.solid_height == Approx(0.315 - 3.8 * 0.030));
    CHECK(f.shear_stress_per_force_nominal == Approx(8 * 0.24 / (kPi * 0.04 * 0.04 * 0.04)));
    // Ancker-Goodier for C = 6, tan(alpha) = 0.07/(0.24 pi), nu = 0.3
    const double ta = 0.07 / (0.24 * kPi);
    CHECK(f.rate_corrected == Approx(f.rate_textbook / (1 - 3.0 / 64 / 9 + 3.3 / 2.6 * ta * ta)));
    // Curved-bar ratio by hand: compliances relative to torsion, shear J / (kappa A R^2) =
    // d^2 / (8 kappa R^2) = 1 / (72 kappa), bending tan^2 GJ / EI = tan^2 / (1 + nu), axial
    // tan^2 GJ / (EA R^2) = tan^2 (G / E) / 72 (E = 2.6 G here).
    const double kappa = 7.8 / 8.8, shear = 1.0 / (72 * kappa);
    const double rest = ta * ta / 1.3 + ta * ta / (72 * 2.6);
    CHECK(f.rate_ratio_3d_to_rod == Approx((1 + shear + rest) / (1 - 3.0 / (16 * 36) + rest)).epsilon(1e-9));
}

namespace {
void expect_invalid(const SpringSpec& s, const std::string& field) {
    try {
        s.validate();
        FAIL("expected InvalidParameter for " << field);
    } catch (const InvalidParameter& e) {
        CHECK(e.parameter() == field);
    }
}
}  // namespace

TEST_CASE("validation names the field") {
    SpringSpec s = paper_spring();
    s.wire_diameter = -1;
    expect_invalid(s, "wire_diameter");
    s = paper_spring(); s.mean_diameter = NAN;
    expect_invalid(s, "mean_diameter");
    s = paper_spring(); s.active_coils = 5.0;
    expect_invalid(s, "active_coils");
    s = paper_spring(); s.active_pitch = 0.039;
    expect_invalid(s, "active_pitch");
    s = paper_spring(); s.free_height = 0.25;   // end pitch negative
    expect_invalid(s, "free_height");
    s = paper_spring(); s.mean_diameter = 0.1;  // C = 2.5
    expect_invalid(s, "mean_diameter");
    s = paper_spring(); s.material.poisson_ratio = 0.5;
    expect_invalid(s, "material.poisson_ratio");
    s = paper_spring(); s.material.density = 0;
    expect_invalid(s, "material.density");
    s = paper_spring(); s.material.youngs_modulus = 210e9;  // inconsistent triple
    expect_invalid(s, "material");
    s = helix_spring(); s.free_height = 0.4;
    expect_invalid(s, "free_height");
    CHECK_THROWS_AS(Material::from_constants(200e9, 80e9, 0.3, 7850), InvalidParameter);
    CHECK(Material::from_constants(200e9, std::nullopt, 0.25, 7850).shear_modulus == Approx(80e9));
    s = paper_spring(); s.mean_diameter = 0.84;  // C = 21: warning only
    REQUIRE_NOTHROW(s.validate());
    CHECK(s.warnings().size() == 1);
}

TEST_CASE("linked numerical libraries work") {
    const DependencyReport r = check_dependencies();
    CHECK(r.cholmod_residual < 1e-12);
    CHECK(r.spectra_error < 1e-8);
    CHECK(r.cvode_error < 1e-7);
    CHECK_THAT(r.sundials_version, Contains("6."));
}
