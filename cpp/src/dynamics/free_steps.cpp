// Free steps of the caller (step_cubic, cubic_step.cpp): a step far from any contact is taken
// whole, without evaluating a single gap, when a bound from its start proves that no contact
// can change side anywhere in it.
//
// Per mode z' = lambda z + f(t), f = G s(t) + g0 with s the drives' signals (cubics over the
// step). Split z into the quasi-static part -f / lambda and the rest w = z + f / lambda:
// w' = lambda w + f' / lambda, so with Re lambda <= 0, |w(t)| <= |w(0)| + h max|f'| / |lambda|.
// A contact's gap g = gap0 + ap . x + Re(X z) is then
//     g(t) = Q(t) + Re(X w(t)),   Q = gap0 + ap . x - Re(X f / lambda),
// with Q the quasi-static gap: linear in the signals and the drives, a cubic over the step,
// whose minimum is found exactly. Only the dynamic part w goes through the triangle
// inequality |Re(X w)| <= sum_j |X_j| |w_j|: bounding the whole z that way would add up the
// quasi-static deflection mode by mode, about N times the gap change of an N-mass chain.
// The test depends on the state at the step's start alone: after a restored state (a master's
// rollback) the same steps are free.
#include <algorithm>
#include <cmath>

#include "dynamics/cubic_minimum.hpp"
#include "dynamics/exact_integrator.hpp"
#include "dynamics/excursion_bound.hpp"
#include "linalg/small_gemv.hpp"

