// ExactIntegrator::step_cubic (exact_integrator.hpp): the caller's step of the force element,
// whose drives are cubics given by their Hermite end data. The cubic is known in closed form,
// so the drives are not sampled and its interpolant needs no check; the exact propagation of
// each contact state over the step (or over a resolving substep) is one cached CubicWeights
// (modal_states.hpp), z1 = e^{lambda h} z0 + constant + data . (x0, v0, x1, v1). A step that a
// bound from its start proves free of contact changes is taken whole without its gaps (free
// steps, free_steps.cpp). A substep over which a contact changes side (end signs, or the
// Hermite cubic of its gap dipping across) is handed to the general advance(), which locates
// the events on the exact solution.
#include <cmath>
#include <complex>
#include <vector>

#include "dynamics/exact_integrator.hpp"
#include "linalg/small_gemv.hpp"

namespace coilspring::detail {

const CubicWeights& ExactIntegrator::cubic_for(ContactState& cs, double h, int substeps) {
    if (cs.cubic_h != h) cs.cubic_steps.clear(), cs.cubic_h = h;
    auto it = cs.cubic_steps.find(substeps);
    if (it == cs.cubic_steps.end()) {
        ++stats_.jacobian_evaluations;
        it = cs.cubic_steps.emplace(substeps, modal_.cubic_weights(cs, h / substeps)).first;
    }
    return it->second;
}

bool ExactIntegrator::step_clear(double h) {
    ContactState& cs = *cs_;
    const Eigen::Index K = z_.size(), ns = static_cast<Eigen::Index>(signals_.size());
    for (int c = 0; c < nc_; ++c)
        if (across(c, gaps_end_(2 * c))) return false;
    prepare_bounds(cs);
    if (!cs.stable) return false;  // the bound below needs |e^{lambda t}| <= 1
    // Per mode z' = lambda z + f(t) with f a cubic in t: z = z_p + e^{lambda t} (z(0) - z_p(0)),
    // z_p = -(f / lambda + f' / lambda^2 + f'' / lambda^3 + f''' / lambda^4) a cubic, so
    // |z''''(t)| <= |lambda|^4 |z(0) - z_p(0)|: the free vibration that the step starts with.
    // The forcing's derivatives at the start, column q of F = d^q f / dt^q (interleaved reals,
    // 2K x 4), are column sums over the signals: signal s of order o adds G.col(s) times its
    // drive's derivative q + o. So F = g0 e_0^T + G D with D(s, q) that derivative.
    Eigen::MatrixXd& F = clear_forcing_;
    const Eigen::Index R = 2 * K;
    F.resize(R, 4);
    Eigen::MatrixXd& D = clear_derivatives_;
    D.setZero(ns, 4);
    for (Eigen::Index sig = 0; sig < ns; ++sig) {
        const int d = signals_[sig].drive, o = signals_[sig].order;
        const double dq[4] = {cubic_(0, d), cubic_(1, d) / h, 2.0 * cubic_(2, d) / (h * h),
                              6.0 * cubic_(3, d) / (h * h * h)};
        for (int q = 0; q + o < 4; ++q) D(sig, q) = dq[q + o];
    }
    const Eigen::Map<const Eigen::MatrixXd> G = as_real_rows(cs.G);
    F.col(0) = as_reals(cs.g0);
    small::gemv_add(G, D.col(0).data(), F.col(0).data());
    for (int q = 1; q < 4; ++q) small::gemv(G, D.col(q).data(), F.col(q).data());
    Eigen::VectorXd& B = u_;   // free here: the per-mode bound of |z''''|
    B.resize(K);
    // zp = -il (f + il (f' + il (f'' + il f'''))) with il = 1 / lambda, in real arithmetic on
    // the interleaved (re, im) columns (std::complex's products check for NaN at every step).
    const double* f = F.data();
    const double* il = reinterpret_cast<const double*>(cs.inv_lambda.data());
    const double* z = reinterpret_cast<const double*>(z_.data());
    for (Eigen::Index j = 0; j < K; ++j) {
        const double lr = il[2 * j], li = il[2 * j + 1];
        double ar = f[3 * R + 2 * j], ai = f[3 * R + 2 * j + 1];
        for (int q = 2; q >= 0; --q) {
            const double tr = lr * ar - li * ai, ti = lr * ai + li * ar;
            ar = f[q * R + 2 * j] + tr, ai = f[q * R + 2 * j + 1] + ti;
        }
        const double dr = z[2 * j] + (lr * ar - li * ai), di = z[2 * j + 1] + (lr * ai + li * ar);  // z - zp
        B(j) = cs.lambda4(j) * std::sqrt(dr * dr + di * di);
    }
    // Each gap's interpolation error bound, h^4 / 384 max|g''''|.
    clear_error_.resize(nc_);
    small::gemv(cs.gap_abs, B.data(), clear_error_.data());
    clear_error_ *= h * h * h * h / 384.0;
    for (int c = 0; c < nc_; ++c) {
        const HermiteGap p = hermite_gap(c, h);
        const double margin = clear_error_(c) + 1e-12 * (std::abs(p.g0) + std::abs(p.g1) + std::abs(p.d0) + std::abs(p.d1));
        // The cheap lower bound first: most contacts are far from their other side and pass on it.
        if (p.lower_bound() > margin) continue;
        if (!(p.minimum() > margin)) return false;
    }
    return true;
}

// z1 = e^{lambda h} z_ + constant + data . (x_a, v_a, x_b, v_b) per drive: the data part as real
// products on data's interleaved (re, im) rows, drive by drive (a drive at rest at zero adds
// nothing: a seat held fixed).
void ExactIntegrator::propagate_cubic(const CubicWeights& w, const std::vector<MotionSample>& a,
                                      const std::vector<MotionSample>& b, Eigen::VectorXcd& z1) {
    z1.resize(z_.size());
    z1 = w.decay.cwiseProduct(z_) + w.constant;
    Eigen::VectorXd& u = cubic_data_;
    u.resize(4 * nd_);
    const Eigen::Map<const Eigen::MatrixXd> data = as_real_rows(w.data);
    double* out = reinterpret_cast<double*>(z1.data());
    for (int d = 0; d < nd_; ++d) {
        u.segment<4>(4 * d) << a[d].value, a[d].velocity, b[d].value, b[d].velocity;
        if (a[d].value != 0.0 || a[d].velocity != 0.0 || b[d].value != 0.0 || b[d].velocity != 0.0)
            small::gemv_add(data.middleCols(4 * d, 4), u.data() + 4 * d, out);
    }
}

void ExactIntegrator::step_cubic(double t0, double h, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0,
                                 const Eigen::VectorXd& x1, const Eigen::VectorXd& v1) {
    motion_changed();
    // p_d(sigma) = c0 + c1 sigma + c2 sigma^2 + c3 sigma^3 with sigma = (t - t0) / h.
    cubic_.resize(4, nd_);
    cubic_t0_ = t0, cubic_h_ = h;
    for (int d = 0; d < nd_; ++d) {
        const double a = x0(d), b = h * v0(d), e = x1(d), f = h * v1(d);
        cubic_(0, d) = a, cubic_(1, d) = b, cubic_(2, d) = -3.0 * a - 2.0 * b + 3.0 * e - f;
        cubic_(3, d) = 2.0 * a + b - 2.0 * e + f;
    }
    const auto sample = [&](double sigma, std::vector<MotionSample>& out) {
        // The ends are the caller's data exactly (the cubic gives them only to rounding), so
        // that the next step's start is this step's end bit for bit.
        if (sigma == 0.0 || sigma == 1.0) {
            const bool at_start = sigma == 0.0;
            const Eigen::VectorXd &x = at_start ? x0 : x1, &v = at_start ? v0 : v1;
            for (int d = 0; d < nd_; ++d) {
                out[d].value = x(d), out[d].velocity = v(d);
                out[d].acceleration = (2.0 * cubic_(2, d) + (at_start ? 0.0 : 6.0 * cubic_(3, d))) / (h * h);
            }
            return;
        }
        for (int d = 0; d < nd_; ++d) {
            const double c1 = cubic_(1, d), c2 = cubic_(2, d), c3 = cubic_(3, d);
            out[d].value = cubic_(0, d) + sigma * (c1 + sigma * (c2 + sigma * c3));
            out[d].velocity = (c1 + sigma * (2.0 * c2 + 3.0 * sigma * c3)) / h;
            out[d].acceleration = (2.0 * c2 + 6.0 * sigma * c3) / (h * h);
        }
    };
    std::vector<MotionSample>&start = cubic_start_, &end = cubic_end_;
    start.resize(nd_), end.resize(nd_);
    sample(0.0, start);
    // The whole step in one exact propagation (into z_end_), and taking it.
    const auto make_whole_step = [&] {
        sample(1.0, end);
        propagate_cubic(cubic_for(*cs_, h, 1), start, end, z_end_);
    };
    const auto take_whole_step = [&] {
        ++stats_.steps;
        stats_.last_step = h;
        z_.swap(z_end_);
        sample(1.0, cached_motion_);
        cached_t_ = t0 + h;
    };
    if (nc_ && options_.free_intervals && free_step(h)) {  // no contact can change side: no gaps needed (free_steps.cpp)
        ++free_steps_;
        make_whole_step();
        end_gaps_.cs = nullptr;
        return take_whole_step();
    }
    if (nc_) {
        if (end_gaps_.match(cs_, z_, start)) gaps_start_ = end_gaps_.gaps;
        else gap_values(z_, start, gaps_start_);
    }
    end_gaps_.cs = nullptr;
    int substeps = nc_ ? resolving(h) : 1;
    if (substeps > 1) {
        // One step over the whole of h when the gap bound shows that no contact can change side.
        make_whole_step();
        gap_values(z_end_, end, gaps_end_);
        if (step_clear(h)) {
            take_whole_step();
            gaps_start_.swap(gaps_end_);
            end_gaps_.keep(cs_, z_, cached_motion_, gaps_start_);
            return;
        }
    }
    bool last_substep_swapped = false;  // gaps_start_ then holds z_'s gaps at the step's end
    for (int i = 0; i < substeps;) {
        const double sigma_a = static_cast<double>(i) / substeps;
        const double sigma_b = i + 1 == substeps ? 1.0 : static_cast<double>(i + 1) / substeps;
        sample(sigma_b, end);
        const CubicWeights& w = cubic_for(*cs_, h, substeps);
        Eigen::VectorXcd& z1 = z_end_;
        propagate_cubic(w, start, end, z1);
        ++stats_.steps;
        stats_.last_step = h / substeps;
        if (nc_ == 0) {
            z_.swap(z1), start.swap(end), ++i;
            continue;
        }
        gap_values(z1, end, gaps_end_);
        bool changes = false;
        for (int c = 0; c < nc_ && !changes; ++c)
            changes = across(c, gaps_end_(2 * c)) || hermite_dips(c, h / substeps);
        if (!changes) {
            z_.swap(z1), gaps_start_.swap(gaps_end_), start.swap(end), ++i;
            last_substep_swapped = true;
            continue;
        }
        last_substep_swapped = false;
        // A contact changes side in this substep: the general path (drives sampled from their
        // Hermite segments, the same cubic), events located on the exact solution.
        double worst = 0.0;
        motion_changed();
        cubic_drives_ = true;
        substep_end_known_ = true;
        try {
            advance(t0 + h * sigma_a, i + 1 == substeps ? t0 + h : t0 + h * sigma_b, false, 0, worst);
        } catch (...) {
            cubic_drives_ = false;
            throw;
        }
        cubic_drives_ = false;
        sample(sigma_b, start);
        ++i;
        // A stiffer contact state needs finer substeps: the grid refines by a power of two,
        // so the substep end reached is a point of the finer grid.
        if (const int finer = resolving(h); finer > substeps) i *= finer / substeps, substeps = finer;
    }
    // The motion at the step's end, for reactions() and the next step's gaps.
    sample(1.0, cached_motion_);
    cached_t_ = t0 + h;
    if (nc_ && last_substep_swapped) end_gaps_.keep(cs_, z_, cached_motion_, gaps_start_);
}

}  // namespace coilspring::detail
