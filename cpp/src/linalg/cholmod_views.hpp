#pragma once
// CHOLMOD views of Eigen storage (no copies) and the node-graph METIS ordering, shared by
// CholmodSolver and its two-domain factorization. Internal header.
#include <cholmod.h>

#include <vector>

#include "coilspring/linalg/cholmod_solver.hpp"

namespace coilspring::cholmod_views {

// A cholmod_sparse view of an Eigen compressed column-major matrix; symmetric, lower triangle used.
cholmod_sparse sparse_view(const SparseMatrix& A);

// A cholmod_dense view of a column-major rows x cols block with leading dimension `stride`.
cholmod_dense dense_view(double* data, int rows, int cols, int stride);

// METIS nested-dissection ordering of A's graph with consecutive columns of identical pattern
// merged into one vertex (for FE matrices: the DOFs of a node), expanded back to the columns.
// Any permutation is valid: a poor grouping (e.g. an unsymmetric stored pattern) only costs
// fill, never correctness. Returns false when METIS fails (the caller falls back to AMD).
bool compressed_metis_ordering(const SparseMatrix& A, cholmod_common& c, std::vector<int>& perm);

// Entries of a factor: the dense nrows x ncols block of each supernode, or the simplicial counts.
double factor_entries(const cholmod_factor* L);

}  // namespace coilspring::cholmod_views
