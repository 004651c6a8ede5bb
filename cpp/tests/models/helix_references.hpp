#pragma once
// Independent references for the beam and wave tests: Castigliano's theorem for a uniform
// open-coiled helix loaded at a point on its axis, rigidly linked to the top wire end, the
// bottom wire end clamped. The section resultants are known in closed form (statically
// determinate), so the compliance is the integral of the complementary energy density:
//   delta / Q = int (N^2/EA + V_n^2/kGA + V_b^2/kGA + T^2/GJ + M_n^2/EI + M_b^2/EI) ds
// per unit load Q. For the axial load it has the classical closed form
//   delta / P = L [R^2 cos^2 a / GJ + R^2 sin^2 a / EI + sin^2 a / EA + cos^2 a / kGA].
#include <Eigen/Dense>
#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/spring/rod_section.hpp"
#include "coilspring/spring/spring_spec.hpp"

namespace helix_refs {

struct Castigliano {
    double axial, lateral_x, lateral_y;  // stiffness at the top axis point [N/m]
};

inline Castigliano castigliano(const coilspring::SpringSpec& spec) {
    using namespace coilspring;
    const Centerline c(spec);
    const RodSection s = RodSection::of(spec);
    const double a = c.helix_angle(0.0), R = c.radius(), L = c.total_length();
    const double ca = std::cos(a), sa = std::sin(a);
    Castigliano out;
    out.axial = 1.0 / (L * (R * R * ca * ca / s.GJ() + R * R * sa * sa / s.EI() + sa * sa / s.EA() + ca * ca / s.GAs()));
    // Lateral: unit force along x (then y) at the top axis point; Gauss quadrature of the
    // energy integral (smooth trigonometric integrand: converged to rounding).
    const Eigen::Vector3d top(0.0, 0.0, c.position(c.theta_max()).z());
    const Eigen::Vector3d w(1.0 / s.EA(), 1.0 / s.GAs(), 1.0 / s.GAs());
    const Eigen::Vector3d wm(1.0 / s.GJ(), 1.0 / s.EI(), 1.0 / s.EI());
    const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
    const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
    double cx = 0.0, cy = 0.0;
    const int parts = 2000;
    const double h = c.theta_max() / parts, ds = L / c.theta_max();
    for (int p = 0; p < parts; ++p)
        for (int g = 0; g < 4; ++g) {
            const double th = h * (p + 0.5 * (gx[g] + 1.0));
            const Frame f = c.frame(th);
            Eigen::Matrix3d q;
            q << f.tangent, f.normal, f.binormal;
            const Eigen::Vector3d arm = top - c.position(th);
            for (int dir = 0; dir < 2; ++dir) {
                const Eigen::Vector3d force = dir == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
                const Eigen::Vector3d fl = q.transpose() * force, ml = q.transpose() * arm.cross(force);
                const double e = (fl.cwiseProduct(fl).dot(w) + ml.cwiseProduct(ml).dot(wm)) * 0.5 * h * gw[g] * ds;
                (dir == 0 ? cx : cy) += e;
            }
        }
    out.lateral_x = 1.0 / cx;
    out.lateral_y = 1.0 / cy;
    return out;
}

// 6x6 stiffness of the top axis point with the bottom wire end clamped, from a 12x12
// master stiffness whose masters are the two wire ends (open ends): rigid link from the top
// wire end to the axis point at the same height.
template <class Model>
Eigen::Matrix<double, 6, 6> axis_top_stiffness(const Eigen::Matrix<double, 12, 12>& k_ends, const Model& model) {
    const Eigen::Vector3d end = model.top_master();
    const Eigen::Vector3d axis(0.0, 0.0, end.z());
    const Eigen::Matrix<double, 6, 6> g = coilspring::rigid_link(end - axis);
    return g.transpose() * k_ends.block<6, 6>(6, 6) * g;
}

}  // namespace helix_refs
