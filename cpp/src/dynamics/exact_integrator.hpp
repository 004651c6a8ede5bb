#pragma once
// The exact integrator of piecewise-linear systems (exact_integrator.cpp): simulate() runs it
// over the output grid; HermiteStepper (step_integrator.hpp) drives it one caller's step at a time.
#include <Eigen/Core>
#include <algorithm>
#include <complex>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include "coilspring/dynamics/dynamics.hpp"
#include "dynamics/cubic_minimum.hpp"
#include "dynamics/modal_states.hpp"

namespace coilspring::detail {

// Largest h |lambda| of a step with contacts: 4 steps per period of the fastest mode, so that a
// gap cannot cross zero and come back within a step unseen by the Hermite check.
constexpr double kResolvedPhase = 1.5707963267948966;  // pi / 2

// The block buffers keep their storage from block to block (at least rows x cols; the columns
// used are the leading ones) instead of being reallocated for every block length.
template <class Matrix>
void reserve_columns(Matrix& m, Eigen::Index rows, Eigen::Index cols) {
    if (m.rows() != rows || m.cols() < cols) m.resize(rows, cols);
}
inline void reserve_columns(Eigen::VectorXd& v, Eigen::Index size) {
    if (v.size() < size) v.resize(size);
}

// One step's interpolant of the signals.
struct StepForcing {
    double t0 = 0.0, h = 0.0;
    Eigen::VectorXd coeff;                   // kNodes x signals monomial coefficients, (i, sig) -> i*ns + sig
    double error_ratio = 0.0;                // worst |interpolant - signal| / tolerance at the check point
    long serial = 0;                         // which interpolant: forcing() counts them
};

class ExactIntegrator {
public:
    ExactIntegrator(const PartitionedSystem& system, const std::vector<Drive>& drives,
                    const std::vector<GapContact>& contacts, const SimulationOptions& options, double duration)
        : sys_(system), drives_(drives), contacts_(contacts), options_(options), duration_(duration),
          n_(system.free_count()), m_(system.prescribed_count()), nd_(static_cast<int>(drives.size())),
          nc_(static_cast<int>(contacts.size())), modal_(system, drives, contacts, options.rtol),
          signals_(modal_.signals()), ap_shape_(modal_.prescribed_gap_shapes()), gap0_(gap_offsets(contacts)),
          ap_abs_(ap_shape_.cwiseAbs()) {
        motion_.resize(nd_), cached_motion_.resize(nd_);
        value_signal_.assign(nd_, -1);
        for (std::size_t s = 0; s < signals_.size(); ++s)
            if (signals_[s].order == 0) value_signal_[signals_[s].drive] = static_cast<int>(s);
    }

    SimulationOutput run();

