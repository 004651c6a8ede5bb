// StateSpaceStepper (state_space_stepper.hpp): the fitted spring's modal states propagated
// exactly for the cubic Hermite seat motion of each step, pole by pole.
#include "coilspring/force_element/state_space_stepper.hpp"

#include <cmath>
#include <complex>
#include <string>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

using cd = std::complex<double>;

// phi_1 .. phi_4 of z (phi_j(z) = sum_k z^k / (k + j)!): the series for |z| < 1 (no
// cancellation), else the recurrence phi_(j+1) = (phi_j - 1/j!) / z from phi_0 = e^z, which
// loses at most a factor 4! / |z|^4 ~ 24 of round-off there.
void phi_1_to_4(cd z, cd phi[5]) {
    if (std::abs(z) < 1.0) {
        for (int j = 1; j <= 4; ++j) {
            double inv_fact = 1.0;
            for (int i = 2; i <= j; ++i) inv_fact /= i;
            cd term = inv_fact, sum = term;
            for (int k = 1; k < 40 && std::abs(term) > 1e-18 * std::abs(sum); ++k) {
                term *= z / static_cast<double>(k + j);
                sum += term;
            }
            phi[j] = sum;
        }
        return;
    }
    phi[0] = std::exp(z);
    double inv_fact = 1.0;  // 1 / j!
    for (int j = 0; j < 4; ++j) {
        phi[j + 1] = (phi[j] - inv_fact) / z;
        inv_fact /= (j + 1);
    }
}

}  // namespace

StateSpaceStepper::StateSpaceStepper(const ReducedModel& model_in) {
    ReducedModel model = model_in;
    if (model.kind != "fitted") throw InvalidParameter("kind", "the state-space stepper runs kind 'fitted' only");
    model.validate();
    const PartitionedSystem& S = model.system;
    m_ = S.K_pp.rows();
    poles_ = model.state_space.poles, input_ = model.state_space.input, output_ = model.state_space.output;
    K_ = S.K_pp, C_ = S.C_pp, M_ = S.M_pp;
    output_reals_.resize(2 * poles_.size(), m_);  // Re(output x) = output_reals^T x as interleaved reals
    for (Eigen::Index j = 0; j < poles_.size(); ++j)
        output_reals_.row(2 * j) = output_.col(j).real().transpose(), output_reals_.row(2 * j + 1) = -output_.col(j).imag().transpose();
    x_ = Eigen::VectorXcd::Zero(poles_.size());
    decay_.resize(poles_.size());
    start(0.0, Eigen::VectorXd::Zero(m_), Eigen::VectorXd::Zero(m_));
}

void StateSpaceStepper::start(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
    if (x.size() != m_ || v.size() != m_) throw InvalidParameter("seat motion", "needs one entry per seat DOF");
    const Eigen::VectorXd bx = input_ * x, bv = input_ * v;
    for (Eigen::Index j = 0; j < poles_.size(); ++j) {
        const cd p = poles_(j);
        x_(j) = -bx(j) / p - bv(j) / (p * p);
    }
    t0_ = t - 1.0, h_ = 1.0;  // a linear motion ending at t (no acceleration)
    x1_ = x, v1_ = v, x0_ = x - v, v0_ = v;
}

void StateSpaceStepper::set_weights(double h) {
    cd phi[5];
    Eigen::VectorXcd w[4];  // the Hermite data's weights per state
    for (Eigen::VectorXcd& wk : w) wk.resize(poles_.size());
    for (Eigen::Index j = 0; j < poles_.size(); ++j) {
        const cd z = poles_(j) * h;
        phi_1_to_4(z, phi);
        decay_(j) = std::exp(z);
        // I_n = integral_0^h e^(p (h - tau)) (tau / h)^n dtau = n! h phi_(n+1)(p h)
        const cd I0 = h * phi[1], I1 = h * phi[2], I2 = 2.0 * h * phi[3], I3 = 6.0 * h * phi[4];
        w[0](j) = I0 - 3.0 * I2 + 2.0 * I3;       // of u(t)      (h00 = 1 - 3 s^2 + 2 s^3)
        w[1](j) = h * (I1 - 2.0 * I2 + I3);       // of u'(t)     (h10 = s - 2 s^2 + s^3, times h)
        w[2](j) = 3.0 * I2 - 2.0 * I3;            // of u(t + h)  (h01 = 3 s^2 - 2 s^3)
        w[3](j) = h * (I3 - I2);                  // of u'(t + h) (h11 = s^3 - s^2, times h)
    }
    // The weights times the input rows, as interleaved (re, im) reals: column k m + i gives every
    // state's share of seat DOF i's datum k (x0, v0, x1, v1), so that a step is one vectorised
    // pass over the states per moving seat DOF after the decay.
    const Eigen::Index K = poles_.size();
    input_weights_.resize(2 * K, 4 * m_);
    for (int k = 0; k < 4; ++k)
        for (Eigen::Index i = 0; i < m_; ++i)
            for (Eigen::Index j = 0; j < K; ++j) {
                const cd v = w[k](j) * input_(j, i);
                input_weights_(2 * j, k * m_ + i) = v.real(), input_weights_(2 * j + 1, k * m_ + i) = v.imag();
            }
    h_weights_ = h;
}

