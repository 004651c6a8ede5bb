#pragma once
// Helpers shared by the engine's source files (not part of the public API).
#include <vector>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"

namespace coilspring::detail {

struct StaticState {
    Eigen::VectorXd q, v;        // quasi-static displacement and velocity of the free DOFs
    std::vector<char> active;    // contacts closed in that state
};

void validate_contacts(const std::vector<GapContact>& contacts, Eigen::Index n, Eigen::Index m);
double gap_value(const GapContact& g, const Eigen::VectorXd& q, const Eigen::VectorXd& x_p);
// Equilibrium at x_p (active-set iteration over the contacts) and the quasi-static velocity
// for a prescribed velocity v_p (empty = zero).
StaticState static_state(const PartitionedSystem& sys, const Eigen::VectorXd& x_p, const Eigen::VectorXd& v_p,
                         const std::vector<GapContact>& contacts);

// --- set-up shared by the integrators (simulation_setup.cpp)
void validate_options(const SimulationOptions& options, Eigen::Index n);
// Checks the drives; the simulated time (options.duration, or the longest drive).
double simulation_duration(const std::vector<Drive>& drives, Eigen::Index m, const SimulationOptions& options);
struct StartState {
    Eigen::VectorXd q, v, x_p;   // free displacement and velocity, prescribed displacement at t = 0
    std::vector<char> active;    // contacts closed at the start
};
// The given initial state, or the quasi-static one at x_p(0), x_p'(0) (contacts included).
StartState start_state(const PartitionedSystem& system, const std::vector<Drive>& drives,
                       const std::vector<GapContact>& contacts, const SimulationOptions& options);
// Sample times 0, 1/rate, ... <= duration and the output matrices sized for them.
SimulationOutput output_buffers(double duration, const SimulationOptions& options, Eigen::Index n, Eigen::Index m);
// Drops samples beyond the first `samples` (rounding can leave the last one past the end).
void keep_samples(SimulationOutput& out, Eigen::Index samples);

// The exact integrator of piecewise-linear systems (exact_integrator.cpp). Throws
// NotDiagonalizable when a contact state's system matrix has no well-conditioned eigenbasis.
struct NotDiagonalizable : SolverError {
    using SolverError::SolverError;
};
SimulationOutput simulate_exact(const PartitionedSystem& system, const std::vector<Drive>& drives,
                                const std::vector<GapContact>& contacts, const SimulationOptions& options,
                                double duration);

}  // namespace coilspring::detail
