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

}  // namespace coilspring::detail
