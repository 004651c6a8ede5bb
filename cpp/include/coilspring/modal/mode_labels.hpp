#pragma once
// Movement type of a spring mode (expansion, twist, bending) from the rigid-body motion of its
// turns (docs/modes.md).
//
// Rule: the free wire (the points with free_begin < theta < free_end) is cut into equal windows
// of about one turn each (round(span / 2 pi) windows, at least one). The motion of each window
// is fitted, mass-weighted least squares, as a rigid body about its centre of mass c:
// u ~ T + W x (x - c). With the window's mass M and inertia tensor J about c, the kinetic
// energy of that rigid motion splits into
//   expansion = M T_z^2                             (axial translation)
//   twist     = J_zz W_z^2                          (rotation about the spring axis direction)
//   bending   = M (T_x^2 + T_y^2) + W_h^T J_hh W_h  (lateral translation plus tilt, W_h = (W_x, W_y))
// summed over the windows and divided by their sum. A coil that tilts moves axially on one
// side and the opposite way on the other: that is bending, not expansion. The label is the
// largest share; the mode is flagged `mixed` when that share is below kMixedBelow.
#include <Eigen/Core>
#include <limits>
#include <string>

namespace coilspring {

constexpr double kMixedBelow = 0.6;

struct ModeEnergy {
    double axial = 0.0, twist = 0.0, lateral = 0.0;  // expansion / twist / bending shares, sum 1
    std::string label;                                 // "expansion", "twist" or "bending"
    bool mixed = false;                                // the largest share is below kMixedBelow
    int windows = 0;                                   // number of one-turn windows used
};

// positions: N x 3 points on the wire; theta: their centerline parameters [rad];
// translations: N x 3 mode displacements; masses: N nodal masses (lumped, e.g. row sums of M).
// Only points with free_begin < theta < free_end take part (the default: all of them); the
// models pass the ends of their seat zones, whose points move with the seats.
ModeEnergy classify_mode(const Eigen::MatrixXd& positions, const Eigen::VectorXd& theta,
                         const Eigen::MatrixXd& translations, const Eigen::VectorXd& masses,
                         double free_begin = -std::numeric_limits<double>::infinity(),
                         double free_end = std::numeric_limits<double>::infinity());

}  // namespace coilspring
