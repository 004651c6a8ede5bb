// The mass-spring chain: assembly of the partitioned system, damping, contact elements,
// constrained modes, harmonic response and time simulation through the dynamics engine.
#include "coilspring/models/chain/chain_model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "coilspring/spring/classical.hpp"
#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Splits a full N x N chain matrix into the blocks of free (1..N-2) and prescribed (0, N-1) DOFs.
void partition(const Eigen::MatrixXd& full, Eigen::MatrixXd& ff, Eigen::MatrixXd& fp, Eigen::MatrixXd& pp) {
    const Eigen::Index N = full.rows(), n = N - 2;
    ff = full.block(1, 1, n, n);
    fp.resize(n, 2);
    fp.col(0) = full.block(1, 0, n, 1);
    fp.col(1) = full.block(1, N - 1, n, 1);
    pp.resize(2, 2);
    pp << full(0, 0), full(0, N - 1), full(N - 1, 0), full(N - 1, N - 1);
}

// Tridiagonal series-element matrix: element i joins masses i and i+1 with value v.
Eigen::MatrixXd element_matrix(Eigen::Index N, double v) {
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
    for (Eigen::Index i = 0; i + 1 < N; ++i) {
        A(i, i) += v, A(i + 1, i + 1) += v;
        A(i, i + 1) -= v, A(i + 1, i) -= v;
    }
    return A;
}
}  // namespace

ChainModel::ChainModel(const SpringSpec& spec, const ChainOptions& o) {
    const ClassicalFigures fig = classical_figures(spec);  // validates the spec
    // At most 1000 (issue 20): the build (dense modal basis of the exact integrator) costs about
    // n^3, 3 s at 1000 masses and minutes at 5000, and runs without a progress report.
    if (o.n_masses < 3 || o.n_masses > 1000)
        throw InvalidParameter("n_masses", "must be an integer in 3..1000 (at least one free mass; the build cost "
                                           "grows as n^3), got " + std::to_string(o.n_masses));
    if (!std::isfinite(o.rate) || o.rate < 0.0) throw InvalidParameter("rate", "must be > 0 N/m (0 = textbook rate)");
    if (!std::isfinite(o.active_mass) || o.active_mass < 0.0)
        throw InvalidParameter("active_mass", "must be > 0 kg (0 = the active coils' mass)");
    if (!std::isfinite(o.seat_mass)) throw InvalidParameter("seat_mass", "must be >= 0 kg (< 0 = half the end coils)");
    if (!std::isfinite(o.damping_ratio) || o.damping_ratio >= 1.0)
        throw InvalidParameter("damping_ratio", "must be in [0, 1) (< 0 = the spec's modal ratio)");
    if (!std::isfinite(o.contact_stiffness) || o.contact_stiffness < 0.0)
        throw InvalidParameter("contact_stiffness", "must be > 0 N/m (0 = 100 k_i)");

    n_ = o.n_masses;
    const Eigen::Index N = n_;
    rate_ = o.rate > 0.0 ? o.rate : fig.rate_textbook;
    active_mass_ = o.active_mass > 0.0 ? o.active_mass : fig.mass_active;
    seat_mass_ = o.seat_mass >= 0.0 ? o.seat_mass : 0.5 * (fig.mass_total - fig.mass_active);
    k_element_ = (N - 1) * rate_;
    m_node_ = active_mass_ / N;
    ratio_ = o.damping_ratio >= 0.0 ? o.damping_ratio : spec.damping.modal_ratio;
    k_contact_ = o.contact_stiffness > 0.0 ? o.contact_stiffness : 100.0 * k_element_;
    solid_gap_ = fig.travel_to_solid / static_cast<double>(N - 1) - o.contact_tolerance;
    if (!std::isfinite(o.contact_tolerance) || !(solid_gap_ > 0.0))
        throw InvalidParameter("contact_tolerance", "must be finite and below the solid gap per element (" +
                                                        std::to_string(fig.travel_to_solid / (N - 1)) + " m)");
    z_ = Eigen::VectorXd::LinSpaced(N, 0.0, spec.free_height);

    const Eigen::MatrixXd K = element_matrix(N, k_element_);
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(N, N) * m_node_;
    M(0, 0) += seat_mass_, M(N - 1, N - 1) += seat_mass_;
    PartitionedSystem& s = system_;
    partition(K, s.K_ff, s.K_fp, s.K_pp);
    partition(M, s.M_ff, s.M_fp, s.M_pp);
    const Eigen::Index n = N - 2;

    modal_damping_ = o.damping_model == ChainOptions::DampingModel::modal;
    build_damping();

    // Element i (masses i, i+1): g = gap0 + u_{i+1} - u_i, u_0 = x_bottom, u_{N-1} = x_top.
    if (!o.element_gaps.empty() && static_cast<Eigen::Index>(o.element_gaps.size()) != N - 1)
        throw InvalidParameter("element_gaps", "must have one gap per element (" + std::to_string(N - 1) + "), got " +
                                                   std::to_string(o.element_gaps.size()));
    gaps_.resize(N - 1);
    for (Eigen::Index i = 0; i + 1 < N; ++i) {
        const double g0 = o.element_gaps.empty() ? solid_gap_ : o.element_gaps[i] - o.contact_tolerance;
        if (!std::isfinite(g0) || !(g0 > 0.0))
            throw InvalidParameter("element_gaps", "each gap less the contact tolerance must be finite and > 0 m");
        gaps_(i) = g0;
        GapContact g;
        g.gap0 = g0;
        g.a_free = Eigen::VectorXd::Zero(n);
        g.a_prescribed = Eigen::VectorXd::Zero(2);
        const auto add = [&](Eigen::Index node, double sign) {
            if (node == 0) g.a_prescribed(bottom) += sign;
            else if (node == N - 1) g.a_prescribed(top) += sign;
            else g.a_free(node - 1) += sign;
        };
        add(i + 1, 1.0);
        add(i, -1.0);
        g.stiffness = k_contact_;
        gap_elements_.push_back(g);
    }
    contact_ = o.contact;
    if (contact_) contacts_ = gap_elements_;
    unloaded_ = system_;
    free_height_ = spec.free_height;
}

