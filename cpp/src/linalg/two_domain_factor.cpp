#include "linalg/two_domain_factor.hpp"

#include <cholmod.h>

#include <algorithm>
#include <exception>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "linalg/blas_products.hpp"
#include "linalg/cholmod_status.hpp"
#include "linalg/cholmod_views.hpp"
#include "coilspring/common/errors.hpp"
#include "linalg/supernodal_solve.hpp"

namespace coilspring {

struct TwoDomainFactor::Domain {
    cholmod_common common;             // CHOLMOD workspace of this domain (analysis, factorization)
    cholmod_factor* factor = nullptr;
    std::vector<int> interior;         // local row i < ni -> global row, ascending
    std::vector<int> permuted_global;  // position q < ni of the factor's ordering -> global row
    std::vector<int> separator_slot;   // position ni + k of the factor's ordering -> separator index
    Eigen::MatrixXd L_ss;              // separator block of the factor (lower, factor's order)
    mutable std::vector<double> work;  // solves: blocks of supernodal::kWidth right-hand sides

    Domain() {
        cholmod_start(&common);
        common.print = 0;
    }
    ~Domain() {
        if (factor) cholmod_free_factor(&factor, &common);
        cholmod_finish(&common);
    }
    int interior_size() const { return static_cast<int>(interior.size()); }
};

namespace {

// Runs task(0) and task(1) on two threads when OpenMP has two to give (serially otherwise, e.g.
// inside a caller's parallel region), OpenBLAS single-threaded meanwhile. Rethrows the first
// exception of either task.
template <class Task>
void on_both_domains(const Task& task) {
    std::exception_ptr failure[2];
    auto run = [&](int p) {
        try {
            task(p);
        } catch (...) {
            failure[p] = std::current_exception();
        }
    };
    if (TwoDomainFactor::parallel_available()) {
        const blas::SingleThreadedBlas serial_blas;
#pragma omp parallel for num_threads(2) schedule(static, 1)
        for (int p = 0; p < 2; ++p) run(p);
    } else {
        run(0);
        run(1);
    }
    for (const std::exception_ptr& f : failure)
        if (f) std::rethrow_exception(f);
}

// The [interior, separator] block of the lower triangle of A, in local numbering (interior
// rows 0..ni-1 ascending, then the separator), stored as a lower triangle.
SparseMatrix domain_block(const SparseMatrix& A, const std::vector<int>& interior, const std::vector<int>& separator) {
    const int ni = static_cast<int>(interior.size()), ns = static_cast<int>(separator.size());
    std::vector<int> local(A.rows(), -1);
    for (int i = 0; i < ni; ++i) local[interior[i]] = i;
    for (int k = 0; k < ns; ++k) local[separator[k]] = ni + k;
    std::vector<Eigen::Triplet<double>> entries;
    for (int lc = 0; lc < ni + ns; ++lc) {
        const int g = lc < ni ? interior[lc] : separator[lc - ni];
        for (SparseMatrix::InnerIterator it(A, g); it; ++it) {
            const int lr = local[it.row()];
            if (it.row() < g || lr < 0) continue;  // lower triangle of A, rows of this domain
            entries.emplace_back(std::max(lr, lc), std::min(lr, lc), it.value());
        }
    }
    SparseMatrix block(ni + ns, ni + ns);
    block.setFromTriplets(entries.begin(), entries.end());
    return block;
}

// Fill-reducing ordering of a domain block with the separator (local rows >= ni) last: METIS
// on the node graph with the separator moved behind, or constrained AMD (CAMD).
std::vector<int> separator_last_ordering(const SparseMatrix& block, int ni, bool metis, cholmod_common& c) {
    const int n = static_cast<int>(block.rows());
    std::vector<int> perm(n);
    if (metis && cholmod_views::compressed_metis_ordering(block, c, perm)) {
        std::stable_partition(perm.begin(), perm.end(), [ni](int i) { return i < ni; });
        return perm;
    }
    std::vector<int> group(n, 0);
    std::fill(group.begin() + ni, group.end(), 1);
    cholmod_sparse view = cholmod_views::sparse_view(block);
    if (!cholmod_camd(&view, nullptr, 0, group.data(), perm.data(), &c))
        throw SolverError("CAMD ordering of a subdomain failed: " + cholmod_status::text(c.status));
    return perm;
}

// A caller's partition must have one entry 0, 1 or 2 per row, and no entry of A may join sides
// 0 and 1 (else the domain factors would be of another matrix).
void check_partition(const SparseMatrix& A, const std::vector<int>& part) {
    const int n = static_cast<int>(A.rows());
    if (static_cast<int>(part.size()) != n)
        throw InvalidParameter("partition", "needs one entry per row (" + std::to_string(n) + "), got " +
                                                std::to_string(part.size()));
    for (int v : part)
        if (v < 0 || v > 2) throw InvalidParameter("partition", "entries must be 0, 1 (sides) or 2 (separator)");
    for (int j = 0; j < n; ++j)
        for (SparseMatrix::InnerIterator it(A, j); it; ++it)
            if (part[j] + part[it.row()] == 1 && it.value() != 0.0)
                throw InvalidParameter("partition", "does not separate: entry (" + std::to_string(it.row()) + ", " +
                                                        std::to_string(j) + ") joins sides 0 and 1");
}

// METIS's node bisection of A's graph (indistinguishable vertices compressed first), in the
// partition's form. False when METIS fails.
bool metis_bisection(const SparseMatrix& A, std::vector<int>& part) {
    part.resize(A.rows());
    cholmod_common c;
    cholmod_start(&c);
    c.print = 0;
    cholmod_sparse view = cholmod_views::sparse_view(A);
    const long separator = cholmod_bisect(&view, nullptr, 0, 1, part.data(), &c);
    const bool ok = separator >= 0 && c.status >= CHOLMOD_OK;
    cholmod_finish(&c);
    return ok;
}

bool separator_is_last(const cholmod_factor* L, int ni) {
    const int* perm = static_cast<const int*>(L->Perm);
    for (size_t q = ni; q < L->n; ++q)
        if (perm[q] < ni) return false;
    return true;
}

}  // namespace

bool TwoDomainFactor::parallel_available() {
#ifdef _OPENMP
    return omp_get_max_threads() >= 2 && !omp_in_parallel();
#else
    return false;
#endif
}

TwoDomainFactor::TwoDomainFactor() = default;
TwoDomainFactor::~TwoDomainFactor() = default;

std::unique_ptr<TwoDomainFactor> TwoDomainFactor::factorize(const SparseMatrix& A, bool metis,
                                                             const std::vector<int>& partition) {
    const int n = static_cast<int>(A.rows());
    if (n < 2) return nullptr;
    std::unique_ptr<TwoDomainFactor> f(new TwoDomainFactor());
    f->n_ = n;

    std::vector<int> part = partition;
    if (!part.empty()) check_partition(A, part);
    else if (!metis_bisection(A, part)) return nullptr;
    std::array<std::vector<int>, 2> interior;
    for (int i = 0; i < n; ++i) {
        if (part[i] == 2) f->separator_.push_back(i);
        else interior[part[i]].push_back(i);
    }
    const int ns = f->separator_size();
    const double min_domain = kMinDomainFraction * n;
    if (ns == 0 || ns > kMaxSeparator || ns > kMaxSeparatorFraction * n || interior[0].size() < min_domain ||
        interior[1].size() < min_domain)
        return nullptr;

    for (auto& d : f->domains_) d = std::make_unique<Domain>();
    bool split_ok[2] = {true, true};
    on_both_domains([&](int p) {
        Domain& d = *f->domains_[p];
        d.interior = std::move(interior[p]);
        const int ni = d.interior_size();
        const SparseMatrix block = domain_block(A, d.interior, f->separator_);
        cholmod_common& c = d.common;
        c.final_ll = 1;
        c.supernodal = CHOLMOD_SUPERNODAL;  // the separator block is read from the supernodes
        c.quick_return_if_not_posdef = 1;
        c.nmethods = 1;
        c.method[0].ordering = CHOLMOD_GIVEN;
        std::vector<int> perm = separator_last_ordering(block, ni, metis, c);
        cholmod_sparse view = cholmod_views::sparse_view(block);
        d.factor = cholmod_analyze_p(&view, perm.data(), nullptr, 0, &c);
        if (d.factor && !separator_is_last(d.factor, ni)) {
            // The elimination-tree postorder moved a part not connected to the separator behind it.
            cholmod_free_factor(&d.factor, &c);
            c.postorder = 0;
            d.factor = cholmod_analyze_p(&view, perm.data(), nullptr, 0, &c);
        }
        if (!d.factor || c.status < CHOLMOD_OK)
            throw SolverError("CHOLMOD analysis of a subdomain failed: " + cholmod_status::text(c.status));
        if (!separator_is_last(d.factor, ni)) {
            split_ok[p] = false;
            return;
        }
        cholmod_status::require_factor_memory(c, d.factor, 2.0);  // both subdomains are factored at once
        const int* order = static_cast<const int*>(d.factor->Perm);
        d.permuted_global.resize(ni);
        for (int q = 0; q < ni; ++q) d.permuted_global[q] = d.interior[order[q]];
        d.separator_slot.resize(ns);
        for (int k = 0; k < ns; ++k) d.separator_slot[k] = order[ni + k] - ni;

        cholmod_factorize(&view, d.factor, &c);
        if (c.status == CHOLMOD_NOT_POSDEF || d.factor->minor < d.factor->n) {
            const int q = static_cast<int>(d.factor->minor);
            const int row = q < ni ? d.permuted_global[q] : f->separator_[d.separator_slot[q - ni]];
            throw SolverError("matrix is not positive definite (CHOLMOD stopped at row " + std::to_string(row) +
                              " of " + std::to_string(n) + ", subdomain " + std::to_string(p + 1) + " of 2)");
        }
        if (c.status < CHOLMOD_OK || !d.factor->is_super || !d.factor->is_ll)
            throw SolverError("CHOLMOD factorization of a subdomain failed: " + cholmod_status::text(c.status));

        // The separator columns are the factor's last ns; their rows are all separator rows.
        d.L_ss.setZero(ns, ns);
        const cholmod_factor* L = d.factor;
        const int* super = static_cast<const int*>(L->super);
        const int* pi = static_cast<const int*>(L->pi);
        const int* px = static_cast<const int*>(L->px);
        const int* rows = static_cast<const int*>(L->s);
        const double* x = static_cast<const double*>(L->x);
        for (size_t s = 0; s < L->nsuper; ++s) {
            const int k1 = super[s], k2 = super[s + 1], height = pi[s + 1] - pi[s];
            for (int j = std::max(k1, ni); j < k2; ++j)
                for (int r = j - k1; r < height; ++r)
                    d.L_ss(rows[pi[s] + r] - ni, j - ni) = x[px[s] + static_cast<size_t>(j - k1) * height + r];
        }
    });
    if (!split_ok[0] || !split_ok[1]) return nullptr;

    // S = sum_p Q_p L_ss L_ss' Q_p' - C, with Q_p the domain's separator order.
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(ns, ns);
    for (const auto& d : f->domains_) {
        const Eigen::MatrixXd part_of_s = d->L_ss.triangularView<Eigen::Lower>() * d->L_ss.transpose();
        for (int b = 0; b < ns; ++b)
            for (int a = 0; a < ns; ++a) S(d->separator_slot[a], d->separator_slot[b]) += part_of_s(a, b);
    }
    std::vector<int> slot_of(n, -1);
    for (int k = 0; k < ns; ++k) slot_of[f->separator_[k]] = k;
    for (int k = 0; k < ns; ++k)
        for (SparseMatrix::InnerIterator it(A, f->separator_[k]); it; ++it) {
            const int r = slot_of[it.row()];
            if (r < 0 || it.row() < f->separator_[k]) continue;  // separator rows, lower triangle
            S(r, k) -= it.value();
            if (r != k) S(k, r) -= it.value();
        }
    f->schur_.compute(S);
    if (f->schur_.info() != Eigen::Success)
        throw SolverError("matrix is not positive definite (the Schur complement on the separator of the two-domain "
                          "factorization is not)");
    return f;
}

double TwoDomainFactor::factor_nonzeros() const {
    const double ns = separator_size();
    return cholmod_views::factor_entries(domains_[0]->factor) + cholmod_views::factor_entries(domains_[1]->factor) +
           0.5 * ns * (ns + 1);
}

// With the domain factor L = [L_ii 0; L_si L_ss] (L_si = B' L_ii^-T):
//  forward  L [b_i; 0] = [z; w]   gives  L_ss w = -B' A_ii^-1 b_i,
//  separator  S x_s = b_s - sum_p Bp' Ap^-1 bp = b_s + sum_p L_ss,p w_p,
//  backward L' [x_i; x_s] = [z; L_ss' x_s]  gives  x_i = A_ii^-1 (b_i - B x_s).
// The right-hand sides go through the domain factors in blocks of kWidth (the last one
// zero-padded), row-major, or alone when there is one.
void TwoDomainFactor::solve(const double* B, double* X, int columns) const {
    constexpr int W = supernodal::kWidth;
    using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    // Blocks of W columns; one column alone goes through the single-column kernel.
    const int w = columns == 1 ? 1 : W;
    const int ns = separator_size(), blocks = (columns + w - 1) / w;
    auto column = [&](const double* M, int j) { return M + static_cast<std::size_t>(j) * n_; };
    std::array<Eigen::MatrixXd, 2> contribution;  // L_ss,p w_p in separator order
    on_both_domains([&](int p) {
        const Domain& d = *domains_[p];
        const int ni = d.interior_size(), rows = ni + ns;
        d.work.assign(static_cast<std::size_t>(blocks) * rows * w, 0.0);
        contribution[p].resize(ns, columns);
        for (int k = 0; k < blocks; ++k) {
            double* Y = d.work.data() + static_cast<std::size_t>(k) * rows * w;
            const int width = std::min(w, columns - k * w);
            for (int c = 0; c < width; ++c) {
                const double* b = column(B, k * w + c);
                for (int q = 0; q < ni; ++q) Y[q * w + c] = b[d.permuted_global[q]];
            }
            supernodal::forward(*d.factor, Y, w);
            const Block lw = d.L_ss.triangularView<Eigen::Lower>() * Eigen::Map<const Block>(Y + ni * w, ns, w);
            for (int i = 0; i < ns; ++i)
                contribution[p].row(d.separator_slot[i]).segment(k * w, width) = lw.row(i).head(width);
        }
    });
    Eigen::MatrixXd xs = contribution[0] + contribution[1];
    for (int j = 0; j < columns; ++j)
        for (int i = 0; i < ns; ++i) xs(i, j) += column(B, j)[separator_[i]];
    schur_.solveInPlace(xs);
    on_both_domains([&](int p) {
        const Domain& d = *domains_[p];
        const int ni = d.interior_size(), rows = ni + ns;
        for (int k = 0; k < blocks; ++k) {
            double* Y = d.work.data() + static_cast<std::size_t>(k) * rows * w;
            const int width = std::min(w, columns - k * w);
            Block xs_local = Block::Zero(ns, w);
            for (int i = 0; i < ns; ++i) xs_local.row(i).head(width) = xs.row(d.separator_slot[i]).segment(k * w, width);
            Eigen::Map<Block>(Y + ni * w, ns, w).noalias() = d.L_ss.transpose().triangularView<Eigen::Upper>() * xs_local;
            supernodal::backward(*d.factor, Y, w);
            for (int c = 0; c < width; ++c) {
                double* x = X + static_cast<std::size_t>(k * w + c) * n_;
                for (int q = 0; q < ni; ++q) x[d.permuted_global[q]] = Y[q * w + c];
            }
        }
    });
    for (int j = 0; j < columns; ++j)
        for (int i = 0; i < ns; ++i) X[separator_[i] + static_cast<std::size_t>(j) * n_] = xs(i, j);
}

}  // namespace coilspring
