#include "linalg/supernodal_solve.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

#include "coilspring/common/errors.hpp"

// Compiled for AVX-512 and AVX2 as well as the baseline x86-64 the library is built for; the
// variant is chosen once at run time from the CPU (and COILSPRING_KERNELS, see the header).
#if COILSPRING_HAVE_VECTOR_VARIANTS
// The 8-wide row vectors are passed between inlined helpers only, never across an ABI boundary.
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace coilspring::supernodal {
namespace {

struct Supernodes {
    const int* super;  // columns super[s] .. super[s+1]-1
    const int* pi;     // rows of s: s_rows[pi[s] .. pi[s+1]), the first ncols are its own columns
    const int* px;     // values of s: x[px[s] ..], nrows x ncols, column-major
    const int* s_rows;
    const double* x;
    int count;
};

// A row of W values as W / V native vectors of V doubles (GCC/Clang vector extension: V = 8
// for AVX-512, 4 for AVX2, 2 for SSE2, 1 for one value), loaded and stored unaligned. One
// vector of W = 8 on AVX2 would be lowered by the compiler through the stack.
template <int V>
struct Vec {
    typedef double type __attribute__((vector_size(V * sizeof(double))));
    typedef double unaligned __attribute__((vector_size(V * sizeof(double)), aligned(alignof(double)), may_alias));
};
template <>
struct Vec<1> {
    using type = double;
    using unaligned = double;
};

#define COILSPRING_INLINE __attribute__((always_inline)) inline
template <int W, int V>
struct Row {
    static constexpr int N = W / V;
    typename Vec<V>::type v[N];
    COILSPRING_INLINE Row& operator+=(const Row& o) {
        for (int k = 0; k < N; ++k) v[k] += o.v[k];
        return *this;
    }
    COILSPRING_INLINE Row& operator-=(const Row& o) {
        for (int k = 0; k < N; ++k) v[k] -= o.v[k];
        return *this;
    }
    COILSPRING_INLINE Row operator+(const Row& o) const { Row r = *this; return r += o; }
    COILSPRING_INLINE Row operator-(const Row& o) const { Row r = *this; return r -= o; }
    COILSPRING_INLINE Row operator*(double a) const {
        Row r;
        for (int k = 0; k < N; ++k) r.v[k] = v[k] * a;
        return r;
    }
    COILSPRING_INLINE friend Row operator*(double a, const Row& x) {
        Row r;
        for (int k = 0; k < N; ++k) r.v[k] = a * x.v[k];
        return r;
    }
};

template <int W, int V>
COILSPRING_INLINE Row<W, V> load(const double* p) {
    Row<W, V> r;
    for (int k = 0; k < Row<W, V>::N; ++k) r.v[k] = *reinterpret_cast<const typename Vec<V>::unaligned*>(p + k * V);
    return r;
}

template <int W, int V>
COILSPRING_INLINE void store(double* p, const Row<W, V>& r) {
    for (int k = 0; k < Row<W, V>::N; ++k) *reinterpret_cast<typename Vec<V>::unaligned*>(p + k * V) = r.v[k];
}

Supernodes supernodes_of(const cholmod_factor& L) {
    return {static_cast<const int*>(L.super), static_cast<const int*>(L.pi), static_cast<const int*>(L.px),
            static_cast<const int*>(L.s),     static_cast<const double*>(L.x), static_cast<int>(L.nsuper)};
}

// The kernels are inlined into the per-instruction-set entry points at the end.
template <int W, int V>
COILSPRING_INLINE void forward_rows(const cholmod_factor& L, double* Y) {
    using Row = coilspring::supernodal::Row<W, V>;
    const Supernodes sn = supernodes_of(L);
    for (int s = 0; s < sn.count; ++s) {
        const int k1 = sn.super[s], nc = sn.super[s + 1] - k1, nr = sn.pi[s + 1] - sn.pi[s];
        const double* Ls = sn.x + sn.px[s];  // L(i, j) = Ls[i + j nr]
        const int* rows = sn.s_rows + sn.pi[s];
        double* top = Y + static_cast<std::size_t>(k1) * W;  // the supernode's own rows
        for (int j = 0; j < nc; ++j) {                       // diagonal block: forward substitution
            const Row yj = load<W, V>(top + j * W) * (1.0 / Ls[j + j * nr]);
            store<W, V>(top + j * W, yj);
            for (int i = j + 1; i < nc; ++i) store<W, V>(top + i * W, load<W, V>(top + i * W) - Ls[i + j * nr] * yj);
        }
        // Rows below: y_rows -= L(rows, j) y_j, four columns j at a time: four contiguous
        // streams of the factor, each gathered row read and written once per four columns.
        int j = 0;
        for (; j + 4 <= nc; j += 4) {
            const Row t0 = load<W, V>(top + j * W), t1 = load<W, V>(top + (j + 1) * W);
            const Row t2 = load<W, V>(top + (j + 2) * W), t3 = load<W, V>(top + (j + 3) * W);
            const double* l = Ls + j * nr;
            for (int i = nc; i < nr; ++i) {
                double* yi = Y + static_cast<std::size_t>(rows[i]) * W;
                store<W, V>(yi, load<W, V>(yi) - (l[i] * t0 + l[i + nr] * t1) - (l[i + 2 * nr] * t2 + l[i + 3 * nr] * t3));
            }
        }
        for (; j < nc; ++j) {
            const Row t = load<W, V>(top + j * W);
            const double* l = Ls + j * nr;
            for (int i = nc; i < nr; ++i) {
                double* yi = Y + static_cast<std::size_t>(rows[i]) * W;
                store<W, V>(yi, load<W, V>(yi) - l[i] * t);
            }
        }
    }
}

template <int W, int V>
COILSPRING_INLINE void backward_rows(const cholmod_factor& L, double* Y) {
    using Row = coilspring::supernodal::Row<W, V>;
    const Supernodes sn = supernodes_of(L);
    for (int s = sn.count - 1; s >= 0; --s) {
        const int k1 = sn.super[s], nc = sn.super[s + 1] - k1, nr = sn.pi[s + 1] - sn.pi[s];
        const double* Ls = sn.x + sn.px[s];
        const int* rows = sn.s_rows + sn.pi[s];
        double* top = Y + static_cast<std::size_t>(k1) * W;
        // Rows below: y_j -= L(rows, j)' y_rows, four columns at a time (each gathered row once).
        int j = 0;
        for (; j + 4 <= nc; j += 4) {
            const double* l = Ls + j * nr;
            Row acc0 = Row{}, acc1 = Row{}, acc2 = Row{}, acc3 = Row{};
            for (int i = nc; i < nr; ++i) {
                const Row t = load<W, V>(Y + static_cast<std::size_t>(rows[i]) * W);
                acc0 += l[i] * t;
                acc1 += l[i + nr] * t;
                acc2 += l[i + 2 * nr] * t;
                acc3 += l[i + 3 * nr] * t;
            }
            store<W, V>(top + j * W, load<W, V>(top + j * W) - acc0);
            store<W, V>(top + (j + 1) * W, load<W, V>(top + (j + 1) * W) - acc1);
            store<W, V>(top + (j + 2) * W, load<W, V>(top + (j + 2) * W) - acc2);
            store<W, V>(top + (j + 3) * W, load<W, V>(top + (j + 3) * W) - acc3);
        }
        for (; j < nc; ++j) {
            const double* l = Ls + j * nr;
            Row acc0 = Row{}, acc1 = Row{};
            int i = nc;
            for (; i + 2 <= nr; i += 2) {
                acc0 += l[i] * load<W, V>(Y + static_cast<std::size_t>(rows[i]) * W);
                acc1 += l[i + 1] * load<W, V>(Y + static_cast<std::size_t>(rows[i + 1]) * W);
            }
            if (i < nr) acc0 += l[i] * load<W, V>(Y + static_cast<std::size_t>(rows[i]) * W);
            store<W, V>(top + j * W, load<W, V>(top + j * W) - acc0 - acc1);
        }
        // Diagonal block: back substitution, each dot product in four partial sums (one chain
        // of dependent multiply-adds per row would wait on the adder's latency: large
        // supernodes made this part three times the forward substitution's cost).
        for (int j = nc - 1; j >= 0; --j) {
            const double* l = Ls + j * nr;
            Row a0 = load<W, V>(top + j * W), a1 = Row{}, a2 = Row{}, a3 = Row{};
            int i = j + 1;
            for (; i + 4 <= nc; i += 4) {
                a0 -= l[i] * load<W, V>(top + i * W);
                a1 -= l[i + 1] * load<W, V>(top + (i + 1) * W);
                a2 -= l[i + 2] * load<W, V>(top + (i + 2) * W);
                a3 -= l[i + 3] * load<W, V>(top + (i + 3) * W);
            }
            for (; i < nc; ++i) a0 -= l[i] * load<W, V>(top + i * W);
            store<W, V>(top + j * W, ((a0 + a1) + (a2 + a3)) * (1.0 / l[j]));
        }
    }
}

// One entry point per kernel, width and instruction set; the kernels above are inlined into
// each, so that each is compiled for its own instruction set.
using Kernel = void (*)(const cholmod_factor&, double*);
struct KernelSet {
    Kernel forward_8, forward_1, backward_8, backward_1;
};

// The variadic part is the function attribute (none for the portable set).
// V: the doubles of the set's native vector register.
#define COILSPRING_KERNEL_SET(suffix, V, ...)                                                                  \
    __VA_ARGS__ void forward_8_##suffix(const cholmod_factor& L, double* Y) { forward_rows<8, V>(L, Y); }   \
    __VA_ARGS__ void forward_1_##suffix(const cholmod_factor& L, double* Y) { forward_rows<1, 1>(L, Y); }   \
    __VA_ARGS__ void backward_8_##suffix(const cholmod_factor& L, double* Y) { backward_rows<8, V>(L, Y); } \
    __VA_ARGS__ void backward_1_##suffix(const cholmod_factor& L, double* Y) { backward_rows<1, 1>(L, Y); } \
    constexpr KernelSet kernels_##suffix{forward_8_##suffix, forward_1_##suffix, backward_8_##suffix, backward_1_##suffix};

COILSPRING_KERNEL_SET(portable, 2)
#if COILSPRING_HAVE_VECTOR_VARIANTS
COILSPRING_KERNEL_SET(avx2, 4, __attribute__((target("avx2"))))
COILSPRING_KERNEL_SET(avx512, 8, __attribute__((target("avx512f"))))
#endif

bool cpu_has(KernelIsa isa) {
#if COILSPRING_HAVE_VECTOR_VARIANTS
    __builtin_cpu_init();
    if (isa == KernelIsa::avx512) return __builtin_cpu_supports("avx512f");
    if (isa == KernelIsa::avx2) return __builtin_cpu_supports("avx2");
#endif
    return isa == KernelIsa::portable;
}

// The best the CPU has, or what COILSPRING_KERNELS asks for (never more than the CPU has).
KernelIsa initial_isa() {
    KernelIsa best = cpu_has(KernelIsa::avx512) ? KernelIsa::avx512
                     : cpu_has(KernelIsa::avx2) ? KernelIsa::avx2
                                                : KernelIsa::portable;
    const char* asked = std::getenv("COILSPRING_KERNELS");
    if (asked == nullptr || *asked == '\0' || std::strcmp(asked, "auto") == 0) return best;
    for (KernelIsa isa : {KernelIsa::portable, KernelIsa::avx2, KernelIsa::avx512})
        if (std::strcmp(asked, kernel_isa_name(isa)) == 0) return cpu_has(isa) ? isa : best;
    throw InvalidParameter("COILSPRING_KERNELS", std::string("must be auto, portable, avx2 or avx512, got '") + asked + "'");
}

const KernelSet& kernels() {
#if COILSPRING_HAVE_VECTOR_VARIANTS
    switch (kernel_isa()) {
        case KernelIsa::avx512: return kernels_avx512;
        case KernelIsa::avx2: return kernels_avx2;
        case KernelIsa::portable: break;
    }
#endif
    return kernels_portable;
}

}  // namespace

const char* kernel_isa_name(KernelIsa isa) {
    switch (isa) {
        case KernelIsa::avx512: return "avx512";
        case KernelIsa::avx2: return "avx2";
        case KernelIsa::portable: break;
    }
    return "portable";
}

namespace isa_cache {
std::atomic<int> chosen{-1};
KernelIsa choose() {
    // The first choice, once (a bad COILSPRING_KERNELS throws here, and again on the next use);
    // a choice made already by select_kernel_isa() stays.
    static const KernelIsa initial = initial_isa();
    int none = -1;
    chosen.compare_exchange_strong(none, static_cast<int>(initial), std::memory_order_relaxed);
    return static_cast<KernelIsa>(chosen.load(std::memory_order_relaxed));
}
}  // namespace isa_cache

bool select_kernel_isa(KernelIsa isa) {
    if (!cpu_has(isa)) return false;
    isa_cache::choose();  // COILSPRING_KERNELS is checked on first use, whichever call that is
    isa_cache::chosen.store(static_cast<int>(isa), std::memory_order_relaxed);
    return true;
}

void forward(const cholmod_factor& L, double* Y, int width) {
    if (width == kWidth) return kernels().forward_8(L, Y);
    if (width == 1) return kernels().forward_1(L, Y);
    throw InvalidParameter("width", "must be 1 or " + std::to_string(kWidth));
}

void backward(const cholmod_factor& L, double* Y, int width) {
    if (width == kWidth) return kernels().backward_8(L, Y);
    if (width == 1) return kernels().backward_1(L, Y);
    throw InvalidParameter("width", "must be 1 or " + std::to_string(kWidth));
}

}  // namespace coilspring::supernodal
