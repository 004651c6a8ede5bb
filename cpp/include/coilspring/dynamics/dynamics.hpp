#pragma once
// The dynamics engine shared by every model in the time and frequency domain.
//
// A linear structure split into free DOFs q (n) and prescribed DOFs x_p (m):
//   M_ff q'' + C_ff q' + K_ff q = -(M_fp x_p'' + C_fp x_p' + K_fp x_p) + f_contact
// and the reactions the prescribed DOFs need (what an actuator applies to them):
//   R_p = M_pf q'' + M_pp x_p'' + C_pf q' + C_pp x_p' + K_pf q + K_pp x_p - f_contact_p
// with the symmetric blocks X_pf = X_fp^T. Prescribed motion is a sum of drives
// x_p(t) = sum_j shape_j s_j(t), each s_j from an Excitation.
//
// simulate() integrates it either exactly between contact events (Method::exact; the default,
// Method::automatic, takes it where it applies) or with CVODE (BDF or Adams) and an analytic
// Jacobian, dense or banded. Penalty contacts: every closing and opening is located (a root
// function for CVODE, which restarts there), logged, and the contact state switches. harmonic_stiffness()
// condenses the harmonic dynamic stiffness on the prescribed DOFs.
// The engine is generic: models (chain, beam, flexible) build a PartitionedSystem and
// GapContacts and interpret reactions themselves. docs/chain.md describes it.
#include <Eigen/Core>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "coilspring/common/progress.hpp"

namespace coilspring {

struct PartitionedSystem {
    Eigen::MatrixXd M_ff, C_ff, K_ff;  // n x n
    Eigen::MatrixXd M_fp, C_fp, K_fp;  // n x m
    Eigen::MatrixXd M_pp, C_pp, K_pp;  // m x m

