// Exact integration of a PartitionedSystem between contact events (Method::exact).
//
// With the set of closed contacts fixed, y = [q; v] obeys y' = A y + b(t) with
//   A = [[0, I], [-M^-1 K_A, -M^-1 C]],  K_A = K + sum_closed k a a^T,
// and b linear in the drive signals (s_d, s_d', s_d'') and a constant (closed gaps' gap0).
// In the eigenbasis A = V Lambda V^-1 of each contact state (modal_states.cpp) each mode obeys z_j' = lambda_j z_j + G_j . u(t), which is
// solved exactly over a step once u is replaced by its degree-5 interpolant on Chebyshev-Lobatto
// nodes (phi functions, phi_functions.hpp). The only approximation is that interpolant; its error,
// checked at one extra point per step, is held below 0.1 x rtol x each signal's scale. Steps are
// the output interval divided by a power of two, so every sample is a step end. Conjugate mode
// pairs are propagated once: y = Re sum_j w_j V_j z_j with w = 2 for a pair, 1 for a real mode.
// A contact whose gap changes sign over a step (or whose Hermite cubic dips through zero inside
// it) is located by safeguarded Newton iteration on the exact solution; the state then changes
// basis to the new contact set's (cached) modes and the step is finished from the event.
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"
#include "dynamics/dynamics_internal.hpp"
#include "dynamics/exact_integrator.hpp"
#include "dynamics/modal_states.hpp"
#include "dynamics/phi_functions.hpp"
#include "linalg/small_gemv.hpp"

namespace coilspring::detail {
namespace {

using cplx = std::complex<double>;

// Chebyshev-Lobatto nodes on [0, 1], node values -> monomial coefficients in sigma = r / h, and
// the check point where the node polynomial prod (sigma - node) is largest.
struct Interpolation {
    std::array<double, kNodes> node{};
    Eigen::Matrix<double, kNodes, kNodes> to_monomial;
    std::array<double, kNodes> check_power{};
    double check = 0.0;

    Interpolation() {
        Eigen::Matrix<double, kNodes, kNodes> vandermonde;
        for (int l = 0; l < kNodes; ++l) {
            node[l] = 0.5 * (1.0 - std::cos(M_PI * l / kDegree));
            for (int i = 0; i < kNodes; ++i) vandermonde(l, i) = std::pow(node[l], i);
        }
        to_monomial = vandermonde.inverse();
        double best = 0.0;
        for (int k = 1; k < 4000; ++k) {
            const double s = k / 4000.0;
            double w = 1.0;
            for (double x : node) w *= s - x;
            if (std::abs(w) > best) best = std::abs(w), check = s;
        }
        for (int i = 0; i < kNodes; ++i) check_power[i] = std::pow(check, i);
    }
};
const Interpolation& interpolation() {
    static const Interpolation I;
    return I;
}

// forcing() reads a signal of order o (s, s', s'') as the o-th double of a MotionSample.
static_assert(sizeof(MotionSample) == 3 * sizeof(double) && offsetof(MotionSample, velocity) == sizeof(double) &&
                  offsetof(MotionSample, acceleration) == 2 * sizeof(double),
              "MotionSample must be (value, velocity, acceleration) in a row");

}  // namespace

ContactState& ExactIntegrator::state_for(const std::vector<char>& active) {
    auto it = states_.find(active);
    if (it != states_.end()) return *it->second;
    auto cs = std::make_unique<ContactState>(modal_.build(active));
    ++stats_.linear_setups;
    return *states_.emplace(active, std::move(cs)).first->second;
}

void ExactIntegrator::to_modes(const ContactState& cs, const Eigen::VectorXd& y, Eigen::VectorXcd& z) {
    z.resize(cs.Vinv.rows());  // z = Vinv y as one real product on interleaved (re, im) rows
    small::gemv(as_real_rows(cs.Vinv), y.data(), reinterpret_cast<double*>(z.data()));
}

void ExactIntegrator::enter_state(const Eigen::VectorXd& y) {
    if (leave_out_rest_ && !reach_tried_) {
        // A run's start: the modes of the subspace that the forcing and this start reach.
        reach_tried_ = true;
        auto cs = std::make_unique<ContactState>(modal_.build(active_, &y));
        ++stats_.linear_setups;
        if (cs->states < 2 * n_) {
            modes_left_out_ = 0;
            cs_ = cs.get();
            to_modes(*cs_, y, z_);
            reached_ = std::move(cs);
            return;
        }
        states_.emplace(active_, std::move(cs));
    }
    ContactState& full = state_for(active_);
    cs_ = &full;
    to_modes(full, y, z_);
    modes_left_out_ = 0;
    if (!leave_out_rest_) return;
    // A mode is left out when no signal reaches it (relative forcing below 1e-4 rtol: even at
    // a resonance with Q = 1 / (2 zeta) = 1000 its response would stay below rtol / 10) and its
    // amplitude is below the same share of the largest one: round-off of a state at rest.
    const double tolerance = 1e-4 * options_.rtol;
    if (full.unforced_tolerance != tolerance)
        full.unforced = unforced_modes(full, tolerance), full.unforced_tolerance = tolerance;
    const std::vector<char>& unforced = full.unforced;
    const double rest = tolerance * (z_.size() ? std::sqrt(z_.cwiseAbs2().maxCoeff()) : 0.0);
    // The key (contacts, modes left out) and the kept modes in members: no allocation per event.
    restricted_key_.first = active_;
    std::vector<char>& out = restricted_key_.second;
    std::vector<Eigen::Index>& keep = kept_modes_;
    out.assign(z_.size(), 0);
    keep.clear();
    for (Eigen::Index j = 0; j < z_.size(); ++j) {
        out[j] = unforced[j] && std::norm(z_(j)) <= rest * rest;
        if (!out[j]) keep.push_back(j);
    }
    if (keep.empty() || keep.size() == static_cast<std::size_t>(z_.size())) return;
    auto it = restricted_.find(restricted_key_);
    if (it == restricted_.end())
        it = restricted_.emplace(restricted_key_, std::make_unique<ContactState>(restricted(full, keep))).first;
    cs_ = it->second.get();
    Eigen::VectorXcd& z = z_kept_;
    z.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) z(static_cast<Eigen::Index>(k)) = z_(keep[k]);
    z_.swap(z);
    modes_left_out_ = static_cast<Eigen::Index>(out.size() - keep.size());
}

