#include "coilspring/modal/modal_stress.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <string>
#include <vector>

#include "coilspring/modal/craig_bampton.hpp"
#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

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

// Largest and smallest eigenvalue of the symmetric tensor s (xx yy zz xy yz zx), in closed form
// (trigonometric solution of the characteristic cubic): exact for a simple largest eigenvalue,
// within ~1e-8 of the tensor's deviatoric size when the two largest (smallest) nearly coincide.
void extreme_principal(const double* s, double& largest, double& smallest) {
    const double q = (s[0] + s[1] + s[2]) / 3.0;
    const double a = s[0] - q, b = s[1] - q, c = s[2] - q, xy = s[3], yz = s[4], zx = s[5];
    const double p2 = a * a + b * b + c * c + 2.0 * (xy * xy + yz * yz + zx * zx);
    if (!(p2 > 0.0)) {
        largest = smallest = q;
        return;
    }
    const double p = std::sqrt(p2 / 6.0);
    const double det = a * (b * c - yz * yz) - xy * (xy * c - yz * zx) + zx * (xy * yz - b * zx);
    const double r = std::clamp(det / (2.0 * p * p * p), -1.0, 1.0);
    const double angle = std::acos(r) / 3.0;
    largest = q + 2.0 * p * std::cos(angle);
    smallest = q + 2.0 * p * std::cos(angle + kTwoPi / 3.0);
}

// Brent's maximisation of f on [a, b] (golden section with parabolic steps), from the interior
// point x with value fx; to |dx| <= tol. Returns the largest value seen.
template <class F>
double brent_max(F f, double a, double b, double x, double fx, double tol) {
    constexpr double golden = 0.3819660112501051;
    double w = x, v = x, fw = fx, fv = fx, d = 0.0, e = 0.0;
    for (int it = 0; it < 40; ++it) {
        const double m = 0.5 * (a + b);
        if (std::abs(x - m) <= 2.0 * tol - 0.5 * (b - a)) break;
        bool golden_step = true;
        if (std::abs(e) > tol) {  // parabola through x, w, v (maximising f = minimising -f)
            double r = (x - w) * (fv - fx), q = (x - v) * (fw - fx), p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if (q > 0.0) p = -p;
            q = std::abs(q);
            const double e_old = e;
            e = d;
            if (std::abs(p) < std::abs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
                d = p / q;
                const double u = x + d;
                if (u - a < 2.0 * tol || b - u < 2.0 * tol) d = x < m ? tol : -tol;
                golden_step = false;
            }
        }
        if (golden_step) {
            e = (x < m ? b : a) - x;
            d = golden * e;
        }
        const double u = std::abs(d) >= tol ? x + d : x + (d > 0 ? tol : -tol);
        const double fu = f(u);
        if (fu >= fx) {
            (u < x ? b : a) = x;
            v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
        } else {
            (u < x ? a : b) = u;
            if (fu >= fw || w == x) {
                v = w, fv = fw, w = u, fw = fu;
            } else if (fu >= fv || v == x || v == w) {
                v = u, fv = fu;
            }
        }
    }
    return fx;
}

// Peak over the cycle of the largest principal stress of s(phi) = P cos(phi) - Q sin(phi), from
// N = trig.size() / 2 * 2 samples (trig: cos, sin of the first half cycle's sample phases).
// f(phi) = s1(phi) is the upper envelope of the sinusoids n^T s(phi) n (|n| = 1), so near its
// peak V it stays >= V cos(phi - phi_peak): the sample nearest the peak is >= V cos(pi / N).
// Every sampled local maximum that high is refined by Brent's method on its two neighbours'
// interval, and the largest refined value is the peak (never below V cos(pi / N), and equal to it
// to the refinement tolerance unless the envelope has a second peak between two samples).
// s1(phi + pi) = -s3(phi), so one closed-form eigen solve gives two samples.
double cyclic_max_principal(const Eigen::Matrix<double, 6, 1>& P, const Eigen::Matrix<double, 6, 1>& Q,
                            const std::vector<std::pair<double, double>>& trig, std::vector<double>& v) {
    const int half = static_cast<int>(trig.size()), N = 2 * half;
    v.resize(N);
    for (int k = 0; k < half; ++k) {
        double s[6];
        for (int c = 0; c < 6; ++c) s[c] = P(c) * trig[k].first - Q(c) * trig[k].second;
        double s1, s3;
        extreme_principal(s, s1, s3);
        v[k] = s1;
        v[k + half] = -s3;
    }
    double best = v[0];
    for (int k = 1; k < N; ++k) best = std::max(best, v[k]);
    if (!(best > 0.0)) return std::max(best, 0.0);  // no stress at all (the peak is >= 0)
    auto f = [&](double phi) {
        const double c = std::cos(phi), sn = std::sin(phi);
        double s[6];
        for (int i = 0; i < 6; ++i) s[i] = P(i) * c - Q(i) * sn;
        double s1, s3;
        extreme_principal(s, s1, s3);
        return s1;
    };
    const double threshold = best * std::cos(0.5 * kTwoPi / N), step = kTwoPi / N;
    double peak = best;
    for (int k = 0; k < N; ++k) {
        const double here = v[k], left = v[(k + N - 1) % N], right = v[(k + 1) % N];
        if (here < threshold || here < left || here < right) continue;
        const double phi = step * k;
        peak = std::max(peak, brent_max(f, phi - step, phi + step, phi, here, 1e-6));
    }
    return peak;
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

CyclicStress cyclic_stress(const Eigen::MatrixXcd& A, int phases) {
    if (A.rows() % 6 != 0) throw InvalidParameter("amplitudes", "needs 6 rows per point");
    if (phases < 8) throw InvalidParameter("phases", "must be >= 8");
    const Eigen::Index np = A.rows() / 6;
    // Sample phases of the principal-stress search: `phases` rounded up to even, half a cycle.
    const int half = (phases + 1) / 2;
    std::vector<std::pair<double, double>> trig(half);
    for (int k = 0; k < half; ++k) trig[k] = {std::cos(kTwoPi * k / (2 * half)), std::sin(kTwoPi * k / (2 * half))};
    CyclicStress out;
    out.von_mises.resize(np, A.cols());
    out.max_principal.resize(np, A.cols());
    out.min_principal.resize(np, A.cols());
    const Eigen::Index columns = A.cols();
#pragma omp parallel if (columns * np > 256)
    {
    std::vector<double> samples;
#pragma omp for schedule(static)
    for (Eigen::Index k = 0; k < columns; ++k)
        for (Eigen::Index p = 0; p < np; ++p) {
            // s(phi) = Re(a e^{i phi}) = P cos(phi) - Q sin(phi): sigma_v^2 is a quadratic form in
            // (cos, sin), whose maximum over the cycle is the larger eigenvalue of its 2 x 2 matrix
            // (exact).
            Eigen::Matrix<double, 6, 1> P, Q;
            for (int c = 0; c < 6; ++c) P(c) = A(6 * p + c, k).real(), Q(c) = -A(6 * p + c, k).imag();
            const double aa = vm2(P, P), cc = vm2(Q, Q), bb = vm2(P, Q);
            out.von_mises(p, k) = std::sqrt(std::max(0.0, 0.5 * (aa + cc) + std::hypot(0.5 * (aa - cc), bb)));
            // s(phi + pi) = -s(phi), so the least s3 over the cycle is minus the largest s1.
            const double s1 = cyclic_max_principal(P, Q, trig, samples);
            out.max_principal(p, k) = s1;
            out.min_principal(p, k) = -s1;
        }
    }
    return out;
}

}  // namespace coilspring
