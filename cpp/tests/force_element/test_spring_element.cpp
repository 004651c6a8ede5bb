// The force element against the engine's simulate() on the same sampled motion, the
// reduced-model file's round trip and rejection of damaged files, rollback, preload, threads.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>

#include "coilspring/common/errors.hpp"
#include "coilspring/force_element/spring_element.hpp"
#include "coilspring/io/reduced_model_file.hpp"
#include "coilspring/models/chain/chain_model.hpp"
#include "coilspring/spring/classical.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;

namespace {

ReducedModel chain_file_model(bool contact) {
    ChainOptions o;
    o.contact = contact;
    const ChainModel chain(paper_spring(), o);
    ReducedModel rm;
    rm.kind = "chain";
    rm.system = chain.system();
    rm.contacts = chain.contacts();
    rm.seat_dofs = {"bottom_uz", "top_uz"};
    return rm;
}

// A sampled sweep of the top seat (relative motion) at rate fs: knots of the spline that both
// the element (values and slopes at the knots) and simulate() (SampledExcitation) see.
struct Sweep {
    Eigen::VectorXd t, x;
};
Sweep sweep(double fs, double duration, double amplitude, double f0, double f1) {
    const SineExcitation s(SineExcitation::Law::linear, amplitude, f0, f1, duration, 0.0, 0.02);
    const Eigen::Index n = static_cast<Eigen::Index>(std::round(duration * fs)) + 1;
    Sweep w;
    w.t = Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) / fs);
    w.x.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) w.x(k) = s.at(w.t(k)).value;
    return w;
}

// Steps the element through the spline knots (relative motion; the installed deflection is
// the element's preload) and returns the top seat force after each step (index 0: start).
// rollback: before every step, a trial step with the seats held where they are, then the state
// saved before it restored, as a master iterating on a step does. The trial ends at the motion
// the real step starts from, in another state: what the element kept from the trial's end must
// not be taken for the restored start.
Eigen::VectorXd element_top_force(SpringElement& e, const Sweep& w, double offset, bool rollback = false) {
    const SampledExcitation spline(w.t, w.x.array() + offset);
    const int top = e.seat_dof("top_uz");
    const Eigen::Index m = e.seat_dof_count(), n = w.t.size();
    Eigen::VectorXd x = Eigen::VectorXd::Zero(m), v = Eigen::VectorXd::Zero(m), F(n);
    x(top) = w.x(0), v(top) = spline.at(0.0).velocity;
    e.set_seat_motion(x, v);
    e.reset(0.0);
    F(0) = e.seat_forces()(top);
    for (Eigen::Index k = 1; k < n; ++k) {
        if (rollback) {
            const std::vector<double> saved = e.serialize();
            e.set_seat_motion(x, v);
            e.do_step(e.time(), w.t(k) - w.t(k - 1));
            e.deserialize(saved);
        }
        const MotionSample s = spline.at(w.t(k));
        x(top) = s.value - offset, v(top) = s.velocity;
        e.set_seat_motion(x, v);
        e.do_step(e.time(), w.t(k) - w.t(k - 1));
        F(k) = e.seat_forces()(top);
    }
    return F;
}

}  // namespace