void ExactIntegrator::motion_at(double t, std::vector<MotionSample>& out) {
    if (t == cached_t_) {
        out = cached_motion_;
        return;
    }
    for (int d = 0; d < nd_; ++d) out[d] = drives_[d].motion->at(t);
    stats_.rhs_evaluations++;
}

const StepForcing& ExactIntegrator::forcing(double t0, double t1) {
    if (cubic_drives_) return cubic_forcing(t0, t1);
    const double h = t1 - t0;
    const Interpolation& I = interpolation();
    const Eigen::Index ns = static_cast<Eigen::Index>(signals_.size());
    StepForcing& f = step_;
    f.t0 = t0, f.h = h, f.error_ratio = 0.0, ++f.serial;
    f.coeff.resize(kNodes * ns);
    // The nodes, then the check point; at a drive breakpoint the step ends with the signal's
    // left limit (the next step starts with its right limit: the cache is then keyed to a
    // different time). The start is usually the previous step's end, cached.
    double times[kNodes + 1];
    for (int l = 0; l < kNodes; ++l)
        times[l] = l == kDegree ? (is_breakpoint(t1) ? std::nextafter(t1, t0) : t1) : t0 + I.node[l] * h;
    times[kNodes] = t0 + I.check * h;
    const int first = times[0] == cached_t_ ? 1 : 0;
    node_motion_.resize(static_cast<std::size_t>(nd_) * (kNodes + 1));
    for (int d = 0; d < nd_; ++d) {
        MotionSample* m = node_motion_.data() + d * (kNodes + 1);
        if (first) m[0] = cached_motion_[d];
        drives_[d].motion->at_times(times + first, kNodes + 1 - first, m + first);
    }
    stats_.rhs_evaluations += kNodes + 1 - first;
    for (int d = 0; d < nd_; ++d) motion_[d] = cached_motion_[d] = node_motion_[d * (kNodes + 1) + kDegree];
    cached_t_ = times[kDegree];
    // Per signal: its node values (a MotionSample's value, velocity, acceleration in a row), the
    // monomial coefficients c_i = sum_l T_il u_l straight into f.coeff (i * ns + s), and the
    // interpolant's error at the check point.
    double* coeff = f.coeff.data();
    for (Eigen::Index s = 0; s < ns; ++s) {
        const Signal& signal = signals_[s];
        const double* m = reinterpret_cast<const double*>(node_motion_.data() + signal.drive * (kNodes + 1)) + signal.order;
        constexpr int stride = sizeof(MotionSample) / sizeof(double);
        double u[kNodes];
        for (int l = 0; l < kNodes; ++l) u[l] = m[l * stride];
        double p = 0.0;
        for (int i = 0; i < kNodes; ++i) {
            double c = 0.0;
            for (int l = 0; l < kNodes; ++l) c += I.to_monomial(i, l) * u[l];
            coeff[i * ns + s] = c;
            p += c * I.check_power[i];
        }
        const double exact = m[kNodes * stride];
        f.error_ratio = std::max(f.error_ratio, std::abs(p - exact) / std::max(signal.tolerance, 1e-300));
    }
    return f;
}

