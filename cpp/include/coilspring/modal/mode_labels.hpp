#pragma once
// Movement type of a spring mode (expansion, twist, bending) from where its kinetic energy goes.
//
// Rule (docs/modes.md): for each point of the wire with translation u, split u into the axial
// part u_z and the horizontal part u_h. The twist part is the tangential component
// t = u_h . e_theta (e_theta = z x r / |r|) averaged over one turn of wire centred at the
// point (a rigid rotation about the spring axis keeps that average; a lateral translation
// averages out over a turn). Energies, weighted by nodal mass m:
//   axial   = sum m u_z^2
//   twist   = sum m <t>^2
//   lateral = sum m |u_h|^2 - twist
// The label is the largest: axial -> "expansion", twist -> "twist", lateral -> "bending".
#include <Eigen/Core>
#include <string>

namespace coilspring {

struct ModeEnergy {
    double axial = 0.0, twist = 0.0, lateral = 0.0;  // fractions, sum 1
    std::string label;                                 // "expansion", "twist" or "bending"
};

// positions: N x 3 points on the wire; theta: their centerline parameters [rad];
// translations: N x 3 mode displacements; masses: N nodal masses (lumped, e.g. row sums of M).
ModeEnergy classify_mode(const Eigen::MatrixXd& positions, const Eigen::VectorXd& theta,
                         const Eigen::MatrixXd& translations, const Eigen::VectorXd& masses);

}  // namespace coilspring
