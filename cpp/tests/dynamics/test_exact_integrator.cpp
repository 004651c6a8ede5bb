// The exact integrator (Method::exact) against closed forms and against CVODE at a tight tolerance.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <memory>

#include "dynamics/phi_functions.hpp"
#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"
#include "dynamics/one_mass_system.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;
namespace {
constexpr double kPi = 3.14159265358979323846;
using cplx = std::complex<double>;

using test::one_mass;

// n free masses in a line between two prescribed ends (0 bottom, 1 top), springs k, dampers c
// in parallel with each spring, end masses m_end on the prescribed DOFs.
PartitionedSystem driven_chain(int n, double m, double k, double c, double m_end) {
    const int N = n + 2;  // node 0 bottom, nodes 1..n free, node n + 1 top
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(N, N), C = Eigen::MatrixXd::Zero(N, N), M = Eigen::MatrixXd::Zero(N, N);
    for (int e = 0; e + 1 < N; ++e) {
        K(e, e) += k, K(e + 1, e + 1) += k, K(e, e + 1) -= k, K(e + 1, e) -= k;
        C(e, e) += c, C(e + 1, e + 1) += c, C(e, e + 1) -= c, C(e + 1, e) -= c;
    }
    for (int i = 1; i <= n; ++i) M(i, i) = m;
    M(0, 0) = M(N - 1, N - 1) = m_end;
    PartitionedSystem s;
    const auto part = [&](const Eigen::MatrixXd& X, Eigen::MatrixXd& ff, Eigen::MatrixXd& fp, Eigen::MatrixXd& pp) {
        ff = X.block(1, 1, n, n);
        fp.resize(n, 2), fp.col(0) = X.block(1, 0, n, 1), fp.col(1) = X.block(1, N - 1, n, 1);
        pp.resize(2, 2), pp << X(0, 0), X(0, N - 1), X(N - 1, 0), X(N - 1, N - 1);
    };
    part(K, s.K_ff, s.K_fp, s.K_pp);
    part(C, s.C_ff, s.C_fp, s.C_pp);
    part(M, s.M_ff, s.M_fp, s.M_pp);
    return s;
}

// Coil-contact-like gaps between neighbours: g_i = gap0 + q_{i+1} - q_i (and the end gaps).
std::vector<GapContact> neighbour_gaps(int n, double gap0, double kN) {
    std::vector<GapContact> gaps;
    for (int i = 0; i <= n; ++i) {
        GapContact g{gap0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(2), kN};
        if (i < n) g.a_free(i) += 1.0;
        else g.a_prescribed(1) += 1.0;
        if (i > 0) g.a_free(i - 1) -= 1.0;
        else g.a_prescribed(0) -= 1.0;
        gaps.push_back(g);
    }
    return gaps;
}

Drive drive_top(std::shared_ptr<const Excitation> e) { return Drive{(Eigen::VectorXd(2) << 0.0, 1.0).finished(), e}; }

double max_abs(const Eigen::MatrixXd& x) { return x.cwiseAbs().maxCoeff(); }
}  // namespace

TEST_CASE("phi functions match their closed forms and integral definition", "[exact]") {
    for (const cplx z : {cplx(1e-3, 0), cplx(0.5, 2.0), cplx(-3.9, 0.1), cplx(0, 4.1), cplx(-50, 3), cplx(2, 30),
                         cplx(-1e4, 0), cplx(0, 0)}) {
        cplx phi[7];
        detail::phi_functions(z, 6, phi);
        INFO("z = " << z << ": phi_0 error " << std::abs(phi[0] - std::exp(z)) / std::abs(std::exp(z)));
        CHECK(std::abs(phi[0] - std::exp(z)) <= 1e-14 * std::abs(std::exp(z)));
        if (std::abs(z) > 0.5) {
            CHECK(std::abs(phi[1] - (std::exp(z) - 1.0) / z) <= 1e-13 * std::abs(phi[1]));
            CHECK(std::abs(phi[2] - (std::exp(z) - 1.0 - z) / (z * z)) <= 1e-12 * std::abs(phi[2]));
        }
        // phi_k(z) = int_0^1 e^{(1-s) z} s^(k-1) / (k-1)! ds by composite Simpson on 4000 panels.
        for (int k = 1; k <= 6; ++k) {
            if (std::abs(z) > 10) continue;  // the integrand is a boundary layer there
            const int panels = 4000;
            cplx sum = 0.0;
            double fact = 1.0;
            for (int j = 2; j < k; ++j) fact *= j;
            for (int i = 0; i <= panels; ++i) {
                const double s = double(i) / panels, w = (i == 0 || i == panels) ? 1.0 : (i % 2 ? 4.0 : 2.0);
                sum += w * std::exp((1.0 - s) * z) * std::pow(s, k - 1) / fact;
            }
            sum /= 3.0 * panels;
            INFO("z = " << z << ", k = " << k);
            CHECK(std::abs(phi[k] - sum) <= 1e-10 * std::abs(phi[k]));
        }
    }
}