void StateSpaceStepper::step(double h, const Eigen::VectorXd& x1, const Eigen::VectorXd& v1) {
    if (!(std::isfinite(h) && h > 0.0)) throw InvalidParameter("step size", "must be finite and > 0 s");
    if (x1.size() != m_ || v1.size() != m_) throw InvalidParameter("seat motion", "needs one entry per seat DOF");
    if (h != h_weights_) set_weights(h);
    const Eigen::Index K = poles_.size();
    // In real arithmetic on the interleaved (re, im) parts (std::complex's product guards against
    // NaN on every multiply): the decay, then the seat motion's weighted input.
    double* x = reinterpret_cast<double*>(x_.data());
    const double* d = reinterpret_cast<const double*>(decay_.data());
    for (Eigen::Index j = 0; j < K; ++j) {
        const double xr = x[2 * j], xi = x[2 * j + 1], dr = d[2 * j], di = d[2 * j + 1];
        x[2 * j] = dr * xr - di * xi, x[2 * j + 1] = dr * xi + di * xr;
    }
    // Each moving seat DOF's four data in one pass over the states (x read and written once).
    const Eigen::Index n = 2 * K;
    for (Eigen::Index i = 0; i < m_; ++i) {
        const double c0 = x1_(i), c1 = v1_(i), c2 = x1(i), c3 = v1(i);
        if (c0 == 0.0 && c1 == 0.0 && c2 == 0.0 && c3 == 0.0) continue;
        const double* w0 = input_weights_.col(i).data();
        const double* w1 = input_weights_.col(m_ + i).data();
        const double* w2 = input_weights_.col(2 * m_ + i).data();
        const double* w3 = input_weights_.col(3 * m_ + i).data();
        for (Eigen::Index r = 0; r < n; ++r) x[r] += w0[r] * c0 + w1[r] * c1 + w2[r] * c2 + w3[r] * c3;
    }
    t0_ = time(), h_ = h;
    x0_ = x1_, v0_ = v1_, x1_ = x1, v1_ = v1;
}

Eigen::VectorXd StateSpaceStepper::reactions() const {
    Eigen::VectorXd R;
    reactions(R);
    return R;
}

void StateSpaceStepper::reactions(Eigen::VectorXd& R) const {
    // Re(C x) + K x1 + C v1 + M a by hand: a few seat DOFs and states, no temporaries.
    accel_.resize(m_);
    for (Eigen::Index i = 0; i < m_; ++i) accel_(i) = (6.0 * (x0_(i) - x1_(i)) + h_ * (2.0 * v0_(i) + 4.0 * v1_(i))) / (h_ * h_);
    R.resize(m_);
    const Eigen::Map<const Eigen::VectorXd> xr(reinterpret_cast<const double*>(x_.data()), 2 * x_.size());
    for (Eigen::Index r = 0; r < m_; ++r) {
        double acc = output_reals_.col(r).dot(xr);
        for (Eigen::Index i = 0; i < m_; ++i) acc += K_(r, i) * x1_(i) + C_(r, i) * v1_(i) + M_(r, i) * accel_(i);
        R(r) = acc;
    }
}

Eigen::MatrixXd StateSpaceStepper::static_stiffness() const {
    Eigen::MatrixXd k = K_;
    for (Eigen::Index j = 0; j < poles_.size(); ++j)
        k -= (output_.col(j) * input_.row(j).cast<cd>() / poles_(j)).real();
    return k;
}

StepperState StateSpaceStepper::state() const {
    StepperState s;
    s.modal = x_, s.t0 = t0_, s.h = h_, s.x0 = x0_, s.v0 = v0_, s.x1 = x1_, s.v1 = v1_;
    return s;
}

void StateSpaceStepper::set_state(const StepperState& s) {
    if (s.modal.size() != poles_.size() || !s.active.empty() || s.x0.size() != m_ || s.v0.size() != m_ ||
        s.x1.size() != m_ || s.v1.size() != m_ || !s.modal.allFinite() || !(s.h > 0.0) || !std::isfinite(s.t0))
        throw InvalidParameter("state", "not a state of this fitted model");
    x_ = s.modal, t0_ = s.t0, h_ = s.h, x0_ = s.x0, v0_ = s.v0, x1_ = s.x1, v1_ = s.v1;
}

}  // namespace coilspring
