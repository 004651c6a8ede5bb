#pragma once
// CHOLMOD's status codes in words, and the memory check between analysis and factorization
// (issue 20: "status -2" is CHOLMOD's out-of-memory code and must be named as such).
#include <cholmod.h>

#include <algorithm>
#include <string>

#include "coilspring/common/memory.hpp"

namespace coilspring::cholmod_status {

inline std::string text(int status) {
    switch (status) {
        case CHOLMOD_OUT_OF_MEMORY: return "out of memory (CHOLMOD status -2); use a coarser mesh";
        case CHOLMOD_TOO_LARGE: return "problem too large for CHOLMOD's integer type (status -3); use a coarser mesh";
        case CHOLMOD_NOT_INSTALLED: return "CHOLMOD method not installed (status -1)";
        case CHOLMOD_INVALID: return "invalid input to CHOLMOD (status -4)";
        case CHOLMOD_GPU_PROBLEM: return "CHOLMOD GPU failure (status -5)";
        case CHOLMOD_NOT_POSDEF: return "matrix not positive definite (CHOLMOD status 1)";
        case CHOLMOD_DSMALL: return "tiny diagonal entry (CHOLMOD status 2)";
        default: return "CHOLMOD status " + std::to_string(status);
    }
}

// After cholmod_analyze: the numeric factor will hold nnz(L) entries (supernodal: L->xsize,
// which includes the supernodes' padding), values plus row indices at 12 bytes each, and
// CHOLMOD's work space on top (factor 1.25). `copies` factors are made at once.
inline void require_factor_memory(const cholmod_common& c, const cholmod_factor* L, double copies = 1.0) {
    const double entries = std::max(c.lnz, L->is_super ? static_cast<double>(L->xsize) : 0.0) * copies;
    require_memory("mesh", 1.25 * 12.0 * entries,
                   "the sparse Cholesky factor (" + std::to_string(static_cast<long long>(entries)) + " entries)",
                   "use a coarser mesh: fewer section_divisions or segments_per_coil, or a larger element_size "
                   "(CLI: --mesh coarse)");
}

}  // namespace coilspring::cholmod_status
