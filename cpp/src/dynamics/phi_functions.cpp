#include "dynamics/phi_functions.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "linalg/supernodal_solve.hpp"

namespace coilspring::detail {

void phi_functions(std::complex<double> z, int K, std::complex<double>* phi) {
    if (K < 0 || K > 12) throw std::invalid_argument("phi_functions: K must be in 0..12");
    double factorial[14] = {1.0};
    for (int k = 1; k < 14; ++k) factorial[k] = factorial[k - 1] * k;
    if (std::norm(z) >= 16.0) {  // |z| >= 4
        // Forward recurrence: each step divides the error so far by |z| >= 4, so it does not grow.
        // One complex division (a library call, __divdc3) instead of K: |1/z| <= 1/4, and the
        // product's rounding is that of the quotient to a few ulps.
        const std::complex<double> inverse = 1.0 / z;
        phi[0] = std::exp(z);
        for (int k = 0; k < K; ++k) phi[k + 1] = (phi[k] - 1.0 / factorial[k]) * inverse;
        return;
    }
    // Taylor series of phi_K (terms z^j / (j + K)!, below 1e-17 relative after <= 45 terms), then
    // phi_{k-1} = z phi_k + 1/(k-1)! downwards: for |z| < 4 that loses at most 4^K / K! ulps.
    // phi_0 = e^z directly (its series alternates badly for Re z < 0).
    phi[0] = std::exp(z);
    if (K == 0) return;
    std::complex<double> term = 1.0 / factorial[K], sum = term;
    for (int j = 1; j < 60; ++j) {
        term *= z / static_cast<double>(j + K);
        sum += term;
        if (std::norm(term) <= 1e-34 * std::norm(sum)) break;  // |term| <= 1e-17 |sum|, no sqrt
    }
    phi[K] = sum;
    for (int k = K; k > 1; --k) phi[k - 1] = z * phi[k] + 1.0 / factorial[k - 1];
}

namespace {
// 1 / n! for n = 0 .. 40.
struct InverseFactorials {
    double value[41];
    InverseFactorials() {
        value[0] = 1.0;
        for (int n = 1; n <= 40; ++n) value[n] = value[n - 1] / n;
    }
};
const InverseFactorials& inverse_factorials() {
    static const InverseFactorials f;
    return f;
}

// The body of phi_functions_small, inlined into a baseline and an AVX2 + FMA variant: its loops
// over the modes then vectorise 2 or 4 wide.
__attribute__((always_inline)) inline bool phi_small(const std::complex<double>* lambda, long count, double s, int K,
                                                     double* re, double* im) {
    double largest = 0.0;
    for (long j = 0; j < count; ++j) {
        const double xr = lambda[j].real() * s, xi = lambda[j].imag() * s;
        if (!(xr >= -0.5)) return false;
        largest = std::max(largest, xr * xr + xi * xi);
    }
    if (!(largest <= 4.0)) return false;
    // Terms of phi_K = sum_n z^n / (n + K)! up to n = N: the first left out, |z|^(N+1) K! / (N+1+K)!,
    // is below 1e-17 of phi_K (about 1 / K!) for every |z| <= r.
    const double r = std::sqrt(largest);
    const double* inv = inverse_factorials().value;
    int N = 0;
    for (double term = 1.0; N < 40 - K; ++N) {
        term *= r / (N + 1 + K);
        if (term <= 1e-17) break;
    }
    constexpr long kChunk = 32;
    double zr[kChunk], zi[kChunk], pr[kChunk], pi[kChunk];
    for (long j0 = 0; j0 < count; j0 += kChunk) {
        const long m = std::min(kChunk, count - j0);
        for (long j = 0; j < m; ++j) zr[j] = lambda[j0 + j].real() * s, zi[j] = lambda[j0 + j].imag() * s;
        // Horner: p = ((c_N z + c_{N-1}) z + ...) z + c_0, c_n = 1 / (n + K)!.
        for (long j = 0; j < m; ++j) pr[j] = inv[N + K], pi[j] = 0.0;
        for (int n = N - 1; n >= 0; --n) {
            const double c = inv[n + K];
            for (long j = 0; j < m; ++j) {
                const double a = pr[j] * zr[j] - pi[j] * zi[j] + c;
                pi[j] = pr[j] * zi[j] + pi[j] * zr[j];
                pr[j] = a;
            }
        }
        double* kr = re + static_cast<long>(K) * count + j0;
        double* ki = im + static_cast<long>(K) * count + j0;
        for (long j = 0; j < m; ++j) kr[j] = pr[j], ki[j] = pi[j];
        // phi_{k-1} = z phi_k + 1 / (k-1)!, from k = K down to 1.
        for (int k = K; k >= 1; --k) {
            const double* hr = re + static_cast<long>(k) * count + j0;
            const double* hi = im + static_cast<long>(k) * count + j0;
            double* lr = re + static_cast<long>(k - 1) * count + j0;
            double* li = im + static_cast<long>(k - 1) * count + j0;
            const double c = inv[k - 1];
            for (long j = 0; j < m; ++j) {
                lr[j] = zr[j] * hr[j] - zi[j] * hi[j] + c;
                li[j] = zr[j] * hi[j] + zi[j] * hr[j];
            }
        }
    }
    return true;
}

bool phi_small_portable(const std::complex<double>* lambda, long count, double s, int K, double* re, double* im) {
    return phi_small(lambda, count, s, K, re, im);
}

#if COILSPRING_HAVE_VECTOR_VARIANTS
__attribute__((target("avx2,fma"))) bool phi_small_avx2(const std::complex<double>* lambda, long count, double s, int K,
                                                         double* re, double* im) {
    return phi_small(lambda, count, s, K, re, im);
}
#endif

// The body of phi_combination (the same two variants), in chunks of modes whose sums stay in
// local arrays.
__attribute__((always_inline)) inline void combine(long K, int nodes, const double* phi_re, const double* phi_im,
                                                   const std::complex<double>* z0, const std::complex<double>* g0,
                                                   double s, const std::complex<double>* m, const double* scale,
                                                   std::complex<double>* z) {
    const double* zz = reinterpret_cast<const double*>(z0);
    const double* gg = reinterpret_cast<const double*>(g0);
    const double* mm = reinterpret_cast<const double*>(m);
    double* out = reinterpret_cast<double*>(z);
    constexpr long kChunk = 32;
    double ar[kChunk], ai[kChunk];
    for (long j0 = 0; j0 < K; j0 += kChunk) {
        const long n = std::min(kChunk, K - j0);
        const double* p0r = phi_re + j0;
        const double* p0i = phi_im + j0;
        const double* p1r = p0r + K;
        const double* p1i = p0i + K;
        for (long j = 0; j < n; ++j) {
            const long q = 2 * (j0 + j);
            const double zr = zz[q], zi = zz[q + 1], gr = s * gg[q], gi = s * gg[q + 1];
            ar[j] = p0r[j] * zr - p0i[j] * zi + p1r[j] * gr - p1i[j] * gi;
            ai[j] = p0r[j] * zi + p0i[j] * zr + p1r[j] * gi + p1i[j] * gr;
        }
        for (int i = 0; i < nodes; ++i) {
            const double* pr = phi_re + (i + 1) * K + j0;
            const double* pi = phi_im + (i + 1) * K + j0;
            const double* mi_col = mm + 2 * (i * K + j0);
            const double c = scale[i];
            for (long j = 0; j < n; ++j) {
                const double mr = c * mi_col[2 * j], mi = c * mi_col[2 * j + 1];
                ar[j] += pr[j] * mr - pi[j] * mi;
                ai[j] += pr[j] * mi + pi[j] * mr;
            }
        }
        for (long j = 0; j < n; ++j) out[2 * (j0 + j)] = ar[j], out[2 * (j0 + j) + 1] = ai[j];
    }
}

void combine_portable(long K, int nodes, const double* phi_re, const double* phi_im, const std::complex<double>* z0,
                      const std::complex<double>* g0, double s, const std::complex<double>* m, const double* scale,
                      std::complex<double>* z) {
    combine(K, nodes, phi_re, phi_im, z0, g0, s, m, scale, z);
}

#if COILSPRING_HAVE_VECTOR_VARIANTS
__attribute__((target("avx2,fma"))) void combine_avx2(long K, int nodes, const double* phi_re, const double* phi_im,
                                                       const std::complex<double>* z0, const std::complex<double>* g0,
                                                       double s, const std::complex<double>* m, const double* scale,
                                                       std::complex<double>* z) {
    combine(K, nodes, phi_re, phi_im, z0, g0, s, m, scale, z);
}
#endif

}  // namespace

void phi_combination(long K, int nodes, const double* phi_re, const double* phi_im, const std::complex<double>* z0,
                     const std::complex<double>* g0, double s, const std::complex<double>* m, const double* scale,
                     std::complex<double>* z) {
#if COILSPRING_HAVE_VECTOR_VARIANTS
    if (supernodal::avx2_variants())
        return combine_avx2(K, nodes, phi_re, phi_im, z0, g0, s, m, scale, z);
#endif
    combine_portable(K, nodes, phi_re, phi_im, z0, g0, s, m, scale, z);
}

bool phi_functions_small(const std::complex<double>* lambda, long count, double s, int K, double* re, double* im) {
    if (K < 0 || K > 12) throw std::invalid_argument("phi_functions_small: K must be in 0..12");
#if COILSPRING_HAVE_VECTOR_VARIANTS
    if (supernodal::avx2_variants()) return phi_small_avx2(lambda, count, s, K, re, im);
#endif
    return phi_small_portable(lambda, count, s, K, re, im);
}

}  // namespace coilspring::detail
