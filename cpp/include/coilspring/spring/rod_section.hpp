#pragma once
// Section and material constants of the wire as a Timoshenko rod (circular section), shared
// by the wave (exact dynamic stiffness) and beam finite-element models.
#include <Eigen/Core>

#include "coilspring/spring/spring_spec.hpp"

namespace coilspring {

struct RodSection {
    double E = 0.0, G = 0.0, nu = 0.0, rho = 0.0;
    double area = 0.0;           // A = pi d^2 / 4
    double inertia = 0.0;        // I = pi d^4 / 64 (both bending axes)
    double polar = 0.0;          // J = 2 I (torsion constant of a circle = polar moment)
    double shear_coefficient = 0.0;  // Cowper (1966) for a circle: 6 (1 + nu) / (7 + 6 nu)

    static RodSection of(const SpringSpec& spec);  // validates the spec
    double EA() const { return E * area; }
    double GAs() const { return shear_coefficient * G * area; }
    double GJ() const { return G * polar; }
    double EI() const { return E * inertia; }
    double mass_per_length() const { return rho * area; }
};

// 3x3 cross-product matrix: cross(a) * b = a x b.
inline Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& a) {
    Eigen::Matrix3d m;
    m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
    return m;
}

// Rigid link from a master point to a point at offset r = x_point - x_master:
// [u; theta]_point = rigid_link(r) [u; theta]_master (u_point = u_m + theta_m x r).
inline Eigen::Matrix<double, 6, 6> rigid_link(const Eigen::Vector3d& r) {
    Eigen::Matrix<double, 6, 6> g = Eigen::Matrix<double, 6, 6>::Identity();
    g.block<3, 3>(0, 3) = -cross_matrix(r);
    return g;
}

// Rigid-body mass matrix (6x6, about the master point, global axes) of the wire between
// centerline parameters theta0 and theta1: translational mass, static moments and the
// inertia tensor including the rotary inertia of the section. Gauss quadrature, exact to
// rounding for the smooth helix integrands.
class Centerline;
Eigen::Matrix<double, 6, 6> wire_rigid_mass(const Centerline& centerline, const RodSection& section,
                                            double theta0, double theta1, const Eigen::Vector3d& master);

}  // namespace coilspring
