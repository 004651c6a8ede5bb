#pragma once
// The phi functions of exponential integrators, phi_0(z) = e^z and
//   phi_k(z) = integral_0^1 e^{(1 - s) z} s^(k-1) / (k-1)! ds = sum_{j>=0} z^j / (j + k)!,
// which give the exact response of x' = lambda x + P(t) to a polynomial forcing P over a step:
//   integral_0^h e^{lambda (h - r)} (r / h)^i dr = h i! phi_{i+1}(lambda h).
#include <complex>

namespace coilspring::detail {

// phi_0(z) .. phi_K(z) into phi[0..K], accurate to a few ulps for any z (series for small |z|,
// the recurrence phi_{k+1} = (phi_k - 1/k!) / z where it is stable). K <= 12.
void phi_functions(std::complex<double> z, int K, std::complex<double>* phi);

// phi_0 .. phi_K of z_j = lambda_j s for all `count` modes at once, into re[k * count + j] and
// im[k * count + j] (K <= 12): a Horner sum of phi_K's series and the downward recurrence, no
// library calls and loops over the modes that vectorise, as accurate as phi_functions() (a few
// ulps). Only for small arguments: returns false, writing nothing useful, when some |z_j| > 2 or
// Re z_j < -1/2 (phi_0 = z phi_1 + 1 would then cancel), where phi_functions() is the way.
bool phi_functions_small(const std::complex<double>* lambda, long count, double s, int K, double* re, double* im);

// The exact propagation over s of K modes from their phi functions (re / im as
// phi_functions_small() writes them, phi_0 .. phi_nodes):
//   z_j = phi_0 z0_j + phi_1 s g0_j + sum_i phi_{i+1} scale_i m_ij,
// m (K x nodes, column-major) the modal interpolant coefficients. Loops over the modes, also
// compiled for AVX2 + FMA (the kernels' choice).
void phi_combination(long K, int nodes, const double* phi_re, const double* phi_im, const std::complex<double>* z0,
                     const std::complex<double>* g0, double s, const std::complex<double>* m, const double* scale,
                     std::complex<double>* z);

}  // namespace coilspring::detail
