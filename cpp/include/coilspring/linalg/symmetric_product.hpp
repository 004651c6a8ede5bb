#pragma once
// Y = A X for a sparse symmetric A given by its LOWER triangle (entries above the diagonal
// are ignored, as in A.selfadjointView<Eigen::Lower>() and in CHOLMOD), and a block X of
// vectors. Each stored lower entry is read once and used twice (a_ij x_j and a_ij x_i), the
// block is processed row-wise (contiguous in the block dimension), and the columns are split
// by non-zero count over Eigen::nbThreads() OpenMP threads (Eigen's own setting, so that
// Eigen::setNbThreads(1) makes it serial), each scattering into its own buffer.
// Eigen's selfadjointView product is single-threaded and goes column by column of X.
#include <Eigen/Core>

#include "coilspring/linalg/cholmod_solver.hpp"

namespace coilspring {

Eigen::MatrixXd symmetric_product(const SparseMatrix& A_lower, const Eigen::MatrixXd& X);

}  // namespace coilspring
