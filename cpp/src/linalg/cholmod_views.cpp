#include "linalg/cholmod_views.hpp"

#include <algorithm>

namespace coilspring::cholmod_views {

cholmod_sparse sparse_view(const SparseMatrix& A) {
    cholmod_sparse s{};
    s.nrow = A.rows();
    s.ncol = A.cols();
    s.nzmax = A.nonZeros();
    s.p = const_cast<int*>(A.outerIndexPtr());
    s.i = const_cast<int*>(A.innerIndexPtr());
    s.x = const_cast<double*>(A.valuePtr());
    s.stype = -1;  // symmetric, lower triangle used
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
}

cholmod_dense dense_view(double* data, int rows, int cols, int stride) {
    cholmod_dense d{};
    d.nrow = rows;
    d.ncol = cols;
    d.nzmax = static_cast<size_t>(stride) * cols;
    d.d = stride;
    d.x = data;
    d.xtype = CHOLMOD_REAL;
    d.dtype = CHOLMOD_DOUBLE;
    return d;
}

bool compressed_metis_ordering(const SparseMatrix& A, cholmod_common& c, std::vector<int>& perm) {
    const int n = static_cast<int>(A.cols());
    const int* p = A.outerIndexPtr();
    const int* rows = A.innerIndexPtr();
    std::vector<int> group(n), first;
    first.reserve(n / 3 + 1);
    for (int j = 0; j < n; ++j) {
        const bool same = j > 0 && p[j + 1] - p[j] == p[j] - p[j - 1] && std::equal(rows + p[j], rows + p[j + 1], rows + p[j - 1]);
        if (!same) first.push_back(j);
        group[j] = static_cast<int>(first.size()) - 1;
    }
    const int ng = static_cast<int>(first.size());
    first.push_back(n);
    // Lower triangle of the group graph (CHOLMOD symmetrizes it).
    std::vector<int> gp(ng + 1, 0), gi;
    gi.reserve(A.nonZeros() / 9 + ng);
    std::vector<int> mark(ng, -1);
    for (int g = 0; g < ng; ++g) {
        const int j = first[g];
        const size_t begin = gi.size();
        for (int q = p[j]; q < p[j + 1]; ++q) {
            const int h = group[rows[q]];
            if (h >= g && mark[h] != g) mark[h] = g, gi.push_back(h);
        }
        std::sort(gi.begin() + begin, gi.end());
        gp[g + 1] = static_cast<int>(gi.size());
    }
    cholmod_sparse graph{};
    graph.nrow = graph.ncol = ng;
    graph.nzmax = gi.size();
    graph.p = gp.data();
    graph.i = gi.data();
    graph.stype = -1;
    graph.itype = CHOLMOD_INT;
    graph.xtype = CHOLMOD_PATTERN;
    graph.dtype = CHOLMOD_DOUBLE;
    graph.sorted = 1;
    graph.packed = 1;
    std::vector<int> group_perm(ng);
    if (!cholmod_metis(&graph, nullptr, 0, 0, group_perm.data(), &c) || c.status < CHOLMOD_OK) return false;
    perm.clear();
    perm.reserve(n);
    for (int g : group_perm)
        for (int j = first[g]; j < first[g + 1]; ++j) perm.push_back(j);
    return static_cast<int>(perm.size()) == n;
}

double factor_entries(const cholmod_factor* L) {
    if (L->is_super) {
        const int* super = static_cast<const int*>(L->super);
        const int* pi = static_cast<const int*>(L->pi);
        double nz = 0;
        for (size_t s = 0; s < L->nsuper; ++s) nz += double(pi[s + 1] - pi[s]) * double(super[s + 1] - super[s]);
        return nz;
    }
    const int* nz = static_cast<const int*>(L->nz);
    double total = 0;
    for (size_t j = 0; j < L->n; ++j) total += nz[j];
    return total;
}

}  // namespace coilspring::cholmod_views
