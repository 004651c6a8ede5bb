#include "coilspring/spring/rod_section.hpp"

#include <cmath>

#include "coilspring/spring/centerline.hpp"

namespace coilspring {

RodSection RodSection::of(const SpringSpec& spec) {
    spec.validate();
    constexpr double pi = 3.14159265358979323846;
    RodSection s;
    s.E = spec.material.youngs_modulus;
    s.G = spec.material.shear_modulus;
    s.nu = spec.material.poisson_ratio;
    s.rho = spec.material.density;
    const double d = spec.wire_diameter;
    s.area = pi * d * d / 4.0;
    s.inertia = pi * std::pow(d, 4) / 64.0;
    s.polar = 2.0 * s.inertia;
    s.shear_coefficient = 6.0 * (1.0 + s.nu) / (7.0 + 6.0 * s.nu);
    return s;
}

Eigen::Matrix<double, 6, 6> wire_rigid_mass(const Centerline& c, const RodSection& sec, double theta0,
                                            double theta1, const Eigen::Vector3d& master) {
    // 8-point Gauss-Legendre on 32 sub-intervals: the integrands are trigonometric in theta.
    static const double xg[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                 -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                 0.7966664774136267,  0.9602898564975363};
    static const double wg[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066278719321,
                                 0.3626837833783620, 0.3626837833783620, 0.3137066278719321,
                                 0.2223810344533745, 0.1012285362903763};
    Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
    if (theta1 <= theta0) return m;
    const int parts = 32;
    const double h = (theta1 - theta0) / parts;
    const Eigen::Matrix3d j_local = Eigen::Vector3d(sec.polar, sec.inertia, sec.inertia).asDiagonal();
    for (int p = 0; p < parts; ++p) {
        for (int g = 0; g < 8; ++g) {
            const double th = theta0 + h * (p + 0.5 * (xg[g] + 1.0));
            const double ds = (c.arc_length(theta1) - c.arc_length(theta0)) / (theta1 - theta0);
            const double w = 0.5 * h * wg[g] * ds;
            const Eigen::Vector3d r = c.position(th) - master;
            const Eigen::Matrix3d rx = cross_matrix(r);
            const Frame f = c.frame(th);
            Eigen::Matrix3d q;
            q << f.tangent, f.normal, f.binormal;
            const double mu = sec.mass_per_length() * w;
            m.block<3, 3>(0, 0) += mu * Eigen::Matrix3d::Identity();
            m.block<3, 3>(0, 3) += -mu * rx;
            m.block<3, 3>(3, 0) += mu * rx;
            m.block<3, 3>(3, 3) += -mu * rx * rx + sec.rho * w * q * j_local * q.transpose();
        }
    }
    return m;
}

}  // namespace coilspring
