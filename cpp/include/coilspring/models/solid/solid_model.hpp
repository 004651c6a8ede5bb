#pragma once
// Full-order solid model of a coil spring: TET10 mesh of the wire (solid_mesh.hpp), K and M
// (solid_assembly.hpp), both seats tied rigidly to 6-DOF masters on the axis, static
// stiffness, constrained modes with movement labels, and stress recovery.
//
// Reduced space (u_full = T u_r): the 3 DOFs of every node outside the seats in node order
// (free_dof_count() of them), then the bottom master (ux, uy, uz, rx, ry, rz) and the top
// master: master DOFs are the last 12.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/progress.hpp"
#include "coilspring/models/solid/solid_mesh.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "coilspring/spring/spring_spec.hpp"
#include "coilspring/models/solid/stress_recovery.hpp"

namespace coilspring {

using MasterVector = Eigen::Matrix<double, 12, 1>;  // bottom (u, r) then top (u, r)

struct StaticSolution {
    Eigen::VectorXd displacement;  // full node DOFs (3 N) [m]
    MasterVector reactions;        // forces/moments the masters apply to the spring [N, N m]
};

struct StaticStiffness {
    double axial = 0.0;    // F_z / dz at the top master (bottom fixed, top guided) [N/m]
    double lateral = 0.0;  // F_x / dx at the top master (bottom fixed, top guided) [N/m]
    StaticSolution axial_case, lateral_case;  // for a unit displacement
};

struct SolidModes {
    EigenSolution eigen;                 // frequencies, M-orthonormal vectors over the FREE DOFs, residuals
    Eigen::MatrixXd shapes;              // full node DOFs (3 N) x modes, seats at rest
    std::vector<std::string> labels;     // expansion | twist | bending
    Eigen::MatrixXd energy_fractions;    // modes x 3: axial, twist, lateral
};

struct SolidTimings {
    double mesh_seconds = 0.0, assembly_seconds = 0.0, reduction_seconds = 0.0;
};

class SolidModel {
public:
    SolidModel(const SpringSpec& spec, const SolidMeshOptions& mesh_options = {}, const ProgressCallback& progress = {});

    const SpringSpec& spec() const { return spec_; }
    const SolidMesh& mesh() const { return mesh_; }
    const SparseMatrix& stiffness() const { return K_; }   // full, node DOFs
    const SparseMatrix& mass() const { return M_; }
    const SparseMatrix& tie_transformation() const { return T_; }  // u_full = T u_r
    const SparseMatrix& reduced_stiffness() const;  // T^T K T (assembled on first use)
    const SparseMatrix& reduced_mass() const;       // T^T M T
    const SparseMatrix& free_stiffness() const { return Kff_; }  // K_ff: free block of T^T K T (seats held)
    const SparseMatrix& free_mass() const { return Mff_; }
    int free_dof_count() const { return free_dofs_; }
    int reduced_dof_count() const { return free_dofs_ + 12; }
    std::vector<int> master_dofs() const;         // 12 reduced indices: bottom 6 then top 6
    std::vector<int> bottom_master_dofs() const;
    std::vector<int> top_master_dofs() const;
    const Eigen::VectorXd& nodal_masses() const { return lumped_; }  // HRZ lumped [kg]
    double total_mass() const;
    const SolidTimings& timings() const { return timings_; }

    // Static response to prescribed master displacements (the free DOFs carry no load).
    StaticSolution static_response(const MasterVector& master_displacement) const;
    StaticStiffness static_stiffness() const;

    // Constrained modes (both seats fixed). With the automatic shift they use (and keep) the
    // LL^T factorization of K_ff that the static solves use.
    SolidModes modes(const EigenRequest& request, const ProgressCallback& progress = {}) const;
    // Expands a vector over the reduced DOFs (or over the free DOFs only) to the node DOFs.
    Eigen::VectorXd expand(const Eigen::VectorXd& reduced) const;

    const StressRecovery& stress() const { return *stress_; }
    StressRows nodal_stress(const Eigen::VectorXd& u_full) const { return stress_->nodal_stress(u_full); }
    SparseMatrix stress_operator(const std::vector<int>& nodes) const { return stress_->stress_operator(nodes); }
    // Stress at the surface point (theta, psi: 0 = inner side), interpolated in its element.
    Eigen::Matrix<double, 6, 1> surface_stress(double theta, double psi, const Eigen::VectorXd& u_full) const;

private:
    SpringSpec spec_;
    SolidMesh mesh_;
    const CholmodSolver& free_solver() const;  // LL^T of K_ff, made on first use and kept
    std::vector<int> cross_section_partition() const;  // split of K_ff for its two-domain LL^T

    SparseMatrix K_, M_, T_;
    SparseMatrix Kff_, Mff_, Kb_, Mb_;  // free blocks and master columns of T^T K T, T^T M T
    mutable std::unique_ptr<SparseMatrix> Kr_, Mr_;  // whole T^T K T, T^T M T, on first use
    int free_dofs_ = 0;
    std::vector<int> free_nodes_;  // node of each free DOF triple (the untied nodes, in order)
    Eigen::VectorXd lumped_;
    SolidTimings timings_;
    std::unique_ptr<StressRecovery> stress_;
    mutable std::unique_ptr<CholmodSolver> free_solver_;  // K_ff, made on first static or modal solve
};

}  // namespace coilspring
