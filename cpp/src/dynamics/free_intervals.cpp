// Free intervals of the exact integrator: output intervals taken in the steps the drive alone
// needs, without resolving the contact state's fastest mode.
//
// With contacts, interval() takes steps that resolve the fastest mode (h |lambda|max <= pi/2), so
// that the end-sign and Hermite checks cannot miss a contact that begins and ends inside a step.
// Far from any contact that costs steps for nothing: a chain's closed-contact modes are ten times
// faster than its open ones. An interval is free when a bound on every gap's excursion over it
// proves that no contact can change side anywhere in it (not only at the step ends); then no
// check inside is needed and the drive's steps suffice. The bound, per mode j over a step
// (Re lambda_j <= 0, forcing f_j from the step's interpolant):
//   |z_j(t) - z_j(t_s)| <= min(2, |lambda_j| h) |z_j(t_s) + f_j(t_s) / lambda_j| + h max|f_j - f_j(t_s)|,
// and a contact's gap moves by at most sum_j |a_cj| dev_j plus |a_prescribed . shape_d| times the
// drive's own excursion (from its order-0 interpolant, plus the interpolant's tolerance). The
// step-by-step path (free_interval) bounds each interval from its start, the blocks
// (run_free_block) bound from the block's start, so their steps may differ where a block is
// refused; each is exact up to the drive's interpolant.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "coilspring/common/errors.hpp"
#include "dynamics/exact_integrator.hpp"
#include "dynamics/excursion_bound.hpp"
#include "linalg/small_gemv.hpp"

