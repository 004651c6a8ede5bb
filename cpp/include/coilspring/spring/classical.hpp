#pragma once
// Classical closed-form figures of a helical compression spring (textbook formulas).
#include "coilspring/spring/spring_spec.hpp"

namespace coilspring {

struct ClassicalFigures {
    double spring_index;          // C = D/d
    double active_helix_angle;    // alpha of the active coils [rad]
    double rate_textbook;         // G d^4 / (8 D^3 n_a) [N/m]
    double rate_corrected;        // Ancker-Goodier (1958): index and helix-angle corrected [N/m]
    // Predicted axial stiffness of 3D elasticity (solid model) over Timoshenko rod theory with
    // straight-bar constants (beam and wave models), same geometry: the curved-bar correction.
    // Castigliano compliances of the active coils T (torsion), S (direct shear), P (bending +
    // axial); a curved bar has no S and (1 - 3/(16 C^2)) T: (T + S + P) / ((1 - 3/(16 C^2)) T + P).
    double rate_ratio_3d_to_rod;
    double wire_length_total;     // [m]
    double wire_length_active;    // [m]
    double mass_total;            // [kg]
    double mass_active;           // [kg]
    double surge_frequency;       // fixed-fixed axial: (1/2) sqrt(k_textbook / m_active) [Hz]
    double solid_height;          // free height less the active coils' clearance: H0 - n_a (p_a - d) [m]
    double travel_to_solid;       // H0 - solid_height [m]
    double wahl_factor;           // (4C - 1)/(4C - 4) + 0.615/C
    double bergstrasser_factor;   // (4C + 2)/(4C - 3)
    double shear_stress_per_force_nominal;    // 8 D / (pi d^3) [Pa/N]
    double shear_stress_per_force;            // Bergstrasser-corrected [Pa/N]
    double shear_stress_per_deflection;       // corrected stress per unit deflection at rate_textbook [Pa/m]
};

ClassicalFigures classical_figures(const SpringSpec& spec);

}  // namespace coilspring