TEST_CASE("phi functions of small arguments, all modes at once, equal the one-by-one ones", "[exact]") {
    // Modes of a lightly damped system and a step that resolves the fastest (|lambda s| <= 2),
    // with a real mode, a zero and one at the edge of the range; then arguments outside it.
    const std::vector<cplx> lambda = {cplx(-0.01, 1.0), cplx(-0.3, 0.2), cplx(0.0, 0.0), cplx(-0.5, 0.0),
                                      cplx(-0.02, -1.9), cplx(1e-3, 1e-6), cplx(-0.4, 1.95)};
    const long count = static_cast<long>(lambda.size());
    for (const double s : {1.0, 0.37, 1e-4, 0.0}) {
        std::vector<double> re(7 * count), im(7 * count);
        REQUIRE(detail::phi_functions_small(lambda.data(), count, s, 6, re.data(), im.data()));
        for (long j = 0; j < count; ++j) {
            cplx phi[7];
            detail::phi_functions(lambda[j] * s, 6, phi);
            for (int k = 0; k <= 6; ++k) {
                INFO("lambda = " << lambda[j] << ", s = " << s << ", k = " << k);
                // Both are accurate to a few ulps of phi_k (|phi_k| >= 0.3 / k! here): 1e-14 of it.
                CHECK(std::abs(cplx(re[k * count + j], im[k * count + j]) - phi[k]) <= 1e-14 * std::abs(phi[k]));
            }
        }
    }
    std::vector<double> re(7 * 2), im(7 * 2);
    const std::vector<cplx> large = {cplx(-0.01, 1.0), cplx(0.0, 2.5)}, damped = {cplx(-0.01, 1.0), cplx(-0.6, 0.0)};
    CHECK_FALSE(detail::phi_functions_small(large.data(), 2, 1.0, 6, re.data(), im.data()));
    CHECK_FALSE(detail::phi_functions_small(damped.data(), 2, 1.0, 6, re.data(), im.data()));
}

TEST_CASE("exact integrator: driven one-mass system follows the exact solution", "[exact]") {
    const double m = 1.5, k1 = 2e5, k2 = 1e5, A = 1e-3, fr = 40.0;
    const PartitionedSystem s = one_mass(m, k1, k2);
    auto sine = std::make_shared<SineExcitation>(SineExcitation::Law::fixed, A, fr, fr, 0.25);
    SimulationOptions o;
    o.method = Method::exact;
    o.store_states = true;
    const double w = 2 * kPi * fr, wn = std::sqrt((k1 + k2) / m), psi = k2 / (k1 + k2);
    const double C = k2 * A / ((k1 + k2) - m * w * w), D = (psi * A * w - C * w) / wn;
    // 400 Hz output: w dt = 0.63; 100 Hz: w dt = 2.5, where one interpolant per output interval
    // is far outside the tolerance and the steps must be cut into substeps.
    for (const auto& [rate, rtol] : {std::pair{400.0, 1e-6}, {400.0, 1e-9}, {100.0, 1e-6}, {100.0, 1e-9}}) {
        o.sample_rate = rate;
        o.rtol = rtol;
        const SimulationOutput out = simulate(s, {drive_top(sine)}, {}, o);
        REQUIRE(out.t.size() == static_cast<Eigen::Index>(0.25 * rate) + 1);
        double worst = 0.0;
        for (Eigen::Index i = 0; i < out.t.size(); ++i) {
            const double t = out.t(i);
            worst = std::max(worst, std::abs(out.states(i, 0) - (C * std::sin(w * t) + D * std::sin(wn * t))));
            CHECK(out.reactions(i, 1) == Approx(k2 * (A * std::sin(w * t) - out.states(i, 0))).margin(1e-9));
            CHECK(out.reactions(i, 0) == Approx(-k1 * out.states(i, 0)).margin(1e-9));
        }
        INFO(rate << " Hz, rtol " << rtol << ": worst error " << worst / A << " A, steps " << out.stats.steps);
        CHECK(worst < 10 * rtol * A);
        CHECK(out.stats.jacobian == "exact (1 modes)");
    }
}