void ChainModel::build_damping() {
    PartitionedSystem& s = system_;
    const Eigen::Index N = n_;
    if (!modal_damping_) {
        // Stiffness-proportional dampers with the ratio exact in the first constrained mode
        // (of the unloaded chain; contacts carry no damping).
        const double w1 = 2.0 * std::sqrt(k_element_ / m_node_) * std::sin(kPi / (2.0 * (N - 1)));
        c_element_ = 2.0 * ratio_ / w1 * k_element_;
        partition(element_matrix(N, c_element_), s.C_ff, s.C_fp, s.C_pp);
    } else {
        // C_ff = M Phi diag(2 zeta w) Phi^T M on the constrained modes, acting on q - Psi x_p
        // (Psi = -K_ff^-1 K_fp, the quasi-static shape): C = T^T C_ff T with T = [I, -Psi].
        Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(s.K_ff, s.M_ff);
        const Eigen::MatrixXd& phi = eig.eigenvectors();
        const Eigen::VectorXd w = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
        const Eigen::MatrixXd MPhi = s.M_ff * phi;
        s.C_ff = MPhi * (2.0 * ratio_ * w).asDiagonal() * MPhi.transpose();
        const Eigen::MatrixXd psi = -s.K_ff.llt().solve(s.K_fp);
        s.C_fp = -s.C_ff * psi;
        s.C_pp = psi.transpose() * s.C_ff * psi;
        // Exact zeros outside the chain's band are not needed here: C_ff is dense.
    }
}

double ChainModel::seat_force(const Eigen::VectorXd& q, const Eigen::VectorXd& x_p,
                              const std::vector<char>& closed) const {
    // Compressive force = -R_top, R_p = K_pf q + K_pp x_p - f_c,p (docs/chain.md, engine).
    double r = unloaded_.K_fp.col(top).dot(q) + unloaded_.K_pp.row(top).dot(x_p);
    for (std::size_t c = 0; c < gap_elements_.size(); ++c)
        if (closed[c]) {
            const GapContact& g = gap_elements_[c];
            const double gap = g.gap0 + g.a_free.dot(q) + g.a_prescribed.dot(x_p);
            r -= g.stiffness * (-gap) * g.a_prescribed(top);
        }
    return -r;
}

