#pragma once
// Shared by the libFuzzer targets (docs/reliability.md, "libFuzzer targets"): an input ends in a
// result or in coilspring::InvalidParameter; anything else (another exception, a non-finite
// result) aborts, which libFuzzer reports as a crash with the input that caused it.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>

namespace coilspring_fuzz {

[[noreturn]] inline void finding(const char* what, const char* detail = "") {
    std::fprintf(stderr, "coilspring fuzz finding: %s %s\n", what, detail);
    std::abort();
}

inline void require_finite(double v, const char* what) {
    if (!std::isfinite(v)) finding("non-finite result:", what);
}

// A double that is often near `base` (scaled, sign-flipped) and sometimes anything: NaN, inf,
// 0, -0, the smallest subnormal, the largest double or raw bits.
inline double value_near(FuzzedDataProvider& in, double base) {
    switch (in.ConsumeIntegralInRange<int>(0, 9)) {
        case 0: return base;
        case 1: return base * in.ConsumeFloatingPointInRange<double>(0.5, 2.0);
        case 2: return base * std::ldexp(1.0, in.ConsumeIntegralInRange<int>(-60, 60));
        case 3: return -base;
        case 4: return std::numeric_limits<double>::quiet_NaN();
        case 5: return in.ConsumeBool() ? HUGE_VAL : -HUGE_VAL;
        case 6: return in.ConsumeBool() ? 0.0 : -0.0;
        case 7: return in.ConsumeBool() ? std::numeric_limits<double>::denorm_min() : std::numeric_limits<double>::max();
        case 8: return in.ConsumeFloatingPoint<double>();
        default: return base * (1.0 + in.ConsumeFloatingPointInRange<double>(-1e-6, 1e-6));
    }
}

}  // namespace coilspring_fuzz
