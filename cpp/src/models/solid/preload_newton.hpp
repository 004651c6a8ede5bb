#pragma once
// Newton's method for the preloaded TET10 spring (private to the solid model's preload files):
// the free DOFs of u_full = T u_r + offset are solved for equilibrium while all 12 master DOFs
// are prescribed (bottom seat fixed, top seat moved along the axis). Rigid ties have a zero
// offset; contact seats put the closed nodes on their plates through it (seat_contact.hpp).
#include <Eigen/Core>
#include <string>

#include "coilspring/common/progress.hpp"
#include "coilspring/models/solid/solid_assembly.hpp"
#include "coilspring/models/solid/solid_model.hpp"

namespace coilspring {

constexpr int kTopUz = 6 + 2;  // master DOF of the top seat's axial motion

class PreloadNewton {
public:
    PreloadNewton(const SolidMesh& mesh, const Material& material, const SparseMatrix& pattern,
                  const PreloadRequest& request, double k_linear, const ProgressCallback& progress);

    // New constraints: the free DOFs take their values from u_full, the top seat's uz is top_uz.
    void constrain(TieTransformation tie, Eigen::VectorXd offset, const Eigen::VectorXd& u_full, double top_uz);
    // Newton with the top seat's uz moved to `target` (its step taken with the first update);
    // returns the compressive force on the top seat. `done` (0..1) scales the progress reports.
    double solve(double target, const std::string& what, double done);
    // dF/d delta of the top seat at the state of the last solve(), the tangent condensed on the
    // free DOFs.
    double condensed_axial_tangent();
    // The linear response, about the start state (the last equilibrium, with its tangent), to the
    // current constraints with the top seat at `target`: the node displacements and the
    // linearised internal force there (an active set settles on it before Newton runs).
    void linear_response(double target, Eigen::VectorXd& u_full, Eigen::VectorXd& internal_force);
    const Eigen::VectorXd& start_state() const { return u_start_; }

    Eigen::VectorXd u_full() const { return tie_.T * ur_ + offset_; }
    double top_uz() const { return ur_(tie_.free_dofs + kTopUz); }
    const Eigen::VectorXd& internal_force() const { return f_int_; }  // at the current state
    const SparseMatrix& tangent() const { return KT_; }               // at the current state
    const TieTransformation& tie() const { return tie_; }
    int iterations() const { return iterations_; }

private:
    Eigen::VectorXd residual(const Eigen::VectorXd& ur, bool with_tangent);  // T^T f_int
    // The reduced state that the held DOFs' jump from u_start_ and the free DOFs' linear response
    // to it reach, the top seat at target; jump: its full-DOF jump.
    Eigen::VectorXd predictor(double target, Eigen::VectorXd& jump);
    void assemble_start();  // f_start_, K_start_ at u_start_, unless there already
    double free_norm(const Eigen::VectorXd& r) const;

    const SolidMesh& mesh_;
    const Material& material_;
    const SparseMatrix& pattern_;
    const PreloadRequest& request_;
    double k_linear_;
    ProgressCallback progress_;
    TieTransformation tie_;
    SparseMatrix Tt_, KT_;
    Eigen::VectorXd offset_, ur_, f_int_, r_, u_start_;  // u_start_: the state the next solve starts from
    Eigen::VectorXd f_start_;  // internal force and tangent at u_start_ (when start_assembled_)
    SparseMatrix K_start_;
    bool start_assembled_ = false;
    // The last predictor() (its target, reduced state and jump), valid until the constraints or
    // the state change: solve() takes the one the active set's last linear pass made.
    double predicted_target_ = 0.0;
    Eigen::VectorXd predicted_ur_, predicted_jump_;
    bool predicted_ = false;
    int iterations_ = 0;
};

}  // namespace coilspring
