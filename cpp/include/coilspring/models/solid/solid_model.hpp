#pragma once
// Full-order solid model of a coil spring: TET10 mesh of the wire (solid_mesh.hpp), K and M
// (solid_assembly.hpp), both seats tied rigidly to 6-DOF masters on the axis (or, after a
// preload with contact seats, the closed contact nodes held to their plates' masters), static
// stiffness, constrained modes with movement labels, and stress recovery.
//
// Reduced space (u_full = T u_r): every node DOF that is not tied, in node-DOF order
// (free_dof_count() of them; with rigid ties the 3 DOFs of every node outside the seats), then
// the bottom master (ux, uy, uz, rx, ry, rz) and the top master: master DOFs are the last 12.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/common/progress.hpp"
#include "coilspring/models/solid/solid_assembly.hpp"
#include "coilspring/models/solid/solid_mesh.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "coilspring/spring/spring_spec.hpp"
#include "coilspring/models/solid/stress_recovery.hpp"
#include "coilspring/modal/mode_labels.hpp"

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

// A point on the wire surface located in the mesh (SolidModel::surface_point).
struct SurfacePoint {
    double theta = 0.0, psi = 0.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  // C(theta) + a (cos psi N + sin psi B) [m]
    int element = -1;
    Eigen::Vector3d xi = Eigen::Vector3d::Zero();         // natural coordinates in that element
    Eigen::Matrix<int, 10, 1> nodes;                      // the element's nodes
    Eigen::Matrix<double, 10, 1> weights;                 // TET10 shape functions at xi (sum 1)
    // Gauge frame: wire axis (centerline tangent), outward surface normal, and
    // hoop = normal x axis (the axis turned by +90 degrees about the normal).
    Eigen::Vector3d axis = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero(), hoop = Eigen::Vector3d::Zero();
};

// Preload of the installed spring (SolidModel::apply_preload): the top seat compressed along
// the axis (guided: its other five DOFs held, the bottom seat fixed) to a deflection or a force.
//
// Seats: `tied` keeps the rigid ties of the seat node sets (the canonical model). `contact`
// replaces them by two rigid plates, z = 0 on the bottom master and z = H0 on the top master,
// in unilateral contact with every node within one wire diameter of a plate (node to plane, an
// active set: closed nodes lie on the plate, open ones may not be below it by more than
// gap_tolerance). Closed nodes are held normal to the plate (frictionless) or, sticking, in
// all directions where they touched down; frictionless seats hold the spring's three in-plane
// rigid motions at its lower wire tip (two nodes of the tip face: x, y and y), which carry no
// force in equilibrium. The linearisation about the preloaded state keeps the contact state
// (docs/solid.md, "Contact seats").
struct PreloadRequest {
    enum class Target { displacement, force };
    enum class Seats { tied, contact };
    enum class Friction { sticking, frictionless };
    Target target = Target::displacement;
    double value = 0.0;         // deflection of the top seat [m] or compressive force [N], > 0
    int steps = 4;              // load steps in deflection
    double tolerance = 1e-9;    // Newton: |free residual|_max <= tolerance x the seat force
    int max_iterations = 25;    // per load step
    Seats seats = Seats::tied;
    Friction friction = Friction::sticking;
    double gap_tolerance = 1e-6;  // largest penetration of an open node, x the wire diameter
    int max_active_set_iterations = 60;  // per load step
};

struct PreloadResult {
    double displacement = 0.0, force = 0.0;              // deflection [m], compressive force [N]
    int steps = 0, iterations = 0;                       // load steps (and force corrections), Newton iterations
    int cutbacks = 0;                                    // sub-steps started again at half the size
    std::vector<double> path_displacement, path_force;   // the force-deflection path, one point per step
    Eigen::VectorXd u_full;                              // node displacements of the preloaded state
    // Contact seats only: the closed nodes of each plate, their normal forces [N] (compressive
    // > 0), the largest penetration of an open node [m] and the active-set iterations.
    std::vector<int> bottom_contact, top_contact;
    std::vector<double> bottom_contact_force, top_contact_force;
    std::vector<int> path_bottom_contacts, path_top_contacts;  // closed nodes per step
    // Per step: every closed node presses. Not so while the spring stands on one point per plate
    // (a plate keeps two closed nodes, the second then pulls); such a final state is an error.
    std::vector<bool> path_seated;
    bool contact_seats = false;
    double max_penetration = 0.0;
    int active_set_iterations = 0;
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