namespace coilspring::detail {
namespace {
// The longest free block (doubled from 1 while blocks are accepted). Longer ones are refused
// more often, the bound growing with the block, and a refused block's steps are thrown away:
// 256 made bench_chain's contact sweep 5-10 % slower and did not help the ride.
constexpr Eigen::Index kMaxFreeIntervals = 64;
}  // namespace

void ExactIntegrator::prepare_bounds(ContactState& cs) const {
    if (cs.gap_abs.rows() == nc_ && cs.G_abs.rows() == cs.G.rows()) return;
    const Eigen::Index K = cs.lambda.size();
    cs.gap_abs.resize(nc_, K);
    for (int c = 0; c < nc_; ++c)
        for (Eigen::Index j = 0; j < K; ++j) cs.gap_abs(c, j) = std::hypot(cs.gaps(2 * c, 2 * j), cs.gaps(2 * c, 2 * j + 1));
    cs.G_abs = cs.G.cwiseAbs();
    cs.inv_lambda.resize(K);
    for (Eigen::Index j = 0; j < K; ++j) cs.inv_lambda(j) = std::abs(cs.lambda(j)) > 0.0 ? 1.0 / cs.lambda(j) : 0.0;
    cs.lambda4 = cs.lambda.cwiseAbs2().cwiseAbs2();
    cs.lambda_abs = cs.lambda.cwiseAbs();
    cs.static_modes.clear();
    for (Eigen::Index j = 0; j < K; ++j)
        if (!(cs.lambda_abs(j) > 0.0)) cs.static_modes.push_back(j);
    cs.stable = (cs.lambda.real().array() <= 0.0).all();
}

bool ExactIntegrator::free_applies(double dt) {
    if (!nc_ || cubic_drives_ || !options_.free_intervals) return false;
    prepare_bounds(*cs_);
    return cs_->stable && drive_substeps_ < resolving(dt);
}

void ExactIntegrator::drive_reference(const double* coeff, Eigen::VectorXd& x_ref) const {
    x_ref.setZero(nd_);
    for (int d = 0; d < nd_; ++d)
        if (value_signal_[d] >= 0) x_ref(d) = coeff[value_signal_[d]];
}

void ExactIntegrator::bound_intervals(const Eigen::MatrixXd& coeff, const Eigen::VectorXd& h, const Eigen::MatrixXcd& z,
                                      Eigen::Index intervals, int S, Eigen::MatrixXd& running,
                                      Eigen::MatrixXd& running_drive) {
    const ContactState& cs = *cs_;
    const Eigen::Index K = cs.lambda.size(), ns = static_cast<Eigen::Index>(signals_.size()), steps = intervals * S;
    drive_reference(coeff.col(0).data(), x_ref_);
    slack_base_valid_ = false;  // a new start (z_, x_ref_)
    // Per step: the spread of each signal's interpolant (sum of |c_i|, i >= 1: it bounds
    // |u(t) - u(t_s)| over the step), the modal forcing at the step start G c_0 (one product on
    // G as interleaved reals) and the bound of its variation |G| spread.
    reserve_columns(spreads_, ns, steps);
    for (Eigen::Index s = 0; s < steps; ++s)
        for (Eigen::Index sig = 0; sig < ns; ++sig) {
            double a = 0.0;
            for (int i = 1; i < kNodes; ++i) a += std::abs(coeff(i * ns + sig, s));
            spreads_(sig, s) = a;
        }
    reserve_columns(forcing0_, 2 * K, steps), reserve_columns(variations_, K, steps);
    if (ns) {
        small::gemm(forcing0_.leftCols(steps), as_real_rows(cs.G), coeff.topLeftCorner(ns, steps));
        small::gemm(variations_.leftCols(steps), cs.G_abs, spreads_.leftCols(steps));
    } else {
        forcing0_.setZero(), variations_.setZero();
    }
    reserve_columns(running, K, intervals), reserve_columns(running_drive, nd_, intervals);
    dev_.setZero(K), dev_drive_.setZero(nd_);
    const double* g0 = reinterpret_cast<const double*>(cs.g0.data());
    const double* il = reinterpret_cast<const double*>(cs.inv_lambda.data());
    const double* ref = reinterpret_cast<const double*>(z_.data());
    const double* speed = cs.lambda_abs.data();
    for (Eigen::Index s = 0; s < steps; ++s) {
        const double* z0 = reinterpret_cast<const double*>(s ? z.col(s - 1).data() : z_.data());
        const double* f = forcing0_.col(s).data();
        const double* v = variations_.col(s).data();
        const double hs = h(s);
        double* dev = dev_.data();
        // |e^{lambda r} - 1| |z0 + f0 / lambda| + h max|f - f0| per mode (excursion_bound.hpp); a
        // mode with lambda = 0 gets h max|f - f0| there and its h |f0| below (z' = f:
        // |z(t) - z0| <= h (|f0| + max|f - f0|)).
        excursion_bound(K, z0, f, g0, il, speed, v, hs, ref, dev);
        for (const Eigen::Index j : cs.static_modes) {
            const double fr = f[2 * j] + g0[2 * j], fi = f[2 * j + 1] + g0[2 * j + 1];
            const double dr = z0[2 * j] - ref[2 * j], di = z0[2 * j + 1] - ref[2 * j + 1];
            dev[j] = std::max(dev[j], std::sqrt(dr * dr + di * di) + hs * (std::sqrt(fr * fr + fi * fi) + v[j]));
        }
        for (int d = 0; d < nd_; ++d)
            if (const int sig = value_signal_[d]; sig >= 0)
                dev_drive_(d) = std::max(dev_drive_(d), std::abs(coeff(sig, s) - x_ref_(d)) + spreads_(sig, s) +
                                                            signals_[sig].tolerance);
        if ((s + 1) % S == 0) running.col(s / S) = dev_, running_drive.col(s / S) = dev_drive_;
    }
}

void ExactIntegrator::contact_slack(const Eigen::VectorXd& dev, const Eigen::VectorXd& dev_drive, Eigen::VectorXd& slack) {
    const ContactState& cs = *cs_;
    if (!slack_base_valid_) {
        // Each contact's distance from zero at the start less the round-off margin: the same for
        // every bound from this start (the bisection of run_free_block asks several).
        z_abs_ = z_.cwiseAbs2().cwiseSqrt();  // sqrt(re^2 + im^2): no library hypot per mode
        slack_base_.resize(nc_);
        small::gemv(cs.gap_abs, z_abs_.data(), slack_base_.data());
        for (int c = 0; c < nc_; ++c) {
            double side = active_[c] ? -gaps_start_(2 * c) : gaps_start_(2 * c);
            double scale = slack_base_(c) + std::abs(contacts_[c].gap0);
            for (int d = 0; d < nd_; ++d) {
                const double a = ap_abs_(c, d);
                if (a == 0.0) continue;
                // No order-0 interpolant of this drive to bound its motion by: the contact is not
                // provably clear.
                if (value_signal_[d] < 0) side = -std::numeric_limits<double>::infinity();
                scale += a * std::abs(x_ref_(d));
            }
            // The margin covers the round-off of the gap's sum of terms of that size.
            slack_base_(c) = side - 1e-9 * scale;
        }
        slack_base_valid_ = true;
    }
    // slack = base - |a_c . Vq| dev - |ap| dev_drive, the drives' part column by column over
    // the contacts (a drive without excursion adds nothing).
    slack.resize(nc_);
    small::gemv(cs.gap_abs, dev.data(), slack.data());
    double* out = slack.data();
    for (int c = 0; c < nc_; ++c) out[c] = -out[c];
    for (int d = 0; d < nd_; ++d) {
        const double e = dev_drive(d);
        if (e == 0.0) continue;
        const double* a = ap_abs_.col(d).data();
        for (int c = 0; c < nc_; ++c) out[c] -= a[c] * e;
    }
    for (int c = 0; c < nc_; ++c) out[c] += slack_base_(c);
}

bool ExactIntegrator::contacts_stay(const Eigen::VectorXd& dev, const Eigen::VectorXd& dev_drive) {
    contact_slack(dev, dev_drive, slack_);
    return (slack_.array() > 0.0).all();
}

// After resolved steps (S per interval, worst interpolation error ratio `worst`): the error
// grows as h^6, so half the free intervals' substeps would pass where worst (S / (d / 2))^6 < 1/2.
// Without this, free intervals refused once by the drive's error would never be tried again.
void ExactIntegrator::relax_drive_substeps(int S, double worst) {
    if (!nc_ || drive_substeps_ <= 1) return;
    const double ratio = static_cast<double>(S) / (drive_substeps_ / 2);
    if (worst * std::pow(ratio, kDegree + 1) < 0.5) drive_substeps_ /= 2;
}

bool ExactIntegrator::free_interval(double tk, double tk1, double dt) {
    if (tk == free_refused_) {  // the block path found this interval not clear already
        free_refused_ = std::numeric_limits<double>::quiet_NaN();
        return false;
    }
    if (free_backoff_.waiting(tk, dt) || !free_applies(dt)) return false;
    const int S = drive_substeps_;
    while (next_break_ < breakpoints_.size() && breakpoints_[next_break_] <= tk) ++next_break_;
    if (next_break_ < breakpoints_.size() && breakpoints_[next_break_] < tk1) return false;
    const Eigen::Index K = cs_->lambda.size(), P = kNodes * static_cast<Eigen::Index>(signals_.size());
    free_coeff_.resize(P, S), free_h_.resize(S), free_z_.resize(K, S);
    double worst = 0.0;
    for (int i = 0; i < S; ++i) {
        double t0, t1;
        substep_ends(tk, tk1, i, S, t0, t1);
        const StepForcing& f = forcing(t0, t1);
        if (f.error_ratio > 1.0) {  // the drive needs shorter steps: the next try takes them
            drive_substeps_ = 2 * S;
            return false;
        }
        worst = std::max(worst, f.error_ratio);
        free_coeff_.col(i) = f.coeff, free_h_(i) = f.h;
        apply(grid_weights(S, f.h), i ? free_z1_ : z_, f.coeff, free_z0_);  // free_z1_: substep i - 1's end
        free_z_.col(i) = free_z0_;
        free_z1_.swap(free_z0_);
    }
    bound_intervals(free_coeff_, free_h_, free_z_, 1, S, free_running_, free_running_drive_);
    if (!contacts_stay(free_running_.col(0), free_running_drive_.col(0))) {
        free_backoff_.refused(tk, dt);
        return false;
    }
    free_backoff_.accepted();
    if ((stats_.steps += S) > options_.max_steps)
        throw SolverError("exact integrator: too much work: more than max_steps = " + std::to_string(options_.max_steps) +
                          " steps, at t = " + std::to_string(tk) + " s");
    stats_.last_step = (tk1 - tk) / S;
    z_ = free_z_.col(S - 1);
    motion_at(tk1, motion_);
    gap_values(z_, motion_, gaps_start_);
    if (S > 1 && worst < 1.0 / 128.0) drive_substeps_ = S / 2;  // halving divides the error by 2^6
    return true;
}

// A block of free intervals: propagated as run_block's blocks are, then bounded from the block
// start over all its steps (as watch_contacts does). When some contact is not provably clear
// over the whole block, the longest clear run of whole intervals from its start is kept (the
// bound grows with the intervals: bisection on the per-interval running bounds); 0 when none is.
Eigen::Index ExactIntegrator::run_free_block(Eigen::Index k, SimulationOutput& out) {
    const int S = drive_substeps_;
    const Eigen::Index samples = out.t.size();
    const Eigen::Index max_intervals = std::min<Eigen::Index>(free_intervals_, samples - 1 - k);
    bool halve_after = false;
    Eigen::Index intervals = block_interpolants(k, S, max_intervals, false, 1, halve_after, out);
    if (intervals == 0) return 0;
    Block& b = block_;
    propagate_block(grid_weights(S, b.h(0)), intervals * S);
    bound_intervals(b.coeff, b.h, b.z, intervals, S, b.running, b.running_drive);
    dev_ = b.running.col(intervals - 1), dev_drive_ = b.running_drive.col(intervals - 1);
    Eigen::Index accepted = intervals;
    if (!contacts_stay(dev_, dev_drive_)) {
        Eigen::Index lo = 0, hi = intervals - 1;  // intervals [0, lo) clear; [0, hi] not
        while (hi - lo > 0) {
            const Eigen::Index mid = (lo + hi) / 2;  // is [0, mid] clear?
            if (contacts_stay(b.running.col(mid), b.running_drive.col(mid))) lo = mid + 1;
            else hi = mid;
        }
        accepted = lo;
        halve_after = false;
        free_intervals_ = std::max<Eigen::Index>(1, free_intervals_ / 4);
        if (accepted == 0) {
            free_refused_ = out.t(k);  // free_interval() would test interval k the same way
            free_backoff_.refused(out.t(k), out.t(k + 1) - out.t(k));
            return 0;
        }
    } else {
        free_intervals_ = std::min<Eigen::Index>(kMaxFreeIntervals, 2 * free_intervals_);
    }
    free_backoff_.accepted();
    accept_block(accepted, S, out, k);
    if (halve_after) drive_substeps_ = S / 2;
    return accepted;
}

}  // namespace coilspring::detail
