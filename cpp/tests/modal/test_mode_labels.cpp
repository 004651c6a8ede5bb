#include <catch2/catch.hpp>
#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/modal/mode_labels.hpp"

using namespace coilspring;

namespace {
// Points along the paper spring's centerline, with a displacement field u(position, theta).
template <class Field>
ModeEnergy classify_field(Field field, double free_begin = -INFINITY, double free_end = INFINITY) {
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
    return classify_mode(pos, theta, u, mass, free_begin, free_end);
}
constexpr double H = 0.315;
}  // namespace

TEST_CASE("mode labels: known movement types", "[modes]") {
    // Axial surge: axial displacement with a half sine along the height. Inside a turn the
    // displacement grows with theta (the turn rises by a pitch p), and the first harmonic of
    // that ramp is exactly a tilt of the fitted rigid body, so the expansion share is not 1:
    // the tilt angle is about the ramp's slope (pi/H cos) p/pi, and its energy share about
    // (p/H)^2 / 2 (2.5 % for p = 70 mm, H = 315 mm; 1.6 % measured with the 0.92-turn windows).
    // Bounded here by (p/H)^2, which a rule that mistook the surge for bending would exceed.
    auto surge = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        return Eigen::Vector3d(0, 0, std::sin(M_PI * p.z() / H));
    });
    CHECK(surge.label == "expansion");
    const double pitch_ratio = paper_spring().active_pitch / H;
    CHECK(surge.lateral > 0.0);
    CHECK(surge.lateral < pitch_ratio * pitch_ratio);
    CHECK(surge.twist < 1e-4);
    CHECK_FALSE(surge.mixed);
    CHECK(surge.windows == 5);  // 4.6 turns of wire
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

TEST_CASE("mode labels: a tilting coil is bending, not expansion", "[modes]") {
    // Every turn rotates about the horizontal x axis through its height: its points move
    // axially, up on one side and down on the other. A rule that looks at the axial
    // component point by point calls this expansion.
    auto tilt = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        const Eigen::Vector3d w(std::sin(M_PI * p.z() / H), 0, 0), r(p.x(), p.y(), 0);
        return w.cross(r);
    });
    CHECK(tilt.label == "bending");
    CHECK(tilt.lateral > 0.9);
    // The axial part of that motion alone (no horizontal component at all) is still a tilt.
    auto axial_tilt = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        return Eigen::Vector3d(0, 0, p.y() * std::sin(M_PI * p.z() / H));
    });
    CHECK(axial_tilt.label == "bending");
    CHECK(axial_tilt.lateral > 0.9);
}

TEST_CASE("mode labels: shares of rigid motions in closed form, mixed flag", "[modes]") {
    // A translation (a along z, b along x) moves every window rigidly: the fit is exact, no
    // rotation, and the shares are a^2 / (a^2 + b^2) and b^2 / (a^2 + b^2).
    auto translate = [&](double a, double b) {
        return classify_field([&](const Eigen::Vector3d&, double) -> Eigen::Vector3d { return {b, 0, a}; });
    };
    const ModeEnergy clear = translate(1.0, 0.8);  // 1 / 1.64 = 0.6098
    CHECK(clear.axial == Approx(1.0 / 1.64).epsilon(1e-12));
    CHECK(clear.lateral == Approx(0.64 / 1.64).epsilon(1e-12));
    CHECK(clear.twist == Approx(0.0).margin(1e-12));
    CHECK(clear.label == "expansion");
    CHECK_FALSE(clear.mixed);
    const ModeEnergy even = translate(1.0, 1.0);
    CHECK(even.axial == Approx(0.5).epsilon(1e-12));
    CHECK(even.mixed);
    const ModeEnergy lateral = translate(0.8, 1.0);
    CHECK(lateral.label == "bending");
    CHECK_FALSE(lateral.mixed);
    // A rigid rotation about the axis: twist, up to the small lateral motion of each window's
    // centre of mass, which is off the axis by the pitch's lean.
    const ModeEnergy spin = classify_field([&](const Eigen::Vector3d& p, double) -> Eigen::Vector3d {
        return {-p.y(), p.x(), 0};
    });
    CHECK(spin.label == "twist");
    CHECK(spin.twist > 0.95);
}

TEST_CASE("mode labels: only the free wire counts", "[modes]") {
    const Centerline line(paper_spring());
    const double b = line.bottom_end_zone_end(), t = line.top_end_zone_begin();
    // Axial surge on the free wire and a large lateral motion on the seat zones outside it.
    auto field = [&](const Eigen::Vector3d& p, double th) -> Eigen::Vector3d {
        if (th <= b || th >= t) return {10.0, 0, 0};
        return {0, 0, std::sin(M_PI * (th - b) / (t - b))};
    };
    const ModeEnergy e = classify_field(field, b, t);
    CHECK(e.label == "expansion");
    CHECK(e.axial > 0.9);
    CHECK(e.windows == 4);  // 3.8 active turns
    CHECK(classify_field(field).label == "bending");  // all of the wire
}

TEST_CASE("mode labels: bad input", "[modes]") {
    Eigen::MatrixXd pos = Eigen::MatrixXd::Ones(3, 3), u = Eigen::MatrixXd::Zero(3, 3);
    Eigen::VectorXd theta = Eigen::VectorXd::LinSpaced(3, 0, 1), m = Eigen::VectorXd::Ones(3);
    CHECK_THROWS_AS(classify_mode(pos, theta, u, m), InvalidParameter);  // no energy
    u(0, 0) = 1;
    CHECK_THROWS_AS(classify_mode(pos, theta.head(2), u, m), InvalidParameter);
    CHECK_THROWS_AS(classify_mode(pos, theta, u, m, 1.0, 0.5), InvalidParameter);   // empty range
    CHECK_THROWS_AS(classify_mode(pos, theta, u, m, 2.0, 3.0), InvalidParameter);   // no point inside
    m(1) = -1;
    CHECK_THROWS_AS(classify_mode(pos, theta, u, m), InvalidParameter);
}
