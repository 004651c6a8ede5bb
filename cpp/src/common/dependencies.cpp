#include "coilspring/common/dependencies.hpp"

#include <cholmod.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <Spectra/SymEigsSolver.h>
#include <Spectra/Util/Version.h>
#include <Spectra/MatOp/DenseSymMatProd.h>
#include <cmath>
#include <string>

#include "coilspring/common/errors.hpp"

namespace coilspring {
namespace {

double cholmod_check() {
    cholmod_common c;
    cholmod_start(&c);
    // 1D Laplacian of size 5 (SPD), lower triangle stored.
    const int n = 5;
    cholmod_sparse* A = cholmod_allocate_sparse(n, n, 2 * n - 1, 1, 1, -1, CHOLMOD_REAL, &c);
    auto* p = static_cast<int*>(A->p);
    auto* i = static_cast<int*>(A->i);
    auto* x = static_cast<double*>(A->x);
    int k = 0;
    for (int col = 0; col < n; ++col) {
        p[col] = k;
        i[k] = col, x[k++] = 2.0;
        if (col + 1 < n) i[k] = col + 1, x[k++] = -1.0;
    }
    p[n] = k;
    cholmod_dense* b = cholmod_ones(n, 1, CHOLMOD_REAL, &c);
    cholmod_factor* L = cholmod_analyze(A, &c);
    cholmod_factorize(A, L, &c);
    cholmod_dense* sol = cholmod_solve(CHOLMOD_A, L, b, &c);
    double minus_one[2] = {-1, 0}, one[2] = {1, 0};
    cholmod_dense* r = cholmod_copy_dense(b, &c);
    cholmod_sdmult(A, 0, minus_one, one, sol, r, &c);  // r = b - A x
    const double res = cholmod_norm_dense(r, 2, &c);
    cholmod_free_dense(&r, &c);
    cholmod_free_dense(&sol, &c);
    cholmod_free_factor(&L, &c);
    cholmod_free_dense(&b, &c);
    cholmod_free_sparse(&A, &c);
    cholmod_finish(&c);
    return res;
}

double spectra_check() {
    const int n = 10;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) A(k, k) = k + 1.0;
    Spectra::DenseSymMatProd<double> op(A);
    Spectra::SymEigsSolver<Spectra::DenseSymMatProd<double>> eigs(op, 1, 6);
    eigs.init();
    eigs.compute(Spectra::SortRule::LargestAlge);
    if (eigs.info() != Spectra::CompInfo::Successful) throw SolverError("Spectra self-check did not converge");
    return std::abs(eigs.eigenvalues()(0) - n);
}

int decay_rhs(sunrealtype, N_Vector y, N_Vector ydot, void*) {
    NV_Ith_S(ydot, 0) = -NV_Ith_S(y, 0);
    return 0;
}

double cvode_check() {
    SUNContext ctx;
    SUNContext_Create(nullptr, &ctx);
    N_Vector y = N_VNew_Serial(1, ctx);
    NV_Ith_S(y, 0) = 1.0;
    void* mem = CVodeCreate(CV_BDF, ctx);
    CVodeInit(mem, decay_rhs, 0.0, y);
    CVodeSStolerances(mem, 1e-10, 1e-12);
    SUNMatrix J = SUNDenseMatrix(1, 1, ctx);
    SUNLinearSolver LS = SUNLinSol_Dense(y, J, ctx);
    CVodeSetLinearSolver(mem, LS, J);
    sunrealtype t = 0.0;
    const int flag = CVode(mem, 1.0, y, &t, CV_NORMAL);
    const double err = flag < 0 ? INFINITY : std::abs(NV_Ith_S(y, 0) - std::exp(-1.0));
    CVodeFree(&mem);
    SUNLinSolFree(LS);
    SUNMatDestroy(J);
    N_VDestroy(y);
    SUNContext_Free(&ctx);
    return err;
}

}  // namespace

DependencyReport check_dependencies() {
    DependencyReport r;
    r.eigen_version = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                      std::to_string(EIGEN_MINOR_VERSION);
    int v[3];
    cholmod_version(v);
    r.cholmod_version = std::to_string(v[0]) + "." + std::to_string(v[1]) + "." + std::to_string(v[2]);
    char buf[64];
    SUNDIALSGetVersion(buf, sizeof buf);
    r.sundials_version = buf;
    r.spectra_version = std::to_string(SPECTRA_MAJOR_VERSION) + "." + std::to_string(SPECTRA_MINOR_VERSION) + "." +
                        std::to_string(SPECTRA_PATCH_VERSION);
    r.cholmod_residual = cholmod_check();
    r.spectra_error = spectra_check();
    r.cvode_error = cvode_check();
    return r;
}

}  // namespace coilspring