// step_cubic()'s drives are the cubics p_d(sigma) = sum_j cubic_(j, d) sigma^j, sigma = (t - T) / H
// over its step [T, T + H]: over [t0, t1] (h = t1 - t0, r = (t - t0) / h) signal (d, o) =
// H^-o p_d^(o)(sigma_0 + rho r), rho = h / H, has the monomial coefficients
// c_i = H^-o rho^i p_d^(o + i)(sigma_0) / i!: exact, no nodes sampled, nothing to check.
const StepForcing& ExactIntegrator::cubic_forcing(double t0, double t1) {
    const double h = t1 - t0, H = cubic_h_, sigma0 = (t0 - cubic_t0_) / H, rho = h / H;
    const Eigen::Index ns = static_cast<Eigen::Index>(signals_.size());
    StepForcing& f = step_;
    f.t0 = t0, f.h = h, f.error_ratio = 0.0, ++f.serial;
    f.coeff.setZero(kNodes * ns);
    for (Eigen::Index s = 0; s < ns; ++s) {
        const int d = signals_[s].drive, o = signals_[s].order;
        const double c1 = cubic_(1, d), c2 = cubic_(2, d), c3 = cubic_(3, d);
        // taylor[j] = p^(j)(sigma_0) / j!, so c_i = H^-o rho^i taylor[o + i] (o + i)! / i!
        const double taylor[4] = {cubic_(0, d) + sigma0 * (c1 + sigma0 * (c2 + sigma0 * c3)),
                                  c1 + sigma0 * (2.0 * c2 + 3.0 * sigma0 * c3), c2 + 3.0 * sigma0 * c3, c3};
        double rho_i = 1.0;
        for (int k = 0; k < o; ++k) rho_i /= H;  // H^-o rho^i, from i = 0
        for (int i = 0; i + o < 4; ++i, rho_i *= rho) {
            double falling = 1.0;  // (o + i)! / i!
            for (int k = i + 1; k <= o + i; ++k) falling *= k;
            f.coeff(i * ns + s) = rho_i * falling * taylor[o + i];
        }
    }
    return f;
}

// z at t0 + s inside the step of f (0 < s <= h), from z0 at t0: the exact propagation over s of
// the same interpolant, whose coefficients in (r / s)^i are c_i (s / h)^i.
void ExactIntegrator::propagate(const Eigen::VectorXcd& z0, const StepForcing& f, double s, Eigen::VectorXcd& z) {
    const ContactState& cs = *cs_;
    const Eigen::Index K = cs.lambda.size(), ns = static_cast<Eigen::Index>(signals_.size());
    if (f.serial != step_modal_serial_ || cs_ != step_modal_cs_) {
        const Eigen::Map<const Eigen::MatrixXd> C(f.coeff.data(), ns, kNodes);  // (sig, i)
        // G c_i on interleaved reals, (G_re + i G_im) C = G_re C + i G_im C: one real product.
        step_modal_.resize(K, kNodes);
        small::gemm(Eigen::Map<Eigen::MatrixXd>(reinterpret_cast<double*>(step_modal_.data()), 2 * K, kNodes),
                    as_real_rows(cs.G), C);
        step_modal_serial_ = f.serial, step_modal_cs_ = cs_;
    }
    z.resize(K);
    const double x = s / f.h;
    double scale[kNodes];  // s i! x^i
    scale[0] = s;
    for (int i = 1; i < kNodes; ++i) scale[i] = scale[i - 1] * i * x;
    phi_re_.resize((kNodes + 1) * K), phi_im_.resize((kNodes + 1) * K);
    // Every mode's phi functions at once where |lambda s| is small (resolved steps: |lambda s| <=
    // pi / 2 with contacts), else mode by mode; then their combination with the start and the
    // forcing (phi_functions.hpp).
    if (!phi_functions_small(cs.lambda.data(), K, s, kNodes, phi_re_.data(), phi_im_.data())) {
        cplx phi[kNodes + 1];
        for (Eigen::Index j = 0; j < K; ++j) {
            phi_functions(cs.lambda(j) * s, kNodes, phi);
            for (int k = 0; k <= kNodes; ++k) phi_re_[k * K + j] = phi[k].real(), phi_im_[k * K + j] = phi[k].imag();
        }
    }
    phi_combination(K, kNodes, phi_re_.data(), phi_im_.data(), z0.data(), cs.g0.data(), s, step_modal_.data(), scale,
                    z.data());
}

