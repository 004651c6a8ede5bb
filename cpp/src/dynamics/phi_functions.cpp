#include "dynamics/phi_functions.hpp"

#include <cmath>
#include <stdexcept>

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

}  // namespace coilspring::detail
