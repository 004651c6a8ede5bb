#pragma once
// The spring as a force element inside a vehicle simulator, stepped by the caller's clock
// (docs/fmu.md). It runs any model written as a reduced-model file (chain, flexible, beam):
//  - inputs: each seat DOF's displacement and velocity at the end of the next step, relative to
//    the installed position (labels: bottom_ux .. top_rz, those the model has);
//  - do_step(t, h): exact integration over [t, t + h] (HermiteStepper: the seat motion inside
//    the step is the cubic Hermite interpolant of the displacements and velocities at both
//    ends), contact events located on the exact solution;
//  - outputs: the force (moment) the spring exerts on each seat DOF's body, stress at the
//    points (von Mises and six components), the closed contacts;
//  - state get/set for rollback, reset, static preload (installed deflection or force).
// Instances share nothing: different instances may be stepped from different threads.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "coilspring/dynamics/hermite_stepper.hpp"
#include "coilspring/force_element/state_space_stepper.hpp"
#include "coilspring/io/reduced_model_file.hpp"

namespace coilspring {

struct ElementState {
    StepperState stepper;
    Eigen::VectorXd next_x, next_v;      // seat motion set for the next step's end
};

class SpringElement {
public:
    explicit SpringElement(ReducedModel model, double rtol = 1e-10);
    static std::unique_ptr<SpringElement> from_file(const std::string& path, double rtol = 1e-10);

    const ReducedModel& model() const { return model_; }
    const std::vector<std::string>& seat_dofs() const { return model_.seat_dofs; }
    Eigen::Index seat_dof_count() const { return static_cast<Eigen::Index>(model_.seat_dofs.size()); }
    int seat_dof(const std::string& label) const;        // index, or -1 when the model lacks it
    Eigen::Index point_count() const { return static_cast<Eigen::Index>(model_.point_names.size()); }
    int contact_count() const { return static_cast<int>(model_.contacts.size()); }

    // Static preload along the axis: the top seat's installed displacement top_uz = -deflection
    // from the free spring (deflection > 0 compresses), or the deflection at which the static
    // axial force on the top seat equals `force` (> 0 compresses; contacts included). Takes
    // effect at the next reset().
    void set_preload_deflection(double deflection);
    void set_preload_force(double force);
    double preload_deflection() const { return preload_; }

    // Starts at time t0 in the quasi-static state (contacts included) of the seat motion last
    // set (zero = the installed position, at rest) - the FMU's inputs during initialisation.
    void reset(double t0 = 0.0);
    // Seat displacement and velocity at the end of the next step (seat_dof_count() each);
    // before reset(), the motion at the start time.
    void set_seat_motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v);
    // Advances from t (= time(), to 1e-9 relative) to t + h, h > 0.
    void do_step(double t, double h);
    double time() const { return fitted_ ? fitted_->time() : stepper_->time(); }

    // Force (moment) on each seat DOF's body [N, N m]: minus the reaction the seat applies.
    // Computed once per step, when first asked (the reference stays valid until the next step).
    const Eigen::VectorXd& seat_forces();
    // points x 7: von Mises, then xx, yy, zz, xy, yz, zx [Pa]; computed once per step when asked.
    const Eigen::MatrixXd& stress() const;
    int closed_contacts() const;
    long contact_events() const { return fitted_ ? 0 : stepper_->contact_events(); }
    // d(seat_forces) / d(seat displacement) in static equilibrium at the current contact state:
    // minus the condensed stiffness K_pp - K_pf K_ff^-1 K_fp (closed contacts included).
    Eigen::MatrixXd force_jacobian() const;

    ElementState state() const;
    void set_state(const ElementState& s);
    // The state as a flat array of doubles (for C and FMI callers) and back.
    std::vector<double> serialize() const;
    void deserialize(const std::vector<double>& data);

private:
    Eigen::VectorXd installed() const;   // prescribed displacement of the installed position
    double static_top_force(double deflection) const;

    ReducedModel model_;
    double rtol_;
    std::unique_ptr<HermiteStepper> stepper_;
    std::unique_ptr<StateSpaceStepper> fitted_;  // kind "fitted" (reduced_model_file.hpp) runs on this instead
    int top_uz_ = -1;
    double preload_ = 0.0;
    Eigen::VectorXd next_x_, next_v_;
    // Per-step work buffers and the outputs computed at most once per step (no allocation in
    // the stepping loop after the first step).
    void outputs_changed() { forces_valid_ = stress_valid_ = false; }
    Eigen::VectorXd x_abs_, forces_;
    mutable Eigen::VectorXd stress_state_, q_, stress_comp_;
    mutable Eigen::MatrixXd stress_out_;
    bool forces_valid_ = false;
    mutable bool stress_valid_ = false;
};

}  // namespace coilspring
