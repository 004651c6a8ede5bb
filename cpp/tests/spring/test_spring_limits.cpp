// The plausibility ranges of the spring definition (issue 20, docs/reliability.md "Input
// checks"), each tested at its bound (accepted) and one floating-point step beyond (refused,
// naming the field): E and G in [1e6, 1e13] Pa, density in [100, 1e5] kg/m^3, 1e-5 <= d <= 1 m,
// D <= 10 m, 1 <= n_a, n_t <= 1000, pitch angle at most 45 degrees (p <= pi D).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "coilspring/common/errors.hpp"
#include "coilspring/spring/spring_spec.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;

namespace {
constexpr double kPi = 3.14159265358979323846;
double below(double x) { return std::nextafter(x, -HUGE_VAL); }
double above(double x) { return std::nextafter(x, HUGE_VAL); }

// E and G given, nu = E / 2G - 1 so that the triple is consistent.
Material material(double E, double G, double density = 7850.0) {
    Material m;
    m.youngs_modulus = E, m.shear_modulus = G, m.poisson_ratio = E / (2.0 * G) - 1.0, m.density = density;
    return m;
}

// A Material or SpringSpec whose validate() must refuse `field` by name.
template <class Validated>
void refused(const Validated& v, const char* field) {
    try {
        v.validate();
        FAIL(std::string("accepted: ") + field);
    } catch (const InvalidParameter& e) {
        CHECK(e.parameter() == field);
    }
}

// An open-ended helix of n coils at pitch p (free height n p + d follows), wire d, diameter D.
SpringSpec helix(double d, double D, double n, double p) {
    SpringSpec s = helix_spring();
    s.wire_diameter = d, s.mean_diameter = D, s.total_coils = s.active_coils = n, s.active_pitch = p;
    s.free_height = n * p + d;
    return s;
}
}  // namespace

TEST_CASE("elastic moduli: [1e6, 1e13] Pa, bounds included", "[spring-limits]") {
    CHECK_NOTHROW(material(1e6, 1e6).validate());      // E at its lower bound (nu = -0.5)
    CHECK_NOTHROW(material(2.6e6, 1e6).validate());    // G at its lower bound
    CHECK_NOTHROW(material(1e13, 1e13 / 2.6).validate());  // E at its upper bound
    CHECK_NOTHROW(material(1e13, 1e13).validate());    // G at its upper bound
    refused(material(below(1e6), 1e6), "material.youngs_modulus");
    refused(material(above(1e13), 1e13 / 2.6), "material.youngs_modulus");
    refused(material(2.6e6, below(1e6)), "material.shear_modulus");
    refused(material(1e13, above(1e13)), "material.shear_modulus");
    // A boolean read as 1 Pa (the defect of issue 20) and the GPa-for-Pa slip are far outside.
    CHECK_THROWS_WITH(Material::from_constants(204e9, 1.0, std::nullopt, 7850.0), Contains("material.shear_modulus"));
    refused(material(204.0, 78.5), "material.youngs_modulus");
    CHECK_THROWS_WITH(Material::from_constants(std::nullopt, 1.0, 0.3, 7850.0),
                      Contains("material.shear_modulus") && Contains("[1e+06, 1e+13]"));
    CHECK_THROWS_WITH(Material::from_constants(above(1e13), std::nullopt, 0.3, 7850.0),
                      Contains("material.youngs_modulus"));
}

TEST_CASE("density: [100, 1e5] kg/m^3, bounds included", "[spring-limits]") {
    CHECK_NOTHROW(material(204e9, 78.5e9, 100.0).validate());
    CHECK_NOTHROW(material(204e9, 78.5e9, 1e5).validate());
    refused(material(204e9, 78.5e9, below(100.0)), "material.density");
    refused(material(204e9, 78.5e9, above(1e5)), "material.density");
}

TEST_CASE("sizes: d <= 1 m, D <= 10 m, coils in [1, 1000]", "[spring-limits]") {
    CHECK_NOTHROW(helix(1.0, 10.0, 2.0, 2.0).validate());  // d and D at their bounds
    refused(helix(above(1.0), 10.0, 2.0, 2.0), "wire_diameter");
    refused(helix(0.5, above(10.0), 2.0, 2.0), "mean_diameter");
    CHECK_NOTHROW(helix(1e-5, 1e-4, 3.0, 2e-5).validate());  // d at its lower bound, 10 um
    refused(helix(below(1e-5), 1e-4, 3.0, 2e-5), "wire_diameter");
    refused(helix(5e-324, 1e-4, 3.0, 2e-5), "wire_diameter");  // found by cpp/fuzz: D/d was inf
    CHECK_NOTHROW(helix(0.04, 0.24, 1.0, 0.07).validate());     // one coil
    CHECK_NOTHROW(helix(0.04, 0.24, 1000.0, 0.07).validate());  // 1000 coils
    refused(helix(0.04, 0.24, below(1.0), 0.07), "total_coils");
    refused(helix(0.04, 0.24, above(1000.0), 0.07), "total_coils");
    SpringSpec s = paper_spring();
    s.active_coils = below(1.0);
    refused(s, "active_coils");
}

TEST_CASE("pitch angle at most 45 degrees: p <= pi D in the active and the end zones", "[spring-limits]") {
    const double D = 0.24;
    CHECK_NOTHROW(helix(0.04, D, 3.0, kPi * D).validate());
    refused(helix(0.04, D, 3.0, above(kPi * D)), "active_pitch");
    // Closed ends: the end pitch follows from the free height; its largest value is pi D.
    SpringSpec s = paper_spring();
    const double h_max = s.wire_diameter + s.active_coils * s.active_pitch + 2.0 * s.end_coils() * kPi * s.mean_diameter;
    s.free_height = h_max * (1.0 - 1e-12);
    CHECK_NOTHROW(s.validate());
    s.free_height = h_max * (1.0 + 1e-12);
    refused(s, "free_height");
    CHECK_THROWS_WITH(s.validate(), Contains("pitch angle at most 45 degrees"));
    s.free_height = 100.0;  // the 100 m free height of issue 20
    CHECK_THROWS_WITH(s.validate(), Contains("free_height") && Contains("need free_height <="));
}
