// SpringElement (spring_element.hpp): a reduced model from its file on a HermiteStepper, with
// the seat motion relative to the installed position and the outputs a multibody code expects.
#include "coilspring/force_element/spring_element.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <string>

#include "coilspring/common/errors.hpp"

namespace coilspring {

SpringElement::SpringElement(ReducedModel model, double rtol) : model_(std::move(model)), rtol_(rtol) {
    model_.validate();
    if (model_.kind == "fitted") fitted_ = std::make_unique<StateSpaceStepper>(model_);
    else stepper_ = std::make_unique<HermiteStepper>(model_.system, model_.contacts, rtol_);
    top_uz_ = seat_dof("top_uz");
    reset(0.0);
}

std::unique_ptr<SpringElement> SpringElement::from_file(const std::string& path, double rtol) {
    return std::make_unique<SpringElement>(read_reduced_model(path), rtol);
}

int SpringElement::seat_dof(const std::string& label) const {
    for (std::size_t i = 0; i < model_.seat_dofs.size(); ++i)
        if (model_.seat_dofs[i] == label) return static_cast<int>(i);
    return -1;
}

Eigen::VectorXd SpringElement::installed() const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(seat_dof_count());
    if (top_uz_ >= 0) x(top_uz_) = -preload_;
    return x;
}

// Static axial force on the top seat's body at installed deflection d (contacts included):
// -R_top with R_p = K_pf q + K_pp x_p + sum_closed k g a_p (dynamics.hpp).
double SpringElement::static_top_force(double deflection) const {
    const PartitionedSystem& S = model_.system;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(seat_dof_count());
    x(top_uz_) = -deflection;
    if (fitted_) return -(fitted_->static_stiffness() * x)(top_uz_);
    const Eigen::VectorXd q = static_equilibrium(S, x, model_.contacts);
    Eigen::VectorXd R = S.K_fp.transpose() * q + S.K_pp * x;
    for (const GapContact& g : model_.contacts) {
        const double gap = g.gap0 + g.a_free.dot(q) + (g.a_prescribed.size() ? g.a_prescribed.dot(x) : 0.0);
        if (gap < 0.0 && g.a_prescribed.size()) R += g.stiffness * gap * g.a_prescribed;
    }
    return -R(top_uz_);
}

void SpringElement::set_preload_deflection(double deflection) {
    if (!std::isfinite(deflection)) throw InvalidParameter("preload deflection", "must be finite [m]");
    if (deflection != 0.0 && top_uz_ < 0) throw InvalidParameter("preload deflection", "the model has no top_uz seat DOF");
    preload_ = deflection;
}

void SpringElement::set_preload_force(double force) {
    if (!std::isfinite(force)) throw InvalidParameter("preload force", "must be finite [N]");
    if (force == 0.0) {
        preload_ = 0.0;
        return;
    }
    if (top_uz_ < 0) throw InvalidParameter("preload force", "the model has no top_uz seat DOF");
    // The static force is piecewise linear and increasing in the deflection: regula falsi with
    // the Illinois rule (no stagnation at a contact kink) on a bracket from the open-coil rate.
    const PartitionedSystem& S = model_.system;
    const double k0 = fitted_ ? fitted_->static_stiffness()(top_uz_, top_uz_) : S.K_pp(top_uz_, top_uz_) -
                      S.K_fp.col(top_uz_).dot(Eigen::LDLT<Eigen::MatrixXd>(S.K_ff).solve(S.K_fp.col(top_uz_)));
    if (!(k0 > 0.0)) throw SolverError("preload force: the model has no positive axial stiffness");
    double lo = 0.0, f_lo = -force, hi = force / k0, f_hi = static_top_force(hi) - force;
    for (int i = 0; i < 200 && (f_hi < 0.0) == (f_lo < 0.0); ++i) lo = hi, f_lo = f_hi, hi *= 2.0, f_hi = static_top_force(hi) - force;
    if ((f_hi < 0.0) == (f_lo < 0.0)) throw SolverError("preload force: no deflection reaches this force");
    double d = hi;
    int side = 0;
    bool converged = false;
    for (int i = 0; i < 200 && !converged; ++i) {
        d = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        if (!(d > std::min(lo, hi) && d < std::max(lo, hi))) d = 0.5 * (lo + hi);
        const double f = static_top_force(d) - force;
        converged = std::abs(f) <= 1e-12 * std::abs(force) || std::abs(hi - lo) <= 1e-15 * std::abs(d);
        if ((f < 0.0) == (f_lo < 0.0)) {
            lo = d, f_lo = f;
            if (side == -1) f_hi *= 0.5;
            side = -1;
        } else {
            hi = d, f_hi = f;
            if (side == 1) f_lo *= 0.5;
            side = 1;
        }
    }
    if (!converged) throw SolverError("preload force: the deflection search did not converge");
    preload_ = d;
}

