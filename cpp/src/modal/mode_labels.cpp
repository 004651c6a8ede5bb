#include "coilspring/modal/mode_labels.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
constexpr double kTwoPi = 6.28318530717958647692;

// Sums of one window for the rigid-body fit.
struct Window {
    double mass = 0.0;
    Eigen::Vector3d first = Eigen::Vector3d::Zero();     // sum m x
    Eigen::Vector3d momentum = Eigen::Vector3d::Zero();  // sum m u
};
}  // namespace

ModeEnergy classify_mode(const Eigen::MatrixXd& positions, const Eigen::VectorXd& theta,
                         const Eigen::MatrixXd& translations, const Eigen::VectorXd& masses, double free_begin,
                         double free_end) {
    const Eigen::Index n = positions.rows();
    if (positions.cols() != 3 || translations.cols() != 3)
        throw InvalidParameter("positions", "positions and translations must have 3 columns");
    if (theta.size() != n || translations.rows() != n || masses.size() != n)
        throw InvalidParameter("theta", "positions, theta, translations and masses must have the same length");
    if (n == 0) throw InvalidParameter("positions", "need at least one point");
    if (!masses.allFinite() || (masses.array() < 0.0).any())
        throw InvalidParameter("masses", "must be finite and >= 0");
    if (!translations.allFinite()) throw InvalidParameter("translations", "must be finite");
    if (!positions.allFinite() || !theta.allFinite()) throw InvalidParameter("positions", "must be finite");
    if (std::isnan(free_begin) || std::isnan(free_end) || !(free_begin < free_end))
        throw InvalidParameter("free_begin", "the free wire range must satisfy free_begin < free_end");

    std::vector<Eigen::Index> free;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index i = 0; i < n; ++i)
        if (theta[i] > free_begin && theta[i] < free_end) {
            free.push_back(i);
            lo = std::min(lo, theta[i]);
            hi = std::max(hi, theta[i]);
        }
    if (free.empty()) throw InvalidParameter("theta", "no point lies on the free wire (free_begin < theta < free_end)");

    // Equal windows of about one turn over the free points' theta span.
    const double span = hi - lo;
    const int nw = std::max(1, static_cast<int>(std::lround(span / kTwoPi)));
    const double width = span > 0.0 ? span / nw : 1.0;
    auto window_of = [&](double th) { return std::min(nw - 1, static_cast<int>((th - lo) / width)); };

    // First pass: mass, centre of mass and mean translation of each window.
    std::vector<Window> w(nw);
    for (Eigen::Index i : free) {
        Window& s = w[window_of(theta[i])];
        const double m = masses[i];
        s.mass += m;
        s.first += m * positions.row(i).transpose();
        s.momentum += m * translations.row(i).transpose();
    }
    // Second pass: inertia tensor J about the centre and angular momentum h = sum m r x (u - T).
    std::vector<Eigen::Matrix3d> inertia(nw, Eigen::Matrix3d::Zero());
    std::vector<Eigen::Vector3d> angular(nw, Eigen::Vector3d::Zero());
    for (Eigen::Index i : free) {
        const int k = window_of(theta[i]);
        const Window& s = w[k];
        if (!(s.mass > 0.0)) continue;
        const double m = masses[i];
        const Eigen::Vector3d r = positions.row(i).transpose() - s.first / s.mass;
        const Eigen::Vector3d du = translations.row(i).transpose() - s.momentum / s.mass;
        inertia[k] += m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
        angular[k] += m * r.cross(du);
    }

    double expansion = 0.0, twist = 0.0, bending = 0.0;
    for (int k = 0; k < nw; ++k) {
        const Window& s = w[k];
        if (!(s.mass > 0.0)) continue;
        const Eigen::Vector3d T = s.momentum / s.mass;
        // J W = h, least squares: a window on a straight line has a singular J (no rotation
        // about that line can be seen), so the pseudo-inverse drops such directions.
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia[k]);
        const Eigen::Vector3d lam = eig.eigenvalues();
        const double cut = 1e-12 * std::max(lam.cwiseAbs().maxCoeff(), 0.0);
        Eigen::Vector3d coef = eig.eigenvectors().transpose() * angular[k];
        for (int j = 0; j < 3; ++j) coef[j] = lam[j] > cut && lam[j] > 0.0 ? coef[j] / lam[j] : 0.0;
        const Eigen::Vector3d W = eig.eigenvectors() * coef;
        const Eigen::Matrix3d& J = inertia[k];
        const Eigen::Vector2d wh(W.x(), W.y());
        expansion += s.mass * T.z() * T.z();
        twist += J(2, 2) * W.z() * W.z();
        bending += s.mass * (T.x() * T.x() + T.y() * T.y()) + wh.dot(J.topLeftCorner<2, 2>() * wh);
    }
    const double total = expansion + twist + bending;
    if (!(total > 0.0)) throw InvalidParameter("translations", "the mode has no kinetic energy on the free wire (all zero)");

    ModeEnergy e;
    e.axial = expansion / total;
    e.twist = twist / total;
    e.lateral = bending / total;
    e.windows = nw;
    if (e.axial >= e.twist && e.axial >= e.lateral) e.label = "expansion";
    else if (e.twist >= e.lateral) e.label = "twist";
    else e.label = "bending";
    e.mixed = std::max({e.axial, e.twist, e.lateral}) < kMixedBelow;
    return e;
}

}  // namespace coilspring
