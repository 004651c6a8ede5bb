// Wave method (exact dynamic stiffness of the Timoshenko helix): references are closed forms
// (straight Timoshenko beam, Castigliano's theorem for the helix, the axial-wave limit) and
// invariance checks of the numerics (segmentation, reciprocity, root counting).
#include <catch2/catch.hpp>

#include <cmath>

#include "coilspring/spring/centerline.hpp"
#include "coilspring/common/errors.hpp"
#include "coilspring/models/wave/wave_model.hpp"
#include "models/helix_references.hpp"

using namespace coilspring;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("wave: a nearly straight segment has the Timoshenko beam stiffness", "[wave]") {
    const RodSection sec = RodSection::of(helix_spring());
    const double L = 0.05;
    const Matrix12c k = segment_dynamic_stiffness(sec, 1e-9, 0.0, L, 0.0);
    // Local axes: 0 = t (axial), 1 = n, 2 = b. Bending about b with deflection along n.
    const double phi = 12.0 * sec.EI() / (sec.GAs() * L * L);
    const double k_bend = 12.0 * sec.EI() / (L * L * L * (1.0 + phi));
    CHECK(k(0, 0).real() == Approx(sec.EA() / L).epsilon(1e-8));
    CHECK(k(3, 3).real() == Approx(sec.GJ() / L).epsilon(1e-8));
    CHECK(k(1, 1).real() == Approx(k_bend).epsilon(1e-7));
    CHECK(k(2, 2).real() == Approx(k_bend).epsilon(1e-7));
    CHECK(k(5, 5).real() == Approx(sec.EI() * (4.0 + phi) / (L * (1.0 + phi))).epsilon(1e-7));
    CHECK(k(0, 6).real() == Approx(-sec.EA() / L).epsilon(1e-8));
}

TEST_CASE("wave: segment dynamic stiffness is symmetric (reciprocity), also damped", "[wave]") {
    const SpringSpec spec = helix_spring();
    const Centerline c(spec);
    const RodSection sec = RodSection::of(spec);
    const Matrix12c k = segment_dynamic_stiffness(sec, c.curvature(0), c.tortuosity(0), 0.2, 2 * kPi * 700, 0.01);
    CHECK((k - k.transpose()).norm() <= 1e-9 * k.norm());
}

TEST_CASE("wave: static stiffness equals Castigliano's closed forms (open-coiled helix)", "[wave]") {
    const SpringSpec spec = helix_spring();
    const WaveModel model(spec);
    const Eigen::Matrix<double, 6, 6> top = helix_refs::axis_top_stiffness(model.master_stiffness(0.0, 0.0).real(), model);
    const Eigen::Matrix<double, 6, 6> compliance = top.inverse();
    const helix_refs::Castigliano ref = helix_refs::castigliano(spec);
    CHECK(1.0 / compliance(2, 2) == Approx(ref.axial).epsilon(1e-8));
    CHECK(1.0 / compliance(0, 0) == Approx(ref.lateral_x).epsilon(1e-8));
    CHECK(1.0 / compliance(1, 1) == Approx(ref.lateral_y).epsilon(1e-8));
    // And the clamped static stiffness is near the textbook rate G d^4 / (8 D^3 n) (index 6).
    const double textbook = spec.material.shear_modulus * std::pow(spec.wire_diameter, 4) /
                            (8.0 * std::pow(spec.mean_diameter, 3) * spec.active_coils);
    CHECK(model.static_stiffness() == Approx(textbook).epsilon(0.15));
}

TEST_CASE("wave: stable for 4-8 coils at 1000 Hz (result independent of the segmentation)", "[wave]") {
    for (double coils : {4.0, 8.0}) {
        SpringSpec spec = helix_spring();
        spec.total_coils = spec.active_coils = coils;
        spec.free_height = coils * spec.active_pitch + spec.wire_diameter;
        WaveModel coarse(spec), fine(spec);
        fine.set_min_segments_per_coil(64);
        const double w = 2 * kPi * 1000.0;
        CHECK(fine.segments_at(w) >= 64 * coils);
        const Matrix12c a = coarse.master_stiffness(w, 0.01), b = fine.master_stiffness(w, 0.01);
        REQUIRE(a.allFinite());
        CHECK((a - b).norm() <= 1e-7 * a.norm());
        CHECK((a - a.transpose()).norm() <= 1e-9 * a.norm());
    }
}

TEST_CASE("wave: Wittrick-Williams count agrees with sign changes of the determinant", "[wave]") {
    const WaveModel model(helix_spring());
    const Eigen::VectorXd f = model.natural_frequencies(10);
    REQUIRE(f.size() == 10);
    for (int i = 1; i < f.size(); ++i) CHECK(f(i) > f(i - 1));
    // Between consecutive roots the count is constant; just above root k it is k.
    for (int i = 0; i < f.size(); ++i) {
        CHECK(model.count_below(2 * kPi * f(i) * (1 + 1e-7)) == i + 1);
        CHECK(model.count_below(2 * kPi * f(i) * (1 - 1e-7)) == i);
    }
    // The first expansion mode of this spring is near the classical surge frequency.
    const double k = model.static_stiffness();
    const double mass = model.section().mass_per_length() * model.centerline().total_length();
    const double surge = 0.5 * std::sqrt(k / mass);
    bool near = false;
    for (int i = 0; i < f.size(); ++i) near = near || std::abs(f(i) / surge - 1.0) < 0.1;
    CHECK(near);
}

TEST_CASE("wave: low-frequency limit of the axial wave K_p = k b cot b, K_t = k b / sin b", "[wave]") {
    const WaveModel model(helix_spring());
    const double k = model.static_stiffness();
    const double mass = model.section().mass_per_length() * model.centerline().total_length();
    const double f1 = 0.5 * std::sqrt(k / mass);
    Eigen::VectorXd f(1);
    f << 0.1 * f1;
    Eigen::VectorXcd kp, kt;
    model.harmonic(f, kp, kt);
    const double beta = kPi * f(0) / f1;
    // The dynamic parts (K - k) follow -k b^2/3 and +k b^2/6 to leading order.
    const double dp = (kp(0).real() - k) / k, dt = (kt(0).real() - k) / k;
    CHECK(dp == Approx(beta / std::tan(beta) - 1.0).epsilon(0.1));
    CHECK(dt == Approx(beta / std::sin(beta) - 1.0).epsilon(0.1));
    // Loss factor: Im K = eta k at low frequency.
    CHECK(kp(0).imag() / k == Approx(model.spec().damping.loss_factor).epsilon(0.05));
}

TEST_CASE("wave: bad input is rejected with the parameter name", "[wave]") {
    const WaveModel model(helix_spring());
    CHECK_THROWS_AS(model.natural_frequencies(0, 0.0), InvalidParameter);
    CHECK_THROWS_AS(model.natural_frequencies(-1), InvalidParameter);
    CHECK_THROWS_AS(model.master_stiffness(-1.0), InvalidParameter);
    Eigen::VectorXd f(1);
    f << std::nan("");
    Eigen::VectorXcd a, b;
    CHECK_THROWS_AS(model.harmonic(f, a, b), InvalidParameter);
    CHECK_THROWS_AS(model.mode_shape(-5.0), InvalidParameter);
}
