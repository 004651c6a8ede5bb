// Time integration of a PartitionedSystem with CVODE: analytic dense or band Jacobian,
// penalty contacts as root functions (located events, restart), sampled output.
//
// State layout: interleaved y = [q_0, v_0, q_1, v_1, ...] so that a banded K, C (a chain)
// gives a banded Jacobian. Between events the system is linear, so the right-hand side is
// one matrix-vector product with the precomputed [M^-1 K | M^-1 C] (interleaved columns)
// plus the drive and contact terms; no allocation happens inside the CVODE callbacks.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>

#include "coilspring/dynamics/dynamics.hpp"
#include "coilspring/common/errors.hpp"
#include "dynamics/dynamics_internal.hpp"

namespace coilspring {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

std::string flag_name(int flag) {
    char* name = CVodeGetReturnFlagName(flag);
    std::string s = name ? name : ("flag " + std::to_string(flag));
    std::free(name);
    return s;
}

// Everything the CVODE callbacks need; built once per simulate() call.
struct Engine {
    Eigen::Index n = 0, m = 0, N = 0;
    PartitionedSystem sys;
    std::vector<Drive> drives;
    std::vector<GapContact> contacts;

    Eigen::MatrixXd minus_AB;                       // n x N: -[M^-1 K | M^-1 C], interleaved columns
    Eigen::SparseMatrix<double, Eigen::RowMajor> minus_AB_sparse;
    bool sparse_rhs = false;
    Eigen::MatrixXd drive_k, drive_c, drive_m;      // n x drives: M^-1 X_fp shape_d
    Eigen::MatrixXd contact_w;                      // n x contacts: M^-1 a_free
    Eigen::MatrixXd contact_a;                      // N x contacts: a_free interleaved (zeros at v)
    Eigen::MatrixXd contact_ap_shape;               // contacts x drives: a_prescribed . shape_d
    Eigen::VectorXd contact_gap0, contact_k;
    std::vector<char> active;

    Eigen::MatrixXd jacobian;                       // N x N for the current active set
    bool jacobian_stale = true;
    long mu = 0, ml = 0;
    JacobianKind solver = JacobianKind::dense;

    // reduced Newton solver: S = M + gamma C + gamma^2 K_eff, K_eff = K + sum_active k a a^T
    void* cvode_mem = nullptr;
    Eigen::MatrixXd K_eff;
    long active_version = 0, factored_version = -1;
    double factored_gamma = NAN;
    Eigen::LLT<Eigen::MatrixXd> llt;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    bool use_lu = false;
    long factorizations = 0, stiffness_updates = 0, setup_calls = 0;
    Eigen::VectorXd bq, bv, red_rhs, xv;

    // work space (never resized inside callbacks)
    Eigen::VectorXd s, ds, dds;                     // per drive
    Eigen::VectorXd acc;                            // n
    std::string last_error;

    void motion_at(double t) {
        for (std::size_t d = 0; d < drives.size(); ++d) {
            const MotionSample ms = drives[d].motion->at(t);
            s(d) = ms.value, ds(d) = ms.velocity, dds(d) = ms.acceleration;
        }
    }

    double gap(std::size_t c, const double* y) const {
        const Eigen::Map<const Eigen::VectorXd> Y(y, N);
        double g = contact_gap0(c) + contact_a.col(c).dot(Y);
        if (!drives.empty()) g += contact_ap_shape.row(c).dot(s);
        return g;
    }

    // ydot = f(t, y); motion_at(t) must have been called.
    void rhs(const double* y, double* ydot) {
        const Eigen::Map<const Eigen::VectorXd> Y(y, N);
        if (sparse_rhs)
            acc.noalias() = minus_AB_sparse * Y;
        else
            acc.noalias() = minus_AB * Y;
        if (!drives.empty()) {
            acc.noalias() -= drive_k * s;
            acc.noalias() -= drive_c * ds;
            acc.noalias() -= drive_m * dds;
        }
        for (std::size_t c = 0; c < contacts.size(); ++c)
            if (active[c]) acc += (-contact_k(c) * gap(c, y)) * contact_w.col(c);
        for (Eigen::Index i = 0; i < n; ++i) {
            ydot[2 * i] = y[2 * i + 1];
            ydot[2 * i + 1] = acc(i);
        }
    }

