// Checks of the partitioned system, static equilibrium with contacts (active set) and the
// generic harmonic condensation on the prescribed DOFs.
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"
#include "dynamics/dynamics_internal.hpp"

namespace coilspring {
namespace {

void check_block(const char* name, Eigen::MatrixXd& block, Eigen::Index rows, Eigen::Index cols, bool may_be_empty) {
    if (may_be_empty && block.size() == 0) {
        block = Eigen::MatrixXd::Zero(rows, cols);
        return;
    }
    if (block.rows() != rows || block.cols() != cols)
        throw InvalidParameter(name, "must be " + std::to_string(rows) + " x " + std::to_string(cols) + ", got " +
                                         std::to_string(block.rows()) + " x " + std::to_string(block.cols()));
    if (!block.allFinite()) throw InvalidParameter(name, "must be finite (no NaN or inf)");
}

}  // namespace

void PartitionedSystem::validate() {
    const Eigen::Index n = K_ff.rows(), m = K_pp.rows();
    if (n == 0) throw InvalidParameter("K_ff", "the system needs at least one free DOF");
    check_block("K_ff", K_ff, n, n, false);
    check_block("M_ff", M_ff, n, n, false);
    check_block("C_ff", C_ff, n, n, true);
    check_block("K_fp", K_fp, n, m, true);
    check_block("M_fp", M_fp, n, m, true);
    check_block("C_fp", C_fp, n, m, true);
    check_block("K_pp", K_pp, m, m, true);
    check_block("M_pp", M_pp, m, m, true);
    check_block("C_pp", C_pp, m, m, true);
    if (!M_ff.isApprox(M_ff.transpose(), 1e-10) || !K_ff.isApprox(K_ff.transpose(), 1e-10))
        throw InvalidParameter("M_ff", "M_ff and K_ff must be symmetric");
}

namespace detail {

void validate_contacts(const std::vector<GapContact>& contacts, Eigen::Index n, Eigen::Index m) {
    for (std::size_t c = 0; c < contacts.size(); ++c) {
        const GapContact& g = contacts[c];
        const std::string name = "contacts[" + std::to_string(c) + "]";
        if (g.a_free.size() != n) throw InvalidParameter(name + ".a_free", "must have one entry per free DOF");
        if (g.a_prescribed.size() != 0 && g.a_prescribed.size() != m)
            throw InvalidParameter(name + ".a_prescribed", "must be empty or have one entry per prescribed DOF");
        if (!std::isfinite(g.gap0)) throw InvalidParameter(name + ".gap0", "must be finite");
        if (!g.a_free.allFinite() || !g.a_prescribed.allFinite())
            throw InvalidParameter(name + ".a_free", "must be finite");
        if (!(g.stiffness > 0.0) || !std::isfinite(g.stiffness))
            throw InvalidParameter(name + ".stiffness", "must be finite and > 0 N/m");
    }
}

double gap_value(const GapContact& g, const Eigen::VectorXd& q, const Eigen::VectorXd& x_p) {
    double value = g.gap0 + g.a_free.dot(q);
    if (g.a_prescribed.size() != 0) value += g.a_prescribed.dot(x_p);
    return value;
}

StaticState static_state(const PartitionedSystem& sys, const Eigen::VectorXd& x_p, const Eigen::VectorXd& v_p,
                         const std::vector<GapContact>& contacts) {
    const Eigen::Index n = sys.free_count();
    std::vector<char> active(contacts.size(), 0);
    const int max_iterations = 2 * static_cast<int>(contacts.size()) + 10;
    for (int iteration = 0; iteration < max_iterations; ++iteration) {
        Eigen::MatrixXd K = sys.K_ff;
        Eigen::MatrixXd coupling = sys.K_fp;  // d(force)/d(x_p) with a minus sign
        Eigen::VectorXd rhs = -(sys.K_fp * x_p);
        for (std::size_t c = 0; c < contacts.size(); ++c) {
            if (!active[c]) continue;
            const GapContact& g = contacts[c];
            K.noalias() += g.stiffness * g.a_free * g.a_free.transpose();
            double g_p = g.gap0;
            if (g.a_prescribed.size() != 0) {
                g_p += g.a_prescribed.dot(x_p);
                coupling.noalias() += g.stiffness * g.a_free * g.a_prescribed.transpose();
            }
            rhs -= g.stiffness * g_p * g.a_free;
        }
        Eigen::LDLT<Eigen::MatrixXd> ldlt(K);
        if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
            ldlt.vectorD().minCoeff() <= 1e-13 * ldlt.vectorD().cwiseAbs().maxCoeff())
            throw SolverError("static equilibrium: the free-DOF stiffness K_ff is singular (the free DOFs need "
                              "a support through the prescribed DOFs or an initial state)");
        Eigen::VectorXd q = ldlt.solve(rhs);
        std::vector<char> now(contacts.size(), 0);
        for (std::size_t c = 0; c < contacts.size(); ++c) now[c] = gap_value(contacts[c], q, x_p) < 0.0;
        if (now == active) {
            StaticState s;
            s.q = q;
            s.v = v_p.size() ? Eigen::VectorXd(-ldlt.solve(coupling * v_p)) : Eigen::VectorXd::Zero(n);
            s.active = active;
            return s;
        }
        active = now;
    }
    throw SolverError("static equilibrium: the contact active set did not settle in " +
                      std::to_string(max_iterations) + " iterations");
}

}  // namespace detail