    // Stepping by the caller (HermiteStepper): start from the free state (q, v) with the
    // contacts `active` closed at time t, or from a saved modal state; then advance one
    // caller's step at a time. The drives' motion must cover each step (step() notes that it
    // changed since the last one).
    void begin(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const std::vector<char>& active);
    void set_modal_state(double t, const std::vector<char>& active, const Eigen::VectorXcd& z);
    void step(double t0, double h);
    // The same step when drive d moves along the cubic with Hermite end data (x0(d), v0(d)) at
    // t0 and (x1(d), v1(d)) at t0 + h (HermiteStepper; the drives' motion must be that cubic):
    // cached per-state cubic weights, substeps that resolve the state's fastest mode when there
    // are contacts, and the general path only for a substep in which a contact changes side.
    void step_cubic(double t0, double h, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0,
                    const Eigen::VectorXd& x1, const Eigen::VectorXd& v1);
    void reactions(double t, Eigen::VectorXd& R);  // R_p at time t on the current state
    Eigen::VectorXd free_displacement() const;
    void free_displacement(Eigen::VectorXd& q) const;
    Eigen::VectorXd free_velocity() const;
    const Eigen::VectorXcd& modal_state() const { return z_; }
    const std::vector<char>& active() const { return active_; }
    std::size_t event_count() const { return events_.size(); }
    void clear_events() { events_.clear(); }
    const IntegratorStats& stats() const { return stats_; }
    long free_steps() const { return free_steps_; }  // step_cubic()'s free steps since begin()
    void motion_changed() { cached_t_ = std::numeric_limits<double>::quiet_NaN(); }

private:
    int resolving(double dt) const;
    // Ends of substep i of S of [tk, tk1]; the outer ends are tk and tk1 exactly.
    static void substep_ends(double tk, double tk1, int i, int S, double& t0, double& t1) {
        t0 = i == 0 ? tk : tk + (tk1 - tk) * i / S;
        t1 = i + 1 == S ? tk1 : tk + (tk1 - tk) * (i + 1) / S;
    }
    void interval(double tk, double tk1, double dt);
    // The rest of interval [tk, tk1] in substeps_ grid steps from substep `first` on, the state at
    // its start (`worst`: the largest error ratio of the interpolants before it).
    void finish_interval(double tk, double tk1, double dt, int first, double worst);
    ContactState& state_for(const std::vector<char>& active);
    // Sets cs_ and z_ for the contacts active_ from the free state y = [q; v]. In a run
    // (leave_out_rest_), the modes that no signal reaches and that start at rest are left out:
    // cs_ is then the state restricted to the others (docs/chain.md, "Modes at rest").
    void enter_state(const Eigen::VectorXd& y);
    StepWeights weights(const ContactState& cs, double h) {
        ++stats_.jacobian_evaluations;
        return modal_.weights(cs, h);
    }
    void motion_at(double t, std::vector<MotionSample>& out);
    const StepForcing& forcing(double t0, double t1);
    const StepForcing& cubic_forcing(double t0, double t1);  // forcing() of step_cubic()'s cubic drives
    static void apply(const StepWeights& w, const Eigen::VectorXcd& z0, const Eigen::VectorXd& coeff,
                      Eigen::VectorXcd& z1);
    // z at time s into the step of f from its start state z0, mode by mode (event location, the
    // steps after an event): e^{lambda s} z0 + s phi_1 g0 + sum_i s i! phi_{i+1}(lambda s) (s/h)^i (G c_i),
    // with the modal interpolant G c_i made once per step and contact state (step_modal_).
    void propagate(const Eigen::VectorXcd& z0, const StepForcing& f, double s, Eigen::VectorXcd& z);
    void gap_values(const Eigen::VectorXcd& z, const std::vector<MotionSample>& motion, Eigen::VectorXd& g) const;
    double gap_of(int c, const Eigen::VectorXcd& z, const std::vector<MotionSample>& motion, double& rate) const;
    // Contact c's gap (and rate) at time s into the step of f, on the exact solution from z_.
    double gap_at(int c, const StepForcing& f, double s, double& rate);
    void add_prescribed_part(int c, const std::vector<MotionSample>& motion, double& g, double& rate) const;
    // The modal coordinates z = Vinv y of the state y = [q; v] in contact state cs.
    static void to_modes(const ContactState& cs, const Eigen::VectorXd& y, Eigen::VectorXcd& z);
    // z as interleaved (re, im) reals, the layout ContactState::gaps acts on.
    static Eigen::Map<const Eigen::VectorXd> as_reals(const Eigen::VectorXcd& z) {
        return {reinterpret_cast<const double*>(z.data()), 2 * z.size()};
    }
    // A complex matrix with contiguous columns (a matrix, or a block of whole columns) as
    // interleaved (re, im) reals, 2 rows per complex row: (A_re + i A_im) B for a real B is then
    // one real product.
    template <class Z>
    static Eigen::Map<const Eigen::MatrixXd> as_real_rows(const Z& z) {
        return {reinterpret_cast<const double*>(z.data()), 2 * z.rows(), z.cols()};
    }
    bool advance(double t0, double t1, bool grid, int substeps, double& worst_ratio);
    double locate(int c, const StepForcing& f, double s_new, double guess);
    struct HermiteGap {
        double g0, d0, g1, d1;  // value and rate x h at x = 0 and x = 1
        double operator()(double x) const {
            const double x2 = x * x, x3 = x2 * x;
            return (2 * x3 - 3 * x2 + 1) * g0 + (x3 - 2 * x2 + x) * d0 + (-2 * x3 + 3 * x2) * g1 + (x3 - x2) * d1;
        }
        // A lower bound on [0, 1] in a few flops: the weights of g0 and g1 are >= 0 and sum to 1,
        // that of d0 lies in [0, 4/27] and that of d1 in [-4/27, 0].
        double lower_bound() const {
            return std::min(g0, g1) - 4.0 / 27.0 * (std::max(0.0, -d0) + std::max(0.0, d1));
        }
        double minimum() const {  // on [0, 1], from the cubic's monomial coefficients
            return cubic_minimum(g0, d0, -3.0 * g0 - 2.0 * d0 + 3.0 * g1 - d1, 2.0 * g0 + d0 - 2.0 * g1 + d1);
        }
    };
    // Contact c's gap over the step as the Hermite cubic through its value and rate at both
    // ends, in x = time / h and signed so that it is > 0 on the contact's old side.
    HermiteGap hermite_gap(int c, double h) const {
        const double sign = active_[c] ? -1.0 : 1.0;
        return {sign * gaps_start_(2 * c), sign * gaps_start_(2 * c + 1) * h, sign * gaps_end_(2 * c),
                sign * gaps_end_(2 * c + 1) * h};
    }
    // The Hermite cubic of contact c's gap over a step of length h dips to its other side.
    bool hermite_dips(int c, double h) const;
    const CubicWeights& cubic_for(ContactState& cs, double h, int substeps);
    // True when no contact can change side over the whole caller's step [0, h] of step_cubic()
    // (z_ at its start, z_end_ and gaps_end_ at its end): each gap's Hermite cubic stays on its
    // side by more than the cubic's error bound h^4 / 384 max|g''''| (g'''' bounded mode by mode
    // by the free vibration the step starts with): the step needs no substeps even where it
    // does not resolve the fastest mode.
    bool step_clear(double h);
    void propagate_cubic(const CubicWeights& w, const std::vector<MotionSample>& a, const std::vector<MotionSample>& b,
                         Eigen::VectorXcd& z1);
    double hermite_root(int c, double h, double s_new) const;
    // True when gap value g lies on the side contact c is not in yet (it has crossed).
    bool across(int c, double g) const { return active_[c] ? g > 0.0 : g < 0.0; }
    bool hidden_crossing(int c, const StepForcing& f, double& s_new);
    void switch_state(double t_event);
    void record(Eigen::Index k, SimulationOutput& out);
    bool is_breakpoint(double t) const { return std::binary_search(breakpoints_.begin(), breakpoints_.end(), t); }
    // Grid steps in blocks (exact_blocks.cpp): from sample k, up to block_intervals_ output
    // intervals propagated together (matrix products) while no contact can change side; the
    // interval where one might, or where the drive needs a finer step, is left to interval().
    // Returns the intervals done and recorded (0: none).
    Eigen::Index run_block(Eigen::Index k, double dt, SimulationOutput& out);
    void record_block(Eigen::Index k, Eigen::Index intervals, int substeps, SimulationOutput& out);
    Eigen::Index cut_block(Eigen::Index k, Eigen::Index intervals, int done, int S, double dt, SimulationOutput& out);
    void watch_contacts(Eigen::Index steps);
    // Free intervals (free_intervals.cpp): an output interval in the steps the drive alone needs
    // (drive_substeps_), not resolving the contact state's fastest mode, when a bound on every
    // gap's excursion over the interval proves that no contact can change side in it. Both the
    // step-by-step path (free_interval) and the blocks (run_free_block) make the same decision
    // per interval.
    bool free_interval(double tk, double tk1, double dt);
    Eigen::Index run_free_block(Eigen::Index k, SimulationOutput& out);
    bool free_applies(double dt);
    void relax_drive_substeps(int S, double worst);
    // The bounds' per-state data (ContactState::gap_abs, G_abs, inv_lambda, stable).
    void prepare_bounds(ContactState& cs) const;
    // Each drive's value in a step's interpolant coefficients (0 without an order-0 signal).
    void drive_reference(const double* coeff, Eigen::VectorXd& x_ref) const;
    // Running excursion bounds from the current start (z_; x_ref_, the drives' values there):
    // after each of `intervals` intervals of S steps (coeff: interpolant coefficients x steps,
    // h: their lengths, z: the states at the step ends), column i of running (kept modes x
    // intervals) bounds |z_j(t) - z_j| and of running_drive (drives x intervals) |x_d(t) - x_ref_d|
    // over intervals 0..i.
    void bound_intervals(const Eigen::MatrixXd& coeff, const Eigen::VectorXd& h, const Eigen::MatrixXcd& z,
                         Eigen::Index intervals, int S, Eigen::MatrixXd& running, Eigen::MatrixXd& running_drive);
    // Free steps of step_cubic() (free_steps.cpp): true when the step from z_ with the drives'
    // cubic cubic_ provably leaves every contact on its side, from the quasi-static gap over the
    // step and a bound of the dynamic rest; from the step's start alone, no gap evaluated.
    bool free_step(double h);
    long free_steps_ = 0;
    void prepare_free_steps(ContactState& cs, double h) const;  // the ContactState::free_* data for steps h
    Eigen::VectorXd free_u_abs_, free_signal_, free_abs_, free_w_, free_dynamic_;
    Eigen::ArrayXd free_need_, free_low_;
    // Per contact, its distance from zero at the current start (z_, gaps_start_) less its
    // excursion bound from dev and dev_drive and a round-off margin: > 0 when it provably stays
    // on its side.
    void contact_slack(const Eigen::VectorXd& dev, const Eigen::VectorXd& dev_drive, Eigen::VectorXd& slack);
    bool contacts_stay(const Eigen::VectorXd& dev, const Eigen::VectorXd& dev_drive);
    // Block parts shared by run_block and run_free_block (exact_blocks.cpp).
    Eigen::Index block_interpolants(Eigen::Index k, int S, Eigen::Index max_intervals, bool resolve, int min_substeps,
                                    bool& halve_after, const SimulationOutput& out);
    const StepWeights& grid_weights(int substeps, double h);
    void propagate_block(const StepWeights& w, Eigen::Index steps);
    void block_gaps(Eigen::Index steps);
    void accept_block(Eigen::Index intervals, int substeps, SimulationOutput& out, Eigen::Index k);
    struct Block {
        Eigen::MatrixXd coeff;       // signal coefficients x steps
        Eigen::MatrixXd ends;        // 3 drives x steps: s, s', s'' at each step end
        Eigen::VectorXd h;           // steps: length
        Eigen::VectorXd ratio;       // steps: the interpolant's error ratio
        Eigen::MatrixXd forcing;     // 2 kept x steps: W coeff as interleaved (re, im)
        Eigen::MatrixXcd z;          // kept x steps: state at each step end
        Eigen::MatrixXd gaps;        // 2 contacts x steps: gap and rate at each step end
        Eigen::MatrixXd reactions;   // reactions x samples
        Eigen::MatrixXd motion;      // 3 drives x samples: s, s', s'' at the samples (record_block)
        std::vector<int> watched;    // contacts that may change side in the block
        Eigen::MatrixXd watched_rows; // their gap and rate rows
        const ContactState* rows_state = nullptr;  // watched_rows are rows_of's rows in this state
        std::vector<int> rows_of;
        Eigen::MatrixXd running, running_drive;  // free blocks: bounds from the block start after each interval
    } block_;
    Eigen::Index block_intervals_ = 8;       // current block length (adapts to how often events come)
    double last_worst_ = 0.0;                // block_interpolants(): the last interval's worst error ratio
    int drive_substeps_ = 1;                 // free intervals: substeps the drive's interpolant needs
    Eigen::Index free_intervals_ = 1;        // current free block length (adapts like block_intervals_)
    double free_refused_ = std::numeric_limits<double>::quiet_NaN();  // interval start the free test refused
    // Tries of free intervals and of resolved blocks back off after a refusal: among chattering
    // contacts nearly every try is refused (a free interval not clear, a block cut by an event),
    // and its steps past the refusal are thrown away. No try for the intervals starting before
    // retry_t; the wait (in intervals) doubles with each refusal in a row, up to kMaxWait.
    struct Backoff {
        static constexpr int kMaxWait = 16;
        double retry_t = -std::numeric_limits<double>::infinity();
        int wait = 0;
        bool waiting(double tk, double dt) const { return tk < retry_t - 0.5 * dt; }
        void refused(double tk, double dt) {
            wait = std::min(kMaxWait, std::max(1, 2 * wait));
            retry_t = tk + wait * dt;
        }
        void accepted() { wait = 0; }
    };
    Backoff free_backoff_, block_backoff_;
    std::vector<int> value_signal_;          // per drive: its order-0 signal, or -1
    Eigen::VectorXd dev_, dev_drive_, x_ref_, slack_, z_abs_;  // the bounds' work space
    Eigen::VectorXd slack_base_;             // contact_slack()'s terms of the start, valid after bound_intervals()
    bool slack_base_valid_ = false;
    Eigen::VectorXcd free_z0_, free_z1_;     // free_interval(): a substep's end, the previous one's
    Eigen::MatrixXd free_coeff_, spreads_, forcing0_, variations_, free_running_, free_running_drive_;
    Eigen::VectorXd free_h_;
    Eigen::MatrixXcd free_z_;

