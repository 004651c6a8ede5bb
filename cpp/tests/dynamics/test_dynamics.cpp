// Dynamics engine against closed-form answers: one-mass systems, a penalty stop, energy.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"
#include "dynamics/one_mass_system.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;
namespace {
constexpr double kPi = 3.14159265358979323846;

using test::one_mass;

// A fixed-fixed chain of n free masses (K tridiagonal), no prescribed DOFs.
PartitionedSystem free_chain(int n, double m, double k) {
    PartitionedSystem s;
    s.M_ff = m * Eigen::MatrixXd::Identity(n, n);
    s.K_ff = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
        s.K_ff(i, i) = 2 * k;
        if (i + 1 < n) s.K_ff(i, i + 1) = s.K_ff(i + 1, i) = -k;
    }
    s.K_pp.resize(0, 0);
    return s;
}

// These tests are about the CVODE integrator: pin it (the default is Method::automatic).
SimulationOptions cvode_options() {
    SimulationOptions o;
    o.method = Method::bdf;
    return o;
}

Drive drive_top(std::shared_ptr<const Excitation> e) { return Drive{(Eigen::VectorXd(2) << 0.0, 1.0).finished(), e}; }
}  // namespace

TEST_CASE("excitation derivatives agree with finite differences", "[dynamics]") {
    std::vector<std::shared_ptr<Excitation>> cases{
        std::make_shared<SineExcitation>(SineExcitation::Law::linear, 2e-3, 1.0, 200.0, 2.0, -0.01, 0.3),
        std::make_shared<SineExcitation>(SineExcitation::Law::log, 1e-3, 2.0, 100.0, 1.5),
        std::make_shared<SteppedSineExcitation>(1e-3, std::vector<double>{5.0, 7.0}, 0.5),
    };
    Eigen::VectorXd ts = Eigen::VectorXd::LinSpaced(400, 0.0, 1.0);
    Eigen::VectorXd ss = (2 * kPi * 3.0 * ts).array().sin();
    cases.push_back(std::make_shared<SampledExcitation>(ts, ss));
    for (const auto& e : cases) {
        for (double t : {0.11, 0.37, 0.71, 0.93}) {
            const double h = 1e-6;
            const MotionSample a = e->at(t - h), b = e->at(t), c = e->at(t + h);
            CHECK(b.velocity == Approx((c.value - a.value) / (2 * h)).epsilon(1e-5).margin(1e-9));
            CHECK(b.acceleration == Approx((c.velocity - a.velocity) / (2 * h)).epsilon(1e-4).margin(1e-6));
        }
    }
    // The sweep passes its end frequency at the end and its phase has phi' = f.
    SineExcitation lin(SineExcitation::Law::linear, 1.0, 1.0, 200.0, 20.0);
    CHECK(lin.frequency(20.0) == Approx(200.0));
    CHECK((lin.phase(10.0 + 1e-5) - lin.phase(10.0 - 1e-5)) / 2e-5 == Approx(lin.frequency(10.0)));
    SineExcitation lg(SineExcitation::Law::log, 1.0, 1.0, 100.0, 4.0);
    CHECK(lg.frequency(2.0) == Approx(10.0));
    CHECK((lg.phase(3.0 + 1e-6) - lg.phase(3.0 - 1e-6)) / 2e-6 == Approx(lg.frequency(3.0)).epsilon(1e-6));
    // The spline reproduces the sampled sine between the samples.
    const SampledExcitation& sp = static_cast<const SampledExcitation&>(*cases.back());
    CHECK(sp.at(0.5012).value == Approx(std::sin(2 * kPi * 3.0 * 0.5012)).margin(1e-6));
}