    Eigen::Index free_count() const { return K_ff.rows(); }
    Eigen::Index prescribed_count() const { return K_pp.rows(); }
    // Throws InvalidParameter naming the first block with a wrong size or non-finite entry.
    // Empty C blocks are allowed and mean "no viscous damping" (they are zero-filled).
    void validate();
};

// Penalty contact on a gap linear in the state: g = gap0 + a_free.q + a_prescribed.x_p.
// While g < 0 it pushes with force stiffness * (-g) along the gap gradient (a_free on the
// free DOFs, a_prescribed on the prescribed ones), i.e. it opens the gap.
struct GapContact {
    double gap0 = 0.0;
    Eigen::VectorXd a_free;          // n
    Eigen::VectorXd a_prescribed;    // m (may be empty = zero)
    double stiffness = 0.0;          // k_N [N/m], > 0
};

// Value and first two time derivatives of a scalar motion s(t).
struct MotionSample {
    double value = 0.0, velocity = 0.0, acceleration = 0.0;
};

// A scalar prescribed motion s(t) on [0, duration()].
class Excitation {
public:
    virtual ~Excitation() = default;
    virtual MotionSample at(double t) const = 0;
    // The motion at `count` times close together (a step's interpolation nodes) into out[0..count).
    // The default calls at() for each; a sine (sweep) evaluates one sine and cosine for all.
    virtual void at_times(const double* t, int count, MotionSample* out) const {
        for (int i = 0; i < count; ++i) out[i] = at(t[i]);
    }
    virtual double duration() const = 0;
    // Instantaneous excitation frequency [Hz] (0 where it has none, e.g. sampled motion).
    virtual double frequency(double t) const { return 0.0; }
    // Highest frequency it reaches [Hz] (for tolerances and step limits; 0 if unknown).
    virtual double max_frequency() const { return 0.0; }
    // Upper bound of |s(t)| (for automatic absolute tolerances).
    virtual double max_abs_value() const = 0;
    // Times where s'' (or s') jumps: the integrator stops and restarts there.
    virtual std::vector<double> breakpoints() const { return {}; }
};

// s(t) = offset + amplitude w(t) sin(2 pi phi(t)), phi' = f(t), phi(0) = 0, with f constant
// (fixed), linear or exponential ("log") in time from f_start to f_end over the duration.
// w(t) = sin^2(pi t / (2 fade_in)) for t < fade_in, then 1 (0 = no fade-in).
class SineExcitation : public Excitation {
public:
    enum class Law { fixed, linear, log };
    SineExcitation(Law law, double amplitude, double f_start, double f_end, double duration,
                   double offset = 0.0, double fade_in = 0.0);
    MotionSample at(double t) const override;
    // From the sine and cosine at t[0], the others by angle addition: their phase differences
    // from t[0] are small, and their sine and cosine short series (libm's large-argument
    // reduction, the cost of at(), is done once).
    void at_times(const double* t, int count, MotionSample* out) const override;
    double duration() const override { return duration_; }
    double frequency(double t) const override;
    double max_frequency() const override;
    double max_abs_value() const override;
    std::vector<double> breakpoints() const override;
    double phase(double t) const;  // phi(t) [cycles]

private:
    Law law_;
    double amplitude_, f_start_, f_end_, duration_, offset_, fade_in_, rate_;
};

// Phase-continuous stepped sine: dwell seconds at each frequency in turn.
// s = offset + amplitude sin(2 pi phi), phi' = f_k during step k.
class SteppedSineExcitation : public Excitation {
public:
    SteppedSineExcitation(double amplitude, std::vector<double> frequencies, double dwell,
                          double offset = 0.0);
    MotionSample at(double t) const override;
    double duration() const override { return dwell_ * static_cast<double>(frequencies_.size()); }
    double frequency(double t) const override;
    double max_frequency() const override;
    double max_abs_value() const override { return std::abs(offset_) + std::abs(amplitude_); }
    std::vector<double> breakpoints() const override;

private:
    std::size_t step_at(double t) const;
    double amplitude_, dwell_, offset_;
    std::vector<double> frequencies_, phase_start_;
};

// A sampled displacement series (e.g. measured track-induced motion), interpolated by a
// natural cubic spline so that s, s' and s'' are continuous. Time starts at t[0] = 0.
class SampledExcitation : public Excitation {
public:
    SampledExcitation(Eigen::VectorXd t, Eigen::VectorXd s);
    MotionSample at(double t) const override;
    double duration() const override { return t_(t_.size() - 1); }
    double max_abs_value() const override;
    double max_frequency() const override;  // Nyquist of the samples

private:
    Eigen::VectorXd t_, s_, curvature_;  // curvature = s'' at the knots
    double uniform_step_ = 0.0;          // > 0: knots at i * step (to round-off): direct lookup
    double inverse_step_ = 0.0;          // 1 / uniform_step_ (0 when not uniform)
};

// One drive: x_p += shape * s(t).
struct Drive {
    Eigen::VectorXd shape;                       // m
    std::shared_ptr<const Excitation> motion;
};

// How CVODE's Newton systems (I - gamma J) x = b are solved (docs/chain.md, "Engine"):
//  reduced: exploits J = [[0, I], [-M^-1 K, -M^-1 C]]: one n x n SPD solve with
//           S = M + gamma C + gamma^2 K (contacts included), refactored when gamma changes;
//  dense / band: CVODE's own 2n x 2n LU of the analytic Jacobian (band for chains).
// automatic: band when the Jacobian is banded and n > 200, otherwise reduced.
enum class JacobianKind { automatic, dense, band, reduced };
// exact: between contact events the system is linear and time-invariant, so the state is
// propagated exactly in its (complex) modal basis; only the drive signals are approximated,
// by a degree-5 polynomial per step whose error is held below rtol x their scale (steps of the
// output interval, halved where needed). Contact events are located by Newton iteration on the
// exact solution. Needs a diagonalizable system matrix in every contact state (not a free
// body, no critically damped mode); otherwise it throws SolverError.
// automatic: exact where it applies, otherwise CVODE BDF. docs/chain.md, "Engine".
enum class Method { bdf, adams, exact, automatic };

struct SimulationOptions {
    double rtol = 1e-6;
    // Absolute tolerances of the free displacements and velocities; 0 = automatic:
    // rtol * (largest |x_p|) and that times 2 pi * (highest excitation frequency, >= 1 Hz).
    double atol_displacement = 0.0;
    double atol_velocity = 0.0;
    double sample_rate = 1000.0;   // output samples per second [Hz]
    double duration = 0.0;         // simulated time; 0 = the longest drive's duration
    JacobianKind jacobian = JacobianKind::automatic;
    Method method = Method::automatic;  // exact where it applies, else CVODE BDF
    int max_order = 0;             // 0 = CVODE's default (5 for BDF, 12 for Adams)
    double max_step = 0.0;         // 0 = none
    long max_steps = 50'000'000;   // total internal steps before "too much work"
    // Start state of the free DOFs. Empty (default): the quasi-static state at x_p(0) and
    // x_p'(0), contacts included, so that a preloaded sweep starts without a jolt.
    Eigen::VectorXd initial_displacement, initial_velocity;
    bool store_states = false;     // q and q' at every sample
    // x_p at every sample (SimulationOutput::prescribed); false: not recorded (0 columns), for
    // callers that know the drives' motion already (a ride: samples x prescribed DOFs of memory).
    bool store_prescribed = true;
    // Method::exact: grid steps in one contact state are propagated in blocks by matrix products
    // (the same steps and event checks, results equal to round-off); false: one step at a time.
    bool block_steps = true;
    // Method::exact with contacts: an output interval in which no contact can change side (a
    // bound on every gap's excursion proves it) takes the drive's steps instead of steps that
    // resolve the fastest mode (docs/chain.md, "Free intervals"); false: always resolved. The
    // force element's stepper (HermiteStepper::set_free_steps) uses it for its free steps.
    bool free_intervals = true;
    // Method::exact: the modes that neither the drives nor the start excite (identical springs
    // in parallel: their differences) are left out while they stay at rest (docs/chain.md,
    // "Modes at rest"); false: every mode is propagated (for checks).
    bool skip_unexcited_modes = true;
    ProgressCallback progress;     // fraction of simulated time, stage "simulate"
};

struct ContactEvent {
    double time = 0.0;
    int element = 0;       // index into the contact list
    bool closing = true;   // true: gap closed (contact starts); false: it opened
};

struct IntegratorStats {
    long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, linear_setups = 0;
    long error_test_failures = 0, nonlinear_iterations = 0, nonlinear_failures = 0;
    long root_evaluations = 0, restarts = 0;
    int last_order = 0;
    double last_step = 0.0;
    double wall_seconds = 0.0;
    std::string jacobian;   // "dense" or "band(mu,ml)"
};

struct SimulationOutput {
    Eigen::VectorXd t;                // samples
    Eigen::MatrixXd prescribed;       // samples x m: x_p(t)
    Eigen::MatrixXd reactions;        // samples x m: R_p(t)
    Eigen::MatrixXd states;           // samples x n: q(t) (if store_states)
    Eigen::MatrixXd velocities;       // samples x n: q'(t) (if store_states)
    Eigen::VectorXd frequency;        // samples: instantaneous frequency of the first drive
    std::vector<ContactEvent> events;
    IntegratorStats stats;
};

SimulationOutput simulate(PartitionedSystem system, const std::vector<Drive>& drives,
                          const std::vector<GapContact>& contacts, const SimulationOptions& options);

// Static equilibrium of the free DOFs for prescribed x_p, contacts included (active set).
Eigen::VectorXd static_equilibrium(const PartitionedSystem& system, const Eigen::VectorXd& x_p,
                                   const std::vector<GapContact>& contacts);

// Harmonic condensation on the prescribed DOFs at circular frequency omega:
//   D = K (1 + i eta) + i omega C - omega^2 M,  D_cond = D_pp - D_pf D_ff^-1 D_fp.
Eigen::MatrixXcd condensed_dynamic_stiffness(const PartitionedSystem& system, double omega,
                                             double loss_factor);

struct HarmonicStiffness {
    Eigen::VectorXd frequencies;     // Hz
    Eigen::VectorXcd point;          // K_p = D_cond(top, top)
    Eigen::VectorXcd transfer;       // K_t = -D_cond(bottom, top)
};

// K_p and K_t for a unit harmonic motion of prescribed DOF `top`, all other prescribed
// DOFs fixed. Set use_viscous = false to ignore C (pure hysteretic damping).
HarmonicStiffness harmonic_stiffness(const PartitionedSystem& system, const Eigen::VectorXd& frequencies_hz,
                                     double loss_factor, Eigen::Index top, Eigen::Index bottom,
                                     bool use_viscous = true, const ProgressCallback& progress = {});

}  // namespace coilspring
