// Block propagation of the exact integrator's grid steps (ExactIntegrator::run_block).
//
// Between contact events every grid step of one contact state has the same propagator
// (decay, forcing weights W, constant), so a run of B steps is
//   z_{s+1} = decay .* z_s + constant + W c_s,
// with c_s the step's interpolant coefficients. The block does the same steps as interval()
// with the work regrouped: the forcing W [c_1 .. c_B], the gaps at every step end and the
// reactions at every sample are each one matrix product (dgemm) instead of B matrix-vector
// products; only the O(kept modes) recurrence stays per step. Every contact's end-of-step gap
// and the Hermite check of interval() are then applied to the block's steps in order; at the
// first step where a contact may have changed side (or where the drive's interpolant fails its
// check, or a drive breakpoint lies inside) the block is cut at the start of that output
// interval, and interval() does that interval step by step (event location, state switch). So
// with every interval resolved (free_intervals off) results equal the step-by-step path's to
// round-off (tests/test_ride_fast.py); free intervals (free_intervals.cpp) are tried first.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "coilspring/common/errors.hpp"
#include "dynamics/exact_integrator.hpp"
#include "linalg/blas_products.hpp"
#include "linalg/small_gemv.hpp"

namespace coilspring::detail {
namespace {
constexpr Eigen::Index kMaxBlockIntervals = 64;
}  // namespace

Eigen::Index ExactIntegrator::run_block(Eigen::Index k, double dt, SimulationOutput& out) {
    const Eigen::Index samples = out.t.size();
    if (dt != grid_interval_ || k + 2 > samples) return 0;  // interval() sets up the grid weights first
    if (!free_backoff_.waiting(out.t(k), dt) && free_applies(dt)) {
        // Free intervals first (free_intervals.cpp); where they are refused, resolved steps.
        if (const Eigen::Index done = run_free_block(k, out)) return done;
    }
    if (block_backoff_.waiting(out.t(k), dt)) return 0;
    const int S = std::max(substeps_, resolving(dt));
    const Eigen::Index max_intervals = std::min<Eigen::Index>(block_intervals_, samples - 1 - k);
    bool halve_after = false;
    Eigen::Index intervals = block_interpolants(k, S, max_intervals, true, resolving(dt), halve_after, out);
    if (intervals == 0) return 0;
    Eigen::Index steps = intervals * S;
    propagate_block(grid_weights(S, block_.h(0)), steps);

    // 3. Gaps at every step end in one product, for the contacts that may change side in the
    // block (the others provably stay where they are: watch_contacts); the first step where one
    // may cuts the block at the start of its interval.
    Block& b = block_;
    if (nc_) {
        watch_contacts(steps);
        const Eigen::Index nw = static_cast<Eigen::Index>(b.watched.size());
        block_gaps(steps);
        Eigen::Index cut = steps;
        for (Eigen::Index s = 0; s < steps && cut == steps; ++s) {
            const double h = b.h(s);
            for (Eigen::Index i = 0; i < nw; ++i) {
                const int c = b.watched[i];
                const double* g0 = s ? b.gaps.col(s - 1).data() + 2 * i : gaps_start_.data() + 2 * c;
                const double* g1 = b.gaps.col(s).data() + 2 * i;
                if (across(c, g1[0])) {
                    cut = s;
                    break;
                }
                // interval()'s Hermite check (hidden_crossing) before its exact confirmation.
                const double sign = active_[c] ? -1.0 : 1.0;
                const HermiteGap p{sign * g0[0], sign * g0[1] * h, sign * g1[0], sign * g1[1] * h};
                if (!(p.d0 < 0.0 && p.d1 > 0.0)) continue;
                double best = std::min(p.g0, p.g1);
                for (int q = 1; q < 16; ++q) best = std::min(best, p(q / 16.0));
                if (best < 0.0) {
                    cut = s;
                    break;
                }
            }
        }
        if (cut < steps) {
            intervals = cut / S;
            halve_after = false;
            block_intervals_ = std::max<Eigen::Index>(1, block_intervals_ / 4);
            if (intervals == 0) block_backoff_.refused(out.t(k), dt);
            else block_backoff_.accepted();
            if (const int done = static_cast<int>(cut % S)) return cut_block(k, intervals, done, S, dt, out);
            if (intervals == 0) return 0;
        } else {
            block_intervals_ = std::min(kMaxBlockIntervals, 2 * block_intervals_);
            block_backoff_.accepted();
        }
    } else {
        block_intervals_ = std::min(kMaxBlockIntervals, 2 * block_intervals_);
    }
    accept_block(intervals, S, out, k);
    substeps_ = halve_after ? S / 2 : S;
    relax_drive_substeps(S, last_worst_);
    return intervals;
}

// A block cut inside interval `intervals` (counted from sample k), after `done` of its S steps:
// the whole intervals before it are accepted, then its steps before the cut, and interval()'s
// step-by-step path finishes it from there (the same steps as interval() alone would take: the
// cut step is the first where a contact may change side). Returns the intervals done.
Eigen::Index ExactIntegrator::cut_block(Eigen::Index k, Eigen::Index intervals, int done, int S, double dt,
                                        SimulationOutput& out) {
    Block& b = block_;
    if (intervals) accept_block(intervals, S, out, k);
    const Eigen::Index first = intervals * S, last = first + done - 1;  // the steps kept of the cut interval
    if ((stats_.steps += done) > options_.max_steps)
        throw SolverError("exact integrator: too much work: more than max_steps = " + std::to_string(options_.max_steps) +
                          " steps, at t = " + std::to_string(out.t(k + intervals)) + " s");
    stats_.last_step = b.h(last);
    z_ = b.z.col(last);
    for (int d = 0; d < nd_; ++d) motion_[d] = {b.ends(3 * d, last), b.ends(3 * d + 1, last), b.ends(3 * d + 2, last)};
    gap_values(z_, motion_, gaps_start_);
    substeps_ = S;
    free_refused_ = std::numeric_limits<double>::quiet_NaN();  // a refusal of this interval is spent
    finish_interval(out.t(k + intervals), out.t(k + intervals + 1), dt, done, b.ratio.segment(first, done).maxCoeff());
    record(k + intervals + 1, out);
    return intervals + 1;
}

// 1. The steps' interpolants, interval by interval, as interval() (or free_interval(), when not
// `resolve`) makes them, from sample k: at most max_intervals intervals of S steps, ending before
// an interval with a drive breakpoint inside or a step whose interpolant fails its check (or,
// when `resolve`, that does not resolve the fastest mode), and after an interval whose
// interpolants were all far within tolerance (halve_after: the next steps may be twice as long,
// down to min_substeps per interval).
Eigen::Index ExactIntegrator::block_interpolants(Eigen::Index k, int S, Eigen::Index max_intervals, bool resolve,
                                                 int min_substeps, bool& halve_after, const SimulationOutput& out) {
    const Eigen::Index ns = static_cast<Eigen::Index>(signals_.size());
    Block& b = block_;
    const Eigen::Index max_steps = max_intervals * S;
    reserve_columns(b.coeff, kNodes * ns, max_steps), reserve_columns(b.ends, 3 * nd_, max_steps);
    reserve_columns(b.h, max_steps), reserve_columns(b.ratio, max_steps);
    Eigen::Index intervals = 0;
    halve_after = false;
    for (; intervals < max_intervals && !halve_after; ++intervals) {
        const double tk = out.t(k + intervals), tk1 = out.t(k + intervals + 1);
        bool ok = true;
        double worst = 0.0;
        for (int i = 0; i < S && ok; ++i) {
            double t0, t1;
            substep_ends(tk, tk1, i, S, t0, t1);
            while (next_break_ < breakpoints_.size() && breakpoints_[next_break_] <= t0) ++next_break_;
            if (next_break_ < breakpoints_.size() && breakpoints_[next_break_] < t1) {
                ok = false;  // a signal's derivative jumps inside: interval() splits the step there
                break;
            }
            const StepForcing& f = forcing(t0, t1);
            if (f.error_ratio > 1.0 || (resolve && nc_ && f.h * cs_->omega_max > kResolvedPhase)) {
                ok = false;  // interval() halves the step
                break;
            }
            worst = std::max(worst, f.error_ratio);
            const Eigen::Index s = intervals * S + i;
            b.coeff.col(s) = f.coeff;
            b.h(s) = f.h;
            b.ratio(s) = f.error_ratio;
            for (int d = 0; d < nd_; ++d) {
                b.ends(3 * d, s) = cached_motion_[d].value;
                b.ends(3 * d + 1, s) = cached_motion_[d].velocity;
                b.ends(3 * d + 2, s) = cached_motion_[d].acceleration;
            }
        }
        if (!ok) break;
        halve_after = S / 2 >= min_substeps && worst < 1.0 / 128.0;
        last_worst_ = worst;
    }
    return intervals;
}

const StepWeights& ExactIntegrator::grid_weights(int substeps, double h) {
    auto it = cs_->grid_steps.find(substeps);
    if (it == cs_->grid_steps.end()) it = cs_->grid_steps.emplace(substeps, weights(*cs_, h)).first;
    return it->second;
}

// 2. Forcing of all steps in one product, then the per-step recurrence: block_.z.
void ExactIntegrator::propagate_block(const StepWeights& w, Eigen::Index steps) {
    Block& b = block_;
    const Eigen::Index K = cs_->lambda.size(), P = b.coeff.rows();
    reserve_columns(b.forcing, 2 * K, steps);
    if (P) small::gemm(b.forcing.leftCols(steps), as_real_rows(w.forcing), b.coeff.leftCols(steps));
    else b.forcing.setZero();
    reserve_columns(b.z, K, steps);
    // On interleaved (re, im) reals: std::complex's product checks for NaNs and does not vectorise.
    const double* decay = reinterpret_cast<const double*>(w.decay.data());
    const double* constant = reinterpret_cast<const double*>(w.constant.data());
    for (Eigen::Index s = 0; s < steps; ++s) {
        const double* prev = reinterpret_cast<const double*>(s ? b.z.col(s - 1).data() : z_.data());
        double* next = reinterpret_cast<double*>(b.z.col(s).data());
        const double* fs = b.forcing.col(s).data();
        for (Eigen::Index j = 0; j < K; ++j) {
            const double dr = decay[2 * j], di = decay[2 * j + 1], pr = prev[2 * j], pi = prev[2 * j + 1];
            next[2 * j] = dr * pr - di * pi + constant[2 * j] + fs[2 * j];
            next[2 * j + 1] = dr * pi + di * pr + constant[2 * j + 1] + fs[2 * j + 1];
        }
    }
}

// The watched contacts' gaps and rates at every step end: block_.gaps (2 watched x steps).
void ExactIntegrator::block_gaps(Eigen::Index steps) {
    Block& b = block_;
    const Eigen::Index nw = static_cast<Eigen::Index>(b.watched.size());
    reserve_columns(b.gaps, 2 * nw, steps);
    if (nw) small::gemm(b.gaps.leftCols(steps), b.watched_rows, as_real_rows(b.z.leftCols(steps)));
    for (Eigen::Index s = 0; s < steps; ++s) {
        double* g = b.gaps.col(s).data();
        for (Eigen::Index i = 0; i < nw; ++i) {
            const int c = b.watched[i];
            g[2 * i] += contacts_[c].gap0;
            for (int d = 0; d < nd_; ++d)
                if (const double a = ap_shape_(c, d); a != 0.0)
                    g[2 * i] += a * b.ends(3 * d, s), g[2 * i + 1] += a * b.ends(3 * d + 1, s);
        }
    }
}

// 4. Accept the block's first `intervals` intervals: the state, the step statistics, every
// contact's gap at the new start (as the step-by-step path has it), the samples.
void ExactIntegrator::accept_block(Eigen::Index intervals, int substeps, SimulationOutput& out, Eigen::Index k) {
    Block& b = block_;
    const Eigen::Index steps = intervals * substeps;
    if ((stats_.steps += steps) > options_.max_steps)
        throw SolverError("exact integrator: too much work: more than max_steps = " + std::to_string(options_.max_steps) +
                          " steps, at t = " + std::to_string(out.t(k + intervals)) + " s");
    stats_.last_step = b.h(steps - 1);
    z_ = b.z.col(steps - 1);
    if (nc_) {
        for (int d = 0; d < nd_; ++d)
            motion_[d] = {b.ends(3 * d, steps - 1), b.ends(3 * d + 1, steps - 1), b.ends(3 * d + 2, steps - 1)};
        gap_values(z_, motion_, gaps_start_);
    }
    record_block(k, intervals, substeps, out);
}

// The contacts that may change side within the block's steps (the others are not watched):
// those whose gap at the block start is not provably farther from zero than its excursion
// bound over the block (bound_step, contact_slack: free_intervals.cpp, relative to the block
// start). In an unstable state (some Re lambda > 0) every contact is watched.
void ExactIntegrator::watch_contacts(Eigen::Index steps) {
    Block& b = block_;
    const Eigen::Index K = cs_->lambda.size();
    prepare_bounds(*cs_);
    b.watched.clear();
    if (!cs_->stable) {
        for (int c = 0; c < nc_; ++c) b.watched.push_back(c);
    } else {
        bound_intervals(b.coeff, b.h, b.z, 1, static_cast<int>(steps), b.running, b.running_drive);
        dev_ = b.running.col(0), dev_drive_ = b.running_drive.col(0);
        contact_slack(dev_, dev_drive_, slack_);
        for (int c = 0; c < nc_; ++c)
            if (!(slack_(c) > 0.0)) b.watched.push_back(c);
    }
    // The rows are copied only when the state or the watched set changed: consecutive blocks
    // usually watch the same contacts, and the copy is strided.
    if (b.rows_state == cs_ && b.rows_of == b.watched) return;
    const Eigen::Index nw = static_cast<Eigen::Index>(b.watched.size());
    b.watched_rows.resize(2 * nw, 2 * K);
    for (Eigen::Index i = 0; i < nw; ++i)
        b.watched_rows.middleRows(2 * i, 2) = cs_->gaps.middleRows(2 * b.watched[i], 2);
    b.rows_state = cs_, b.rows_of = b.watched;
}

// Samples k + 1 .. k + intervals from the block's states at the interval ends.
void ExactIntegrator::record_block(Eigen::Index k, Eigen::Index intervals, int substeps, SimulationOutput& out) {
    Block& b = block_;
    const Eigen::Index K = cs_->lambda.size();
    reserve_columns(b.reactions, m_, intervals);
    // The states at the interval ends: every substeps-th column of block_.z, as reals.
    const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> samples(
        reinterpret_cast<const double*>(b.z.data()) + 2 * K * (substeps - 1), 2 * K, intervals,
        Eigen::OuterStride<>(2 * K * substeps));
    blas::multiply_at_b(b.reactions.leftCols(intervals), cs_->Rz_reals, samples);
    // The drives' motion at the samples (3 drives x intervals), then the prescribed motion and
    // the reactions' motion terms for all samples in two products.
    Eigen::MatrixXd& U = b.motion;
    reserve_columns(U, 3 * nd_, intervals);
    for (Eigen::Index i = 0; i < intervals; ++i) {
        const Eigen::Index sample = k + i + 1, s = (i + 1) * substeps - 1;
        const double t = out.t(sample);
        if (is_breakpoint(t)) {  // the block's end motion is the left limit there; record() takes it at t
            motion_at(t, motion_);
            for (int d = 0; d < nd_; ++d)
                U(3 * d, i) = motion_[d].value, U(3 * d + 1, i) = motion_[d].velocity, U(3 * d + 2, i) = motion_[d].acceleration;
        } else {
            U.col(i) = b.ends.col(s);
        }
        out.frequency(sample) = nd_ ? drives_[0].motion->frequency(t) : 0.0;
        if (options_.store_states) {
            const Eigen::VectorXcd z = b.z.col(s);
            out.states.row(sample) = (cs_->Vq * z).real().transpose();
            out.velocities.row(sample) = (cs_->Vv * z).real().transpose();
        }
    }
    auto reactions = b.reactions.leftCols(intervals);
    reactions.colwise() += cs_->R0;
    reactions.noalias() += cs_->Ru * U.leftCols(intervals);
    out.reactions.middleRows(k + 1, intervals) = reactions.transpose();
    if (!out.prescribed.cols()) return;  // not stored
    auto prescribed = out.prescribed.middleRows(k + 1, intervals);
    prescribed.setZero();
    for (int d = 0; d < nd_; ++d) prescribed.noalias() += U.row(3 * d).head(intervals).transpose() * drives_[d].shape.transpose();
}

}  // namespace coilspring::detail
