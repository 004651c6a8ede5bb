#pragma once
// The 10-node (quadratic, isoparametric) tetrahedron of linear isotropic elasticity.
// Node order (VTK_QUADRATIC_TETRA = CalculiX/Abaqus C3D10): corners 0..3, then mid-edge nodes
// of the edges (0,1), (1,2), (0,2), (0,3), (1,3), (2,3).
// Natural coordinates xi = (L1, L2, L3) with L0 = 1 - L1 - L2 - L3 (barycentric).
// Voigt order of stress/strain: xx, yy, zz, xy, yz, zx (engineering shear strains).
#include <Eigen/Core>
#include <array>
#include <vector>

namespace coilspring {

using Tet10Nodes = Eigen::Matrix<double, 3, 10>;  // columns: node coordinates
using Matrix30 = Eigen::Matrix<double, 30, 30>;
using Matrix10 = Eigen::Matrix<double, 10, 10>;
using StressStrain = Eigen::Matrix<double, 6, 6>;

struct QuadraturePoint {
    Eigen::Vector3d xi;  // (L1, L2, L3)
    double weight;       // weights sum to the reference volume 1/6
};

// Keast's 4-point rule, exact for polynomials of degree 2 (stiffness of a straight-sided TET10).
const std::vector<QuadraturePoint>& tet_rule_degree2();
// Collapsed (Duffy) Gauss-Legendre product rule, 36 positive-weight points, exact for degree 4
// (consistent mass of a straight-sided TET10) and degree 5 in most directions.
const std::vector<QuadraturePoint>& tet_rule_degree4();

// Shape functions and their derivatives d N / d xi (10 x 3) at natural coordinates xi.
Eigen::Matrix<double, 10, 1> tet10_shape(const Eigen::Vector3d& xi);
Eigen::Matrix<double, 10, 3> tet10_shape_derivatives(const Eigen::Vector3d& xi);
// Natural coordinates of the 10 nodes (columns).
const Eigen::Matrix<double, 3, 10>& tet10_node_coordinates();

StressStrain isotropic_elasticity(double youngs_modulus, double poisson_ratio);

// Jacobian determinant at xi (positive for a correctly oriented element).
double tet10_jacobian(const Tet10Nodes& X, const Eigen::Vector3d& xi);
// Strain-displacement matrix B (6 x 30, DOFs node-major: u0x u0y u0z u1x ...) at xi; detJ out.
Eigen::Matrix<double, 6, 30> tet10_strain_matrix(const Tet10Nodes& X, const Eigen::Vector3d& xi, double* det_j);

Matrix30 tet10_stiffness(const Tet10Nodes& X, const StressStrain& D);
// Scalar consistent mass rho int N N^T dV (the same for every displacement component).
Matrix10 tet10_scalar_mass(const Tet10Nodes& X, double density);

// Quality of the element's straight-sided (corner) tetrahedron: 6 sqrt(2) V / l_rms^3 in (0, 1],
// 1 for the regular tetrahedron.
double tet_quality(const Tet10Nodes& X);

}  // namespace coilspring
