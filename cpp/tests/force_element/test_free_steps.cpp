// The force element's free steps (free_steps.cpp): the installed chain swept through its first
// surge resonance, where the coils clash only through the resonant response (the quasi-static
// gaps stay open). Stepped with free steps, without them, and by simulate() on the same motion.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>
#include <utility>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/dynamics/hermite_stepper.hpp"
#include "coilspring/models/chain/chain_model.hpp"
#include "coilspring/spring/classical.hpp"
#include "dynamics/cubic_minimum.hpp"

using namespace coilspring;

namespace {
struct Run {
    Eigen::VectorXd force;   // on the top seat's body after each step (index 0: the start)
    long events = 0, free_steps = 0, steps_before_contact = 0, free_before_contact = 0;
};

// The top seat at x(t) - preload along the sweep's samples (value and slope at each knot of the
// spline simulate() is given), stepped at the sample rate.
Run step_through(const ChainModel& chain, const SampledExcitation& top, const Eigen::VectorXd& t, bool free_steps) {
    HermiteStepper s(chain.system(), chain.contacts());
    s.set_free_steps(free_steps);
    const auto at = [&](double time) {
        const MotionSample m = top.at(time);
        return std::make_pair(Eigen::Vector2d(0.0, m.value), Eigen::Vector2d(0.0, m.velocity));
    };
    auto [x, v] = at(t(0));
    s.start(t(0), x, v);
    Run r;
    r.force.resize(t.size());
    r.force(0) = -s.reactions()(1);
    for (Eigen::Index k = 1; k < t.size(); ++k) {
        std::tie(x, v) = at(t(k));
        s.step(t(k) - t(k - 1), x, v);
        r.force(k) = -s.reactions()(1);
        if (s.contact_events() == 0) r.steps_before_contact = k, r.free_before_contact = s.free_steps();
    }
    r.events = s.contact_events();
    r.free_steps = s.free_steps();
    return r;
}
}  // namespace

TEST_CASE("element: free steps through the surge resonance equal simulate() and the checked steps", "[force_element][free-steps]") {
    ChainOptions o;
    o.contact = true;
    const ChainModel chain(paper_spring(), o);
    const ClassicalFigures fig = classical_figures(paper_spring());
    // Installed at 0.6 of the travel to solid, 0.005 of it in amplitude, 62 -> 72 Hz in 1 s at
    // 1 kHz (the rate of the benchmark's 1-200 Hz in 20 s): the first surge mode (66.5 Hz)
    // builds up until the coils clash (about 0.56 s in).
    const double fs = 1000.0, preload = 0.6 * fig.travel_to_solid;
    const SineExcitation sweep(SineExcitation::Law::linear, 0.005 * fig.travel_to_solid, 62.0, 72.0, 1.0, 0.0, 0.02);
    const Eigen::Index n = static_cast<Eigen::Index>(std::round(fs)) + 1;
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) / fs);
    Eigen::VectorXd x(n);
    for (Eigen::Index k = 0; k < n; ++k) x(k) = sweep.at(t(k)).value - preload;
    const SampledExcitation top(t, x);

    const Run free_run = step_through(chain, top, t, true), checked = step_through(chain, top, t, false);
    SimulationOptions so;
    so.rtol = 1e-10;
    so.sample_rate = fs;
    so.method = Method::exact;
    const SimulationOutput ref = simulate(chain.system(), {{Eigen::Vector2d(0, 1), std::make_shared<SampledExcitation>(t, x)}},
                                          chain.contacts(), so);
    REQUIRE(!ref.events.empty());
    REQUIRE(ref.reactions.rows() == n);
    const Eigen::VectorXd F_ref = -ref.reactions.col(1);
    const double peak = F_ref.cwiseAbs().maxCoeff();
    // The coils clash only through the resonance: the quasi-static gaps never close.
    CHECK(ref.events.front().time > 0.4);
    // Most steps before the first clash are free; none without free steps.
    INFO("free steps " << free_run.free_steps << ", before contact " << free_run.free_before_contact << " of "
                       << free_run.steps_before_contact);
    CHECK(free_run.free_before_contact >= 0.8 * free_run.steps_before_contact);
    CHECK(checked.free_steps == 0);
    CHECK(free_run.events > 10);
    // Through the first 10 ms of contact events (the rattle amplifies round-off beyond, as in
    // test_spring_element.cpp): the exact solutions agree to the location tolerance.
    const double t_end = ref.events.front().time + 0.01;
    const Eigen::Index end = static_cast<Eigen::Index>(std::floor(t_end * fs));
    int in_window = 0;
    for (const ContactEvent& ev : ref.events) in_window += ev.time <= t_end;
    CHECK(in_window >= 3);
    CHECK((free_run.force.head(end) - F_ref.head(end)).cwiseAbs().maxCoeff() <= 1e-6 * peak);
    CHECK((free_run.force.head(end) - checked.force.head(end)).cwiseAbs().maxCoeff() <= 1e-6 * peak);
}

TEST_CASE("the minimum of a cubic over [0, 1] against dense sampling", "[force_element]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int samples = 20000;
    for (int trial = 0; trial < 400; ++trial) {
        double q[4] = {u(rng), u(rng), u(rng), u(rng)};
        if (trial % 10 == 1) q[3] = 0.0;                  // a parabola
        if (trial % 10 == 2) q[3] = q[2] = 0.0;           // a line
        if (trial % 10 == 3) q[1] = 0.0;                  // a turning point at 0
        if (trial % 10 == 4) q[1] = -(2.0 * q[2] + 3.0 * q[3]);  // a turning point at 1
        double sampled = 1e300, slope = 0.0;
        for (int k = 0; k <= samples; ++k) {
            const double x = static_cast<double>(k) / samples;
            sampled = std::min(sampled, q[0] + x * (q[1] + x * (q[2] + x * q[3])));
            slope = std::max(slope, std::abs(q[1] + x * (2.0 * q[2] + 3.0 * x * q[3])));
        }
        const double found = detail::cubic_minimum(q[0], q[1], q[2], q[3]);
        INFO("trial " << trial << ": " << q[0] << " " << q[1] << " " << q[2] << " " << q[3]);
        // Rounding: each Horner evaluation (here and inside cubic_minimum, at x in [0, 1]) is off
        // by at most 6 eps of sum |q|, and the interior point's own rounding moves its value by
        // less than that again: 16 eps of sum |q| covers both sides.
        const double rounding = 16.0 * std::numeric_limits<double>::epsilon() *
                                (std::abs(q[0]) + std::abs(q[1]) + std::abs(q[2]) + std::abs(q[3]));
        // No sample lies below the minimum, and the minimum lies within one sample spacing's
        // change of the lowest sample.
        CHECK(found <= sampled + rounding);
        CHECK(found >= sampled - slope / samples - rounding);
    }
}