TEST_CASE("exact integrator: mass on a spring hitting a penalty stop (closed-form contact)", "[exact]") {
    // q = A cos(w1 t) until q = -gap0; in contact k1 + kN about q_c; symmetric exit, restitution 1.
    const double m = 0.8, k1 = 2e4, kN = 5e6, A = 3e-3, gap0 = 2e-3;
    PartitionedSystem s;
    s.M_ff = Eigen::MatrixXd::Constant(1, 1, m);
    s.K_ff = Eigen::MatrixXd::Constant(1, 1, k1);
    s.K_pp.resize(0, 0);
    const GapContact stop{gap0, Eigen::VectorXd::Ones(1), Eigen::VectorXd(), kN};
    SimulationOptions o;
    o.method = Method::exact;
    o.duration = 0.12;
    o.sample_rate = 5000.0;
    o.store_states = true;
    o.initial_displacement = Eigen::VectorXd::Constant(1, A);
    o.initial_velocity = Eigen::VectorXd::Zero(1);
    const SimulationOutput out = simulate(s, {}, {stop}, o);
    const double w1 = std::sqrt(k1 / m), w2 = std::sqrt((k1 + kN) / m);
    const double t_in = std::acos(-gap0 / A) / w1, v_in = -w1 * std::sqrt(A * A - gap0 * gap0);
    const double u0 = -gap0 * k1 / (k1 + kN), phase = std::atan2(v_in / w2, u0);
    const double t_contact = (2 * phase + 2 * kPi) / w2;
    REQUIRE(out.events.size() >= 2);
    CHECK(out.events[0].closing);
    CHECK_FALSE(out.events[1].closing);
    CHECK(out.events[0].time == Approx(t_in).epsilon(1e-10));
    CHECK(out.events[1].time - out.events[0].time == Approx(t_contact).epsilon(1e-9));
    // After the exit the free oscillation has the same amplitude (no damping): restitution 1.
    const Eigen::Index last = out.t.size() - 1;
    const double q = out.states(last, 0), v = out.velocities(last, 0);
    if (out.events.size() == 2) CHECK(std::sqrt(q * q + v * v / (w1 * w1)) == Approx(A).epsilon(1e-9));
    CHECK(out.stats.restarts == static_cast<long>(out.events.size()));
    // At 50 samples per second a whole contact (1.2 ms) lies inside one output interval: the
    // steps must still resolve it, giving the same events at the same times.
    o.sample_rate = 50.0;
    const SimulationOutput coarse = simulate(s, {}, {stop}, o);
    REQUIRE(coarse.events.size() == out.events.size());
    for (std::size_t i = 0; i < out.events.size(); ++i) {
        CHECK(coarse.events[i].closing == out.events[i].closing);
        CHECK(coarse.events[i].time == Approx(out.events[i].time).epsilon(1e-9));
    }
}

TEST_CASE("exact integrator: undamped free vibration keeps its energy to rounding", "[exact]") {
    const int n = 12;
    PartitionedSystem s = driven_chain(n, 0.5, 4e5, 0.0, 0.0);
    s.K_fp.setZero(), s.C_fp.setZero(), s.M_fp.setZero();
    SimulationOptions o;
    o.method = Method::exact;
    o.duration = 0.5;
    o.sample_rate = 1000.0;
    o.store_states = true;
    o.initial_displacement = Eigen::VectorXd::LinSpaced(n, 1e-3, -5e-4);
    o.initial_velocity = Eigen::VectorXd::Zero(n);
    const SimulationOutput r = simulate(s, {}, {}, o);
    const auto energy = [&](Eigen::Index i) {
        const Eigen::VectorXd q = r.states.row(i).transpose(), v = r.velocities.row(i).transpose();
        return 0.5 * v.dot(s.M_ff * v) + 0.5 * q.dot(s.K_ff * q);
    };
    double drift = 0.0;
    for (Eigen::Index i = 0; i < r.t.size(); ++i) drift = std::max(drift, std::abs(energy(i) / energy(0) - 1.0));
    INFO("energy drift " << drift);
    CHECK(drift < 1e-9);  // rounding only: 500 steps of an exact propagator
}