TEST_CASE("reduced-model file: round trip, and damaged files are rejected", "[force_element]") {
    const ReducedModel rm = chain_file_model(true);
    const std::string path = "test_chain.csrm";
    write_reduced_model(path, rm);
    const ReducedModel back = read_reduced_model(path);
    CHECK(back.kind == "chain");
    CHECK(back.seat_dofs == rm.seat_dofs);
    CHECK(back.system.K_ff == rm.system.K_ff);
    CHECK(back.system.M_pp == rm.system.M_pp);
    REQUIRE(back.contacts.size() == rm.contacts.size());
    CHECK(back.contacts[3].a_free == rm.contacts[3].a_free);
    CHECK(back.contacts[3].gap0 == rm.contacts[3].gap0);

    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    std::string corrupted = bytes;
    corrupted[bytes.size() / 2] ^= 0x10;
    std::ofstream(path, std::ios::binary | std::ios::trunc) << corrupted;
    CHECK_THROWS_WITH(read_reduced_model(path), Contains("checksum mismatch"));
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 100);
    CHECK_THROWS_WITH(read_reduced_model(path), Contains("truncated"));
    std::ofstream(path, std::ios::binary | std::ios::trunc) << "not a model";
    CHECK_THROWS_WITH(read_reduced_model(path), Contains("not a coilspring reduced-model file"));
    std::remove(path.c_str());
    CHECK_THROWS_WITH(read_reduced_model(path), Contains("cannot be opened"));
    CHECK(crc32(reinterpret_cast<const unsigned char*>("123456789"), 9) == 0xCBF43926ul);  // the CRC-32 check value
}

TEST_CASE("element equals simulate() on the same sampled motion: chain without and with contact", "[force_element]") {
    const ClassicalFigures fig = classical_figures(paper_spring());
    for (bool contact : {false, true}) {
        ReducedModel rm = chain_file_model(contact);
        const double fs = 2000.0, preload = contact ? 0.8 * fig.travel_to_solid : 0.0;
        const double amplitude = contact ? 0.25 * fig.travel_to_solid : 0.01;
        const Sweep w = sweep(fs, 0.5, amplitude, 2.0, 60.0);
        SpringElement e(rm);
        e.set_preload_deflection(preload);
        const Eigen::VectorXd F = element_top_force(e, w, -preload);

        SimulationOptions o;
        o.rtol = 1e-10;
        o.sample_rate = fs;
        o.method = Method::exact;
        const SimulationOutput ref = simulate(rm.system, {{Eigen::Vector2d(0, 1),
                                                           std::make_shared<SampledExcitation>(w.t, w.x.array() - preload)}},
                                              rm.contacts, o);
        REQUIRE(ref.reactions.rows() == F.size());
        const Eigen::VectorXd F_ref = -ref.reactions.col(1);   // force on the top seat's body
        const double peak = F_ref.cwiseAbs().maxCoeff();
        // With coil contact the chain rattles: two exact integrations that locate the same
        // events to 1e-12 h drift apart ~100x per 15 ms of impacts (docs/fmu.md, "Limits"), so
        // the comparison runs through the first 10 ms of contact events.
        Eigen::Index end = F.size();
        if (contact) {
            REQUIRE(!ref.events.empty());
            const double t_end = ref.events.front().time + 0.01;
            end = static_cast<Eigen::Index>(std::floor(t_end * fs));
            int in_window = 0;
            for (const ContactEvent& ev : ref.events) in_window += ev.time <= t_end;
            CHECK(in_window >= 3);
        }
        INFO("contact " << contact << ", compared samples " << end);
        CHECK((F.head(end) - F_ref.head(end)).cwiseAbs().maxCoeff() <= 1e-6 * peak);
    }
}