void SpringElement::reset(double t0) {
    if (!std::isfinite(t0)) throw InvalidParameter("start time", "must be finite");
    const Eigen::Index m = seat_dof_count();
    if (next_x_.size() != m) next_x_ = next_v_ = Eigen::VectorXd::Zero(m);
    if (fitted_) fitted_->start(t0, installed() + next_x_, next_v_);
    else stepper_->start(t0, installed() + next_x_, next_v_);
    outputs_changed();
}

void SpringElement::set_seat_motion(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v) {
    const Eigen::Index m = seat_dof_count();
    if (x.size() != m) throw InvalidParameter("seat displacement", "must have " + std::to_string(m) + " entries");
    if (v.size() != m) throw InvalidParameter("seat velocity", "must have " + std::to_string(m) + " entries");
    if (!x.allFinite()) throw InvalidParameter("seat displacement", "must be finite (got NaN or infinity)");
    if (!v.allFinite()) throw InvalidParameter("seat velocity", "must be finite (got NaN or infinity)");
    next_x_ = x, next_v_ = v;
}

void SpringElement::do_step(double t, double h) {
    // At least a picosecond (issue 20, found by tests/test_fuzz_capi.py): the step's Hermite
    // interpolation divides by h^2, which underflows to 0 for h = 1e-300 (NaN forces); no
    // co-simulation steps that finely. And h must advance the element's time.
    if (!(std::isfinite(h) && h >= 1e-12)) {
        char got[32];
        std::snprintf(got, sizeof got, "%g", h);
        throw InvalidParameter("step size", std::string("must be finite and >= 1e-12 s, got ") + got + " s");
    }
    const double now = time();
    if (!(now + h > now)) throw InvalidParameter("step size", "too small to advance the time " + std::to_string(now) + " s");
    if (!(std::abs(t - now) <= 1e-9 * std::max({1.0, std::abs(now), h})))
        throw InvalidParameter("step start", "must equal the element's time " + std::to_string(now) + " s (got " +
                                                 std::to_string(t) + " s)");
    x_abs_ = next_x_;
    if (top_uz_ >= 0) x_abs_(top_uz_) -= preload_;  // installed() + next_x_, without a temporary
    if (fitted_) fitted_->step(h, x_abs_, next_v_);
    else stepper_->step(h, x_abs_, next_v_);
    outputs_changed();
}

const Eigen::VectorXd& SpringElement::seat_forces() {
    if (!forces_valid_) {
        if (fitted_) fitted_->reactions(forces_);
        else forces_ = stepper_->reactions_now();
        forces_ = -forces_;  // in place: no allocation
        forces_valid_ = true;
    }
    return forces_;
}

const Eigen::MatrixXd& SpringElement::stress() const {
    if (stress_valid_) return stress_out_;
    const Eigen::Index P = point_count(), m = seat_dof_count();
    Eigen::MatrixXd& out = stress_out_;
    out.resize(P, 7);
    stress_valid_ = true;
    if (P == 0) return out;
    Eigen::VectorXd& s = stress_state_;
    s.resize(model_.stress.cols());
    stepper_->free_displacement(q_);
    s.head(m) = stepper_->prescribed_displacement();
    s.tail(s.size() - m) = q_;
    Eigen::VectorXd& c = stress_comp_;
    c.noalias() = model_.stress * s;
    for (Eigen::Index p = 0; p < P; ++p) {
        const double xx = c(6 * p), yy = c(6 * p + 1), zz = c(6 * p + 2), xy = c(6 * p + 3), yz = c(6 * p + 4),
                     zx = c(6 * p + 5);
        out(p, 0) = std::sqrt(0.5 * ((xx - yy) * (xx - yy) + (yy - zz) * (yy - zz) + (zz - xx) * (zz - xx)) +
                              3.0 * (xy * xy + yz * yz + zx * zx));
        out.row(p).tail(6) = c.segment(6 * p, 6).transpose();
    }
    return out;
}

int SpringElement::closed_contacts() const {
    int closed = 0;
    if (fitted_) return closed;
    for (char a : stepper_->active_contacts()) closed += a ? 1 : 0;
    return closed;
}

