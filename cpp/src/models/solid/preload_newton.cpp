#include "preload_newton.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/solid/nonlinear_assembly.hpp"

namespace coilspring {

PreloadNewton::PreloadNewton(const SolidMesh& mesh, const Material& material, const SparseMatrix& pattern,
                             const PreloadRequest& request, double k_linear, const ProgressCallback& progress)
    : mesh_(mesh), material_(material), pattern_(pattern), request_(request), k_linear_(k_linear), progress_(progress) {}

void PreloadNewton::constrain(TieTransformation tie, Eigen::VectorXd offset, const Eigen::VectorXd& u_full,
                              double top) {
    tie_ = std::move(tie);
    offset_ = std::move(offset);
    Tt_ = tie_.T.transpose();
    ur_ = Eigen::VectorXd::Zero(tie_.T.cols());
    for (int k = 0; k < tie_.free_dofs; ++k) ur_(k) = u_full(tie_.free_full_dofs[k]);
    ur_(tie_.free_dofs + kTopUz) = top;
    predicted_ = false;
    if (start_assembled_ && u_start_.size() == u_full.size() && u_start_ == u_full) return;  // same start, same tangent
    u_start_ = u_full;
    start_assembled_ = false;
}

void PreloadNewton::assemble_start() {
    if (start_assembled_) return;
    assemble_nonlinear(mesh_, material_, u_start_, pattern_, &f_start_, &K_start_);
    start_assembled_ = true;
}

Eigen::VectorXd PreloadNewton::predictor(double target, Eigen::VectorXd& jump) {
    // The held DOFs jump from the start state to where the constraints put them (the seat's
    // step, closed contact nodes onto their plates). The jump is taken with the tangent at the
    // start state, a smooth state (the last equilibrium), and the free DOFs' linear response to
    // it: assembling at the jumped state instead would see the strains of single displaced nodes.
    if (predicted_ && predicted_target_ == target) {
        jump = predicted_jump_;
        return predicted_ur_;
    }
    const int nf = tie_.free_dofs;
    Eigen::VectorXd ur = ur_;
    ur(nf + kTopUz) = target;
    jump = tie_.T * ur + offset_ - u_start_;
    if (jump.lpNorm<Eigen::Infinity>() > 0.0) {
        assemble_start();
        const Eigen::VectorXd r = Tt_ * (f_start_ + K_start_ * jump);  // the residual at the jumped state, linearised
        const CholmodSolver solver(tie_reduce(K_start_, tie_).free, CholmodSolver::Kind::llt);
        ur.head(nf) -= solver.solve(Eigen::VectorXd(r.head(nf)));
    }
    predicted_target_ = target, predicted_ur_ = ur, predicted_jump_ = jump, predicted_ = true;
    return ur;
}

void PreloadNewton::linear_response(double target, Eigen::VectorXd& u, Eigen::VectorXd& f) {
    Eigen::VectorXd jump;
    u = tie_.T * predictor(target, jump) + offset_;
    f = f_start_ + K_start_ * (u - u_start_);
}

Eigen::VectorXd PreloadNewton::residual(const Eigen::VectorXd& ur, bool with_tangent) {
    assemble_nonlinear(mesh_, material_, tie_.T * ur + offset_, pattern_, &f_int_, with_tangent ? &KT_ : nullptr);
    return Tt_ * f_int_;
}

double PreloadNewton::free_norm(const Eigen::VectorXd& r) const { return r.head(tie_.free_dofs).lpNorm<Eigen::Infinity>(); }

double PreloadNewton::solve(double target, const std::string& what, double done) {
    const int nf = tie_.free_dofs;
    ur_(nf + kTopUz) = target;
    // Where the constraints jump, the first iterate is the linear response to the jump (predictor()).
    Eigen::VectorXd jump;
    const Eigen::VectorXd first = predictor(target, jump);
    if (jump.lpNorm<Eigen::Infinity>() > 0.0) {
        ++iterations_;
        ur_ = first;
    }
    r_ = residual(ur_, true);
    for (int it = 0;; ++it) {
        const double scale = std::max(std::abs(r_(nf + kTopUz)), 1e-3 * k_linear_ * std::abs(target));
        const double rn = free_norm(r_);
        if (!std::isfinite(rn)) throw SolverError("preload: the Newton iteration diverged (" + what + ")");
        report_progress(progress_, std::min(0.99, done),
                        what + ", iteration " + std::to_string(it) + ", residual " + std::to_string(rn / scale));
        if (rn <= request_.tolerance * scale) break;
        if (it > request_.max_iterations)
            throw SolverError("preload: no convergence in " + std::to_string(request_.max_iterations) +
                              " Newton iterations (" + what + "), residual " + std::to_string(rn / scale) +
                              " of the seat force");
        const TiedBlocks blocks = tie_reduce(KT_, tie_);
        const CholmodSolver solver(blocks.free, CholmodSolver::Kind::llt);
        const Eigen::VectorXd du = solver.solve(Eigen::VectorXd(-r_.head(nf)));
        // Backtracking line search on the free residual.
        double alpha = 1.0;
        Eigen::VectorXd trial;
        for (;;) {
            trial = ur_;
            trial.head(nf) += alpha * du;
            if (free_norm(residual(trial, false)) <= (1.0 - 1e-4 * alpha) * rn || alpha < 1.0 / 64) break;
            alpha *= 0.5;
        }
        ur_ = trial;
        ++iterations_;
        r_ = residual(ur_, true);  // residual and tangent at the new state
    }
    // The equilibrium is the next start state: its force and tangent are those just assembled.
    predicted_ = false;
    u_start_ = u_full();
    f_start_ = f_int_;
    K_start_ = KT_;
    start_assembled_ = true;
    return -r_(nf + kTopUz);  // compressive force on the top seat
}

double PreloadNewton::condensed_axial_tangent() {
    // KT_ is at the current state: solve() ends with the residual and tangent there.
    const int nf = tie_.free_dofs;
    const TiedBlocks blocks = tie_reduce(KT_, tie_);
    const CholmodSolver solver(blocks.free, CholmodSolver::Kind::llt);
    const Eigen::VectorXd kfm = Eigen::VectorXd(blocks.border.topRows(nf).col(kTopUz));
    return blocks.border.coeff(nf + kTopUz, kTopUz) - kfm.dot(solver.solve(kfm));
}

}  // namespace coilspring
