#include "coilspring/models/solid/stress_recovery.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/solid/tet10.hpp"

namespace coilspring {

StressRecovery::StressRecovery(const Tet10Mesh& mesh, const Material& material) : mesh_(mesh) {
    material.validate();
    D_ = isotropic_elasticity(material.youngs_modulus, material.poisson_ratio);
    const int n = mesh.node_count(), ne = mesh.element_count();
    elem_start_.assign(n + 1, 0);
    for (int e = 0; e < ne; ++e)
        for (int k = 0; k < 10; ++k) elem_start_[mesh.elements(e, k) + 1]++;
    for (int i = 0; i < n; ++i) elem_start_[i + 1] += elem_start_[i];
    elem_of_node_.resize(elem_start_[n]);
    local_of_node_.resize(elem_start_[n]);
    std::vector<int> fill(elem_start_.begin(), elem_start_.end() - 1);
    for (int e = 0; e < ne; ++e)
        for (int k = 0; k < 10; ++k) {
            const int p = fill[mesh.elements(e, k)]++;
            elem_of_node_[p] = e, local_of_node_[p] = k;
        }
}

void StressRecovery::check_u(const Eigen::VectorXd& u) const {
    if (u.size() != 3 * mesh_.node_count())
        throw InvalidParameter("u", "must have 3 x nodes = " + std::to_string(3 * mesh_.node_count()) +
                                        " entries, got " + std::to_string(u.size()));
}

namespace {
Tet10Nodes element_nodes(const Tet10Mesh& mesh, int e) {
    Tet10Nodes X;
    for (int k = 0; k < 10; ++k) X.col(k) = mesh.nodes.row(mesh.elements(e, k)).transpose();
    return X;
}
}  // namespace

StressRows StressRecovery::nodal_stress(const Eigen::VectorXd& u) const {
    check_u(u);
    const int n = mesh_.node_count();
    StressRows sum = StressRows::Zero(n, 6);
    Eigen::VectorXi count = Eigen::VectorXi::Zero(n);
    const auto& xi_nodes = tet10_node_coordinates();
    for (int e = 0; e < mesh_.element_count(); ++e) {
        const Tet10Nodes X = element_nodes(mesh_, e);
        Eigen::Matrix<double, 30, 1> ue;
        for (int k = 0; k < 10; ++k) ue.segment<3>(3 * k) = u.segment<3>(3 * mesh_.elements(e, k));
        for (int k = 0; k < 10; ++k) {
            const Eigen::Matrix<double, 6, 1> s = D_ * (tet10_strain_matrix(X, xi_nodes.col(k), nullptr) * ue);
            sum.row(mesh_.elements(e, k)) += s.transpose();
            count(mesh_.elements(e, k))++;
        }
    }
    for (int i = 0; i < n; ++i)
        if (count(i) > 0) sum.row(i) /= count(i);
    return sum;
}

SparseMatrix StressRecovery::stress_operator(const std::vector<int>& nodes) const {
    const int n = mesh_.node_count();
    std::vector<Eigen::Triplet<double>> t;
    const auto& xi_nodes = tet10_node_coordinates();
    for (size_t r = 0; r < nodes.size(); ++r) {
        const int i = nodes[r];
        if (i < 0 || i >= n) throw InvalidParameter("nodes", "node index out of range: " + std::to_string(i));
        const int count = elem_start_[i + 1] - elem_start_[i];
        for (int p = elem_start_[i]; p < elem_start_[i + 1]; ++p) {
            const int e = elem_of_node_[p];
            const Eigen::Matrix<double, 6, 30> DB =
                D_ * tet10_strain_matrix(element_nodes(mesh_, e), xi_nodes.col(local_of_node_[p]), nullptr) / count;
            for (int k = 0; k < 10; ++k)
                for (int c = 0; c < 3; ++c)
                    for (int s = 0; s < 6; ++s)
                        t.emplace_back(6 * static_cast<int>(r) + s, 3 * mesh_.elements(e, k) + c, DB(s, 3 * k + c));
        }
    }
    SparseMatrix S(6 * static_cast<int>(nodes.size()), 3 * n);
    S.setFromTriplets(t.begin(), t.end());  // sums the contributions of shared DOFs
    return S;
}

Eigen::Matrix<double, 6, 1> StressRecovery::stress_at(int element, const Eigen::Vector3d& xi,
                                                       const Eigen::VectorXd& u) const {
    check_u(u);
    if (element < 0 || element >= mesh_.element_count()) throw InvalidParameter("element", "out of range");
    std::vector<int> nodes(10);
    for (int k = 0; k < 10; ++k) nodes[k] = mesh_.elements(element, k);
    const Eigen::VectorXd s = stress_operator(nodes) * u;  // 60: nodal stress of the element's nodes
    const Eigen::Matrix<double, 10, 1> N = tet10_shape(xi);
    Eigen::Matrix<double, 6, 1> out = Eigen::Matrix<double, 6, 1>::Zero();
    for (int k = 0; k < 10; ++k) out += N(k) * s.segment<6>(6 * k);
    return out;
}

Eigen::Matrix<double, 6, 1> StressRecovery::element_stress_at(int element, const Eigen::Vector3d& xi,
                                                               const Eigen::VectorXd& u) const {
    check_u(u);
    if (element < 0 || element >= mesh_.element_count()) throw InvalidParameter("element", "out of range");
    const Tet10Nodes X = element_nodes(mesh_, element);
    Eigen::Matrix<double, 30, 1> ue;
    for (int k = 0; k < 10; ++k) ue.segment<3>(3 * k) = u.segment<3>(3 * mesh_.elements(element, k));
    double det_j = 0.0;
    return D_ * (tet10_strain_matrix(X, xi, &det_j) * ue);
}

int StressRecovery::locate(const Eigen::Vector3d& p, const std::vector<int>& candidates, Eigen::Vector3d* xi_out) const {
    int best = -1;
    double best_inside = -std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_xi = Eigen::Vector3d::Constant(0.25);
    for (int e : candidates) {
        const Tet10Nodes X = element_nodes(mesh_, e);
        Eigen::Vector3d xi = Eigen::Vector3d::Constant(0.25);
        for (int it = 0; it < 25; ++it) {  // Newton on X(xi) = p
            const Eigen::Vector3d r = X * tet10_shape(xi) - p;
            const Eigen::Matrix3d J = X * tet10_shape_derivatives(xi);
            const Eigen::Vector3d step = J.lu().solve(r);
            xi -= step;
            if (step.norm() < 1e-13 || xi.cwiseAbs().maxCoeff() > 10) break;
        }
        const double inside = std::min({xi(0), xi(1), xi(2), 1.0 - xi.sum()});
        if (inside > best_inside) best_inside = inside, best = e, best_xi = xi;
    }
    // A point on the true surface may lie a hair outside the quadratic surface between nodes.
    if (best < 0 || best_inside < -0.05) throw InvalidParameter("point", "lies outside the mesh");
    if (xi_out) *xi_out = best_xi;
    return best;
}

double von_mises(const Eigen::Matrix<double, 6, 1>& s) {
    const double a = s(0) - s(1), b = s(1) - s(2), c = s(2) - s(0);
    return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s(3) * s(3) + s(4) * s(4) + s(5) * s(5)));
}

Eigen::VectorXd von_mises(const StressRows& stress) {
    Eigen::VectorXd v(stress.rows());
    for (Eigen::Index i = 0; i < stress.rows(); ++i) v(i) = von_mises(Eigen::Matrix<double, 6, 1>(stress.row(i).transpose()));
    return v;
}

}  // namespace coilspring