Eigen::MatrixXd SpringElement::force_jacobian() const {
    if (fitted_) return -fitted_->static_stiffness();
    const PartitionedSystem& S = model_.system;
    Eigen::MatrixXd Kff = S.K_ff, Kfp = S.K_fp, Kpp = S.K_pp;
    const std::vector<char>& active = stepper_->active_contacts();
    for (std::size_t c = 0; c < model_.contacts.size(); ++c) {
        if (!active[c]) continue;
        const GapContact& g = model_.contacts[c];
        const Eigen::VectorXd ap = g.a_prescribed.size() ? g.a_prescribed : Eigen::VectorXd::Zero(Kpp.rows());
        Kff += g.stiffness * g.a_free * g.a_free.transpose();
        Kfp += g.stiffness * g.a_free * ap.transpose();
        Kpp += g.stiffness * ap * ap.transpose();
    }
    if (Kff.rows() == 0) return -Kpp;
    return -(Kpp - Kfp.transpose() * Eigen::PartialPivLU<Eigen::MatrixXd>(Kff).solve(Kfp));
}

ElementState SpringElement::state() const { return {fitted_ ? fitted_->state() : stepper_->state(), next_x_, next_v_}; }

void SpringElement::set_state(const ElementState& s) {
    const Eigen::Index m = seat_dof_count();
    if (s.next_x.size() != m || s.next_v.size() != m || !s.next_x.allFinite() || !s.next_v.allFinite())
        throw InvalidParameter("state", "next seat motion must be finite with one entry per seat DOF");
    if (fitted_) fitted_->set_state(s.stepper);
    else stepper_->set_state(s.stepper);
    next_x_ = s.next_x, next_v_ = s.next_v;
    outputs_changed();
}

// Layout: tag, m, contacts, modal count K, active flags, K (re, im), t0, h, x0, v0, x1, v1,
// next x, next v.
static constexpr double kStateTag = 20260001.0;

std::vector<double> SpringElement::serialize() const {
    const ElementState s = state();
    const Eigen::Index m = seat_dof_count(), K = s.stepper.modal.size();
    std::vector<double> d = {kStateTag, static_cast<double>(m), static_cast<double>(s.stepper.active.size()),
                             static_cast<double>(K)};
    for (char a : s.stepper.active) d.push_back(a ? 1.0 : 0.0);
    for (Eigen::Index j = 0; j < K; ++j) d.push_back(s.stepper.modal(j).real()), d.push_back(s.stepper.modal(j).imag());
    d.push_back(s.stepper.t0), d.push_back(s.stepper.h);
    for (const Eigen::VectorXd* v : {&s.stepper.x0, &s.stepper.v0, &s.stepper.x1, &s.stepper.v1, &s.next_x, &s.next_v})
        d.insert(d.end(), v->data(), v->data() + m);
    return d;
}

void SpringElement::deserialize(const std::vector<double>& d) {
    const Eigen::Index m = seat_dof_count();
    const std::size_t nc = model_.contacts.size();
    if (d.size() < 4 || d[0] != kStateTag || d[1] != static_cast<double>(m) || d[2] != static_cast<double>(nc) ||
        !(d[3] >= 0.0 && d[3] < 1e7))
        throw InvalidParameter("state", "not a state of this model");
    const std::size_t K = static_cast<std::size_t>(d[3]);
    if (d.size() != 4 + nc + 2 * K + 2 + 6 * static_cast<std::size_t>(m))
        throw InvalidParameter("state", "has the wrong length for this model");
    ElementState s;
    std::size_t i = 4;
    for (std::size_t c = 0; c < nc; ++c) s.stepper.active.push_back(d[i++] != 0.0);
    s.stepper.modal.resize(static_cast<Eigen::Index>(K));
    for (std::size_t j = 0; j < K; ++j, i += 2) s.stepper.modal(static_cast<Eigen::Index>(j)) = {d[i], d[i + 1]};
    s.stepper.t0 = d[i++], s.stepper.h = d[i++];
    for (Eigen::VectorXd* v : {&s.stepper.x0, &s.stepper.v0, &s.stepper.x1, &s.stepper.v1, &s.next_x, &s.next_v}) {
        *v = Eigen::Map<const Eigen::VectorXd>(d.data() + i, m);
        i += static_cast<std::size_t>(m);
    }
    set_state(s);
}

}  // namespace coilspring
