#include "coilspring/spring/spring_spec.hpp"

#include <cmath>
#include <sstream>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRelTolConsistency = 1e-6;

// Plausibility limits (issue 20; docs/spring-definition.md): wider than any real coil spring,
// narrow enough that a unit slip (mm for m, GPa for Pa) or a boolean read as 1 is rejected.
constexpr double kMinModulus = 1e6, kMaxModulus = 1e13;  // Pa: soft elastomers .. diamond
constexpr double kMinDensity = 100.0, kMaxDensity = 1e5;  // kg/m^3: foams .. the densest metals
constexpr double kMaxWireDiameter = 1.0, kMaxMeanDiameter = 10.0;  // m
// 10 um, the finest wire springs; below it a subnormal d passed and gave D/d = inf (cpp/fuzz).
constexpr double kMinWireDiameter = 1e-5;  // m
constexpr double kMinActiveCoils = 1.0, kMaxCoils = 1000.0;

void require_in_closed_range(const std::string& parameter, double value, double lo, double hi,
                             const std::string& unit, const std::string& why) {
    if (!(value >= lo && value <= hi)) {
        std::ostringstream s;
        s << "must be in [" << lo << ", " << hi << "]" << unit << " (" << why << "), got " << value;
        throw InvalidParameter(parameter, s.str());
    }
}

std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}
}  // namespace

Material Material::from_constants(std::optional<double> E, std::optional<double> G,
                                  std::optional<double> nu, double density) {
    int given = int(E.has_value()) + int(G.has_value()) + int(nu.has_value());
    if (given < 2)
        throw InvalidParameter("material", "give at least two of youngs_modulus, shear_modulus, poisson_ratio");
    if (E) require_positive("material.youngs_modulus", *E);
    if (G) require_positive("material.shear_modulus", *G);
    if (E) require_in_closed_range("material.youngs_modulus", *E, kMinModulus, kMaxModulus, " Pa", "elastomers to diamond");
    if (G) require_in_closed_range("material.shear_modulus", *G, kMinModulus, kMaxModulus, " Pa", "elastomers to diamond");
    if (nu) require_in_open_range("material.poisson_ratio", *nu, -1.0, 0.5);
    Material m;
    m.density = density;
    if (E && G) {
        m.youngs_modulus = *E;
        m.shear_modulus = *G;
        m.poisson_ratio = *E / (2.0 * *G) - 1.0;
        if (nu) {
            if (std::abs(*nu - m.poisson_ratio) > kRelTolConsistency)
                throw InvalidParameter("material.poisson_ratio",
                                       "inconsistent with E and G: E/(2G) - 1 = " + fmt(m.poisson_ratio) +
                                           ", got " + fmt(*nu));
            m.poisson_ratio = *nu;  // keep the user's consistent triple as given
        }
    } else if (E) {
        m.youngs_modulus = *E;
        m.poisson_ratio = *nu;
        m.shear_modulus = *E / (2.0 * (1.0 + *nu));
    } else {
        m.shear_modulus = *G;
        m.poisson_ratio = *nu;
        m.youngs_modulus = 2.0 * *G * (1.0 + *nu);
    }
    m.validate();
    return m;
}

void Material::validate() const {
    require_positive("material.youngs_modulus", youngs_modulus);
    require_positive("material.shear_modulus", shear_modulus);
    require_in_open_range("material.poisson_ratio", poisson_ratio, -1.0, 0.5);
    require_positive("material.density", density);
    require_in_closed_range("material.youngs_modulus", youngs_modulus, kMinModulus, kMaxModulus, " Pa",
                            "elastomers to diamond");
    require_in_closed_range("material.shear_modulus", shear_modulus, kMinModulus, kMaxModulus, " Pa",
                            "elastomers to diamond");
    require_in_closed_range("material.density", density, kMinDensity, kMaxDensity, " kg/m^3",
                            "foams to the densest metals");
    const double E_from_G = 2.0 * shear_modulus * (1.0 + poisson_ratio);
    if (std::abs(E_from_G - youngs_modulus) > kRelTolConsistency * youngs_modulus)
        throw InvalidParameter("material", "E, G and nu are inconsistent: 2 G (1 + nu) = " + fmt(E_from_G) +
                                               " Pa but E = " + fmt(youngs_modulus) + " Pa");
}

void Damping::validate() const {
    if (!std::isfinite(modal_ratio) || modal_ratio < 0.0 || modal_ratio >= 1.0)
        throw InvalidParameter("damping.modal_ratio", "must be in [0, 1), got " + fmt(modal_ratio));
    if (!std::isfinite(loss_factor) || loss_factor < 0.0 || loss_factor >= 2.0)
        throw InvalidParameter("damping.loss_factor", "must be in [0, 2), got " + fmt(loss_factor));
}

double SpringSpec::wire_area() const { return 0.25 * kPi * wire_diameter * wire_diameter; }

double SpringSpec::end_pitch() const {
    if (ends == EndType::open || end_coils() <= 0.0) return active_pitch;
    return (free_height - wire_diameter - active_coils * active_pitch) / (2.0 * end_coils());
}