    const PartitionedSystem& sys_;
    const std::vector<Drive>& drives_;
    const std::vector<GapContact>& contacts_;
    const SimulationOptions& options_;
    const double duration_;
    const Eigen::Index n_, m_;
    const int nd_, nc_;
    const ModalSystem modal_;
    const std::vector<Signal>& signals_;
    const Eigen::MatrixXd& ap_shape_;        // contacts x drives: a_prescribed . shape_d
    const Eigen::VectorXd gap0_;             // contacts: each contact's gap0
    const Eigen::MatrixXd ap_abs_;           // contacts x drives: |ap_shape_|
    std::vector<double> breakpoints_;        // drive breakpoints inside (0, duration), sorted

    std::map<std::vector<char>, std::unique_ptr<ContactState>> states_;
    // Restricted states: the start's on the subspace it reaches; the others by (contacts, modes left out).
    std::unique_ptr<ContactState> reached_;
    std::map<std::pair<std::vector<char>, std::vector<char>>, std::unique_ptr<ContactState>> restricted_;
    std::pair<std::vector<char>, std::vector<char>> restricted_key_;  // enter_state()'s lookup key
    std::vector<Eigen::Index> kept_modes_;                            // enter_state()'s kept modes
    Eigen::VectorXcd z_kept_;                                         // enter_state(): z on them
    Eigen::VectorXd y_event_;                                         // switch_state(): [q; v] at the event
    bool leave_out_rest_ = false;            // run() only: the stepping API keeps every mode
    bool reach_tried_ = false;               // the start's reachable subspace was tried
    Eigen::Index modes_left_out_ = 0;        // by the last entry
    ContactState* cs_ = nullptr;
    std::vector<char> active_;
    Eigen::VectorXcd z_;
    Eigen::VectorXd gaps_start_, gaps_end_;  // gap and rate of every contact at the step ends
    std::vector<ContactEvent> events_;