TEST_CASE("element: preload force, rollback, bad input, threads", "[force_element]") {
    const ClassicalFigures fig = classical_figures(paper_spring());
    ReducedModel rm = chain_file_model(true);
    SpringElement e(rm);
    SECTION("preload force gives that static force, also with coils in contact") {
        for (double share : {0.5, 0.95}) {
            const double d = share * fig.travel_to_solid;
            e.set_preload_deflection(d);
            e.reset();
            const double F = e.seat_forces()(1);
            e.set_preload_force(F);
            CHECK(e.preload_deflection() == Approx(d).epsilon(1e-10));
            e.reset();
            CHECK(e.seat_forces()(1) == Approx(F).epsilon(1e-10));
            CHECK(e.seat_forces()(0) == Approx(-F).epsilon(1e-10));  // static: the bottom seat carries the same
        }
        e.set_preload_deflection(0.5 * fig.travel_to_solid);
        e.reset();
        CHECK(e.seat_forces()(1) == Approx(fig.rate_textbook * 0.5 * fig.travel_to_solid).epsilon(1e-9));
        CHECK(e.force_jacobian()(1, 1) == Approx(-fig.rate_textbook).epsilon(1e-9));
    }
    SECTION("get state, step, set state, step again: the same result") {
        e.set_preload_deflection(0.85 * fig.travel_to_solid);
        e.reset();
        const Sweep w = sweep(1000.0, 0.2, 0.2 * fig.travel_to_solid, 5.0, 40.0);
        for (Eigen::Index k = 1; k < 100; ++k) {
            e.set_seat_motion(Eigen::Vector2d(0, w.x(k)), Eigen::Vector2d(0, 0));
            e.do_step(e.time(), 1e-3);
        }
        const std::vector<double> saved = e.serialize();
        e.set_seat_motion(Eigen::Vector2d(0, w.x(100)), Eigen::Vector2d(0, 0.1));
        e.do_step(e.time(), 1e-3);
        const Eigen::VectorXd first = e.seat_forces();
        e.deserialize(saved);
        e.set_seat_motion(Eigen::Vector2d(0, w.x(100)), Eigen::Vector2d(0, 0.1));  // the state holds the old inputs
        e.do_step(e.time(), 1e-3);
        CHECK(e.seat_forces() == first);
        std::vector<double> wrong = saved;
        wrong.pop_back();
        CHECK_THROWS_AS(e.deserialize(wrong), InvalidParameter);
    }
    SECTION("a step starts from the gaps the last one ended with: the same as recomputing them") {
        // After a rollback the gaps kept from the trial step's end must not be used: the run
        // with a trial step and a rollback before every step recomputes each step's starting
        // gaps, the plain run keeps them. The gaps decide where the steps resolve and where
        // events are sought; the coils rattle here (thousands of events), so a different
        // decision would show in the forces.
        const Sweep w = sweep(2000.0, 0.3, 0.22 * fig.travel_to_solid, 5.0, 80.0);
        e.set_preload_deflection(0.8 * fig.travel_to_solid);
        const Eigen::VectorXd kept = element_top_force(e, w, -0.8 * fig.travel_to_solid);
        CHECK(e.contact_events() > 100);
        // (contact_events() counts the trial steps' events too: "since the last reset")
        CHECK(element_top_force(e, w, -0.8 * fig.travel_to_solid, /*rollback=*/true) == kept);
    }
    SECTION("bad input is rejected with the parameter named") {
        CHECK_THROWS_WITH(e.set_seat_motion(Eigen::Vector2d(0, NAN), Eigen::Vector2d(0, 0)), Contains("seat displacement"));
        CHECK_THROWS_WITH(e.do_step(e.time(), -1e-3), Contains("step size"));
        CHECK_THROWS_WITH(e.do_step(e.time() + 1.0, 1e-3), Contains("step start"));
        CHECK_THROWS_WITH(e.set_seat_motion(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0)), Contains("2 entries"));
    }
    SECTION("instances stepped on two threads equal the same runs one after the other") {
        const Sweep w = sweep(2000.0, 0.3, 0.22 * fig.travel_to_solid, 5.0, 80.0);
        SpringElement a(rm), b(rm);
        a.set_preload_deflection(0.8 * fig.travel_to_solid);
        b.set_preload_deflection(0.7 * fig.travel_to_solid);
        Eigen::VectorXd Fa, Fb;
        std::thread ta([&] { Fa = element_top_force(a, w, -0.8 * fig.travel_to_solid); });
        std::thread tb([&] { Fb = element_top_force(b, w, -0.7 * fig.travel_to_solid); });
        ta.join(), tb.join();
        SpringElement c(rm);
        c.set_preload_deflection(0.8 * fig.travel_to_solid);
        CHECK(element_top_force(c, w, -0.8 * fig.travel_to_solid) == Fa);
        c.set_preload_deflection(0.7 * fig.travel_to_solid);
        CHECK(element_top_force(c, w, -0.7 * fig.travel_to_solid) == Fb);
    }
}
