#include "coilspring/linalg/cholmod_solver.hpp"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "linalg/cholmod_status.hpp"
#include "linalg/cholmod_views.hpp"
#include "coilspring/common/errors.hpp"
#include "linalg/two_domain_factor.hpp"

namespace coilspring {

struct CholmodSolver::Impl {
    mutable cholmod_common common;  // CHOLMOD's workspace: solves write to it
    cholmod_factor* factor = nullptr;        // whole factorization, or
    std::unique_ptr<TwoDomainFactor> split;  // two domains (then factor is null)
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

CholmodSolver::CholmodSolver(const SparseMatrix& A_in, Kind kind, Ordering ordering, Domains domains,
                             const std::vector<int>& partition)
    : impl_(std::make_unique<Impl>()) {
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
    if (!partition.empty() && static_cast<Eigen::Index>(partition.size()) != A->rows())
        throw InvalidParameter("partition", "needs one entry per row (" + std::to_string(A->rows()) + "), got " +
                                                std::to_string(partition.size()));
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
    if (ordering == Ordering::automatic)
        ordering = impl_->n >= kMetisMinRows ? Ordering::metis : Ordering::amd;
    const bool try_split = kind == Kind::llt && (domains == Domains::two ||
                                                 (domains == Domains::automatic && impl_->n >= kTwoDomainMinRows &&
                                                  TwoDomainFactor::parallel_available()));
    if (try_split) {
        impl_->split = TwoDomainFactor::factorize(*A, ordering == Ordering::metis, partition);
        if (impl_->split) {
            impl_->ordering = ordering;
            return;
        }
    }
    cholmod_sparse view = cholmod_views::sparse_view(*A);
    std::vector<int> perm;
    if (ordering == Ordering::metis && !cholmod_views::compressed_metis_ordering(*A, c, perm)) ordering = Ordering::amd;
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
        throw SolverError("CHOLMOD analysis failed: " + cholmod_status::text(c.status));
    cholmod_status::require_factor_memory(c, impl_->factor);
    cholmod_factorize(&view, impl_->factor, &c);
    if (c.status == CHOLMOD_NOT_POSDEF || impl_->factor->minor < impl_->factor->n) {
        const auto col = impl_->factor->minor;
        throw SolverError(std::string(kind == Kind::llt ? "matrix is not positive definite"
                                                        : "LDL^T factorization hit a zero pivot") +
                          " (CHOLMOD stopped at column " + std::to_string(col) + " of " + std::to_string(impl_->n) +
                          ")");
    }
    if (kind == Kind::llt && !impl_->factor->is_ll) throw SolverError("internal: CHOLMOD did not return an LL^T factor");
    if (c.status < CHOLMOD_OK) throw SolverError("CHOLMOD factorization failed: " + cholmod_status::text(c.status));
}

CholmodSolver::~CholmodSolver() = default;
CholmodSolver::CholmodSolver(CholmodSolver&&) noexcept = default;
CholmodSolver& CholmodSolver::operator=(CholmodSolver&&) noexcept = default;

CholmodSolver::Kind CholmodSolver::kind() const { return impl_->kind; }
CholmodSolver::Ordering CholmodSolver::ordering() const { return impl_->ordering; }
int CholmodSolver::rows() const { return impl_->n; }
int CholmodSolver::domains() const { return impl_->split ? 2 : 1; }

double CholmodSolver::factor_nonzeros() const {
    return impl_->split ? impl_->split->factor_nonzeros() : cholmod_views::factor_entries(impl_->factor);
}

int CholmodSolver::negative_pivots() const {
    const cholmod_factor* L = impl_->factor;
    if (impl_->kind != Kind::ldlt || !L || L->is_ll || L->is_super)
        throw SolverError("negative_pivots needs an LDL^T factorization (Kind::ldlt)");
    const int* p = static_cast<const int*>(L->p);
    const double* x = static_cast<const double*>(L->x);
    int negative = 0;
    for (size_t j = 0; j < L->n; ++j)
        if (x[p[j]] < 0.0) ++negative;  // the diagonal D_jj is the first entry of column j
    return negative;
}

void CholmodSolver::solve_in_place(const double* x, double* y) const {
    if (impl_->split) return impl_->split->solve(x, y, 1);
    cholmod_common& c = impl_->common;
    cholmod_dense b = cholmod_views::dense_view(const_cast<double*>(x), impl_->n, 1, impl_->n);
    cholmod_dense* r = cholmod_solve(CHOLMOD_A, impl_->factor, &b, &c);
    if (!r) throw SolverError("CHOLMOD solve failed: " + cholmod_status::text(c.status));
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
    if (impl_->split) {
        Eigen::MatrixXd Y(impl_->n, B.cols());
        impl_->split->solve(B.data(), Y.data(), static_cast<int>(B.cols()));
        return Y;
    }
    cholmod_common& c = impl_->common;
    cholmod_dense b = cholmod_views::dense_view(const_cast<double*>(B.data()), impl_->n, static_cast<int>(B.cols()), impl_->n);
    cholmod_dense* r = cholmod_solve(CHOLMOD_A, impl_->factor, &b, &c);
    if (!r) throw SolverError("CHOLMOD solve failed: " + cholmod_status::text(c.status));
    Eigen::MatrixXd Y = Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(r->x), impl_->n, B.cols());
    cholmod_free_dense(&r, &c);
    return Y;
}

}  // namespace coilspring
