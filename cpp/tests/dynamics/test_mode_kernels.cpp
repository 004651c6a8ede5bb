// The exact integrator's per-mode loops with a baseline and an AVX2 + FMA variant
// (phi_combination in phi_functions.hpp, excursion_bound and dynamic_rest_bound in
// excursion_bound.hpp) against their definitions written
// with std::complex, in every variant the CPU has, on mode counts that reach the loops' chunks
// and vector remainders.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "dynamics/excursion_bound.hpp"
#include "dynamics/phi_functions.hpp"
#include "linalg/supernodal_solve.hpp"

using coilspring::supernodal::KernelIsa;
namespace supernodal = coilspring::supernodal;
using cplx = std::complex<double>;

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();

// body() once per loop variant the CPU has (the baseline, AVX2 + FMA); then back to the kernels
// the test started with.
template <class Body>
void in_every_variant(Body body) {
    const KernelIsa initial = supernodal::kernel_isa();
    for (KernelIsa isa : {KernelIsa::portable, KernelIsa::avx2}) {
        if (!supernodal::select_kernel_isa(isa)) continue;
        INFO("kernels " << supernodal::kernel_isa_name(isa));
        body();
    }
    supernodal::select_kernel_isa(initial);
}
}  // namespace

TEST_CASE("phi_combination equals its sum written with std::complex", "[exact]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    constexpr int nodes = 6;
    in_every_variant([&] {
        for (long K : {1L, 3L, 18L, 33L, 70L}) {
            std::vector<double> re((nodes + 1) * K), im((nodes + 1) * K), scale(nodes);
            std::vector<cplx> z0(K), g0(K), m(K * nodes), z(K, cplx(std::nan(""), 0.0));
            for (auto& x : re) x = u(rng);
            for (auto& x : im) x = u(rng);
            for (auto& x : scale) x = u(rng);
            for (auto* v : {&z0, &g0, &m})
                for (auto& x : *v) x = cplx(u(rng), u(rng));
            const double s = 0.37;
            coilspring::detail::phi_combination(K, nodes, re.data(), im.data(), z0.data(), g0.data(), s, m.data(),
                                                scale.data(), z.data());
            for (long j = 0; j < K; ++j) {
                const auto phi = [&](int k) { return cplx(re[k * K + j], im[k * K + j]); };
                cplx expected = phi(0) * z0[j] + phi(1) * (s * g0[j]);
                double size = std::abs(phi(0) * z0[j]) + std::abs(phi(1) * (s * g0[j]));
                for (int i = 0; i < nodes; ++i) {
                    const cplx term = phi(i + 1) * (scale[i] * m[i * K + j]);
                    expected += term, size += std::abs(term);
                }
                // 2 + nodes complex products and sums in another order (and with or without FMA):
                // a few round-offs of each term, 8 (nodes + 3) eps of their sum of magnitudes.
                INFO("K " << K << ", mode " << j);
                CHECK(std::abs(z[j] - expected) <= 8.0 * (nodes + 3) * kEps * size);
            }
        }
    });
}

TEST_CASE("excursion_bound equals its definition written with std::complex", "[exact]") {
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    in_every_variant([&] {
        for (long K : {1L, 3L, 18L, 37L}) {
            std::vector<cplx> z0(K), f(K), g0(K), il(K), ref(K);
            std::vector<double> speed(K), v(K), dev(K), before(K);
            for (auto* x : {&z0, &f, &g0, &il, &ref})
                for (auto& c : *x) c = cplx(u(rng), u(rng));
            for (long j = 0; j < K; ++j) {
                speed[j] = 10.0 * std::abs(u(rng)), v[j] = std::abs(u(rng));
                // Half the modes start above their new bound (max keeps them), half below.
                before[j] = dev[j] = j % 2 ? 100.0 : 0.0;
            }
            il[0] = 0.0, speed[0] = 0.0;  // a mode with lambda = 0
            const double h = 0.3;
            const auto reals = [](const std::vector<cplx>& x) { return reinterpret_cast<const double*>(x.data()); };
            coilspring::detail::excursion_bound(K, reals(z0), reals(f), reals(g0), reals(il), speed.data(), v.data(), h,
                                                reals(ref), dev.data());
            for (long j = 0; j < K; ++j) {
                const double bound = std::abs(z0[j] - ref[j]) +
                                     std::min(2.0, speed[j] * h) * std::abs(z0[j] + (f[j] + g0[j]) * il[j]) + h * v[j];
                const double expected = std::max(before[j], bound);
                INFO("K " << K << ", mode " << j);
                CHECK(std::abs(dev[j] - expected) <= 16.0 * kEps * expected);
            }
        }
    });
}

TEST_CASE("dynamic_rest_bound equals its definition written with std::complex", "[exact]") {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    in_every_variant([&] {
        for (long K : {1L, 3L, 18L, 37L}) {
            std::vector<cplx> z0(K), f(K), g0(K), il(K);
            std::vector<double> rate(K), il_abs(K), W(K, std::nan(""));
            for (auto* x : {&z0, &f, &g0, &il})
                for (auto& c : *x) c = cplx(u(rng), u(rng));
            for (long j = 0; j < K; ++j) rate[j] = std::abs(u(rng)), il_abs[j] = std::abs(il[j]);
            const auto reals = [](const std::vector<cplx>& x) { return reinterpret_cast<const double*>(x.data()); };
            coilspring::detail::dynamic_rest_bound(K, reals(z0), reals(f), reals(g0), reals(il), rate.data(),
                                                   il_abs.data(), W.data());
            for (long j = 0; j < K; ++j) {
                const double expected = std::abs(z0[j] + (f[j] + g0[j]) * il[j]) + rate[j] * il_abs[j];
                // Two sums, a complex product and a modulus, in another order (and with or without
                // FMA): a few round-offs of each term, 16 eps of their sum of magnitudes.
                const double size = std::abs(z0[j]) + (std::abs(f[j]) + std::abs(g0[j])) * std::abs(il[j]) +
                                    rate[j] * il_abs[j];
                INFO("K " << K << ", mode " << j);
                CHECK(std::abs(W[j] - expected) <= 16.0 * kEps * size);
            }
        }
    });
}