Eigen::VectorXd static_equilibrium(const PartitionedSystem& system, const Eigen::VectorXd& x_p,
                                   const std::vector<GapContact>& contacts) {
    PartitionedSystem sys = system;
    sys.validate();
    if (x_p.size() != sys.prescribed_count()) throw InvalidParameter("x_p", "must have one entry per prescribed DOF");
    detail::validate_contacts(contacts, sys.free_count(), sys.prescribed_count());
    return detail::static_state(sys, x_p, Eigen::VectorXd(), contacts).q;
}

Eigen::MatrixXcd condensed_dynamic_stiffness(const PartitionedSystem& system, double omega, double loss_factor) {
    PartitionedSystem sys = system;
    sys.validate();
    if (!std::isfinite(omega) || omega < 0.0) throw InvalidParameter("omega", "must be finite and >= 0 rad/s");
    if (!std::isfinite(loss_factor) || loss_factor < 0.0 || loss_factor >= 2.0)
        throw InvalidParameter("loss_factor", "must be in [0, 2)");
    const std::complex<double> hyst(1.0, loss_factor), iw(0.0, omega);
    const double w2 = omega * omega;
    const Eigen::MatrixXcd D_ff = sys.K_ff.cast<std::complex<double>>() * hyst + iw * sys.C_ff - w2 * sys.M_ff;
    const Eigen::MatrixXcd D_fp = sys.K_fp.cast<std::complex<double>>() * hyst + iw * sys.C_fp - w2 * sys.M_fp;
    const Eigen::MatrixXcd D_pp = sys.K_pp.cast<std::complex<double>>() * hyst + iw * sys.C_pp - w2 * sys.M_pp;
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu(D_ff);
    Eigen::MatrixXcd D = D_pp - D_fp.transpose() * lu.solve(D_fp);
    if (!D.allFinite())
        throw SolverError("harmonic condensation: D_ff is singular at omega = " + std::to_string(omega) +
                          " rad/s (an undamped natural frequency)");
    return D;
}

HarmonicStiffness harmonic_stiffness(const PartitionedSystem& system, const Eigen::VectorXd& frequencies_hz,
                                     double loss_factor, Eigen::Index top, Eigen::Index bottom, bool use_viscous,
                                     const ProgressCallback& progress) {
    PartitionedSystem sys = system;
    sys.validate();
    const Eigen::Index m = sys.prescribed_count();
    if (top < 0 || top >= m) throw InvalidParameter("top", "must index a prescribed DOF (0.." + std::to_string(m - 1) + ")");
    if (bottom < -1 || bottom >= m || bottom == top)
        throw InvalidParameter("bottom", "must index another prescribed DOF, or be -1 for none");
    if (!frequencies_hz.allFinite() || (frequencies_hz.size() && frequencies_hz.minCoeff() < 0.0))
        throw InvalidParameter("frequencies", "must be finite and >= 0 Hz");
    if (!std::isfinite(loss_factor) || loss_factor < 0.0 || loss_factor >= 2.0)
        throw InvalidParameter("loss_factor", "must be in [0, 2)");
    if (!use_viscous) {
        sys.C_ff.setZero();
        sys.C_fp.setZero();
        sys.C_pp.setZero();
    }
    HarmonicStiffness out;
    out.frequencies = frequencies_hz;
    out.point.resize(frequencies_hz.size());
    out.transfer.resize(frequencies_hz.size());
    const std::complex<double> hyst(1.0, loss_factor);
    for (Eigen::Index k = 0; k < frequencies_hz.size(); ++k) {
        const double omega = 2.0 * M_PI * frequencies_hz(k);
        const std::complex<double> iw(0.0, omega);
        const double w2 = omega * omega;
        const Eigen::MatrixXcd D_ff = sys.K_ff.cast<std::complex<double>>() * hyst + iw * sys.C_ff - w2 * sys.M_ff;
        const auto column = [&](Eigen::Index p) -> Eigen::VectorXcd {
            return sys.K_fp.col(p).cast<std::complex<double>>() * hyst + iw * sys.C_fp.col(p) - w2 * sys.M_fp.col(p);
        };
        const auto entry = [&](Eigen::Index i, Eigen::Index j) {
            return sys.K_pp(i, j) * hyst + iw * sys.C_pp(i, j) - w2 * sys.M_pp(i, j);
        };
        const Eigen::VectorXcd d_top = column(top);
        const Eigen::VectorXcd x = Eigen::PartialPivLU<Eigen::MatrixXcd>(D_ff).solve(d_top);
        out.point(k) = entry(top, top) - (d_top.transpose() * x)(0);
        out.transfer(k) = bottom < 0 ? 0.0 : -(entry(bottom, top) - (column(bottom).transpose() * x)(0));
        if (!std::isfinite(std::abs(out.point(k))) || !std::isfinite(std::abs(out.transfer(k))))
            throw SolverError("harmonic condensation: D_ff is singular at " + std::to_string(frequencies_hz(k)) +
                              " Hz (an undamped natural frequency)");
        if ((k + 1) % 16 == 0) report_progress(progress, double(k + 1) / double(frequencies_hz.size()), "harmonic");
    }
    return out;
}

}  // namespace coilspring
