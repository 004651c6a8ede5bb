#pragma once
// Exact stepping of a fitted state-space spring (reduced-model file kind "fitted",
// docs/reduced_model_file.md) by the caller's clock, the fitted counterpart of HermiteStepper.
//
// The realisation is modal (pole-residue): K modal states x_j, each with its own pole p_j,
//   x_j' = p_j x_j + b_j . u,        R = Re sum_j c_j x_j + K_pp u + C_pp u' + M_pp u'',
// u the seat displacements, R the reactions the seats apply to the spring (as R_p of
// dynamics.hpp). A pole with Im p_j > 0 stands for a conjugate pair (two real states; c_j
// carries the factor 2), a real pole for one real state. Over a step the seat motion is the
// cubic Hermite interpolant of the displacements and velocities at both ends, and each x_j is
// propagated exactly for it: x_j(t + h) = e^(p_j h) x_j(t) + w_j . (b_j.u0, b_j.v0, b_j.u1,
// b_j.v1), the four weights per state computed once per step length. O(K m) per step.
#include <Eigen/Core>
#include <vector>

#include "coilspring/dynamics/hermite_stepper.hpp"
#include "coilspring/io/reduced_model_file.hpp"

namespace coilspring {

class StateSpaceStepper {
public:
    // Throws InvalidParameter when the realisation is inconsistent or not stable (Re p_j < 0).
    explicit StateSpaceStepper(const ReducedModel& model);

    Eigen::Index prescribed_count() const { return m_; }
    Eigen::Index state_count() const { return poles_.size(); }

    // Quasi-static start at time t with seat motion x, v: the steady response to the ramp
    // x + v (t' - t), x_j = -(b_j.x) / p_j - (b_j.v) / p_j^2 (at rest when v = 0).
    void start(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v);
    // Advances by h > 0 to the seat motion (x1, v1) at t + h.
    void step(double h, const Eigen::VectorXd& x1, const Eigen::VectorXd& v1);

    double time() const { return t0_ + h_; }
    const Eigen::VectorXd& prescribed_displacement() const { return x1_; }
    const Eigen::VectorXd& prescribed_velocity() const { return v1_; }
    // R at the current time (the acceleration term from the last step's cubic); the second form
    // writes into R without allocating (the force element asks every step).
    Eigen::VectorXd reactions() const;
    void reactions(Eigen::VectorXd& R) const;
    // d R / d x in static equilibrium: K_pp - Re sum_j c_j b_j^T / p_j (the fit's K(0)).
    Eigen::MatrixXd static_stiffness() const;

    // The state in the HermiteStepper's form (modal = the K states; no contacts).
    StepperState state() const;
    void set_state(const StepperState& s);

private:
    void set_weights(double h);

    Eigen::Index m_ = 0;
    Eigen::VectorXcd poles_;
    Eigen::MatrixXd input_;          // K x m
    Eigen::MatrixXcd output_;        // m x K
    Eigen::MatrixXd K_, C_, M_;      // direct terms (m x m)
    Eigen::VectorXcd x_;             // modal states
    Eigen::VectorXcd decay_;         // e^(p h) for the current h
    Eigen::MatrixXd input_weights_;  // 2 K x 4 m: Hermite datum k's weight w_k(j) times input_(j, i), interleaved reals
    Eigen::MatrixXd output_reals_;   // 2 K x m: Re(output_ x) = output_reals_^T x on interleaved reals
    double h_weights_ = -1.0;
    double t0_ = 0.0, h_ = 1.0;
    Eigen::VectorXd x0_, v0_, x1_, v1_;
    mutable Eigen::VectorXd accel_;  // reactions(): the seat acceleration at the step's end
};

}  // namespace coilspring
