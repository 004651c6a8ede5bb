#pragma once
// Geometrically nonlinear TET10 (total Lagrangian, St. Venant-Kirchhoff material): the second
// Piola-Kirchhoff stress S = D E of the Green-Lagrange strain E = (F^T F - I) / 2, the internal
// force f = int B_NL^T S dV0 and the tangent stiffness K_T = int (B_NL^T D B_NL + G^T S G) dV0
// (material + geometric part), on the reference configuration. This is what CalculiX's
// C3D10 does with NLGEOM and a linear elastic material (docs/solid.md, "Preload").
#include <Eigen/Core>

#include "coilspring/models/solid/tet10.hpp"

namespace coilspring {

using Vector30 = Eigen::Matrix<double, 30, 1>;

// Internal force and (if tangent != nullptr) tangent stiffness of one element for the element
// displacements ue (node-major, u0x u0y u0z u1x ...). Keast's 4-point rule, as the linear K.
void tet10_total_lagrangian(const Tet10Nodes& X, const StressStrain& D, const Vector30& ue, Vector30* force,
                            Matrix30* tangent);

// Green-Lagrange strain (Voigt, engineering shear) and 2nd Piola-Kirchhoff stress at xi.
void tet10_green_strain(const Tet10Nodes& X, const StressStrain& D, const Vector30& ue, const Eigen::Vector3d& xi,
                        Eigen::Matrix<double, 6, 1>* strain, Eigen::Matrix<double, 6, 1>* stress);

}  // namespace coilspring