void SpringSpec::validate() const {
    require_positive("wire_diameter", wire_diameter);
    require_positive("mean_diameter", mean_diameter);
    require_positive("total_coils", total_coils);
    require_positive("active_coils", active_coils);
    require_positive("free_height", free_height);
    require_positive("active_pitch", active_pitch);
    require_in_closed_range("wire_diameter", wire_diameter, kMinWireDiameter, kMaxWireDiameter, " m",
                            "plausible coil springs");
    require_in_closed_range("mean_diameter", mean_diameter, 0.0, kMaxMeanDiameter, " m", "plausible coil springs");
    require_in_closed_range("total_coils", total_coils, kMinActiveCoils, kMaxCoils, "", "plausible coil springs");
    require_in_closed_range("active_coils", active_coils, kMinActiveCoils, kMaxCoils, "",
                            "at least one active turn: less is not a coil spring and cannot be meshed");
    // Pitch angle at most 45 degrees (p <= pi D) in every zone: steeper is no longer a coil
    // spring, and the chain and classical figures assume a small helix angle.
    if (active_pitch > kPi * mean_diameter)
        throw InvalidParameter("active_pitch", "must be <= pi * mean_diameter = " + fmt(kPi * mean_diameter) +
                                                   " m (pitch angle at most 45 degrees), got " + fmt(active_pitch));
    if (active_coils > total_coils)
        throw InvalidParameter("active_coils", "must be <= total_coils (" + fmt(total_coils) + "), got " +
                                                   fmt(active_coils));
    if (spring_index() < 3.0)
        throw InvalidParameter("mean_diameter", "spring index D/d must be >= 3, got " + fmt(spring_index()));
    if (active_pitch <= wire_diameter)
        throw InvalidParameter("active_pitch", "must exceed wire_diameter (" + fmt(wire_diameter) +
                                                   " m) or the coils overlap in the free state, got " +
                                                   fmt(active_pitch));
    if (ends == EndType::open) {
        if (std::abs(total_coils - active_coils) > 1e-12 * total_coils)
            throw InvalidParameter("total_coils", "open ends need total_coils == active_coils, got " +
                                                      fmt(total_coils) + " and " + fmt(active_coils));
        const double h = active_coils * active_pitch + wire_diameter;
        if (std::abs(free_height - h) > 1e-9 * h)
            throw InvalidParameter("free_height", "open ends need free_height = active_coils * active_pitch + "
                                                  "wire_diameter = " + fmt(h) + " m, got " + fmt(free_height));
    } else if (end_coils() > 0.0) {
        if (end_pitch() < 0.0)
            throw InvalidParameter("free_height", "too small: the end pitch (free_height - d - n_a p_a)/(n_t - n_a) "
                                                  "comes out negative (" + fmt(end_pitch()) + " m/turn); need "
                                                  "free_height >= " +
                                                      fmt(wire_diameter + active_coils * active_pitch) + " m");
        if (end_pitch() > kPi * mean_diameter)
            throw InvalidParameter("free_height", "too large: the end pitch (free_height - d - n_a p_a)/(n_t - n_a) = " +
                                                  fmt(end_pitch()) + " m/turn exceeds pi * mean_diameter = " +
                                                  fmt(kPi * mean_diameter) + " m (pitch angle at most 45 degrees); "
                                                  "need free_height <= " +
                                                  fmt(wire_diameter + active_coils * active_pitch +
                                                      2.0 * end_coils() * kPi * mean_diameter) + " m");
        // Coils must clear each other all along the wire, end zones included.
        Centerline line(*this, Centerline::Unchecked{});
        const double rise = line.min_rise_per_turn();
        if (rise <= wire_diameter)
            throw InvalidParameter("free_height", "coils overlap in the free state: the smallest rise over one "
                                                  "turn is " + fmt(rise) + " m <= wire_diameter " +
                                                      fmt(wire_diameter) + " m");
    } else if (std::abs(free_height - (active_coils * active_pitch + wire_diameter)) > 1e-9 * free_height) {
        throw InvalidParameter("free_height", "with no end coils it must equal active_coils * active_pitch + "
                                              "wire_diameter = " + fmt(active_coils * active_pitch + wire_diameter) +
                                              " m, got " + fmt(free_height));
    }
    material.validate();
    damping.validate();
}

std::vector<std::string> SpringSpec::warnings() const {
    std::vector<std::string> out;
    if (spring_index() > 20.0)
        out.push_back("mean_diameter: spring index D/d = " + fmt(spring_index()) +
                      " is above 20; such springs buckle and tangle easily and the classical formulas lose accuracy");
    return out;
}

const char* to_string(EndType ends) { return ends == EndType::closed ? "closed" : "open"; }

EndType end_type_from_string(const std::string& text) {
    if (text == "closed") return EndType::closed;
    if (text == "open") return EndType::open;
    throw InvalidParameter("ends", "must be 'closed' or 'open', got '" + text + "'");
}

SpringSpec paper_spring() {
    SpringSpec s;
    s.name = "paper";
    s.wire_diameter = 0.040;
    s.mean_diameter = 0.240;
    s.total_coils = 4.6;
    s.active_coils = 3.8;
    s.free_height = 0.315;
    s.active_pitch = 0.070;
    s.ends = EndType::closed;
    s.material = Material::from_constants(std::nullopt, 78.5e9, 0.3, 7850.0);
    return s;
}

SpringSpec helix_spring() {
    SpringSpec s = paper_spring();
    s.name = "helix";
    s.total_coils = 3.8;
    s.active_coils = 3.8;
    s.free_height = 3.8 * 0.070 + 0.040;
    s.ends = EndType::open;
    return s;
}

}  // namespace coilspring