TEST_CASE("a sine's motion at a step's nodes equals its motion at each time", "[dynamics]") {
    // at_times() from one sine and cosine by angle addition against at(): both round the phase
    // 2 pi phi(t) (up to 2 pi 2000 cycles here, 1.3e4 rad) to an ulp, 2.8e-12 rad, so they agree
    // to 1e-11 of amplitude x (2 pi f)^order; the fade-in and phase steps above 1 rad go to at().
    const double f_max = 200.0;
    const SineExcitation cases[] = {
        SineExcitation(SineExcitation::Law::linear, 1e-3, 1.0, f_max, 20.0, -0.05),
        SineExcitation(SineExcitation::Law::log, 1e-3, 1.0, f_max, 20.0),
        SineExcitation(SineExcitation::Law::fixed, 1e-3, f_max, f_max, 20.0),
        SineExcitation(SineExcitation::Law::linear, 1e-3, 1.0, f_max, 20.0, 0.0, 0.5),
    };
    const double w = 2 * kPi * f_max;
    for (const SineExcitation& e : cases)
        for (const double t0 : {0.0, 0.3, 7.31, 13.5, 19.9})
            for (const double h : {1e-5, 2.5e-4, 5e-4, 2e-3}) {
                double t[7];
                for (int i = 0; i < 7; ++i) t[i] = t0 + h * (1.0 - std::cos(kPi * i / 6)) / 2;
                MotionSample out[7];
                e.at_times(t, 7, out);
                for (int i = 0; i < 7; ++i) {
                    const MotionSample m = e.at(t[i]);
                    INFO("t0 = " << t0 << ", h = " << h << ", node " << i);
                    CHECK(std::abs(out[i].value - m.value) <= 1e-11 * 1e-3);
                    CHECK(std::abs(out[i].velocity - m.velocity) <= 1e-11 * 1e-3 * w);
                    CHECK(std::abs(out[i].acceleration - m.acceleration) <= 1e-11 * 1e-3 * w * w);
                }
            }
}

TEST_CASE("excitations reject bad parameters by name", "[dynamics]") {
    using L = SineExcitation::Law;
    CHECK_THROWS_WITH(SineExcitation(L::linear, 1e-3, -1.0, 10.0, 1.0), Contains("f_start"));
    CHECK_THROWS_WITH(SineExcitation(L::fixed, 1e-3, 5.0, 0.0, 0.0), Contains("duration"));
    CHECK_THROWS_WITH(SineExcitation(L::fixed, NAN, 5.0, 0.0, 1.0), Contains("amplitude"));
    CHECK_THROWS_WITH(SineExcitation(L::fixed, 1.0, 5.0, 0.0, 1.0, 0.0, 2.0), Contains("fade_in"));
    CHECK_THROWS_WITH(SteppedSineExcitation(1.0, {}, 1.0), Contains("frequencies"));
    Eigen::VectorXd t(4), s(4);
    t << 0, 1, 1, 2;
    s << 0, 1, 2, 3;
    CHECK_THROWS_AS(SampledExcitation(t, s), InvalidParameter);
}

TEST_CASE("harmonic condensation of one mass matches the closed form", "[dynamics]") {
    const double m = 2.0, k1 = 3e5, k2 = 1e5, eta = 0.02;
    const PartitionedSystem s = one_mass(m, k1, k2);
    Eigen::VectorXd f(3);
    f << 0.0, 30.0, 120.0;
    const HarmonicStiffness h = harmonic_stiffness(s, f, eta, 1, 0);
    for (int i = 0; i < 3; ++i) {
        const double w = 2 * kPi * f(i);
        const std::complex<double> a(1.0, eta);
        const std::complex<double> denom = (k1 + k2) * a - w * w * m;
        const std::complex<double> kp = k2 * a - k2 * a * k2 * a / denom, kt = k1 * a * k2 * a / denom;
        CHECK(std::abs(h.point(i) - kp) < 1e-9 * std::abs(kp));
        CHECK(std::abs(h.transfer(i) - kt) < 1e-9 * std::abs(kt));
    }
    CHECK(h.point(0).real() == Approx(k1 * k2 / (k1 + k2)));  // static: springs in series
    const Eigen::MatrixXcd D = condensed_dynamic_stiffness(s, 0.0, 0.0);
    CHECK(D(1, 1).real() == Approx(k1 * k2 / (k1 + k2)));
    CHECK(-D(0, 1).real() == Approx(k1 * k2 / (k1 + k2)));
    CHECK_THROWS_WITH(harmonic_stiffness(s, f, eta, 2, 0), Contains("top"));
    CHECK_THROWS_WITH(harmonic_stiffness(s, f, -1.0, 1, 0), Contains("loss_factor"));
}

