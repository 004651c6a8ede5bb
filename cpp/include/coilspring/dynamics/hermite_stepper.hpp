#pragma once
// Exact stepping of a PartitionedSystem by the caller's clock (the force element's engine).
// Over each step [t, t + h] every prescribed DOF follows the cubic Hermite interpolant of its
// displacement and velocity at both ends; between contact events the response to that cubic is
// exact (the exact integrator's degree-5 drive interpolant reproduces a cubic), and contact
// events are located on the exact solution as in simulate(). docs/fmu.md, "Inside a step".
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "coilspring/dynamics/dynamics.hpp"

namespace coilspring {

// The complete internal state: enough to restart bit-identically (rollback).
struct StepperState {
    std::vector<char> active;            // closed contacts
    Eigen::VectorXcd modal;              // the exact integrator's modal coordinates
    // The last step's prescribed motion: the Hermite cubic from (x0, v0) at t0 to (x1, v1) at
    // t0 + h, the current time (after start(): a linear motion ending at the start time).
    double t0 = 0.0, h = 1.0;
    Eigen::VectorXd x0, v0, x1, v1;
};

class HermiteStepper {
public:
    // rtol: the exact integrator's tolerance (contact location; the drive is a cubic, exact).
    HermiteStepper(PartitionedSystem system, std::vector<GapContact> contacts, double rtol = 1e-10);
    ~HermiteStepper();
    HermiteStepper(const HermiteStepper&) = delete;
    HermiteStepper& operator=(const HermiteStepper&) = delete;

    Eigen::Index free_count() const;
    Eigen::Index prescribed_count() const;
    int contact_count() const;
    const PartitionedSystem& system() const;
    const std::vector<GapContact>& contacts() const;

    // Quasi-static start at time t with prescribed motion x, v (contacts included): at rest
    // when v = 0.
    void start(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v);
    // Advances by h > 0 to the prescribed motion (x1, v1) at t + h (Hermite cubic inside).
    void step(double h, const Eigen::VectorXd& x1, const Eigen::VectorXd& v1);

    double time() const;
    const Eigen::VectorXd& prescribed_displacement() const;
    const Eigen::VectorXd& prescribed_velocity() const;
    // R_p at the current time: what the seats apply to the structure (dynamics.hpp).
    Eigen::VectorXd reactions();
    const Eigen::VectorXd& reactions_now();  // the same into a buffer kept by the stepper
    Eigen::VectorXd free_displacement() const;
    void free_displacement(Eigen::VectorXd& q) const;  // without allocating when q has the size
    Eigen::VectorXd free_velocity() const;
    const std::vector<char>& active_contacts() const;
    long contact_events() const;         // since start()
    // Free steps (docs/fmu.md, "Free steps"): a step in which a bound from its start proves
    // that no contact can change side is taken whole without evaluating the gaps. Off: every
    // step is checked through its gaps (for checks; the results agree to round-off).
    void set_free_steps(bool on);
    long free_steps() const;             // steps taken free since start()

    StepperState state() const;
    void set_state(const StepperState& s);  // throws InvalidParameter when it does not fit

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace coilspring
