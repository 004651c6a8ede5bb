#include "coilspring/modal/modal_stress.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "coilspring/modal/craig_bampton.hpp"
#include "coilspring/common/errors.hpp"
#include "modal/cyclic_peak.hpp"

namespace coilspring {
namespace {

void require_six_rows(const char* name, Eigen::Index rows) {
    if (rows % 6 != 0) throw InvalidParameter(name, "needs 6 rows per point (xx, yy, zz, xy, yz, zx), got " +
                                                        std::to_string(rows) + " rows");
}

double mises(const double* s, Eigen::Index stride) {
    const double xx = s[0], yy = s[stride], zz = s[2 * stride], xy = s[3 * stride], yz = s[4 * stride],
                 zx = s[5 * stride];
    const double d = (xx - yy) * (xx - yy) + (yy - zz) * (yy - zz) + (zz - xx) * (zz - xx);
    return std::sqrt(0.5 * d + 3.0 * (xy * xy + yz * yz + zx * zx));
}

// von Mises bilinear form: vm2(s, s) = sigma_v^2.
double vm2(const Eigen::Matrix<double, 6, 1>& p, const Eigen::Matrix<double, 6, 1>& q) {
    return 0.5 * ((p(0) - p(1)) * (q(0) - q(1)) + (p(1) - p(2)) * (q(1) - q(2)) + (p(2) - p(0)) * (q(2) - q(0))) +
           3.0 * (p(3) * q(3) + p(4) * q(4) + p(5) * q(5));
}

Eigen::Vector3d principal(const Eigen::Matrix<double, 6, 1>& s) {
    Eigen::Matrix3d t;
    t << s(0), s(3), s(5), s(3), s(1), s(4), s(5), s(4), s(2);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(t, Eigen::EigenvaluesOnly);
    const Eigen::Vector3d e = es.eigenvalues();  // ascending
    return {e(2), e(1), e(0)};
}

}  // namespace

Eigen::MatrixXd stress_modes(const SparseMatrix& S, const Eigen::MatrixXd& basis) {
    require_six_rows("stress_operator", S.rows());
    if (S.cols() != basis.rows())
        throw InvalidParameter("displacement_basis", "must have " + std::to_string(S.cols()) +
                                                         " rows (the stress operator's columns), got " +
                                                         std::to_string(basis.rows()));
    return sparse_times_dense(S, basis);
}

Eigen::MatrixXd select_points(const Eigen::MatrixXd& modes, const Eigen::VectorXi& points) {
    require_six_rows("stress_modes", modes.rows());
    const Eigen::Index np = modes.rows() / 6;
    Eigen::MatrixXd out(6 * points.size(), modes.cols());
    for (Eigen::Index p = 0; p < points.size(); ++p) {
        if (points(p) < 0 || points(p) >= np)
            throw InvalidParameter("points", "index " + std::to_string(points(p)) + " outside [0, " +
                                                 std::to_string(np) + ")");
        out.middleRows(6 * p, 6) = modes.middleRows(6 * points(p), 6);
    }
    return out;
}

Eigen::MatrixXd recover_stress(const Eigen::MatrixXd& modes, const Eigen::MatrixXd& states) {
    require_six_rows("stress_modes", modes.rows());
    if (modes.cols() != states.rows())
        throw InvalidParameter("states", "must have " + std::to_string(modes.cols()) + " rows (one per basis vector), got " +
                                             std::to_string(states.rows()));
    return modes * states;
}

Eigen::MatrixXd recovered_von_mises(const Eigen::MatrixXd& c) {
    require_six_rows("components", c.rows());
    const Eigen::Index np = c.rows() / 6;
    Eigen::MatrixXd out(np, c.cols());
    for (Eigen::Index k = 0; k < c.cols(); ++k)
        for (Eigen::Index p = 0; p < np; ++p) out(p, k) = mises(&c(6 * p, k), 1);
    return out;
}

Eigen::MatrixXd recovered_principal(const Eigen::MatrixXd& c) {
    require_six_rows("components", c.rows());
    const Eigen::Index np = c.rows() / 6;
    Eigen::MatrixXd out(3 * np, c.cols());
    for (Eigen::Index k = 0; k < c.cols(); ++k)
        for (Eigen::Index p = 0; p < np; ++p) out.block<3, 1>(3 * p, k) = principal(c.block<6, 1>(6 * p, k));
    return out;
}

namespace {

// The cycle's peaks at each of np points and `columns` frequencies; amplitude(p, k, P, Q) gives
// the state s(phi) = P cos(phi) - Q sin(phi) of point p at column k. Parallel over the columns.
template <class Amplitude>
CyclicStress cyclic_peaks(Eigen::Index np, Eigen::Index columns, int phases, const Amplitude& amplitude) {
    if (phases < 8) throw InvalidParameter("phases", "must be >= 8");
    CyclicStress out;
    out.von_mises.resize(np, columns);
    out.max_principal.resize(np, columns);
    out.min_principal.resize(np, columns);
#pragma omp parallel if (columns * np > 256)
    {
    cyclic_peak::PeakSearch search(phases);
#pragma omp for schedule(static)
    for (Eigen::Index k = 0; k < columns; ++k)
        for (Eigen::Index p = 0; p < np; ++p) {
            Eigen::Matrix<double, 6, 1> P, Q;
            amplitude(p, k, P, Q);
            // sigma_v^2 is a quadratic form in (cos, sin), whose maximum over the cycle is the
            // larger eigenvalue of its 2 x 2 matrix (exact).
            const double aa = vm2(P, P), cc = vm2(Q, Q), bb = vm2(P, Q);
            out.von_mises(p, k) = std::sqrt(std::max(0.0, 0.5 * (aa + cc) + std::hypot(0.5 * (aa - cc), bb)));
            // s(phi + pi) = -s(phi), so the least s3 over the cycle is minus the largest s1.
            const double s1 = search.max_principal(P.data(), Q.data());
            out.max_principal(p, k) = s1;
            out.min_principal(p, k) = -s1;
        }
    }
    return out;
}

}  // namespace

CyclicStress cyclic_stress(const Eigen::MatrixXcd& A, int phases) {
    if (A.rows() % 6 != 0) throw InvalidParameter("amplitudes", "needs 6 rows per point");
    if (!A.allFinite()) throw InvalidParameter("amplitudes", "must be finite");
    return cyclic_peaks(A.rows() / 6, A.cols(), phases,
                        [&](Eigen::Index p, Eigen::Index k, Eigen::Matrix<double, 6, 1>& P, Eigen::Matrix<double, 6, 1>& Q) {
                            for (int c = 0; c < 6; ++c) P(c) = A(6 * p + c, k).real(), Q(c) = -A(6 * p + c, k).imag();
                        });
}

CyclicStress cyclic_stress_of_states(const Eigen::Ref<const Eigen::MatrixXd>& modes,
                                     const Eigen::Ref<const Eigen::MatrixXcd>& states, int phases) {
    require_six_rows("stress_modes", modes.rows());
    if (modes.cols() != states.rows())
        throw InvalidParameter("states", "must have " + std::to_string(modes.cols()) +
                                             " rows (one per stress mode), got " + std::to_string(states.rows()));
    // Two real products (the modes are real): A = modes states = re + i im.
    if (!modes.allFinite()) throw InvalidParameter("stress_modes", "must be finite");
    const Eigen::MatrixXd re = modes * states.real(), im = modes * states.imag();
    if (!re.allFinite() || !im.allFinite()) throw InvalidParameter("states", "must be finite");
    return cyclic_peaks(modes.rows() / 6, states.cols(), phases,
                        [&](Eigen::Index p, Eigen::Index k, Eigen::Matrix<double, 6, 1>& P, Eigen::Matrix<double, 6, 1>& Q) {
                            P = re.block<6, 1>(6 * p, k);
                            Q = -im.block<6, 1>(6 * p, k);
                        });
}

}  // namespace coilspring