    std::vector<MotionSample> motion_, cached_motion_;
    std::vector<MotionSample> node_motion_;  // forcing(): drive d at node l (l = kNodes: the check point), d * (kNodes + 1) + l
    StepForcing step_;                                    // the current step's interpolant
    Eigen::VectorXd phi_re_, phi_im_;                     // propagate()'s phi functions
    Eigen::MatrixXcd step_modal_;                         // kept x kNodes: G c_i of step_modal_serial_ in step_modal_cs_
    long step_modal_serial_ = -1;
    const ContactState* step_modal_cs_ = nullptr;
    Eigen::VectorXcd z_end_, z_event_, z_probe_;   // z_probe_: gap_at()'s state
    double probe_s_ = 0.0;                         // z_probe_ is z at probe_s_ into the step of forcing serial probe_serial_
    long probe_serial_ = -1;                       // (-1: none)
    Eigen::MatrixXd clear_forcing_;   // step_clear(): the modal forcing's derivatives at the start (2K x 4)
    Eigen::MatrixXd clear_derivatives_;  // step_clear(): each signal's derivatives 0..3 (signals x 4)
    Eigen::VectorXd clear_error_;     // step_clear(): each gap's interpolation error bound
    Eigen::VectorXd gaps_event_;
    struct Crossing {
        double estimate;   // Hermite estimate of the time in the step
        int contact;
        double s_new;      // a time in the step where the gap is known to be across
        bool operator<(const Crossing& o) const { return estimate < o.estimate; }
    };
    std::vector<Crossing> candidates_;                     // a step's crossings
    std::vector<char> located_;
    Eigen::VectorXd u_, x_, reaction_;                    // drive signals, prescribed motion, record()'s reactions
    Eigen::Matrix<double, 4, Eigen::Dynamic> cubic_;      // step_cubic(): monomial coefficients per drive
    double cubic_t0_ = 0.0, cubic_h_ = 1.0;               // step_cubic(): its step, sigma = (t - t0) / h
    std::vector<MotionSample> cubic_start_, cubic_end_;   // step_cubic(): motion at the substep ends
    Eigen::VectorXd cubic_data_;                          // propagate_cubic(): (x0, v0, x1, v1) per drive
    // step_cubic()'s gaps at its end, for the next step's start: the caller's clock starts each
    // step where the last ended, and the gaps are a function of (state, z, motion) alone.
    struct EndGaps {
        const ContactState* cs = nullptr;   // nullptr: nothing kept
        Eigen::VectorXcd z;
        std::vector<MotionSample> motion;
        Eigen::VectorXd gaps;
        void keep(const ContactState* state, const Eigen::VectorXcd& z_end, const std::vector<MotionSample>& m,
                  const Eigen::VectorXd& g) {
            cs = state, z = z_end, motion = m, gaps = g;
        }
        bool match(const ContactState* state, const Eigen::VectorXcd& z_start, const std::vector<MotionSample>& m) const {
            if (state != cs || z_start.size() != z.size() || !(z_start.array() == z.array()).all()) return false;
            for (std::size_t d = 0; d < m.size(); ++d)
                if (m[d].value != motion[d].value || m[d].velocity != motion[d].velocity) return false;
            return true;
        }
    } end_gaps_;
    double cached_t_ = std::numeric_limits<double>::quiet_NaN();
    std::size_t next_break_ = 0;                          // first breakpoint not passed
    double grid_interval_ = 0.0;                          // the interval the grid weights are for
    int substeps_ = 1;                                    // grid substeps per interval
    IntegratorStats stats_;
    long stalled_events_ = 0;
    // step_cubic()'s event substeps: the drives are the step's cubic, which the degree-5
    // interpolant reproduces to round-off, so its check (relative to 1 m, meaningless for
    // the accelerations of short steps) is not applied.
    bool cubic_drives_ = false;
    // step_cubic() -> advance(): z_end_ and gaps_end_ already hold the first step's end.
    bool substep_end_known_ = false;
    static Eigen::VectorXd gap_offsets(const std::vector<GapContact>& contacts) {
        Eigen::VectorXd g(static_cast<Eigen::Index>(contacts.size()));
        for (std::size_t c = 0; c < contacts.size(); ++c) g(static_cast<Eigen::Index>(c)) = contacts[c].gap0;
        return g;
    }
};

}  // namespace coilspring::detail