    void update_jacobian() {
        if (!jacobian_stale) return;
        jacobian.setZero();
        for (Eigen::Index i = 0; i < n; ++i) {
            jacobian(2 * i, 2 * i + 1) = 1.0;
            jacobian.row(2 * i + 1) = minus_AB.row(i);
        }
        for (std::size_t c = 0; c < contacts.size(); ++c) {
            if (!active[c]) continue;
            for (Eigen::Index i = 0; i < n; ++i)
                jacobian.row(2 * i + 1) -= contact_k(c) * contact_w(i, c) * contact_a.col(c).transpose();
        }
        jacobian_stale = false;
    }
};

// --- reduced Newton solver (a custom SUNDIALS linear solver)
// (I - gamma J) [xq; xv] = [bq; bv] with J = [[0, I], [-M^-1 K, -M^-1 C]] gives
//   xq - gamma xv = bq,  gamma M^-1 K xq + (I + gamma M^-1 C) xv = bv
//   => (M + gamma C + gamma^2 K) xv = M bv - gamma K bq,  xq = bq + gamma xv.
// Declared "iterative" (one iteration, exact) rather than "matrix-embedded": CVODE 6.4 never
// calls a matrix-embedded solver's setup and then restarts its Newton convergence-rate
// estimate every step, which costs a second Newton iteration per step.
SUNLinearSolver_Type reduced_type(SUNLinearSolver) { return SUNLINEARSOLVER_ITERATIVE; }
int reduced_iterations(SUNLinearSolver) { return 1; }
int reduced_set_atimes(SUNLinearSolver, void*, SUNATimesFn) { return SUNLS_SUCCESS; }

// Factors S for the current gamma and active set (no-op when both are unchanged).
int reduced_factor(Engine* e, sunrealtype& gamma) {
    if (CVodeGetCurrentGamma(e->cvode_mem, &gamma) != CV_SUCCESS) return SUNLS_MEM_NULL;
    if (e->factored_version != e->active_version) {
        e->K_eff = e->sys.K_ff;
        for (std::size_t c = 0; c < e->contacts.size(); ++c)
            if (e->active[c]) e->K_eff.noalias() += e->contact_k(c) * e->contacts[c].a_free * e->contacts[c].a_free.transpose();
        ++e->stiffness_updates;
    }
    if (gamma != e->factored_gamma || e->factored_version != e->active_version) {
        const Eigen::MatrixXd S = e->sys.M_ff + gamma * e->sys.C_ff + (gamma * gamma) * e->K_eff;
        e->llt.compute(S);
        e->use_lu = e->llt.info() != Eigen::Success;  // C not symmetric PSD: fall back to LU
        if (e->use_lu) e->lu.compute(S);
        e->factored_gamma = gamma;
        e->factored_version = e->active_version;
        ++e->factorizations;
    }
    return SUNLS_SUCCESS;
}

// CVODE calls setup only when it would refresh a Jacobian (registering a dummy preconditioner
// makes it call setup at all); that keeps its Newton convergence-rate memory, so that a linear
// system converges in one iteration per step instead of two.
int reduced_setup(SUNLinearSolver LS, SUNMatrix) {
    sunrealtype gamma = 0.0;
    ++static_cast<Engine*>(LS->content)->setup_calls;
    return reduced_factor(static_cast<Engine*>(LS->content), gamma);
}
int reduced_set_preconditioner(SUNLinearSolver, void*, SUNPSetupFn, SUNPSolveFn) { return SUNLS_SUCCESS; }
int unused_preconditioner_setup(sunrealtype, N_Vector, N_Vector, sunbooleantype, sunbooleantype* jcur, sunrealtype,
                                void*) {
    *jcur = SUNTRUE;
    return 0;
}

int reduced_solve(SUNLinearSolver LS, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
    auto* e = static_cast<Engine*>(LS->content);
    sunrealtype gamma = 0.0;
    const int flag = reduced_factor(e, gamma);  // exact Newton: refactor if gamma moved
    if (flag != SUNLS_SUCCESS) return flag;
    const double* B = N_VGetArrayPointer(b);
    double* X = N_VGetArrayPointer(x);
    const Eigen::Index n = e->n;
    for (Eigen::Index i = 0; i < n; ++i) e->bq(i) = B[2 * i], e->bv(i) = B[2 * i + 1];
    e->red_rhs.noalias() = e->sys.M_ff * e->bv;
    e->red_rhs.noalias() -= gamma * (e->K_eff * e->bq);
    if (e->use_lu)
        e->xv = e->lu.solve(e->red_rhs);
    else
        e->xv = e->llt.solve(e->red_rhs);
    for (Eigen::Index i = 0; i < n; ++i) X[2 * i] = e->bq(i) + gamma * e->xv(i), X[2 * i + 1] = e->xv(i);
    return e->xv.allFinite() ? SUNLS_SUCCESS : SUNLS_PACKAGE_FAIL_REC;
}

int rhs_callback(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* e = static_cast<Engine*>(data);
    e->motion_at(t);
    e->rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
}

int root_callback(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
    auto* e = static_cast<Engine*>(data);
    e->motion_at(t);
    const double* Y = N_VGetArrayPointer(y);
    for (std::size_t c = 0; c < e->contacts.size(); ++c) g[c] = e->gap(c, Y);
    return 0;
}

int dense_jacobian(sunrealtype, N_Vector, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
    auto* e = static_cast<Engine*>(data);
    e->update_jacobian();
    std::memcpy(SUNDenseMatrix_Data(J), e->jacobian.data(), sizeof(double) * e->N * e->N);
    return 0;
}

int band_jacobian(sunrealtype, N_Vector, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
    auto* e = static_cast<Engine*>(data);
    e->update_jacobian();
    SUNMatZero(J);
    for (Eigen::Index j = 0; j < e->N; ++j) {
        const Eigen::Index i0 = std::max<Eigen::Index>(0, j - e->mu), i1 = std::min<Eigen::Index>(e->N - 1, j + e->ml);
        for (Eigen::Index i = i0; i <= i1; ++i) SM_ELEMENT_B(J, i, j) = e->jacobian(i, j);
    }
    return 0;
}

void error_handler(int error_code, const char* module, const char* function, char* msg, void* data) {
    auto* e = static_cast<Engine*>(data);
    e->last_error = std::string(function) + ": " + msg;
}

// RAII owner of the SUNDIALS objects of one run.
struct CvodeRun {
    SUNContext ctx = nullptr;
    N_Vector y = nullptr, atol = nullptr, work = nullptr;
    SUNMatrix J = nullptr;
    SUNLinearSolver LS = nullptr;
    void* mem = nullptr;
    ~CvodeRun() {
        if (mem) CVodeFree(&mem);
        if (LS) SUNLinSolFree(LS);
        if (J) SUNMatDestroy(J);
        if (work) N_VDestroy(work);
        if (atol) N_VDestroy(atol);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }
};

void add_stats(void* mem, IntegratorStats& st) {
    long v = 0;
    CVodeGetNumSteps(mem, &v), st.steps += v;
    CVodeGetNumRhsEvals(mem, &v), st.rhs_evaluations += v;
    CVodeGetNumJacEvals(mem, &v), st.jacobian_evaluations += v;
    CVodeGetNumLinSolvSetups(mem, &v), st.linear_setups += v;
    CVodeGetNumErrTestFails(mem, &v), st.error_test_failures += v;
    CVodeGetNumNonlinSolvIters(mem, &v), st.nonlinear_iterations += v;
    CVodeGetNumNonlinSolvConvFails(mem, &v), st.nonlinear_failures += v;
    CVodeGetNumGEvals(mem, &v), st.root_evaluations += v;
    int order = 0;
    CVodeGetLastOrder(mem, &order);
    st.last_order = order;
    CVodeGetLastStep(mem, &st.last_step);
}

void check_flag(int flag, const char* call, const Engine& e, double t) {
    if (flag >= 0) return;
    throw SolverError("CVODE " + std::string(call) + " failed with " + flag_name(flag) + " at t = " +
                      std::to_string(t) + " s" + (e.last_error.empty() ? "" : " (" + e.last_error + ")"));
}

}  // namespace

