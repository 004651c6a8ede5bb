#include "coilspring/spring/classical.hpp"

#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/spring/rod_section.hpp"

namespace coilspring {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

ClassicalFigures classical_figures(const SpringSpec& spec) {
    const Centerline line(spec);  // validates
    const double d = spec.wire_diameter, D = spec.mean_diameter, n_a = spec.active_coils;
    const double C = spec.spring_index();
    const double G = spec.material.shear_modulus, nu = spec.material.poisson_ratio;

    ClassicalFigures f{};
    f.spring_index = C;
    f.active_helix_angle = std::atan(spec.active_pitch / (kPi * D));
    f.rate_textbook = G * std::pow(d, 4) / (8.0 * std::pow(D, 3) * n_a);
    // Ancker & Goodier, "Pitch and curvature corrections for helical springs", J. Appl. Mech. 25 (1958):
    // delta = (8 F D^3 n / G d^4) [1 - (3/64)(d/R)^2 + (3 + nu)/(2 (1 + nu)) tan^2(alpha)].
    const double d_over_R = d / spec.mean_radius();
    const double tan_a = std::tan(f.active_helix_angle);
    const double compliance_factor =
        1.0 - 3.0 / 64.0 * d_over_R * d_over_R + (3.0 + nu) / (2.0 * (1.0 + nu)) * tan_a * tan_a;
    f.rate_corrected = f.rate_textbook / compliance_factor;

    f.wire_length_total = line.total_length();
    f.wire_length_active = n_a * std::hypot(kPi * D, spec.active_pitch);

    {  // Curved-bar correction of rod theory (docs/validation.md, "Against the solid model").
        const RodSection rod = RodSection::of(spec);
        const double L = f.wire_length_active, R = spec.mean_radius();
        const double c = std::cos(f.active_helix_angle), s = std::sin(f.active_helix_angle);
        const double torsion = L * R * R * c * c / rod.GJ(), shear = L * c * c / rod.GAs();
        const double bending_axial = L * R * R * s * s / rod.EI() + L * s * s / rod.EA();
        f.rate_ratio_3d_to_rod =
            (torsion + shear + bending_axial) / ((1.0 - 3.0 / (16.0 * C * C)) * torsion + bending_axial);
    }
    const double mass_per_length = spec.material.density * spec.wire_area();
    f.mass_total = mass_per_length * f.wire_length_total;
    f.mass_active = mass_per_length * f.wire_length_active;
    f.surge_frequency = 0.5 * std::sqrt(f.rate_textbook / f.mass_active);
    f.travel_to_solid = n_a * (spec.active_pitch - d);
    f.solid_height = spec.free_height - f.travel_to_solid;

    f.wahl_factor = (4.0 * C - 1.0) / (4.0 * C - 4.0) + 0.615 / C;
    f.bergstrasser_factor = (4.0 * C + 2.0) / (4.0 * C - 3.0);
    f.shear_stress_per_force_nominal = 8.0 * D / (kPi * d * d * d);
    f.shear_stress_per_force = f.bergstrasser_factor * f.shear_stress_per_force_nominal;
    f.shear_stress_per_deflection = f.shear_stress_per_force * f.rate_textbook;
    return f;
}

}  // namespace coilspring
