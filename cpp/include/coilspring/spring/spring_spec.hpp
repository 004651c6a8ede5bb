#pragma once
// The spring definition shared by every model. SI units throughout (m, kg, s, N, Pa).
#include <optional>
#include <string>
#include <vector>

namespace coilspring {

// Linear isotropic material. Build it with Material::from_constants from any two of
// E, G, nu (plus the density); a third value, if given, must agree with the other two.
struct Material {
    double youngs_modulus = 0.0;  // E [Pa]
    double shear_modulus = 0.0;   // G [Pa]
    double poisson_ratio = 0.0;   // nu [-]
    double density = 0.0;         // rho [kg/m^3]

    static Material from_constants(std::optional<double> E, std::optional<double> G,
                                   std::optional<double> nu, double density);
    void validate() const;
};

// Damping used by the dynamic models: modal damping ratio in the time domain,
// hysteretic loss factor (K -> K (1 + i eta)) in the frequency domain.
struct Damping {
    double modal_ratio = 0.005;
    double loss_factor = 0.01;
    void validate() const;
};

// How the wire ends are formed.
//  closed: an end zone of constant pitch at each end, (n_t - n_a)/2 turns long, whose pitch
//          follows from the free height (canonical "paper" spring). Seats tie the end zones.
//  open:   a uniform helix, pitch = active pitch everywhere, n_t = n_a, free height =
//          n_a p_a + d (canonical "helix"); the wire end cross-sections are the boundaries.
enum class EndType { closed, open };

struct SpringSpec {
    std::string name = "custom";
    double wire_diameter = 0.0;   // d [m]
    double mean_diameter = 0.0;   // D [m]
    double total_coils = 0.0;     // n_t [-]
    double active_coils = 0.0;    // n_a [-]
    double free_height = 0.0;     // H0 [m], outer seat-to-seat height in the free state
    double active_pitch = 0.0;    // p_a [m/turn]
    EndType ends = EndType::closed;
    Material material;
    Damping damping;

    // Throws InvalidParameter naming the first field that is out of range.
    void validate() const;
    // Non-fatal remarks (e.g. spring index above 20); validate() must pass first.
    std::vector<std::string> warnings() const;

    double mean_radius() const { return 0.5 * mean_diameter; }
    double spring_index() const { return mean_diameter / wire_diameter; }
    double end_coils() const { return 0.5 * (total_coils - active_coils); }  // n_e per end
    double end_pitch() const;     // p_e [m/turn]; = active pitch for open ends
    double wire_area() const;     // pi d^2 / 4
};

const char* to_string(EndType ends);
EndType end_type_from_string(const std::string& text);

// The canonical springs of shared/docs/canonical-spring.md, exactly.
SpringSpec paper_spring();
SpringSpec helix_spring();

}  // namespace coilspring
