#include <catch2/catch.hpp>
#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/modal/mode_labels.hpp"

using namespace coilspring;

namespace {
// Points along the paper spring's centerline, with a displacement field u(position, theta).
template <class Field>
ModeEnergy classify_field(Field field) {
    const Centerline line(paper_spring());
    const int n = 400;
    Eigen::MatrixXd pos(n, 3), u(n, 3);
    Eigen::VectorXd theta(n), mass = Eigen::VectorXd::Ones(n);
    for (int i = 0; i < n; ++i) {
        theta[i] = line.theta_max() * i / (n - 1);
        pos.row(i) = line.position(theta[i]).transpose();
        const Eigen::Vector3d p = line.position(theta[i]);
        u.row(i) = field(p, theta[i]).transpose();
    }
    return classify_mode(pos, theta, u, mass);
}
}  // namespace

TEST_CASE("mode labels: known movement types", "[modes]") {
    const double H = 0.315;
    // Axial surge: axial displacement with a half sine along the height.
    auto surge = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        return Eigen::Vector3d(0, 0, std::sin(M_PI * p.z() / H));
    });
    CHECK(surge.label == "expansion");
    CHECK(surge.axial == Approx(1.0));
    // Twist: rotation about the axis growing with height.
    auto twist = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        return Eigen::Vector3d(-p.y(), p.x(), 0) * std::sin(M_PI * p.z() / H);
    });
    CHECK(twist.label == "twist");
    CHECK(twist.twist > 0.9);
    // Bending: lateral sway in x growing with height (with the small rotation of a bent beam).
    auto bend = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        return Eigen::Vector3d(std::sin(M_PI * p.z() / H), 0, 0.1 * p.x() * std::cos(M_PI * p.z() / H));
    });
    CHECK(bend.label == "bending");
    CHECK(bend.lateral > 0.9);
    CHECK(bend.axial + bend.twist + bend.lateral == Approx(1.0));
}

TEST_CASE("mode labels: bad input", "[modes]") {
    Eigen::MatrixXd pos = Eigen::MatrixXd::Ones(3, 3), u = Eigen::MatrixXd::Zero(3, 3);
    Eigen::VectorXd theta = Eigen::VectorXd::LinSpaced(3, 0, 1), m = Eigen::VectorXd::Ones(3);
    CHECK_THROWS_AS(classify_mode(pos, theta, u, m), InvalidParameter);  // no energy
    u(0, 0) = 1;
    CHECK_THROWS_AS(classify_mode(pos, theta.head(2), u, m), InvalidParameter);
    m(1) = -1;
    CHECK_THROWS_AS(classify_mode(pos, theta, u, m), InvalidParameter);
}
