#include "dynamics/excursion_bound.hpp"

#include <algorithm>
#include <cmath>

#include "linalg/supernodal_solve.hpp"

namespace coilspring::detail {
namespace {

// |z0_j + (f_j + g0_j) il_j|: mode j's distance from its quasi-static point -f / lambda, the
// part of both bounds below that moves with the mode's own vibration.
__attribute__((always_inline)) inline double rest_magnitude(long j, const double* z0, const double* f,
                                                            const double* g0, const double* il) {
    const double fr = f[2 * j] + g0[2 * j], fi = f[2 * j + 1] + g0[2 * j + 1];
    const double wr = z0[2 * j] + fr * il[2 * j] - fi * il[2 * j + 1];
    const double wi = z0[2 * j + 1] + fr * il[2 * j + 1] + fi * il[2 * j];
    return std::sqrt(wr * wr + wi * wi);
}

// Branch-free over the modes (the loop vectorises): a mode with lambda = 0 has il = 0 and
// speed 0, so its excursion here is h v_j (the caller adds its h |f0|).
__attribute__((always_inline)) inline void bound(long K, const double* z0, const double* f, const double* g0,
                                                 const double* il, const double* speed, const double* v, double h,
                                                 const double* ref, double* dev) {
    for (long j = 0; j < K; ++j) {
        const double excursion = std::min(2.0, speed[j] * h) * rest_magnitude(j, z0, f, g0, il) + h * v[j];
        const double dr = z0[2 * j] - ref[2 * j], di = z0[2 * j + 1] - ref[2 * j + 1];
        dev[j] = std::max(dev[j], std::sqrt(dr * dr + di * di) + excursion);
    }
}

__attribute__((always_inline)) inline void rest(long K, const double* z0, const double* f, const double* g0,
                                                const double* il, const double* rate, const double* il_abs, double* W) {
    for (long j = 0; j < K; ++j) W[j] = rest_magnitude(j, z0, f, g0, il) + rate[j] * il_abs[j];
}

void rest_portable(long K, const double* z0, const double* f, const double* g0, const double* il, const double* rate,
                   const double* il_abs, double* W) {
    rest(K, z0, f, g0, il, rate, il_abs, W);
}

void bound_portable(long K, const double* z0, const double* f, const double* g0, const double* il, const double* speed,
                    const double* v, double h, const double* ref, double* dev) {
    bound(K, z0, f, g0, il, speed, v, h, ref, dev);
}

#if COILSPRING_HAVE_VECTOR_VARIANTS
__attribute__((target("avx2,fma"))) void rest_avx2(long K, const double* z0, const double* f, const double* g0,
                                                    const double* il, const double* rate, const double* il_abs, double* W) {
    rest(K, z0, f, g0, il, rate, il_abs, W);
}

__attribute__((target("avx2,fma"))) void bound_avx2(long K, const double* z0, const double* f, const double* g0,
                                                     const double* il, const double* speed, const double* v, double h,
                                                     const double* ref, double* dev) {
    bound(K, z0, f, g0, il, speed, v, h, ref, dev);
}
#endif

}  // namespace

void excursion_bound(long K, const double* z0, const double* f, const double* g0, const double* il,
                     const double* speed, const double* v, double h, const double* ref, double* dev) {
#if COILSPRING_HAVE_VECTOR_VARIANTS
    if (supernodal::avx2_variants())
        return bound_avx2(K, z0, f, g0, il, speed, v, h, ref, dev);
#endif
    bound_portable(K, z0, f, g0, il, speed, v, h, ref, dev);
}

void dynamic_rest_bound(long K, const double* z0, const double* f, const double* g0, const double* il,
                        const double* rate, const double* il_abs, double* W) {
#if COILSPRING_HAVE_VECTOR_VARIANTS
    if (supernodal::avx2_variants()) return rest_avx2(K, z0, f, g0, il, rate, il_abs, W);
#endif
    rest_portable(K, z0, f, g0, il, rate, il_abs, W);
}

}  // namespace coilspring::detail
