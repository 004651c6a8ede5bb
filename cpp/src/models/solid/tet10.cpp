#include "coilspring/models/solid/tet10.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace coilspring {

const std::vector<QuadraturePoint>& tet_rule_degree2() {
    static const std::vector<QuadraturePoint> rule = [] {
        const double a = 0.1381966011250105151795413165634361, b = 0.5854101966249684544613760503096915;
        const double w = 1.0 / 24.0;
        return std::vector<QuadraturePoint>{
            {{a, a, a}, w}, {{b, a, a}, w}, {{a, b, a}, w}, {{a, a, b}, w}};
    }();
    return rule;
}

const std::vector<QuadraturePoint>& tet_rule_degree4() {
    // x = u, y = v (1 - u), z = w (1 - u)(1 - v); Jacobian (1 - u)^2 (1 - v). A degree-p
    // polynomial becomes degree p+2 in u, p+1 in v, p in w: 4 x 3 x 3 Gauss points for p = 4.
    static const std::vector<QuadraturePoint> rule = [] {
        struct Gauss { std::vector<double> x, w; };
        auto on_unit = [](std::vector<double> x, std::vector<double> w) {
            for (auto& v : x) v = 0.5 * (v + 1.0);
            for (auto& v : w) v *= 0.5;
            return Gauss{x, w};
        };
        const double s35 = std::sqrt(3.0 / 5.0);
        const double p4a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
        const double p4b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
        const double w4a = (18.0 + std::sqrt(30.0)) / 36.0, w4b = (18.0 - std::sqrt(30.0)) / 36.0;
        const Gauss g3 = on_unit({-s35, 0.0, s35}, {5.0 / 9, 8.0 / 9, 5.0 / 9});
        const Gauss g4 = on_unit({-p4b, -p4a, p4a, p4b}, {w4b, w4a, w4a, w4b});
        std::vector<QuadraturePoint> r;
        for (size_t i = 0; i < g4.x.size(); ++i)
            for (size_t j = 0; j < g3.x.size(); ++j)
                for (size_t k = 0; k < g3.x.size(); ++k) {
                    const double u = g4.x[i], v = g3.x[j], w = g3.x[k];
                    const double jac = (1 - u) * (1 - u) * (1 - v);
                    r.push_back({{u, v * (1 - u), w * (1 - u) * (1 - v)}, g4.w[i] * g3.w[j] * g3.w[k] * jac});
                }
        return r;
    }();
    return rule;
}

Eigen::Matrix<double, 10, 1> tet10_shape(const Eigen::Vector3d& xi) {
    const double L[4] = {1.0 - xi(0) - xi(1) - xi(2), xi(0), xi(1), xi(2)};
    Eigen::Matrix<double, 10, 1> N;
    for (int i = 0; i < 4; ++i) N(i) = L[i] * (2 * L[i] - 1);
    N(4) = 4 * L[0] * L[1];
    N(5) = 4 * L[1] * L[2];
    N(6) = 4 * L[0] * L[2];
    N(7) = 4 * L[0] * L[3];
    N(8) = 4 * L[1] * L[3];
    N(9) = 4 * L[2] * L[3];
    return N;
}

Eigen::Matrix<double, 10, 3> tet10_shape_derivatives(const Eigen::Vector3d& xi) {
    const double L[4] = {1.0 - xi(0) - xi(1) - xi(2), xi(0), xi(1), xi(2)};
    // dL_i / dxi_k
    static const double dL[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    static const int edges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
    Eigen::Matrix<double, 10, 3> d;
    for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < 4; ++i) d(i, k) = (4 * L[i] - 1) * dL[i][k];
        for (int e = 0; e < 6; ++e) {
            const int a = edges[e][0], b = edges[e][1];
            d(4 + e, k) = 4 * (dL[a][k] * L[b] + L[a] * dL[b][k]);
        }
    }
    return d;
}

const Eigen::Matrix<double, 3, 10>& tet10_node_coordinates() {
    static const Eigen::Matrix<double, 3, 10> c = [] {
        Eigen::Matrix<double, 3, 10> m;
        m << 0, 1, 0, 0, 0.5, 0.5, 0, 0, 0.5, 0,  //
            0, 0, 1, 0, 0, 0.5, 0.5, 0, 0, 0.5,   //
            0, 0, 0, 1, 0, 0, 0, 0.5, 0.5, 0.5;
        return m;
    }();
    return c;
}

StressStrain isotropic_elasticity(double E, double nu) {
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    StressStrain D = StressStrain::Zero();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) D(i, j) = lambda;
        D(i, i) = lambda + 2 * mu;
        D(3 + i, 3 + i) = mu;
    }
    return D;
}

double tet10_jacobian(const Tet10Nodes& X, const Eigen::Vector3d& xi) {
    const Eigen::Matrix3d J = X * tet10_shape_derivatives(xi);  // J(i, k) = d x_i / d xi_k
    return J.determinant();
}

Eigen::Matrix<double, 6, 30> tet10_strain_matrix(const Tet10Nodes& X, const Eigen::Vector3d& xi, double* det_j) {
    const Eigen::Matrix<double, 10, 3> dN = tet10_shape_derivatives(xi);
    const Eigen::Matrix3d J = X * dN;
    const double det = J.determinant();
    if (det_j) *det_j = det;
    const Eigen::Matrix<double, 10, 3> G = dN * J.inverse();  // d N / d x
    Eigen::Matrix<double, 6, 30> B = Eigen::Matrix<double, 6, 30>::Zero();
    for (int a = 0; a < 10; ++a) {
        const double gx = G(a, 0), gy = G(a, 1), gz = G(a, 2);
        const int c = 3 * a;
        B(0, c) = gx;
        B(1, c + 1) = gy;
        B(2, c + 2) = gz;
        B(3, c) = gy, B(3, c + 1) = gx;
        B(4, c + 1) = gz, B(4, c + 2) = gy;
        B(5, c) = gz, B(5, c + 2) = gx;
    }
    return B;
}

Matrix30 tet10_stiffness(const Tet10Nodes& X, const StressStrain& D) {
    Matrix30 K = Matrix30::Zero();
    for (const auto& q : tet_rule_degree2()) {
        double det;
        const Eigen::Matrix<double, 6, 30> B = tet10_strain_matrix(X, q.xi, &det);
        const Eigen::Matrix<double, 6, 30> DB = D * B;
        K.noalias() += (q.weight * det) * B.transpose() * DB;
    }
    return K;
}

Matrix10 tet10_scalar_mass(const Tet10Nodes& X, double density) {
    Matrix10 M = Matrix10::Zero();
    for (const auto& q : tet_rule_degree4()) {
        const Eigen::Matrix<double, 10, 1> N = tet10_shape(q.xi);
        M.noalias() += (q.weight * density * tet10_jacobian(X, q.xi)) * N * N.transpose();
    }
    return M;
}

double tet_quality(const Tet10Nodes& X) {
    const Eigen::Vector3d a = X.col(1) - X.col(0), b = X.col(2) - X.col(0), c = X.col(3) - X.col(0);
    const double volume = a.dot(b.cross(c)) / 6.0;
    double sum2 = 0.0;
    static const int edges[6][2] = {{0, 1}, {1, 2}, {0, 2}, {0, 3}, {1, 3}, {2, 3}};
    for (const auto& e : edges) sum2 += (X.col(e[1]) - X.col(e[0])).squaredNorm();
    const double l_rms = std::sqrt(sum2 / 6.0);
    return 6.0 * std::sqrt(2.0) * volume / (l_rms * l_rms * l_rms);
}

}  // namespace coilspring
