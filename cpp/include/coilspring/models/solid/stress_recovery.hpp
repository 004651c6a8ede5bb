#pragma once
// Nodal stress from a displacement field on a TET10 mesh: the stress D B u of every element at
// each of its nodes, averaged over the elements that share the node (the common "smoothed"
// nodal stress). Linear in u, so it is also available as a sparse operator S (modal stress
// recovery: stress modes = S Phi). Voigt order xx, yy, zz, xy, yz, zx [Pa].
#include <Eigen/Core>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/models/solid/solid_mesh.hpp"
#include "coilspring/spring/spring_spec.hpp"

namespace coilspring {

using StressRows = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

class StressRecovery {
public:
    StressRecovery(const Tet10Mesh& mesh, const Material& material);
    // All nodes: N x 6, from a full displacement field (3 N).
    StressRows nodal_stress(const Eigen::VectorXd& u) const;
    // Selected nodes: S (6 n_selected x 3 N), rows node-major (6 components per node).
    SparseMatrix stress_operator(const std::vector<int>& nodes) const;
    // Stress at a point given by its element and natural coordinates, interpolated from the
    // nodal stress of that element's nodes.
    Eigen::Matrix<double, 6, 1> stress_at(int element, const Eigen::Vector3d& xi, const Eigen::VectorXd& u) const;
    // The element's own stress D B(xi) u_e at a point (no averaging with its neighbours).
    Eigen::Matrix<double, 6, 1> element_stress_at(int element, const Eigen::Vector3d& xi, const Eigen::VectorXd& u) const;
    // Element containing point p among `candidates` (most-inside one), its natural coordinates.
    int locate(const Eigen::Vector3d& p, const std::vector<int>& candidates, Eigen::Vector3d* xi) const;

private:
    const Tet10Mesh& mesh_;
    Eigen::Matrix<double, 6, 6> D_;
    std::vector<int> elem_start_, elem_of_node_, local_of_node_;  // node -> (element, local index)
    void check_u(const Eigen::VectorXd& u) const;
};

// Von Mises equivalent stress of every row (xx, yy, zz, xy, yz, zx).
Eigen::VectorXd von_mises(const StressRows& stress);
double von_mises(const Eigen::Matrix<double, 6, 1>& s);

}  // namespace coilspring
