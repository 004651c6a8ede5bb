#pragma once
// The free intervals' per-mode excursion bound over one step (free_intervals.cpp) and the free
// steps' bound of the dynamic rest (free_steps.cpp), as loops over the modes compiled for the
// baseline and for AVX2 + FMA (the kernels' choice,
// supernodal::kernel_isa(), as linalg/small_gemv.hpp). Internal header.
#include <complex>

namespace coilspring::detail {

// For each of K modes, on interleaved (re, im) z0 (the step's start), f (the forcing at the
// start, less g0), g0, il = 1 / lambda and ref (the bound's reference state):
//   dev_j = max(dev_j, |z0_j - ref_j| + min(2, speed_j h) |z0_j + (f_j + g0_j) il_j| + h v_j),
// v_j bounding the forcing's variation over the step and speed_j = |lambda_j|.
void excursion_bound(long K, const double* z0, const double* f, const double* g0, const double* il,
                     const double* speed, const double* v, double h, const double* ref, double* dev);

// The free steps' bound of each mode's dynamic rest (free_steps.cpp), the same way:
//   W_j = |z0_j + (f_j + g0_j) il_j| + rate_j il_abs_j.
void dynamic_rest_bound(long K, const double* z0, const double* f, const double* g0, const double* il,
                        const double* rate, const double* il_abs, double* W);

}  // namespace coilspring::detail