namespace coilspring::detail {
void ExactIntegrator::prepare_free_steps(ContactState& cs, double h) const {
    if (cs.free_h == h) return;
    prepare_bounds(cs);
    const Eigen::Index K = cs.lambda.size(), ns = static_cast<Eigen::Index>(signals_.size());
    // The quasi-static gaps Q = static_gap0 + static_gap s + ap . x, static_gap = -Re(X Lambda^-1 G)
    // with X the gap rows (even rows of cs.gaps, acting on interleaved (re, im) columns).
    const Eigen::MatrixXcd GL = cs.inv_lambda.asDiagonal() * cs.G;
    const Eigen::VectorXcd gl0 = cs.inv_lambda.cwiseProduct(cs.g0);
    Eigen::MatrixXd X(nc_, 2 * K);
    for (int c = 0; c < nc_; ++c) X.row(c) = cs.gaps.row(2 * c);
    const Eigen::MatrixXd static_gap = -(X * as_real_rows(GL));
    cs.static_gap0 = gap0_ - X * as_reals(gl0);
    cs.static_gap0_abs = gap0_.cwiseAbs() + cs.static_gap0.cwiseAbs();
    cs.inv_lambda_abs = cs.lambda_abs.cwiseInverse();
    // Signal (d, o) is the o-th time derivative of drive d's cubic in sigma = t / h: its
    // coefficient of sigma^k is alpha(o, k) c_{k+o} with alpha = (k+1)...(k+o) / h^o. On the
    // cubics' coefficients u (column 4d + j: c_j of drive d) and their magnitudes |u|:
    //   signal_map u = [f(0) - g0 (interleaved, 2K); Q's coefficients of sigma^k (row k nc + c)]
    //   abs_map |u| = [h max|f'| bound (K) = |G| (|m1| + 2 |m2| + 3 |m3|); the size of Q(0)'s terms (nc)]
    const Eigen::Map<const Eigen::MatrixXd> G = as_real_rows(cs.G);
    const Eigen::Index cols = 4 * nd_;
    cs.free_signal_map.setZero(2 * K + 4 * nc_, cols);
    cs.free_abs_map.setZero(K + nc_, cols);
    for (Eigen::Index sig = 0; sig < ns; ++sig) {
        const int d = signals_[sig].drive, o = signals_[sig].order;
        for (int k = 0; k + o < 4; ++k) {
            double alpha = 1.0;
            for (int i = 1; i <= o; ++i) alpha *= (k + i) / h;
            const Eigen::Index col = 4 * d + k + o;
            if (k == 0) {
                cs.free_signal_map.col(col).head(2 * K) += alpha * G.col(sig);
                cs.free_abs_map.col(col).tail(nc_) += alpha * static_gap.col(sig).cwiseAbs();
            } else {
                cs.free_abs_map.col(col).head(K) += k * alpha * cs.G_abs.col(sig);
            }
            cs.free_signal_map.col(col).segment(2 * K + k * nc_, nc_) += alpha * static_gap.col(sig);
        }
    }
    for (int d = 0; d < nd_; ++d) {
        for (int k = 0; k < 4; ++k) cs.free_signal_map.col(4 * d + k).segment(2 * K + k * nc_, nc_) += ap_shape_.col(d);
        cs.free_abs_map.col(4 * d).tail(nc_) += ap_abs_.col(d);
    }
    // Signed to each contact's side in this state (a closed contact stays closed while Q < 0).
    for (int c = 0; c < nc_; ++c)
        if (active_[c]) {
            for (int k = 0; k < 4; ++k) cs.free_signal_map.row(2 * K + k * nc_ + c) *= -1.0;
            cs.static_gap0(c) = -cs.static_gap0(c);
        }
    cs.free_h = h;
}

bool ExactIntegrator::free_step(double h) {
    ContactState& cs = *cs_;
    prepare_free_steps(cs, h);
    if (!cs.stable || !cs.static_modes.empty()) return false;  // the bound needs |e^{lambda t}| <= 1, lambda != 0
    const Eigen::Index K = z_.size();
    // The two products on the drives' cubic coefficients and their magnitudes.
    const Eigen::Index cols = 4 * nd_;
    free_u_abs_.resize(cols);
    const double* u = cubic_.data();
    for (Eigen::Index i = 0; i < cols; ++i) free_u_abs_(i) = std::abs(u[i]);
    free_signal_.resize(cs.free_signal_map.rows()), free_abs_.resize(cs.free_abs_map.rows());
    // Drive by drive (4 columns each), leaving out drives at rest at zero (a seat held fixed).
    bool first = true;
    for (int d = 0; d < nd_; ++d) {
        if (u[4 * d] == 0.0 && u[4 * d + 1] == 0.0 && u[4 * d + 2] == 0.0 && u[4 * d + 3] == 0.0) continue;
        const auto signal_block = cs.free_signal_map.middleCols(4 * d, 4), abs_block = cs.free_abs_map.middleCols(4 * d, 4);
        if (first) {
            small::gemv(signal_block, u + 4 * d, free_signal_.data());
            small::gemv(abs_block, free_u_abs_.data() + 4 * d, free_abs_.data());
        } else {
            small::gemv_add(signal_block, u + 4 * d, free_signal_.data());
            small::gemv_add(abs_block, free_u_abs_.data() + 4 * d, free_abs_.data());
        }
        first = false;
    }
    if (first) free_signal_.setZero(), free_abs_.setZero();
    // W_j = |w_j(0)| + h max|f_j'| / |lambda_j|, w(0) = z(0) + f(0) / lambda.
    free_w_.resize(K);
    const double* f = free_signal_.data();
    dynamic_rest_bound(K, reinterpret_cast<const double*>(z_.data()), f, reinterpret_cast<const double*>(cs.g0.data()),
                       reinterpret_cast<const double*>(cs.inv_lambda.data()), free_abs_.data(), cs.inv_lambda_abs.data(),
                       free_w_.data());
    free_dynamic_.resize(nc_);
    small::gemv(cs.gap_abs, free_w_.data(), free_dynamic_.data());
    // Free when, on each contact's side, min Q - the dynamic bound exceeds the round-off margin
    // of Q's terms: first the cheap lower bound of the cubic (sigma^k in [0, 1]) for all
    // contacts at once, its exact minimum only where that fails.
    const Eigen::Map<const Eigen::ArrayXd> q0(f + 2 * K, nc_), q1(f + 2 * K + nc_, nc_), q2(f + 2 * K + 2 * nc_, nc_),
        q3(f + 2 * K + 3 * nc_, nc_), size(free_abs_.data() + K, nc_);
    const auto dynamic = free_dynamic_.array();
    free_need_ = dynamic + 1e-9 * (size + cs.static_gap0_abs.array() + dynamic);
    free_low_ = q0 + cs.static_gap0.array() + q1.min(0.0) + q2.min(0.0) + q3.min(0.0);
    if ((free_low_ > free_need_).all()) return true;
    for (int c = 0; c < nc_; ++c)
        if (!(free_low_(c) > free_need_(c)) && !(cubic_minimum(q0(c) + cs.static_gap0(c), q1(c), q2(c), q3(c)) > free_need_(c)))
            return false;
    return true;
}

}  // namespace coilspring::detail