// z1 = e^{lambda h} z0 + forcing . coeff + constant: forcing is complex and coeff real, so the
// forcing part is one real product on forcing's interleaved (re, im) rows.
void ExactIntegrator::apply(const StepWeights& w, const Eigen::VectorXcd& z0, const Eigen::VectorXd& coeff,
                            Eigen::VectorXcd& z1) {
    z1.resize(z0.size());
    z1 = w.decay.cwiseProduct(z0) + w.constant;
    small::gemv_add(as_real_rows(w.forcing), coeff.data(), reinterpret_cast<double*>(z1.data()));
}

// Gap and gap rate of every contact (g(2c), g(2c + 1)) for modal state z.
void ExactIntegrator::gap_values(const Eigen::VectorXcd& z, const std::vector<MotionSample>& motion,
                                 Eigen::VectorXd& g) const {
    g.resize(2 * nc_);
    small::gemv(cs_->gaps, as_reals(z).data(), g.data());
    // add_prescribed_part() for every contact, drive by drive over contiguous columns (the
    // same sums in the same order); a drive at rest at zero adds nothing.
    double* out = g.data();
    for (int c = 0; c < nc_; ++c) out[2 * c] += gap0_[c];
    for (int d = 0; d < nd_; ++d) {
        const double x = motion[d].value, v = motion[d].velocity;
        if (x == 0.0 && v == 0.0) continue;
        const double* a = ap_shape_.col(d).data();
        for (int c = 0; c < nc_; ++c) out[2 * c] += a[c] * x, out[2 * c + 1] += a[c] * v;
    }
}

double ExactIntegrator::gap_of(int c, const Eigen::VectorXcd& z, const std::vector<MotionSample>& motion,
                               double& rate) const {
    double g = cs_->gaps.row(2 * c).dot(as_reals(z));
    rate = cs_->gaps.row(2 * c + 1).dot(as_reals(z));
    add_prescribed_part(c, motion, g, rate);
    return g;
}

double ExactIntegrator::gap_at(int c, const StepForcing& f, double s, double& rate) {
    Eigen::VectorXcd& z = z_probe_;
    propagate(z_, f, s, z);
    probe_s_ = s, probe_serial_ = f.serial;
    motion_at(f.t0 + s, motion_);
    ++stats_.root_evaluations;
    return gap_of(c, z, motion_, rate);
}

// gap0 and the prescribed DOFs' share of contact c's gap and rate.
void ExactIntegrator::add_prescribed_part(int c, const std::vector<MotionSample>& motion, double& g, double& rate) const {
    g += contacts_[c].gap0;
    for (int d = 0; d < nd_; ++d) g += ap_shape_(c, d) * motion[d].value, rate += ap_shape_(c, d) * motion[d].velocity;
}

