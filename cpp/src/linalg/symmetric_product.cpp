#include "coilspring/linalg/symmetric_product.hpp"

#include <algorithm>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "coilspring/common/errors.hpp"

namespace coilspring {

Eigen::MatrixXd symmetric_product(const SparseMatrix& A, const Eigen::MatrixXd& X) {
    if (A.rows() != A.cols() || X.rows() != A.rows())
        throw InvalidParameter("X", "must have " + std::to_string(A.cols()) + " rows, got " + std::to_string(X.rows()));
    const Eigen::Index n = A.rows(), b = X.cols();
    if (n == 0 || b == 0) return Eigen::MatrixXd::Zero(n, b);
    using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const RowBlock Xr = X;  // row i = the b entries of node DOF i, contiguous
    const int* outer = A.outerIndexPtr();
    const int* nnz = A.isCompressed() ? nullptr : A.innerNonZeroPtr();
    const int* inner = A.innerIndexPtr();
    const double* val = A.valuePtr();

    int threads = 1;
#ifdef _OPENMP
    // Threads only pay for large products (a buffer per thread is zeroed and summed).
    if (static_cast<double>(A.nonZeros()) * b > 2e5) threads = std::max(1, Eigen::nbThreads());
#endif
    // Column ranges with about equal numbers of stored entries per thread.
    std::vector<Eigen::Index> split(threads + 1, n);
    split[0] = 0;
    {
        const double total = static_cast<double>(outer[n] - outer[0]);
        int t = 1;
        for (Eigen::Index j = 0; j < n && t < threads; ++j)
            if (outer[j] - outer[0] >= total * t / threads) split[t++] = j;
        for (; t < threads; ++t) split[t] = n;
    }
    // One output buffer per column range (the first is Y itself), zeroed here: the team OpenMP
    // gives may be smaller than `threads` (inside a parallel region it is one thread), so each
    // thread takes every team-th range.
    std::vector<RowBlock> partial(threads - 1, RowBlock::Zero(n, b));
    RowBlock Y = RowBlock::Zero(n, b);

#pragma omp parallel num_threads(threads) if (threads > 1)
    {
        int t = 0, team = 1;
#ifdef _OPENMP
        t = omp_get_thread_num(), team = omp_get_num_threads();
#endif
        const double* x = Xr.data();
        std::vector<double> acc(b);
        for (int range = t; range < threads; range += team) {
            double* y = range == 0 ? Y.data() : partial[range - 1].data();
            for (Eigen::Index j = split[range]; j < split[range + 1]; ++j) {
                const double* xj = x + j * b;
                std::fill(acc.begin(), acc.end(), 0.0);
                const int end = nnz ? outer[j] + nnz[j] : outer[j + 1];
                for (int p = outer[j]; p < end; ++p) {
                    const Eigen::Index i = inner[p];
                    if (i < j) continue;  // upper triangle: not used
                    const double a = val[p];
                    if (i == j) {
                        for (Eigen::Index k = 0; k < b; ++k) acc[k] += a * xj[k];
                        continue;
                    }
                    double* yi = y + i * b;
                    const double* xi = x + i * b;
                    for (Eigen::Index k = 0; k < b; ++k) {
                        yi[k] += a * xj[k];   // a_ij x_j into row i
                        acc[k] += a * xi[k];  // a_ji x_i into row j
                    }
                }
                double* yj = y + j * b;
                for (Eigen::Index k = 0; k < b; ++k) yj[k] += acc[k];
            }
        }
#pragma omp barrier
        // Sum the buffers, rows split evenly over the team.
        const Eigen::Index r0 = n * t / team, r1 = n * (t + 1) / team;
        for (auto& part : partial) Y.middleRows(r0, r1 - r0) += part.middleRows(r0, r1 - r0);
    }
    return Eigen::MatrixXd(Y);
}

}  // namespace coilspring