    // Geometrically nonlinear statics (total Lagrangian TET10, St. Venant-Kirchhoff; Newton with
    // a line search in load steps) to the preloaded state; then the tangent stiffness there
    // (material + geometric) replaces K, so that statics, modes and the reduced matrices all
    // linearise about the installed spring. Once per model (InvalidParameter otherwise).
    const PreloadResult& apply_preload(const PreloadRequest& request, const ProgressCallback& progress = {});
    const PreloadResult* preload() const { return preload_.get(); }

    // Static response to prescribed master displacements (the free DOFs carry no load).
    StaticSolution static_response(const MasterVector& master_displacement) const;
    StaticStiffness static_stiffness() const;

    // Constrained modes (both seats fixed). With the automatic shift they use (and keep) the
    // LL^T factorization of K_ff that the static solves use.
    SolidModes modes(const EigenRequest& request, const ProgressCallback& progress = {}) const;
    // Movement type of a field of node translations (N x 3): classify_mode on the nodes of
    // the free wire (between the seat zones), with the HRZ nodal masses.
    ModeEnergy classify(const Eigen::MatrixXd& node_translations) const;
    // Expands a vector over the reduced DOFs (or over the free DOFs only) to the node DOFs.
    Eigen::VectorXd expand(const Eigen::VectorXd& reduced) const;

    const StressRecovery& stress() const { return *stress_; }
    StressRows nodal_stress(const Eigen::VectorXd& u_full) const { return stress_->nodal_stress(u_full); }
    SparseMatrix stress_operator(const std::vector<int>& nodes) const { return stress_->stress_operator(nodes); }
    // The surface point (theta, psi: 0 = inner side): the element that holds it, its natural
    // coordinates, the element's nodes with the TET10 shape function values there (a nodal
    // field f interpolates to sum weights[k] f[nodes[k]]), and the gauge frame.
    SurfacePoint surface_point(double theta, double psi) const;
    // Stress at the surface point (theta, psi: 0 = inner side), interpolated in its element.
    Eigen::Matrix<double, 6, 1> surface_stress(double theta, double psi, const Eigen::VectorXd& u_full) const;
    // The same point's stress from its element alone, D B(xi) u_e (for the convergence study).
    Eigen::Matrix<double, 6, 1> surface_stress_in_element(double theta, double psi, const Eigen::VectorXd& u_full) const;

private:
    SpringSpec spec_;
    SolidMesh mesh_;
    const CholmodSolver& free_solver() const;  // LL^T of K_ff, made on first use and kept
    std::vector<int> cross_section_partition() const;  // split of K_ff for its two-domain LL^T
    void linearise_about(const SparseMatrix& tangent, const TieTransformation& tie, bool new_ties);  // K_ (and T_) replaced

    SparseMatrix K_, M_, T_;
    SparseMatrix Kff_, Mff_, Kb_, Mb_;  // free blocks and master columns of T^T K T, T^T M T
    mutable std::unique_ptr<SparseMatrix> Kr_, Mr_;  // whole T^T K T, T^T M T, on first use
    int free_dofs_ = 0;
    std::vector<int> free_full_dofs_;  // node DOF of each free DOF (ascending)
    Eigen::VectorXd lumped_;
    SolidTimings timings_;
    std::unique_ptr<StressRecovery> stress_;
    mutable std::unique_ptr<CholmodSolver> free_solver_;  // K_ff, made on first static or modal solve
    std::unique_ptr<PreloadResult> preload_;              // set by apply_preload
};

}  // namespace coilspring