// Time (from the step start) at which contact c's gap changes sign, within (0, s_new]; the gap
// has its new sign at s_new. Safeguarded Newton from `guess` on the exact solution; returns a
// time where the gap has its new sign, within 1e-12 h of the root.
double ExactIntegrator::locate(int c, const StepForcing& f, double s_new, double guess) {
    double a = 0.0, b = s_new;
    double x = guess > a && guess < b ? guess : 0.5 * b;
    const double tol = std::max(1e-12 * f.h, 4 * std::numeric_limits<double>::epsilon() * std::abs(f.t0 + f.h));
    for (int iteration = 0; iteration < 200 && b - a > tol; ++iteration) {
        double rate = 0.0;
        const double gx = gap_at(c, f, x, rate);
        const bool is_new = across(c, gx);
        if (is_new) b = x;
        else a = x;
        const double newton = rate != 0.0 ? x - gx / rate : x;
        // Converged: the root is within tol of x. Return a time on the new side (a hair past
        // the root when x is short of it), so that the contact's new state matches its gap.
        if (std::abs(newton - x) < tol) return is_new ? x : std::min(b, x + 2.0 * std::abs(newton - x) + tol);
        x = newton > a && newton < b ? newton : 0.5 * (a + b);
    }
    return b;
}

// First time in (0, s_new] where the Hermite cubic reaches contact c's other side: a starting
// guess for locate().
double ExactIntegrator::hermite_root(int c, double h, double s_new) const {
    const HermiteGap p = hermite_gap(c, h);
    const double end = s_new / h;
    double lo = 0.0, hi = end;
    for (int k = 1; k <= 16; ++k)
        if (p(end * k / 16.0) < 0.0) {
            hi = end * k / 16.0, lo = end * (k - 1) / 16.0;
            break;
        }
    for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (lo + hi);
        (p(mid) < 0.0 ? hi : lo) = mid;
    }
    return hi * h;
}

bool ExactIntegrator::hermite_dips(int c, double h) const {
    const HermiteGap p = hermite_gap(c, h);
    if (!(p.d0 < 0.0 && p.d1 > 0.0) || p.lower_bound() > 0.0) return false;  // no turning point, or far off
    for (int k = 1; k < 16; ++k)
        if (p(k / 16.0) < 0.0) return true;
    return false;
}

// Both ends of the step have the old sign but the Hermite cubic dips through zero between
// them: returns true and s_new (a time inside with the new sign, exactly checked).
bool ExactIntegrator::hidden_crossing(int c, const StepForcing& f, double& s_new) {
    const HermiteGap p = hermite_gap(c, f.h);
    if (!(p.d0 < 0.0 && p.d1 > 0.0)) return false;  // no turning point towards the other side
    if (p.lower_bound() > 0.0) return false;         // cannot reach it
    double best = std::min(p.g0, p.g1), at = 0.0;
    for (int k = 1; k < 16; ++k)
        if (p(k / 16.0) < best) best = p(k / 16.0), at = k / 16.0;
    if (!(best < 0.0)) return false;
    double rate = 0.0;
    if (!across(c, gap_at(c, f, at * f.h, rate))) return false;
    s_new = at * f.h;
    return true;
}

void ExactIntegrator::switch_state(double t_event) {
    Eigen::VectorXd& y = y_event_;
    y.resize(2 * n_);
    small::gemv(cs_->state_reals, as_reals(z_).data(), y.data());
    enter_state(y);
    motion_at(t_event, motion_);
    gap_values(z_, motion_, gaps_start_);
    ++stats_.restarts;
}

