#pragma once
// Triangular solves with a CHOLMOD supernodal LL^T factor on blocks of kWidth = 8 right-hand
// sides stored row by row (the 8 values of a row contiguous: one AVX-512 register, two AVX2),
// or on a single one, in the factor's permuted order. Internal to the two-domain factorization.
//
// Why not cholmod_solve: with 8 right-hand sides it makes a dtrsm and a dgemm call per
// supernode, and the wire's factors have thousands of small supernodes (about 18 columns), so
// BLAS call, packing and gather overheads cost about as much as reading the factor. Here each
// supernode is one pass over its block, four columns at a time, with the 8 values of a row in
// one register. Measured on the paper spring's mesh (a) (4.4M entries per domain, both domains
// at once): 12-15 ms per 8-vector solve against 17-20 ms with cholmod_solve2, which is close
// to the memory bandwidth (each solve reads the factors twice, 140 MB at about 11 GB/s).
#include <atomic>

#include <cholmod.h>

// Whether AVX2 / AVX-512 variants can be compiled next to the baseline x86-64 the library is
// built for (GCC's target attribute): the sparse solve kernels here and the exact integrator's
// small loops (small_gemv.cpp, phi_functions.cpp, excursion_bound.cpp) follow kernel_isa().
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define COILSPRING_HAVE_VECTOR_VARIANTS 1
#else
#define COILSPRING_HAVE_VECTOR_VARIANTS 0
#endif

namespace coilspring::supernodal {

constexpr int kWidth = 8;

// The instruction set the kernels run with. The best one the CPU has is chosen at first use;
// the environment variable COILSPRING_KERNELS = portable | avx2 | avx512 | auto asks for
// another (one the CPU lacks falls back to the best it has). The variants round differently
// (FMA-free, but other summation widths), so results agree to the solvers' tolerances, not bit
// for bit; tests run both.
enum class KernelIsa { portable, avx2, avx512 };
const char* kernel_isa_name(KernelIsa isa);
namespace isa_cache {
// The kernels' instruction set once chosen (-1 before): read on every small product, so a plain
// atomic without a function-local static's guard.
extern std::atomic<int> chosen;
KernelIsa choose();  // the first use: the CPU's best or COILSPRING_KERNELS
}  // namespace isa_cache
inline KernelIsa kernel_isa() {
    const int chosen = isa_cache::chosen.load(std::memory_order_relaxed);
    return chosen >= 0 ? static_cast<KernelIsa>(chosen) : isa_cache::choose();
}
// Switches the kernels for later solves (tests); false, and no change, when the CPU lacks it.
bool select_kernel_isa(KernelIsa isa);
// True when the small loops with only an AVX2 + FMA variant besides the baseline take it.
inline bool avx2_variants() { return kernel_isa() != KernelIsa::portable; }

// Y <- L^-1 Y, Y: L.n rows x width, row-major; width kWidth or 1 (InvalidParameter otherwise).
void forward(const cholmod_factor& L, double* Y, int width);
// Y <- L^-T Y.
void backward(const cholmod_factor& L, double* Y, int width);

}  // namespace coilspring::supernodal