ChainPreload ChainModel::static_state(const std::string& kind, double value) const {
    if (kind != "displacement" && kind != "force")
        throw InvalidParameter("preload", "the kind must be 'displacement' or 'force', got '" + kind + "'");
    if (!std::isfinite(value) || value <= 0.0) throw InvalidParameter("preload", "must be a compression > 0");
    if (kind == "displacement" && value >= free_height_)
        throw InvalidParameter("preload", "the deflection must be below the free height");
    const auto solve = [&](double d) {
        ChainPreload p;
        p.displacement = d;
        const Eigen::VectorXd x_p = (Eigen::VectorXd(2) << 0.0, -d).finished();
        p.q = static_equilibrium(unloaded_, x_p, gap_elements_);
        std::vector<char> closed(gap_elements_.size(), 0);
        PartitionedSystem lin = unloaded_;  // the tangent: closed contacts as springs
        for (std::size_t c = 0; c < gap_elements_.size(); ++c) {
            const GapContact& g = gap_elements_[c];
            if (g.gap0 + g.a_free.dot(p.q) + g.a_prescribed.dot(x_p) < 0.0) {
                closed[c] = 1;
                p.closed.push_back(static_cast<int>(c));
                lin.K_ff.noalias() += g.stiffness * g.a_free * g.a_free.transpose();
                lin.K_fp.noalias() += g.stiffness * g.a_free * g.a_prescribed.transpose();
                lin.K_pp.noalias() += g.stiffness * g.a_prescribed * g.a_prescribed.transpose();
            }
        }
        p.force = seat_force(p.q, x_p, closed);
        p.tangent_stiffness = condensed_dynamic_stiffness(lin, 0.0, 0.0)(top, top).real();
        return p;
    };
    if (kind == "displacement") return solve(value);
    // Force: Newton on the piecewise-linear, convex (stiffening) force-deflection curve from
    // d = F / k (at or beyond the root): monotone, exact once the active set is the final one.
    double d = value / condensed_dynamic_stiffness(unloaded_, 0.0, 0.0)(top, top).real();
    for (int it = 0; it < 4 * n_ + 10; ++it) {
        ChainPreload p = solve(d);
        const double step = (value - p.force) / p.tangent_stiffness;
        if (std::abs(step) <= 1e-13 * d) return p;
        d += step;
    }
    throw SolverError("chain preload: the force target did not converge");
}

const ChainPreload& ChainModel::apply_preload(const std::string& kind, double value) {
    if (preloaded_) throw InvalidParameter("preload", "is applied once per model");
    preload_ = static_state(kind, value);
    const Eigen::VectorXd x_p = (Eigen::VectorXd(2) << 0.0, -preload_.displacement).finished();
    std::vector<GapContact> open;
    for (std::size_t c = 0; c < gap_elements_.size(); ++c) {
        GapContact g = gap_elements_[c];
        const double gap = g.gap0 + g.a_free.dot(preload_.q) + g.a_prescribed.dot(x_p);
        if (std::binary_search(preload_.closed.begin(), preload_.closed.end(), static_cast<int>(c))) {
            system_.K_ff.noalias() += g.stiffness * g.a_free * g.a_free.transpose();
            system_.K_fp.noalias() += g.stiffness * g.a_free * g.a_prescribed.transpose();
            system_.K_pp.noalias() += g.stiffness * g.a_prescribed * g.a_prescribed.transpose();
        } else {
            g.gap0 = gap;  // the remaining gap, in increments about the installed state
            open.push_back(g);
        }
    }
    contacts_ = contact_ ? open : std::vector<GapContact>{};
    build_damping();
    preloaded_ = true;
    return preload_;
}

double ChainModel::element_damping() const { return c_element_; }

double ChainModel::static_stiffness() const {
    return condensed_dynamic_stiffness(system_, 0.0, 0.0)(top, top).real();
}

ChainModes ChainModel::modes() const {
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(system_.K_ff, system_.M_ff);
    if (eig.info() != Eigen::Success) throw SolverError("chain modes: the eigen solver did not converge");
    const Eigen::Index n = system_.free_count();
    ChainModes m;
    m.frequencies = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() / (2.0 * kPi);
    m.shapes = Eigen::MatrixXd::Zero(n + 2, n);
    m.shapes.middleRows(1, n) = eig.eigenvectors();
    return m;
}

HarmonicStiffness ChainModel::harmonic(const Eigen::VectorXd& frequencies_hz, double loss_factor, bool use_viscous,
                                       const ProgressCallback& progress) const {
    return harmonic_stiffness(system_, frequencies_hz, loss_factor, top, bottom, use_viscous, progress);
}

SimulationOutput ChainModel::simulate(std::shared_ptr<const Excitation> top_motion,
                                      const SimulationOptions& options) const {
    std::vector<Drive> drives;
    if (top_motion) drives.push_back(Drive{(Eigen::VectorXd(2) << 0.0, 1.0).finished(), std::move(top_motion)});
    return coilspring::simulate(system_, drives, contacts_, options);
}

}  // namespace coilspring