// From t0 to t1 (a step on the output grid when `grid`), through any contact events. Returns
// false, with nothing changed, when a grid step fails the interpolation check (the caller then
// halves the grid step); other steps that fail it are split in two.
bool ExactIntegrator::advance(double t0, double t1, bool grid, int substeps, double& worst_ratio) {
    const bool handed_end = std::exchange(substep_end_known_, false);  // not for a split's halves
    double t = t0;
    while (t < t1) {
        const double h = t1 - t;
        const StepForcing& f = forcing(t, t1);
        probe_serial_ = -1;  // z_probe_ is of no use from here (z_ may have changed)
        const bool on_grid = grid && t == t0;
        // With contacts, a gap can only be followed (end signs, Hermite check) if the step
        // resolves the state's fastest mode: a longer step could pass a whole contact unseen.
        const bool unresolved = nc_ && h * cs_->omega_max > kResolvedPhase;
        if ((f.error_ratio > 1.0 && !cubic_drives_) || unresolved) {
            ++stats_.error_test_failures;
            if (on_grid) return false;
            if (!(h > 1e-12))
                throw SolverError("exact integrator: the drive signals cannot be interpolated to rtol at t = " +
                                  std::to_string(t) + " s (step below 1e-12 s)");
            const double mid = t + 0.5 * h;
            advance(t, mid, false, 0, worst_ratio);
            advance(mid, t1, false, 0, worst_ratio);
            return true;
        }
        worst_ratio = std::max(worst_ratio, f.error_ratio);
        if (++stats_.steps > options_.max_steps)
            throw SolverError("exact integrator: too much work: more than max_steps = " + std::to_string(options_.max_steps) +
                              " steps, at t = " + std::to_string(t) + " s");
        stats_.last_step = h;
        Eigen::VectorXcd& z1 = z_end_;
        // step_cubic() hands over a substep whose end it has propagated already (z_end_ and
        // gaps_end_, on the same cubic drive): only the event location remains.
        const bool end_known = handed_end && t == t0;
        if (on_grid) {
            auto it = cs_->grid_steps.find(substeps);
            if (it == cs_->grid_steps.end()) it = cs_->grid_steps.emplace(substeps, weights(*cs_, h)).first;
            apply(it->second, z_, f.coeff, z1);
        } else if (!end_known) {
            ++stats_.jacobian_evaluations;  // a fresh step length: the propagator is made for it
            propagate(z_, f, h, z1);
        }
        if (nc_ == 0) {
            z_.swap(z1), t = t1;
            break;
        }
        if (!end_known) motion_at(t1, motion_), gap_values(z1, motion_, gaps_end_);
        // Contacts that change side over the step, ordered by a Hermite estimate of when.
        candidates_.clear();
        for (int c = 0; c < nc_; ++c) {
            double s_new = h;
            if (!across(c, gaps_end_(2 * c)) && !hidden_crossing(c, f, s_new)) continue;
            candidates_.push_back({hermite_root(c, h, s_new), c, s_new});
        }
        if (candidates_.empty()) {
            z_.swap(z1), gaps_start_.swap(gaps_end_), t = t1;
            continue;
        }
        std::sort(candidates_.begin(), candidates_.end());
        // Locate the first precisely; a contact already across by then crossed earlier: locate
        // that one instead, until none is.
        const double tol = std::max(1e-12 * h, 4 * std::numeric_limits<double>::epsilon() * std::abs(t1));
        std::vector<char>& located = located_;
        located.assign(nc_, 0);
        const Crossing& first = candidates_[0];
        double s_event = locate(first.contact, f, first.s_new, first.estimate);
        located[first.contact] = 1;
        for (bool earlier = true; earlier;) {
            earlier = false;
            // The last location ended where the event is, usually: its state is z_probe_.
            if (probe_serial_ == f.serial && probe_s_ == s_event) z_event_.swap(z_probe_), probe_serial_ = -1;
            else propagate(z_, f, s_event, z_event_);
            motion_at(t + s_event, motion_);
            gap_values(z_event_, motion_, gaps_event_);
            for (const Crossing& x : candidates_) {
                const int c = x.contact;
                if (located[c] || !across(c, gaps_event_(2 * c))) continue;
                located[c] = 1;
                const double s_c = locate(c, f, s_event, std::min(x.estimate, 0.5 * s_event));
                if (s_c < s_event - tol) {
                    s_event = s_c, earlier = true;
                    break;
                }
            }
        }
        const double t_event = t + s_event;
        stalled_events_ = s_event < 1e-12 * h ? stalled_events_ + 1 : 0;
        if (stalled_events_ > 1000)
            throw SolverError("exact integrator: contact events do not advance in time at t = " + std::to_string(t) +
                              " s (chattering contact); lower the contact stiffness or use method 'bdf'");
        z_.swap(z_event_);
        for (const Crossing& x : candidates_)  // every contact across at the event switches
            if (const int c = x.contact; across(c, gaps_event_(2 * c))) {
                active_[c] = !active_[c];
                events_.push_back({t_event, c, static_cast<bool>(active_[c])});
            }
        switch_state(t_event);
        t = t_event;
    }
    return true;
}