TEST_CASE("exact integrator agrees with CVODE at a tight tolerance: sweep, stepped sine, sampled motion", "[exact]") {
    const int n = 8;
    const PartitionedSystem s = driven_chain(n, 0.4, 3e5, 20.0, 0.1);
    std::vector<std::shared_ptr<const Excitation>> motions = {
        std::make_shared<SineExcitation>(SineExcitation::Law::linear, 1e-3, 5.0, 150.0, 0.4, -2e-3, 0.05),
        std::make_shared<SineExcitation>(SineExcitation::Law::log, 1e-3, 20.0, 200.0, 0.3),
        std::make_shared<SteppedSineExcitation>(1e-3, std::vector<double>{30.0, 60.0, 90.0}, 0.1),
    };
    {
        const int samples = 801;
        Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(samples, 0.0, 0.4), x(samples);
        for (int i = 0; i < samples; ++i) x(i) = 1e-3 * std::sin(2 * kPi * 25 * t(i)) * std::sin(2 * kPi * 3 * t(i));
        motions.push_back(std::make_shared<SampledExcitation>(t, x));
    }
    for (std::size_t k = 0; k < motions.size(); ++k) {
        SimulationOptions o;
        o.sample_rate = 2000.0;
        o.store_states = true;
        o.rtol = 1e-11;
        const SimulationOutput ref = simulate(s, {drive_top(motions[k])}, {}, o);
        o.method = Method::exact;
        o.rtol = 1e-6;
        const SimulationOutput ex = simulate(s, {drive_top(motions[k])}, {}, o);
        REQUIRE(ex.t.size() == ref.t.size());
        const double force_error = max_abs(ex.reactions - ref.reactions) / max_abs(ref.reactions);
        const double state_error = max_abs(ex.states - ref.states) / max_abs(ref.states);
        INFO("motion " << k << ": reactions " << force_error << ", states " << state_error << ", steps "
                       << ex.stats.steps << " (CVODE " << ref.stats.steps << ")");
        CHECK(force_error < 1e-6);
        CHECK(state_error < 1e-6);
    }
}

TEST_CASE("exact integrator with coil contacts agrees with CVODE event by event", "[exact]") {
    const int n = 6;
    const PartitionedSystem s = driven_chain(n, 0.4, 3e5, 5.0, 0.1);
    const auto gaps = neighbour_gaps(n, 1.2e-3, 3e7);
    auto sweep = std::make_shared<SineExcitation>(SineExcitation::Law::linear, 1.5e-3, 60.0, 140.0, 0.15, -6e-3);
    SimulationOptions o;
    o.sample_rate = 4000.0;
    o.rtol = 1e-10;
    o.atol_displacement = 1e-14;
    o.atol_velocity = 1e-11;
    const SimulationOutput ref = simulate(s, {drive_top(sweep)}, gaps, o);
    o.method = Method::exact;
    o.rtol = 1e-8;
    const SimulationOutput ex = simulate(s, {drive_top(sweep)}, gaps, o);
    REQUIRE(ref.events.size() >= 10);
    REQUIRE(ex.events.size() >= 10);
    for (int i = 0; i < 10; ++i) {
        INFO("event " << i);
        CHECK(ex.events[i].element == ref.events[i].element);
        CHECK(ex.events[i].closing == ref.events[i].closing);
        CHECK(ex.events[i].time == Approx(ref.events[i].time).margin(1e-8));
    }
    // Until the first contact the forces agree to the tolerance.
    const Eigen::Index before = static_cast<Eigen::Index>(std::floor(ref.events[0].time * o.sample_rate));
    const double error = max_abs(ex.reactions.topRows(before) - ref.reactions.topRows(before)) /
                         max_abs(ref.reactions.topRows(before));
    CHECK(error < 1e-7);
}

TEST_CASE("exact integrator refuses a free body by name; automatic falls back to BDF", "[exact]") {
    PartitionedSystem s;
    s.M_ff = Eigen::MatrixXd::Constant(1, 1, 0.8);
    s.K_ff = Eigen::MatrixXd::Zero(1, 1);
    s.K_pp.resize(0, 0);
    const GapContact stop{2e-3, Eigen::VectorXd::Ones(1), Eigen::VectorXd(), 5e6};
    SimulationOptions o;
    o.duration = 0.03;
    o.sample_rate = 10000.0;
    o.initial_displacement = Eigen::VectorXd::Zero(1);
    o.initial_velocity = Eigen::VectorXd::Constant(1, -0.3);
    o.method = Method::exact;
    CHECK_THROWS_WITH(simulate(s, {}, {stop}, o), Contains("eigenbasis") && Contains("bdf"));
    o.method = Method::automatic;
    const SimulationOutput out = simulate(s, {}, {stop}, o);
    CHECK(out.stats.jacobian == "reduced");
    CHECK(out.events.size() == 2);
    // A stiff enough system goes the exact way under automatic.
    const PartitionedSystem one = one_mass(1.0, 1e5, 1e5);
    auto sine = std::make_shared<SineExcitation>(SineExcitation::Law::fixed, 1e-3, 50.0, 50.0, 0.1);
    CHECK_THAT(simulate(one, {drive_top(sine)}, {}, o).stats.jacobian, Contains("exact"));
    o.method = Method::exact;
    o.max_steps = 20;
    CHECK_THROWS_WITH(simulate(one, {drive_top(sine)}, {}, o), Contains("max_steps") && Contains("t = "));
    o.max_steps = 50'000'000;
    o.progress = [](double fraction, const std::string&) { return fraction < 0.5; };
    CHECK_THROWS_AS(simulate(one, {drive_top(sine)}, {}, o), Cancelled);
}
