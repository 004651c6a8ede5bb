// SolidModel::apply_preload: geometrically nonlinear statics of the TET10 model (total
// Lagrangian, Newton with a backtracking line search, load steps), then the tangent stiffness
// at that state becomes the model's stiffness (docs/solid.md, "Preload").
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/solid/nonlinear_assembly.hpp"
#include "coilspring/models/solid/solid_assembly.hpp"
#include "coilspring/models/solid/solid_model.hpp"

namespace coilspring {
namespace {
constexpr int kTopUz = 6 + 2;  // master DOF of the top seat's axial motion
}

const PreloadResult& SolidModel::apply_preload(const PreloadRequest& request, const ProgressCallback& progress) {
    if (preload_) throw InvalidParameter("preload", "the model is preloaded already (build a new model)");
    if (!std::isfinite(request.value) || !(request.value > 0.0))
        throw InvalidParameter("preload", "must be a compression > 0 (a deflection in m or a force in N)");
    if (request.steps < 1 || request.steps > 1000) throw InvalidParameter("preload_steps", "must be in [1, 1000]");
    if (!(request.tolerance > 0.0) || request.tolerance >= 1e-2)
        throw InvalidParameter("preload_tolerance", "must be in (0, 1e-2)");
    if (request.max_iterations < 1) throw InvalidParameter("preload_iterations", "must be >= 1");
    const bool force_target = request.target == PreloadRequest::Target::force;
    const double k_linear = static_stiffness().axial;
    if (request.target == PreloadRequest::Target::displacement && request.value >= spec_.free_height)
        throw InvalidParameter("preload", "the deflection must be below the free height");

    const TieTransformation tie{T_, free_dofs_, free_nodes_};
    const int nf = free_dofs_, nr = nf + 12;
    const SparseMatrix Tt = T_.transpose();
    Eigen::VectorXd ur = Eigen::VectorXd::Zero(nr), f_int, r;
    SparseMatrix KT;
    PreloadResult out;

    auto residual = [&](const Eigen::VectorXd& x, bool with_tangent) {
        assemble_nonlinear(mesh_, spec_.material, T_ * x, K_, &f_int, with_tangent ? &KT : nullptr);
        return Eigen::VectorXd(Tt * f_int);
    };
    auto free_norm = [&](const Eigen::VectorXd& rr) { return rr.head(nf).lpNorm<Eigen::Infinity>(); };

    // Newton on the free DOFs with the top seat held at uz = target; returns the top reaction.
    int total_iterations = 0;
    auto solve_at = [&](double target, const std::string& what) -> double {
        r = residual(ur, true);
        double step_m = target - ur(nf + kTopUz);  // the seat's step, taken with the first update
        for (int it = 0;; ++it) {
            if (step_m == 0.0) {
                const double scale = std::max(std::abs(r(nf + kTopUz)), 1e-3 * k_linear * std::abs(target));
                const double rn = free_norm(r);
                if (!std::isfinite(rn)) throw SolverError("preload: the Newton iteration diverged (" + what + ")");
                report_progress(progress,
                                std::min(0.99, 0.05 + 0.9 * out.path_displacement.size() / (request.steps + 2.0)),
                                what + ", iteration " + std::to_string(it) + ", residual " + std::to_string(rn / scale));
                if (rn <= request.tolerance * scale) break;
                if (it > request.max_iterations)
                    throw SolverError("preload: no convergence in " + std::to_string(request.max_iterations) +
                                      " Newton iterations (" + what + "), residual " + std::to_string(rn / scale) +
                                      " of the seat force");
            }
            TiedBlocks blocks = tie_reduce(KT, tie);
            Eigen::VectorXd rhs = -r.head(nf);
            if (step_m != 0.0) rhs -= Eigen::VectorXd(blocks.border.topRows(nf).col(kTopUz)) * step_m;
            const CholmodSolver solver(blocks.free, CholmodSolver::Kind::llt);
            const Eigen::VectorXd du = solver.solve(rhs);
            // Backtracking line search on the free residual (the seat's step is taken in full).
            const double r0 = step_m != 0.0 ? std::numeric_limits<double>::infinity() : free_norm(r);
            double alpha = 1.0;
            Eigen::VectorXd trial;
            for (;;) {
                trial = ur;
                trial.head(nf) += alpha * du;
                trial(nf + kTopUz) = target;
                if (free_norm(residual(trial, false)) <= (1.0 - 1e-4 * alpha) * r0 || alpha < 1.0 / 64) break;
                alpha *= 0.5;
            }
            ur = trial;
            step_m = 0.0;
            ++total_iterations;
            r = residual(ur, true);  // residual and tangent at the new state
        }
        return -r(nf + kTopUz);  // compressive force on the top seat
    };

    // Load steps in deflection (for a force target, towards the linear estimate first).
    const double goal = force_target ? request.value / k_linear : request.value;
    double force = 0.0;
    for (int s = 1; s <= request.steps; ++s) {
        const double delta = goal * s / request.steps;
        force = solve_at(-delta, "preload step " + std::to_string(s) + "/" + std::to_string(request.steps));
        out.path_displacement.push_back(delta);
        out.path_force.push_back(force);
    }
    double delta = goal;
    if (force_target) {
        // Newton on the deflection: d delta = (F - F(delta)) / k_t, k_t the condensed tangent.
        for (int it = 0; std::abs(force - request.value) > request.tolerance * request.value; ++it) {
            if (it >= request.max_iterations) throw SolverError("preload: the seat force did not converge");
            residual(ur, true);
            const TiedBlocks blocks = tie_reduce(KT, tie);
            const CholmodSolver solver(blocks.free, CholmodSolver::Kind::llt);
            const Eigen::VectorXd kfm = Eigen::VectorXd(blocks.border.topRows(nf).col(kTopUz));
            const double kt = blocks.border.coeff(nf + kTopUz, kTopUz) - kfm.dot(solver.solve(kfm));
            if (!(kt > 0.0)) throw SolverError("preload: the tangent axial stiffness is not positive");
            delta += (request.value - force) / kt;
            if (!(delta > 0.0) || delta >= spec_.free_height)
                throw SolverError("preload: the force needs a deflection outside (0, free height)");
            force = solve_at(-delta, "preload force correction " + std::to_string(it + 1));
            out.path_displacement.push_back(delta);
            out.path_force.push_back(force);
        }
    }

    // The tangent at the preloaded state replaces K: modes, statics about the state,
    // Craig-Bampton and harmonic all linearise about it.
    residual(ur, true);
    K_ = KT;
    TiedBlocks k = tie_reduce(K_, tie);
    Kff_ = std::move(k.free);
    Kb_ = std::move(k.border);
    Kr_.reset();
    free_solver_.reset();
    out.displacement = delta;
    out.force = force;
    out.steps = static_cast<int>(out.path_displacement.size());
    out.iterations = total_iterations;
    out.u_full = T_ * ur;
    preload_ = std::make_unique<PreloadResult>(std::move(out));
    report_progress(progress, 1.0, "preload done");
    return *preload_;
}

}  // namespace coilspring