TEST_CASE("driven one-mass system follows the exact solution", "[dynamics]") {
    const double m = 1.5, k1 = 2e5, k2 = 1e5, A = 1e-3, fr = 40.0;
    const PartitionedSystem s = one_mass(m, k1, k2);
    auto sine = std::make_shared<SineExcitation>(SineExcitation::Law::fixed, A, fr, fr, 0.25);
    SimulationOptions o = cvode_options();
    o.rtol = 1e-10;
    o.sample_rate = 2000.0;
    o.store_states = true;
    const SimulationOutput out = simulate(s, {drive_top(sine)}, {}, o);
    const double w = 2 * kPi * fr, wn = std::sqrt((k1 + k2) / m), psi = k2 / (k1 + k2);
    const double C = k2 * A / ((k1 + k2) - m * w * w), D = (psi * A * w - C * w) / wn;
    double worst = 0.0;
    for (Eigen::Index i = 0; i < out.t.size(); ++i) {
        const double t = out.t(i);
        const double q = C * std::sin(w * t) + D * std::sin(wn * t);
        worst = std::max(worst, std::abs(out.states(i, 0) - q));
        // Reactions: top = k2 (x - q), bottom = -k1 q (the force the bottom support applies).
        CHECK(out.reactions(i, 1) == Approx(k2 * (A * std::sin(w * t) - out.states(i, 0))).margin(1e-6));
        CHECK(out.reactions(i, 0) == Approx(-k1 * out.states(i, 0)).margin(1e-6));
    }
    CHECK(worst < 1e-7 * A);  // global error over 10 periods, measured 4.3e-8 A (dense and reduced)
    CHECK(out.t.size() == 501);
    CHECK(out.stats.steps > 0);
    CHECK(out.stats.jacobian == "reduced");
}

TEST_CASE("mass dropping on a penalty stop: contact time pi sqrt(m/kN), restitution 1", "[dynamics]") {
    // A free mass (no spring) moving at -v0 towards a stop gap0 away: g = gap0 + q.
    const double m = 0.8, kN = 5e6, v0 = 0.3, gap0 = 2e-3;
    PartitionedSystem s;
    s.M_ff = Eigen::MatrixXd::Constant(1, 1, m);
    s.K_ff = Eigen::MatrixXd::Zero(1, 1);
    s.K_pp.resize(0, 0);
    GapContact stop{gap0, Eigen::VectorXd::Ones(1), Eigen::VectorXd(), kN};
    SimulationOptions o = cvode_options();
    o.rtol = 1e-9;
    o.atol_displacement = 1e-12;
    o.atol_velocity = 1e-10;
    o.duration = 0.03;
    o.sample_rate = 10000.0;
    o.store_states = true;
    o.initial_displacement = Eigen::VectorXd::Zero(1);
    o.initial_velocity = Eigen::VectorXd::Constant(1, -v0);
    const SimulationOutput out = simulate(s, {}, {stop}, o);
    REQUIRE(out.events.size() == 2);
    CHECK(out.events[0].closing);
    CHECK_FALSE(out.events[1].closing);
    CHECK(out.events[0].element == 0);
    CHECK(out.events[0].time == Approx(gap0 / v0).epsilon(1e-7));
    const double duration = out.events[1].time - out.events[0].time;
    CHECK(duration == Approx(kPi * std::sqrt(m / kN)).epsilon(1e-6));
    const double v_after = out.velocities(out.t.size() - 1, 0);
    CHECK(v_after / v0 == Approx(1.0).epsilon(1e-6));  // restitution 1 (no damping)
    CHECK(out.stats.restarts == 2);
}

