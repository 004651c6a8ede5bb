#include "coilspring/models/solid/tet10_nonlinear.hpp"

#include <Eigen/Dense>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

struct PointKinematics {
    Eigen::Matrix<double, 10, 3> dNdX;  // shape function gradients on the reference configuration
    Eigen::Matrix3d F;                  // deformation gradient
    Eigen::Matrix<double, 6, 1> E;      // Green-Lagrange strain, Voigt (engineering shear)
    double det_j = 0.0;
};

PointKinematics kinematics(const Tet10Nodes& X, const Vector30& ue, const Eigen::Vector3d& xi) {
    PointKinematics k;
    const Eigen::Matrix<double, 10, 3> dNdxi = tet10_shape_derivatives(xi);
    const Eigen::Matrix3d J = X * dNdxi;  // J_ij = d x_i / d xi_j
    k.det_j = J.determinant();
    if (!(k.det_j > 0.0)) throw SolverError("TET10 element with a non-positive Jacobian in the nonlinear solve");
    k.dNdX = dNdxi * J.inverse();
    const Eigen::Map<const Eigen::Matrix<double, 3, 10>> U(ue.data());
    const Eigen::Matrix3d H = U * k.dNdX;  // displacement gradient
    k.F = Eigen::Matrix3d::Identity() + H;
    const Eigen::Matrix3d G = 0.5 * (H + H.transpose() + H.transpose() * H);
    k.E << G(0, 0), G(1, 1), G(2, 2), 2 * G(0, 1), 2 * G(1, 2), 2 * G(2, 0);
    return k;
}

}  // namespace

void tet10_green_strain(const Tet10Nodes& X, const StressStrain& D, const Vector30& ue, const Eigen::Vector3d& xi,
                        Eigen::Matrix<double, 6, 1>* strain, Eigen::Matrix<double, 6, 1>* stress) {
    const PointKinematics k = kinematics(X, ue, xi);
    if (strain) *strain = k.E;
    if (stress) *stress = D * k.E;
}

void tet10_total_lagrangian(const Tet10Nodes& X, const StressStrain& D, const Vector30& ue, Vector30* force,
                            Matrix30* tangent) {
    if (force) force->setZero();
    if (tangent) tangent->setZero();
    for (const QuadraturePoint& q : tet_rule_degree2()) {
        const PointKinematics k = kinematics(X, ue, q.xi);
        const Eigen::Matrix<double, 6, 1> S = D * k.E;
        const double w = q.weight * k.det_j;
        // B_NL: variation of E with the nodal displacements, dE_IJ = sym(F^T dH)_IJ.
        Eigen::Matrix<double, 6, 30> B;
        const Eigen::Matrix3d& F = k.F;
        for (int a = 0; a < 10; ++a) {
            const Eigen::Vector3d g = k.dNdX.row(a).transpose();
            for (int i = 0; i < 3; ++i) {
                auto col = B.col(3 * a + i);
                col(0) = F(i, 0) * g(0);
                col(1) = F(i, 1) * g(1);
                col(2) = F(i, 2) * g(2);
                col(3) = F(i, 0) * g(1) + F(i, 1) * g(0);
                col(4) = F(i, 1) * g(2) + F(i, 2) * g(1);
                col(5) = F(i, 2) * g(0) + F(i, 0) * g(2);
            }
        }
        if (force) *force += w * (B.transpose() * S);
        if (tangent) {
            *tangent += w * (B.transpose() * D * B);
            // Geometric (initial stress) part: delta_ij g_a^T S g_b.
            Eigen::Matrix3d Sm;
            Sm << S(0), S(3), S(5), S(3), S(1), S(4), S(5), S(4), S(2);
            const Eigen::Matrix<double, 10, 10> Gs = k.dNdX * Sm * k.dNdX.transpose();
            for (int a = 0; a < 10; ++a)
                for (int b = 0; b < 10; ++b)
                    for (int i = 0; i < 3; ++i) (*tangent)(3 * a + i, 3 * b + i) += w * Gs(a, b);
        }
    }
}

}  // namespace coilspring
