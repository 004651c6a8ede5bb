#include "coilspring/cholmod_solver.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "coilspring/errors.hpp"

namespace coilspring {

struct CholmodSolver::Impl {
    mutable cholmod_common common;  // CHOLMOD's workspace: solves write to it
    cholmod_factor* factor = nullptr;
    Kind kind = Kind::llt;
    Ordering ordering = Ordering::amd;
    int n = 0;

    Impl() {
        cholmod_start(&common);
        common.print = 0;  // failures are reported as exceptions, not on stderr
    }
    ~Impl() {
        if (factor) cholmod_free_factor(&factor, &common);
        cholmod_finish(&common);
    }
};

namespace {

// A cholmod_sparse view of an Eigen compressed column-major matrix (no copy).
cholmod_sparse view_of(const SparseMatrix& A) {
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

cholmod_dense view_of(double* data, int rows, int cols) {
    cholmod_dense d{};
    d.nrow = rows;
    d.ncol = cols;
    d.nzmax = static_cast<size_t>(rows) * cols;
    d.d = rows;
    d.x = data;
    d.xtype = CHOLMOD_REAL;
    d.dtype = CHOLMOD_DOUBLE;
    return d;
}

// METIS nested-dissection ordering of A's graph with consecutive columns of identical pattern
// merged into one vertex (for FE matrices: the DOFs of a node), expanded back to the columns.
// Any permutation is valid: a poor grouping (e.g. an unsymmetric stored pattern) only costs
// fill, never correctness. Returns false when METIS fails (the caller falls back to AMD).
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

}  // namespace

CholmodSolver::CholmodSolver(const SparseMatrix& A_in, Kind kind, Ordering ordering) : impl_(std::make_unique<Impl>()) {
    if (A_in.rows() != A_in.cols() || A_in.rows() == 0)
        throw InvalidParameter("matrix", "must be square and non-empty, got " + std::to_string(A_in.rows()) + " x " +
                                             std::to_string(A_in.cols()));
    SparseMatrix compressed;
    const SparseMatrix* A = &A_in;
    if (!A_in.isCompressed()) {
        compressed = A_in;
        compressed.makeCompressed();
        A = &compressed;
    }
    for (Eigen::Index k = 0; k < A->nonZeros(); ++k)
        if (!std::isfinite(A->valuePtr()[k])) throw InvalidParameter("matrix", "entries must be finite");

    impl_->kind = kind;
    impl_->n = static_cast<int>(A->rows());
    cholmod_common& c = impl_->common;
    if (kind == Kind::ldlt) {
        c.supernodal = CHOLMOD_SIMPLICIAL;  // supernodal is LL^T only
        c.final_ll = 0;
    } else {
        c.final_ll = 1;  // simplicial factors are LDL^T unless asked: LL^T detects indefiniteness
    }
    c.quick_return_if_not_posdef = 1;
    cholmod_sparse view = view_of(*A);
    if (ordering == Ordering::automatic)
        ordering = impl_->n >= kMetisMinRows ? Ordering::metis : Ordering::amd;
    std::vector<int> perm;
    if (ordering == Ordering::metis && !compressed_metis_ordering(*A, c, perm)) ordering = Ordering::amd;
    impl_->ordering = ordering;
    c.nmethods = 1;
    if (ordering == Ordering::metis) {
        c.method[0].ordering = CHOLMOD_GIVEN;  // CHOLMOD still postorders it by the elimination tree
        impl_->factor = cholmod_analyze_p(&view, perm.data(), nullptr, 0, &c);
    } else {
        c.method[0].ordering = CHOLMOD_AMD;
        impl_->factor = cholmod_analyze(&view, &c);
    }
    if (!impl_->factor || c.status < CHOLMOD_OK)
        throw SolverError("CHOLMOD analysis failed (status " + std::to_string(c.status) + ")");
    cholmod_factorize(&view, impl_->factor, &c);
    if (c.status == CHOLMOD_NOT_POSDEF || impl_->factor->minor < impl_->factor->n) {
        const auto col = impl_->factor->minor;
        throw SolverError(std::string(kind == Kind::llt ? "matrix is not positive definite"
                                                        : "LDL^T factorization hit a zero pivot") +
                          " (CHOLMOD stopped at column " + std::to_string(col) + " of " + std::to_string(impl_->n) +
                          ")");
    }
    if (kind == Kind::llt && !impl_->factor->is_ll) throw SolverError("internal: CHOLMOD did not return an LL^T factor");
    if (c.status < CHOLMOD_OK) throw SolverError("CHOLMOD factorization failed (status " + std::to_string(c.status) + ")");
}

CholmodSolver::~CholmodSolver() = default;
CholmodSolver::CholmodSolver(CholmodSolver&&) noexcept = default;
CholmodSolver& CholmodSolver::operator=(CholmodSolver&&) noexcept = default;

CholmodSolver::Kind CholmodSolver::kind() const { return impl_->kind; }
CholmodSolver::Ordering CholmodSolver::ordering() const { return impl_->ordering; }
int CholmodSolver::rows() const { return impl_->n; }

double CholmodSolver::factor_nonzeros() const {
    const cholmod_factor* L = impl_->factor;
    if (L->is_super) {
        // Each supernode stores a dense nrows x ncols block.
        const int* super = static_cast<const int*>(L->super);
        const int* pi = static_cast<const int*>(L->pi);
        double nz = 0;
        for (size_t s = 0; s < L->nsuper; ++s)
            nz += double(pi[s + 1] - pi[s]) * double(super[s + 1] - super[s]);
        return nz;
    }
    const int* nz = static_cast<const int*>(L->nz);
    double total = 0;
    for (size_t j = 0; j < L->n; ++j) total += nz[j];
    return total;
}

int CholmodSolver::negative_pivots() const {
    const cholmod_factor* L = impl_->factor;
    if (impl_->kind != Kind::ldlt || L->is_ll || L->is_super)
        throw SolverError("negative_pivots needs an LDL^T factorization (Kind::ldlt)");
    const int* p = static_cast<const int*>(L->p);
    const double* x = static_cast<const double*>(L->x);
    int negative = 0;
    for (size_t j = 0; j < L->n; ++j)
        if (x[p[j]] < 0.0) ++negative;  // the diagonal D_jj is the first entry of column j
    return negative;
}

void CholmodSolver::solve_in_place(const double* x, double* y) const {
    cholmod_common& c = impl_->common;
    cholmod_dense b = view_of(const_cast<double*>(x), impl_->n, 1);
    cholmod_dense* r = cholmod_solve(CHOLMOD_A, impl_->factor, &b, &c);
    if (!r) throw SolverError("CHOLMOD solve failed (status " + std::to_string(c.status) + ")");
    const double* rx = static_cast<const double*>(r->x);
    std::copy(rx, rx + impl_->n, y);
    cholmod_free_dense(&r, &c);
}

Eigen::VectorXd CholmodSolver::solve(const Eigen::VectorXd& b) const {
    if (b.size() != impl_->n)
        throw InvalidParameter("b", "length must be " + std::to_string(impl_->n) + ", got " + std::to_string(b.size()));
    Eigen::VectorXd y(impl_->n);
    solve_in_place(b.data(), y.data());
    return y;
}

Eigen::MatrixXd CholmodSolver::solve(const Eigen::MatrixXd& B) const {
    if (B.rows() != impl_->n)
        throw InvalidParameter("B", "must have " + std::to_string(impl_->n) + " rows, got " + std::to_string(B.rows()));
    if (B.cols() == 0) return Eigen::MatrixXd(impl_->n, 0);
    cholmod_common& c = impl_->common;
    cholmod_dense b = view_of(const_cast<double*>(B.data()), impl_->n, static_cast<int>(B.cols()));
    cholmod_dense* r = cholmod_solve(CHOLMOD_A, impl_->factor, &b, &c);
    if (!r) throw SolverError("CHOLMOD solve failed (status " + std::to_string(c.status) + ")");
    Eigen::MatrixXd Y = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(r->x), impl_->n, B.cols());
    cholmod_free_dense(&r, &c);
    return Y;
}

}  // namespace coilspring
