#include "coilspring/modal/mode_labels.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

ModeEnergy classify_mode(const Eigen::MatrixXd& positions, const Eigen::VectorXd& theta,
                         const Eigen::MatrixXd& translations, const Eigen::VectorXd& masses) {
    const Eigen::Index n = positions.rows();
    if (positions.cols() != 3 || translations.cols() != 3)
        throw InvalidParameter("positions", "positions and translations must have 3 columns");
    if (theta.size() != n || translations.rows() != n || masses.size() != n)
        throw InvalidParameter("theta", "positions, theta, translations and masses must have the same length");
    if (n == 0) throw InvalidParameter("positions", "need at least one point");
    if (!masses.allFinite() || (masses.array() < 0.0).any())
        throw InvalidParameter("masses", "must be finite and >= 0");
    if (!translations.allFinite()) throw InvalidParameter("translations", "must be finite");

    // Tangential component (about the spring axis) at every point; points on the axis add none.
    std::vector<double> tangential(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const double rx = positions(i, 0), ry = positions(i, 1), r = std::hypot(rx, ry);
        tangential[i] = r > 0.0 ? (-ry * translations(i, 0) + rx * translations(i, 1)) / r : 0.0;
    }

    // Mass-weighted average of the tangential component over one turn (theta +- pi) around
    // each point, with prefix sums over the points sorted by theta.
    std::vector<Eigen::Index> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return theta[a] < theta[b]; });
    std::vector<double> sorted_theta(n), sum_m(n + 1, 0.0), sum_mt(n + 1, 0.0);
    for (Eigen::Index k = 0; k < n; ++k) {
        const Eigen::Index i = order[k];
        sorted_theta[k] = theta[i];
        sum_m[k + 1] = sum_m[k] + masses[i];
        sum_mt[k + 1] = sum_mt[k] + masses[i] * tangential[i];
    }

    double axial = 0.0, horizontal = 0.0, twist = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
        const Eigen::Index i = order[k];
        const double m = masses[i];
        const auto lo = std::lower_bound(sorted_theta.begin(), sorted_theta.end(), theta[i] - kPi) - sorted_theta.begin();
        const auto hi = std::upper_bound(sorted_theta.begin(), sorted_theta.end(), theta[i] + kPi) - sorted_theta.begin();
        const double window_mass = sum_m[hi] - sum_m[lo];
        const double mean_t = window_mass > 0.0 ? (sum_mt[hi] - sum_mt[lo]) / window_mass : 0.0;
        axial += m * translations(i, 2) * translations(i, 2);
        horizontal += m * (translations(i, 0) * translations(i, 0) + translations(i, 1) * translations(i, 1));
        twist += m * mean_t * mean_t;
    }
    twist = std::min(twist, horizontal);  // the average cannot carry more energy than the motion itself
    const double total = axial + horizontal;
    if (!(total > 0.0)) throw InvalidParameter("translations", "the mode has no kinetic energy (all zero)");

    ModeEnergy e;
    e.axial = axial / total;
    e.twist = twist / total;
    e.lateral = (horizontal - twist) / total;
    if (e.axial >= e.twist && e.axial >= e.lateral) e.label = "expansion";
    else if (e.twist >= e.lateral) e.label = "twist";
    else e.label = "bending";
    return e;
}

}  // namespace coilspring