TEST_CASE("undamped free vibration conserves energy to the tolerance; band equals dense", "[dynamics]") {
    // 12 masses, highest mode 285 Hz: 0.5 s is about 140 of its periods.
    const int n = 12;
    const double m = 0.5, k = 4e5;
    const PartitionedSystem s = free_chain(n, m, k);
    SimulationOptions o = cvode_options();
    o.duration = 0.5;
    o.sample_rate = 1000.0;
    o.store_states = true;
    o.initial_displacement = Eigen::VectorXd::LinSpaced(n, 1e-3, -5e-4);
    o.initial_velocity = Eigen::VectorXd::Zero(n);
    o.jacobian = JacobianKind::band;
    const auto energy = [&](const SimulationOutput& r, Eigen::Index i) {
        const Eigen::VectorXd q = r.states.row(i).transpose(), v = r.velocities.row(i).transpose();
        return 0.5 * v.dot(s.M_ff * v) + 0.5 * q.dot(s.K_ff * q);
    };
    const auto drift = [&](const SimulationOutput& r) {
        double worst = 0.0;
        for (Eigen::Index i = 0; i < r.t.size(); ++i) worst = std::max(worst, std::abs(energy(r, i) / energy(r, 0) - 1.0));
        return worst;
    };
    o.rtol = 1e-8;
    const SimulationOutput band = simulate(s, {}, {}, o);
    CHECK(band.stats.jacobian == "band(1,3)");  // no damping: v_i' depends on q_{i-1..i+1} only
    const double drift_8 = drift(band);
    o.rtol = 1e-10;
    const double drift_10 = drift(simulate(s, {}, {}, o));
    o.rtol = 1e-8;
    o.method = Method::adams;
    const double drift_adams = drift(simulate(s, {}, {}, o));
    INFO("energy drift: BDF rtol 1e-8 " << drift_8 << ", 1e-10 " << drift_10 << "; Adams 1e-8 " << drift_adams);
    // BDF loses a little energy each step (numerical damping): about 1e-7 per period of the
    // highest mode at rtol 1e-8 here, i.e. O(rtol), and it shrinks with the tolerance.
    CHECK(drift_8 < 140 * 20 * 1e-8);
    CHECK(drift_10 < drift_8 / 10);
    CHECK(drift_adams < 140 * 2 * 1e-8);
    o.method = Method::bdf;
    o.jacobian = JacobianKind::dense;
    const SimulationOutput dense = simulate(s, {}, {}, o);
    CHECK(dense.stats.jacobian == "dense");
    CHECK((dense.states - band.states).cwiseAbs().maxCoeff() < 1e-6 * 1e-3);
    o.jacobian = JacobianKind::reduced;
    const SimulationOutput reduced = simulate(s, {}, {}, o);
    CHECK(reduced.stats.jacobian == "reduced");
    CHECK((reduced.states - band.states).cwiseAbs().maxCoeff() < 1e-6 * 1e-3);
    o.jacobian = JacobianKind::automatic;
    CHECK(simulate(s, {}, {}, o).stats.jacobian == "reduced");
}

TEST_CASE("integrator failures name the CVODE flag and the time reached", "[dynamics]") {
    const PartitionedSystem s = one_mass(1.0, 1e5, 1e5);
    auto sine = std::make_shared<SineExcitation>(SineExcitation::Law::fixed, 1e-3, 50.0, 50.0, 1.0, -2e-3);
    SimulationOptions o = cvode_options();
    o.max_steps = 20;
    CHECK_THROWS_WITH(simulate(s, {drive_top(sine)}, {}, o), Contains("CV_TOO_MUCH_WORK") && Contains("t = "));
    o = cvode_options();
    o.rtol = 1e-17;
    o.atol_displacement = 1e-30;
    o.atol_velocity = 1e-30;
    CHECK_THROWS_WITH(simulate(s, {drive_top(sine)}, {}, o), Contains("CV_TOO_MUCH_ACC") && Contains("t = "));
    o = cvode_options();
    o.rtol = 0.0;
    CHECK_THROWS_WITH(simulate(s, {drive_top(sine)}, {}, o), Contains("rtol"));
    o = cvode_options();
    o.progress = [](double fraction, const std::string&) { return fraction < 0.5; };
    CHECK_THROWS_AS(simulate(s, {drive_top(sine)}, {}, o), Cancelled);
    PartitionedSystem bad = s;
    bad.K_fp.resize(1, 3);
    CHECK_THROWS_WITH(simulate(bad, {drive_top(sine)}, {}, SimulationOptions{}), Contains("K_fp"));
    GapContact weak{1e-3, Eigen::VectorXd::Ones(1), Eigen::VectorXd(), -1.0};
    CHECK_THROWS_WITH(simulate(s, {drive_top(sine)}, {weak}, SimulationOptions{}), Contains("contacts[0].stiffness"));
}

TEST_CASE("preloaded start is the static equilibrium, contacts included", "[dynamics]") {
    // Top pushed down by 3 mm; a stop closes when q < -1 mm: equilibrium with the stop active.
    const double k1 = 1e5, k2 = 1e5, kN = 1e7;
    const PartitionedSystem s = one_mass(1.0, k1, k2);
    GapContact stop{1e-3, Eigen::VectorXd::Ones(1), Eigen::VectorXd(), kN};
    Eigen::VectorXd x(2);
    x << 0.0, -3e-3;
    const Eigen::VectorXd q = static_equilibrium(s, x, {stop});
    // (k1 + k2 + kN) q = k2 x_top - kN gap0
    CHECK(q(0) == Approx((k2 * -3e-3 - kN * 1e-3) / (k1 + k2 + kN)));
    x(1) = -1e-3;
    CHECK(static_equilibrium(s, x, {stop})(0) == Approx(-0.5e-3));
}