void ExactIntegrator::record(Eigen::Index k, SimulationOutput& out) {
    const double t = out.t(k);
    reactions(t, reaction_);  // also leaves the drives' motion at t in motion_
    out.reactions.row(k) = reaction_.transpose();
    Eigen::VectorXd& x = x_;
    x.setZero(m_);
    for (int d = 0; d < nd_; ++d) x += drives_[d].shape * motion_[d].value;
    if (out.prescribed.cols()) out.prescribed.row(k) = x.transpose();
    out.frequency(k) = nd_ ? drives_[0].motion->frequency(t) : 0.0;
    if (options_.store_states) {
        out.states.row(k) = (cs_->Vq * z_).real().transpose();
        out.velocities.row(k) = (cs_->Vv * z_).real().transpose();
    }
}

// Substeps of an interval of length dt that resolve the current contact state's fastest mode.
int ExactIntegrator::resolving(double dt) const {
    int m = 1;
    if (options_.max_step > 0.0) m = static_cast<int>(std::ceil(dt / options_.max_step - 1e-9));
    while (nc_ && dt / m * cs_->omega_max > kResolvedPhase) m *= 2;
    return m;
}

// One output interval [tk, tk1] of nominal length dt in grid substeps (halved where the drive's
// interpolant fails its check, doubled again when that is safe; cached weights per substep count).
void ExactIntegrator::interval(double tk, double tk1, double dt) {
    if (dt != grid_interval_) {
        // The cached grid weights are for another interval length: drop them.
        for (auto& entry : states_) entry.second->grid_steps.clear();
        grid_interval_ = dt;
        substeps_ = 1, drive_substeps_ = 1;
    }
    if (free_interval(tk, tk1, dt)) return;  // no contact can change side: the drive's steps suffice
    substeps_ = std::max(substeps_, resolving(dt));
    finish_interval(tk, tk1, dt, 0, 0.0);
}

void ExactIntegrator::finish_interval(double tk, double tk1, double dt, int first, double worst) {
    int& substeps = substeps_;
    for (int i = first; i < substeps;) {
        double t0, t1;
        substep_ends(tk, tk1, i, substeps, t0, t1);
        while (next_break_ < breakpoints_.size() && breakpoints_[next_break_] <= t0) ++next_break_;
        if (next_break_ < breakpoints_.size() && breakpoints_[next_break_] < t1) {
            // A jump in a signal's derivative: the interpolant must not straddle it.
            advance(t0, breakpoints_[next_break_], false, 0, worst);
            advance(breakpoints_[next_break_], t1, false, 0, worst);
            ++i;
            continue;
        }
        if (advance(t0, t1, true, substeps, worst)) {
            ++i;
            continue;
        }
        if (substeps > (1 << 24))
            throw SolverError("exact integrator: more than 2^24 steps per output interval at t = " + std::to_string(t0) +
                              " s; the drive cannot be interpolated to rtol");
        substeps *= 2, i *= 2;  // halve the grid step and retry from the same point
    }
    // Halving the step divides the interpolation error by 2^6: double it when that is safe.
    relax_drive_substeps(substeps, worst);
    if (substeps / 2 >= resolving(dt) && worst < 1.0 / 128.0) substeps /= 2;
}

void ExactIntegrator::begin(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                            const std::vector<char>& active) {
    active_ = active;
    free_steps_ = 0;
    Eigen::VectorXd y(2 * n_);
    y << q, v;
    enter_state(y);
    motion_changed();
    end_gaps_.cs = nullptr;
    motion_at(t, motion_);
    if (nc_) gap_values(z_, motion_, gaps_start_);
}

void ExactIntegrator::set_modal_state(double t, const std::vector<char>& active, const Eigen::VectorXcd& z) {
    if (active.size() != static_cast<std::size_t>(nc_)) throw InvalidParameter("state.active", "must have one entry per contact");
    ContactState& cs = state_for(active);
    if (z.size() != cs.lambda.size()) throw InvalidParameter("state.modal", "does not match the model's modal size");
    active_ = active;
    cs_ = &cs;
    z_ = z;
    motion_changed();
    end_gaps_.cs = nullptr;
    motion_at(t, motion_);
    if (nc_) gap_values(z_, motion_, gaps_start_);
}

void ExactIntegrator::step(double t0, double h) {
    motion_changed();
    end_gaps_.cs = nullptr;
    // The drives changed: gaps at the step start from the new motion (continuous with the old).
    motion_at(t0, motion_);
    if (nc_) gap_values(z_, motion_, gaps_start_);
    interval(t0, t0 + h, h);  // keyed by the caller's h: (t0 + h) - t0 differs from it by round-off
}

