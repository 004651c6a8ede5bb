// The chain against the continuous axial-wave formulas (physics notes) as N grows.
#include <catch2/catch.hpp>
#include <cmath>

#include "coilspring/models/chain/chain_model.hpp"
#include "coilspring/spring/classical.hpp"
#include "coilspring/common/errors.hpp"

using namespace coilspring;
using Catch::Matchers::Contains;
namespace {
constexpr double kPi = 3.14159265358979323846;

ChainModel bare_chain(int N) {
    ChainOptions o;
    o.n_masses = N;
    o.seat_mass = 0.0;   // the continuous formula has no seat mass
    o.damping_ratio = 0.0;
    return ChainModel(paper_spring(), o);
}
}  // namespace

TEST_CASE("chain keeps the static rate and the mass", "[chain]") {
    const ClassicalFigures f = classical_figures(paper_spring());
    ChainOptions o;
    const ChainModel c(paper_spring(), o);
    CHECK(c.static_stiffness() == Approx(f.rate_textbook).epsilon(1e-10));
    CHECK(c.element_stiffness() == Approx(19 * f.rate_textbook));
    CHECK(c.node_mass() * 20 == Approx(f.mass_active));
    CHECK(c.seat_mass() == Approx(0.5 * (f.mass_total - f.mass_active)));
    const PartitionedSystem& s = c.system();
    CHECK(s.M_ff.trace() + s.M_pp.trace() == Approx(f.mass_total));
    CHECK(c.solid_gap() == Approx(f.travel_to_solid / 19));
    CHECK(c.contacts().empty());
}

TEST_CASE("constrained frequencies converge to k f1 with f1 = sqrt(K/M)/2", "[chain]") {
    const ClassicalFigures f = classical_figures(paper_spring());
    const double f1 = f.surge_frequency;
    double previous = 1.0;
    for (int N : {10, 20, 40, 80, 160}) {
        const ChainModes m = bare_chain(N).modes();
        const double error = std::abs(m.frequencies(0) / f1 - 1.0);
        const double error3 = std::abs(m.frequencies(2) / (3 * f1) - 1.0);
        INFO("N = " << N << ": f1 error " << error << ", f3 error " << error3);
        CHECK(error < 1.0 / N);          // ~ 1/(2N): the lumped masses' m_i = M/N
        CHECK(error < 0.6 * previous);   // first order in 1/N
        CHECK(error3 < 2.0 / N);
        previous = error;
    }
}

TEST_CASE("K_p, K_t converge to k beta cot(beta), k beta / sin(beta)", "[chain]") {
    const ClassicalFigures fig = classical_figures(paper_spring());
    const double k = fig.rate_textbook, f1 = fig.surge_frequency;
    Eigen::VectorXd freqs(5);
    freqs << 5.0, 30.0, 50.0, 100.0, 160.0;   // below, between and above the first two modes
    double previous = INFINITY;
    for (int N : {20, 40, 80, 160, 320}) {
        const HarmonicStiffness h = bare_chain(N).harmonic(freqs, 0.0, false);
        double worst = 0.0;
        for (Eigen::Index i = 0; i < freqs.size(); ++i) {
            const double beta = kPi * freqs(i) / f1;
            const double kp = k * beta / std::tan(beta), kt = k * beta / std::sin(beta);
            worst = std::max({worst, std::abs(h.point(i).real() - kp) / std::abs(kp),
                              std::abs(h.transfer(i).real() - kt) / std::abs(kt)});
            CHECK(std::abs(h.point(i).imag()) < 1e-9 * k);
        }
        INFO("N = " << N << ": worst relative error " << worst);
        CHECK(worst < 0.6 * previous);
        previous = worst;
    }
    CHECK(previous < 0.01);  // N = 320 within 1 % at every frequency listed (error ~ 1/N)
}

TEST_CASE("modal damping gives the ratio on every constrained mode; rigid motion is undamped", "[chain]") {
    ChainOptions o;
    o.n_masses = 12;
    o.damping_ratio = 0.02;
    const ChainModel c(paper_spring(), o);
    const ChainModes m = c.modes();
    const PartitionedSystem& s = c.system();
    const Eigen::MatrixXd phi = m.shapes.middleRows(1, 10);
    const Eigen::MatrixXd modal = phi.transpose() * s.C_ff * phi;
    for (int j = 0; j < 10; ++j) CHECK(modal(j, j) == Approx(2 * 0.02 * 2 * kPi * m.frequencies(j)).epsilon(1e-8));
    // Rigid translation of everything: C [1; 1] = 0.
    const Eigen::VectorXd ones_f = Eigen::VectorXd::Ones(10), ones_p = Eigen::VectorXd::Ones(2);
    const double scale = s.C_ff.cwiseAbs().maxCoeff();
    CHECK((s.C_ff * ones_f + s.C_fp * ones_p).cwiseAbs().maxCoeff() < 1e-9 * scale);
    CHECK((s.C_fp.transpose() * ones_f + s.C_pp * ones_p).cwiseAbs().maxCoeff() < 1e-9 * scale);

    o.damping_model = ChainOptions::DampingModel::element;
    const ChainModel e(paper_spring(), o);
    const Eigen::MatrixXd phi_e = e.modes().shapes.middleRows(1, 10);
    const double first = (phi_e.col(0).transpose() * e.system().C_ff * phi_e.col(0))(0);
    CHECK(first == Approx(2 * 0.02 * 2 * kPi * m.frequencies(0)).epsilon(1e-8));
}

TEST_CASE("contact elements close under a preload beyond the solid gap", "[chain]") {
    ChainOptions o;
    o.n_masses = 6;
    o.contact = true;
    const ChainModel c(paper_spring(), o);
    REQUIRE(c.contacts().size() == 5);
    const double travel = classical_figures(paper_spring()).travel_to_solid;
    Eigen::VectorXd x(2);
    x << 0.0, -0.5 * travel;  // half-way to solid: all gaps open, uniform compression
    Eigen::VectorXd q = static_equilibrium(c.system(), x, c.contacts());
    CHECK(q(0) == Approx(-0.1 * travel));
    x(1) = -1.02 * travel;    // beyond solid: every element in contact, force = K_s s + k_N share
    q = static_equilibrium(c.system(), x, c.contacts());
    for (Eigen::Index i = 0; i < 4; ++i) CHECK(q(i) == Approx(-(i + 1) * 1.02 * travel / 5));
}

TEST_CASE("chain rejects bad options by name", "[chain]") {
    ChainOptions o;
    o.n_masses = 2;
    CHECK_THROWS_WITH(ChainModel(paper_spring(), o), Contains("n_masses"));
    o = ChainOptions{};
    o.rate = -1.0;
    CHECK_THROWS_WITH(ChainModel(paper_spring(), o), Contains("rate"));
    o = ChainOptions{};
    o.contact = true;
    o.contact_tolerance = 0.1;
    CHECK_THROWS_WITH(ChainModel(paper_spring(), o), Contains("contact_tolerance"));
    o = ChainOptions{};
    o.damping_ratio = 1.5;
    CHECK_THROWS_WITH(ChainModel(paper_spring(), o), Contains("damping_ratio"));
}
