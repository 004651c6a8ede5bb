#pragma once
// The minimum of a cubic over [0, 1] (the gap bounds of step_cubic's steps). Internal header.
#include <algorithm>
#include <cmath>

namespace coilspring::detail {

// min over x in [0, 1] of q0 + q1 x + q2 x^2 + q3 x^3: at an end or at the interior local
// minimum, the root of p' = a x^2 + b x + q1 (a = 3 q3, b = 2 q2) where p'' = 2 a x + b > 0:
// x = (-b + r) / (2 a) with r = sqrt(b^2 - 4 a q1) (there p'' = r), or -q1 / b when a = 0 < b.
inline double cubic_minimum(double q0, double q1, double q2, double q3) {
    double low = std::min(q0, q0 + q1 + q2 + q3);
    const double a = 3.0 * q3, b = 2.0 * q2;
    double x = -1.0;
    if (a != 0.0) {
        const double disc = b * b - 4.0 * a * q1;
        if (disc > 0.0) x = (-b + std::sqrt(disc)) / (2.0 * a);
    } else if (b > 0.0) {
        x = -q1 / b;
    }
    if (x > 0.0 && x < 1.0) low = std::min(low, q0 + x * (q1 + x * (q2 + x * q3)));
    return low;
}

}  // namespace coilspring::detail