void ExactIntegrator::reactions(double t, Eigen::VectorXd& R) {
    motion_at(t, motion_);
    // R0 + Ru u by hand: a handful of drives (a BLAS call costs more than the sum itself; the
    // force element asks for it every step).
    R.resize(m_);
    for (Eigen::Index r = 0; r < m_; ++r) {
        double acc = cs_->R0(r);
        for (int d = 0; d < nd_; ++d)
            acc += cs_->Ru(r, 3 * d) * motion_[d].value + cs_->Ru(r, 3 * d + 1) * motion_[d].velocity +
                   cs_->Ru(r, 3 * d + 2) * motion_[d].acceleration;
        R(r) = acc;
    }
    // Re(Rz z): one contiguous dot product per reaction on z as interleaved reals.
    const Eigen::Map<const Eigen::VectorXd> zr = as_reals(z_);
    for (Eigen::Index r = 0; r < m_; ++r) R(r) += cs_->Rz_reals.col(r).dot(zr);
}

Eigen::VectorXd ExactIntegrator::free_displacement() const { return (cs_->Vq * z_).real(); }
void ExactIntegrator::free_displacement(Eigen::VectorXd& q) const {
    q.setZero(n_);
    for (Eigen::Index j = 0; j < z_.size(); ++j) {
        const double zr = z_(j).real(), zi = z_(j).imag();
        const std::complex<double>* col = cs_->Vq.col(j).data();
        for (Eigen::Index r = 0; r < n_; ++r) q(r) += col[r].real() * zr - col[r].imag() * zi;
    }
}
Eigen::VectorXd ExactIntegrator::free_velocity() const { return (cs_->Vv * z_).real(); }

SimulationOutput ExactIntegrator::run() {
    const auto wall_start = std::chrono::steady_clock::now();
    const StartState start = start_state(sys_, drives_, contacts_, options_);
    leave_out_rest_ = options_.skip_unexcited_modes;
    begin(0.0, start.q, start.v, start.active);

    SimulationOutput out = output_buffers(duration_, options_, n_, m_);
    const Eigen::Index samples = out.t.size();
    for (const Drive& d : drives_)
        for (double b : d.motion->breakpoints())
            if (b > 0.0 && b < duration_) breakpoints_.push_back(b);
    std::sort(breakpoints_.begin(), breakpoints_.end());

    const double dt = 1.0 / options_.sample_rate;
    record(0, out);
    report_progress(options_.progress, 0.0, "simulate");
    const Eigen::Index progress_every = std::max<Eigen::Index>(1, samples / 100);
    Eigen::Index next_progress = progress_every;
    for (Eigen::Index k = 0; k + 1 < samples;) {
        // Runs of grid steps in one contact state in blocks (the same steps, by matrix products);
        // the step-by-step path where the block stops.
        Eigen::Index done = options_.block_steps ? run_block(k, dt, out) : 0;
        if (done == 0) {
            interval(out.t(k), out.t(k + 1), dt);
            record(k + 1, out);
            done = 1;
        }
        k += done;
        if (k >= next_progress) {
            report_progress(options_.progress, static_cast<double>(k) / (samples - 1), "simulate");
            next_progress = (k / progress_every + 1) * progress_every;
        }
    }
    report_progress(options_.progress, 1.0, "simulate");
    out.events = std::move(events_);
    stats_.last_order = kDegree;
    stats_.jacobian = "exact (" + std::to_string(cs_->lambda.size()) + " modes" +
                      (modes_left_out_ ? ", " + std::to_string(modes_left_out_) + " more at rest and not excited" : "") +
                      (cs_->states < 2 * n_ ? ", on the " + std::to_string(cs_->states) + " of " + std::to_string(2 * n_) +
                                                  " states the drives reach" : "") + ")";
    stats_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    out.stats = stats_;
    return out;
}

SimulationOutput simulate_exact(const PartitionedSystem& system, const std::vector<Drive>& drives,
                                const std::vector<GapContact>& contacts, const SimulationOptions& options,
                                double duration) {
    ExactIntegrator integrator(system, drives, contacts, options, duration);
    return integrator.run();
}

}  // namespace coilspring::detail