SimulationOutput simulate(PartitionedSystem system, const std::vector<Drive>& drives,
                          const std::vector<GapContact>& contacts, const SimulationOptions& options) {
    const auto wall_start = std::chrono::steady_clock::now();
    system.validate();
    Engine e;
    e.n = system.free_count();
    e.m = system.prescribed_count();
    e.N = 2 * e.n;
    const Eigen::Index n = e.n, m = e.m, N = e.N;
    detail::validate_options(options, n);
    detail::validate_contacts(contacts, n, m);
    const double duration = detail::simulation_duration(drives, m, options);
    if (options.method == Method::exact || options.method == Method::automatic) {
        try {
            return detail::simulate_exact(system, drives, contacts, options, duration);
        } catch (const detail::NotDiagonalizable&) {
            if (options.method == Method::exact) throw;  // automatic: fall back to CVODE BDF
        }
    }

    // --- precompute M^-1 times everything the right-hand side needs
    Eigen::LLT<Eigen::MatrixXd> mass(system.M_ff);
    if (mass.info() != Eigen::Success) throw InvalidParameter("M_ff", "must be symmetric positive definite");
    const Eigen::MatrixXd A = mass.solve(system.K_ff), B = mass.solve(system.C_ff);
    e.minus_AB.resize(n, N);
    for (Eigen::Index j = 0; j < n; ++j) {
        e.minus_AB.col(2 * j) = -A.col(j);
        e.minus_AB.col(2 * j + 1) = -B.col(j);
    }
    // Drop round-off fill-in (M^-1 K of a lumped chain is exactly banded in exact arithmetic).
    const double scale = e.minus_AB.cwiseAbs().maxCoeff();
    e.minus_AB = (e.minus_AB.cwiseAbs().array() > 1e-14 * scale).select(e.minus_AB, 0.0);
    const Eigen::Index nonzeros = (e.minus_AB.array() != 0.0).count();
    e.sparse_rhs = n >= 32 && nonzeros < n * N / 4;
    if (e.sparse_rhs) e.minus_AB_sparse = e.minus_AB.sparseView();

    e.drives = drives;
    const Eigen::Index nd = static_cast<Eigen::Index>(drives.size());
    e.drive_k.resize(n, nd), e.drive_c.resize(n, nd), e.drive_m.resize(n, nd);
    for (Eigen::Index d = 0; d < nd; ++d) {
        e.drive_k.col(d) = mass.solve(system.K_fp * drives[d].shape);
        e.drive_c.col(d) = mass.solve(system.C_fp * drives[d].shape);
        e.drive_m.col(d) = mass.solve(system.M_fp * drives[d].shape);
    }
    e.s.setZero(nd), e.ds.setZero(nd), e.dds.setZero(nd);
    e.acc.setZero(n);

    e.contacts = contacts;
    const Eigen::Index nc = static_cast<Eigen::Index>(contacts.size());
    e.contact_w.resize(n, nc), e.contact_a = Eigen::MatrixXd::Zero(N, nc), e.contact_ap_shape.setZero(nc, nd);
    e.contact_gap0.resize(nc), e.contact_k.resize(nc);
    for (Eigen::Index c = 0; c < nc; ++c) {
        const GapContact& g = contacts[c];
        e.contact_w.col(c) = mass.solve(g.a_free);
        for (Eigen::Index i = 0; i < n; ++i) e.contact_a(2 * i, c) = g.a_free(i);
        for (Eigen::Index d = 0; d < nd; ++d)
            e.contact_ap_shape(c, d) = g.a_prescribed.size() ? g.a_prescribed.dot(drives[d].shape) : 0.0;
        e.contact_gap0(c) = g.gap0, e.contact_k(c) = g.stiffness;
    }
    e.sys = system;

    // --- Jacobian structure: bandwidths over K, C and every contact that may close
    {
        Eigen::MatrixXd pattern = Eigen::MatrixXd::Zero(N, N);
        for (Eigen::Index i = 0; i < n; ++i) {
            pattern(2 * i, 2 * i + 1) = 1.0;
            pattern.row(2 * i + 1) = e.minus_AB.row(i).cwiseAbs();
            for (Eigen::Index c = 0; c < nc; ++c)
                if (e.contact_w(i, c) != 0.0) pattern.row(2 * i + 1) += e.contact_a.col(c).cwiseAbs().transpose();
        }
        for (Eigen::Index j = 0; j < N; ++j)
            for (Eigen::Index i = 0; i < N; ++i)
                if (pattern(i, j) != 0.0) {
                    e.mu = std::max<long>(e.mu, static_cast<long>(j - i));
                    e.ml = std::max<long>(e.ml, static_cast<long>(i - j));
                }
        const bool band_pays = 2 * e.ml + e.mu + 1 <= N / 2;
        e.solver = options.jacobian;
        if (e.solver == JacobianKind::automatic)
            e.solver = band_pays && n > 200 ? JacobianKind::band : JacobianKind::reduced;
    }
    e.jacobian.setZero(N, N);

    // --- start state
    e.motion_at(0.0);
    detail::StartState start = detail::start_state(system, drives, contacts, options);
    const Eigen::VectorXd &q0 = start.q, &v0 = start.v;
    e.active = start.active;

    // --- tolerances
    double f_ref = 1.0;
    double x_scale = 0.0;
    for (Eigen::Index d = 0; d < nd; ++d) {
        f_ref = std::max(f_ref, drives[d].motion->max_frequency());
        x_scale += drives[d].shape.cwiseAbs().maxCoeff() * drives[d].motion->max_abs_value();
    }
    x_scale = std::max({x_scale, q0.cwiseAbs().maxCoeff(), v0.cwiseAbs().maxCoeff() / (kTwoPi * f_ref)});
    if (!(x_scale > 0.0)) x_scale = 1e-3;
    const double atol_q = options.atol_displacement > 0.0 ? options.atol_displacement : options.rtol * x_scale;
    const double atol_v = options.atol_velocity > 0.0 ? options.atol_velocity : atol_q * kTwoPi * f_ref;

    // --- CVODE
    CvodeRun run;
    if (SUNContext_Create(nullptr, &run.ctx) != 0) throw SolverError("SUNContext_Create failed");
    run.y = N_VNew_Serial(N, run.ctx);
    run.atol = N_VNew_Serial(N, run.ctx);
    run.work = N_VNew_Serial(N, run.ctx);
    double* y = N_VGetArrayPointer(run.y);
    double* at = N_VGetArrayPointer(run.atol);
    for (Eigen::Index i = 0; i < n; ++i) {
        y[2 * i] = q0(i), y[2 * i + 1] = v0(i);
        at[2 * i] = atol_q, at[2 * i + 1] = atol_v;
    }
    run.mem = CVodeCreate(options.method == Method::adams ? CV_ADAMS : CV_BDF, run.ctx);
    if (!run.mem) throw SolverError("CVodeCreate failed");
    CVodeSetErrHandlerFn(run.mem, error_handler, &e);
    check_flag(CVodeInit(run.mem, rhs_callback, 0.0, run.y), "CVodeInit", e, 0.0);
    check_flag(CVodeSetUserData(run.mem, &e), "CVodeSetUserData", e, 0.0);
    check_flag(CVodeSVtolerances(run.mem, options.rtol, run.atol), "CVodeSVtolerances", e, 0.0);
    if (e.solver == JacobianKind::reduced) {
        run.LS = SUNLinSolNewEmpty(run.ctx);
        if (!run.LS) throw SolverError("SUNLinSolNewEmpty failed");
        run.LS->content = &e;
        run.LS->ops->gettype = reduced_type;
        run.LS->ops->solve = reduced_solve;
        run.LS->ops->setup = reduced_setup;
        run.LS->ops->setpreconditioner = reduced_set_preconditioner;
        run.LS->ops->setatimes = reduced_set_atimes;
        run.LS->ops->numiters = reduced_iterations;
        run.LS->ops->free = [](SUNLinearSolver S) {  // the content is the Engine: not ours to free
            S->content = nullptr;
            SUNLinSolFreeEmpty(S);
            return 0;
        };
        e.cvode_mem = run.mem;
        e.bq.setZero(n), e.bv.setZero(n), e.red_rhs.setZero(n), e.xv.setZero(n);
        check_flag(CVodeSetLinearSolver(run.mem, run.LS, nullptr), "CVodeSetLinearSolver", e, 0.0);
        check_flag(CVodeSetPreconditioner(run.mem, unused_preconditioner_setup, nullptr), "CVodeSetPreconditioner", e, 0.0);
        // As an "iterative" solver CVODE would skip solves whose right-hand side is below
        // 0.05 x the Newton tolerance (using b itself); the solve is exact and cheap: always do it.
        check_flag(CVodeSetEpsLin(run.mem, 1e-300), "CVodeSetEpsLin", e, 0.0);
    } else {
        const bool band = e.solver == JacobianKind::band;
        if (band) {
            run.J = SUNBandMatrix(N, e.mu, e.ml, run.ctx);
            run.LS = SUNLinSol_Band(run.y, run.J, run.ctx);
        } else {
            run.J = SUNDenseMatrix(N, N, run.ctx);
            run.LS = SUNLinSol_Dense(run.y, run.J, run.ctx);
        }
        check_flag(CVodeSetLinearSolver(run.mem, run.LS, run.J), "CVodeSetLinearSolver", e, 0.0);
        check_flag(CVodeSetJacFn(run.mem, band ? band_jacobian : dense_jacobian), "CVodeSetJacFn", e, 0.0);
    }
    if (nc) check_flag(CVodeRootInit(run.mem, static_cast<int>(nc), root_callback), "CVodeRootInit", e, 0.0);
    const auto apply_settings = [&] {
        if (options.max_order) check_flag(CVodeSetMaxOrd(run.mem, options.max_order), "CVodeSetMaxOrd", e, 0.0);
        if (options.max_step > 0.0) check_flag(CVodeSetMaxStep(run.mem, options.max_step), "CVodeSetMaxStep", e, 0.0);
    };
    apply_settings();

    // --- output buffers
    SimulationOutput out = detail::output_buffers(duration, options, n, m);
    const Eigen::Index samples = out.t.size();
    out.stats.jacobian = e.solver == JacobianKind::band      ? "band(" + std::to_string(e.mu) + "," + std::to_string(e.ml) + ")"
                         : e.solver == JacobianKind::reduced ? "reduced"
                                                             : "dense";

    Eigen::VectorXd qs(n), vs(n), qdd(n), xs(m), xd(m), xdd(m), fcp(m);
    Eigen::VectorXd ydot_sample(N);
    const auto record = [&](Eigen::Index k, const double* ys) {
        const double t = out.t(k);
        e.motion_at(t);
        e.rhs(ys, ydot_sample.data());
        for (Eigen::Index i = 0; i < n; ++i) qs(i) = ys[2 * i], vs(i) = ys[2 * i + 1], qdd(i) = ydot_sample(2 * i + 1);
        xs.setZero(), xd.setZero(), xdd.setZero(), fcp.setZero();
        for (Eigen::Index d = 0; d < nd; ++d)
            xs += drives[d].shape * e.s(d), xd += drives[d].shape * e.ds(d), xdd += drives[d].shape * e.dds(d);
        for (Eigen::Index c = 0; c < nc; ++c)
            if (e.active[c] && contacts[c].a_prescribed.size())
                fcp += (-contacts[c].stiffness * e.gap(c, ys)) * contacts[c].a_prescribed;
        if (out.prescribed.cols()) out.prescribed.row(k) = xs.transpose();
        out.reactions.row(k) = (system.M_fp.transpose() * qdd + system.M_pp * xdd + system.C_fp.transpose() * vs +
                                system.C_pp * xd + system.K_fp.transpose() * qs + system.K_pp * xs - fcp)
                                   .transpose();
        out.frequency(k) = nd ? drives[0].motion->frequency(t) : 0.0;
        if (options.store_states) out.states.row(k) = qs.transpose(), out.velocities.row(k) = vs.transpose();
    };
    record(0, y);
    Eigen::Index next_sample = 1;

    // Stops: drive breakpoints (a jump in s'' or s') and the end.
    std::vector<double> stops;
    for (const Drive& d : drives)
        for (double b : d.motion->breakpoints())
            if (b > 0.0 && b < duration) stops.push_back(b);
    stops.push_back(duration);
    std::sort(stops.begin(), stops.end());
    std::size_t next_stop = 0;
    check_flag(CVodeSetStopTime(run.mem, stops[0]), "CVodeSetStopTime", e, 0.0);

    std::vector<int> roots(static_cast<std::size_t>(nc));
    double t = 0.0;
    long steps = 0;
    const double progress_step = duration / 100.0;
    double next_progress = progress_step;
    const auto restart = [&](double t_restart) {
        add_stats(run.mem, out.stats);
        ++out.stats.restarts;
        check_flag(CVodeReInit(run.mem, t_restart, run.y), "CVodeReInit", e, t_restart);
        check_flag(CVodeSetStopTime(run.mem, stops[next_stop]), "CVodeSetStopTime", e, t_restart);
    };
    report_progress(options.progress, 0.0, "simulate");
    while (true) {
        double t_reached = t;
        const int flag = CVode(run.mem, duration, run.y, &t_reached, CV_ONE_STEP);
        check_flag(flag, "CVode", e, t_reached > t ? t_reached : t);
        t = t_reached;
        if (++steps > options.max_steps)
            throw SolverError("CVODE: too much work (CV_TOO_MUCH_WORK): more than max_steps = " +
                              std::to_string(options.max_steps) + " steps, at t = " + std::to_string(t) + " s");
        while (next_sample < samples && out.t(next_sample) <= t) {
            check_flag(CVodeGetDky(run.mem, out.t(next_sample), 0, run.work), "CVodeGetDky", e, t);
            record(next_sample, N_VGetArrayPointer(run.work));
            ++next_sample;
        }
        if (flag == CV_ROOT_RETURN) {
            check_flag(CVodeGetRootInfo(run.mem, roots.data()), "CVodeGetRootInfo", e, t);
            for (Eigen::Index c = 0; c < nc; ++c) {
                if (roots[c] == 0) continue;
                const bool closing = roots[c] < 0;  // gap decreasing through zero
                e.active[c] = closing;
                out.events.push_back({t, static_cast<int>(c), closing});
            }
            e.jacobian_stale = true;
            ++e.active_version;
            restart(t);
        } else if (flag == CV_TSTOP_RETURN) {
            if (stops[next_stop] >= duration) break;
            ++next_stop;
            restart(t);
        }
        if (t >= next_progress) {
            report_progress(options.progress, std::min(1.0, t / duration), "simulate");
            next_progress = t + progress_step;
        }
    }
    // Samples at exactly the end time.
    while (next_sample < samples && out.t(next_sample) <= t * (1.0 + 1e-12)) {
        check_flag(CVodeGetDky(run.mem, std::min(out.t(next_sample), t), 0, run.work), "CVodeGetDky", e, t);
        record(next_sample, N_VGetArrayPointer(run.work));
        ++next_sample;
    }
    detail::keep_samples(out, next_sample);  // rounding may leave the last sample a hair beyond the end
    add_stats(run.mem, out.stats);
    if (e.solver == JacobianKind::reduced) {
        out.stats.linear_setups = e.factorizations;
        out.stats.jacobian_evaluations = e.stiffness_updates;
    }
    report_progress(options.progress, 1.0, "simulate");
    out.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return out;
}

}  // namespace coilspring
