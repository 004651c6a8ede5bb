// SolidModel::apply_preload: geometrically nonlinear statics of the TET10 model (total
// Lagrangian, Newton with a backtracking line search, load steps; preload_newton.hpp), with the
// seats tied or in contact (seat_contact.hpp), then the tangent stiffness at that state becomes
// the model's stiffness (docs/solid.md, "Preload" and "Contact seats").
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "coilspring/common/errors.hpp"
#include "coilspring/models/solid/solid_assembly.hpp"
#include "coilspring/models/solid/solid_model.hpp"
#include "preload_newton.hpp"
#include "seat_contact.hpp"

namespace coilspring {
namespace {
std::string millimetres(double metres) {  // for messages: "12.5 mm"
    char text[32];
    std::snprintf(text, sizeof text, "%.4g mm", metres * 1e3);
    return text;
}
std::string newtons(double force) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4g N", force);
    return text;
}
}  // namespace

const PreloadResult& SolidModel::apply_preload(const PreloadRequest& request, const ProgressCallback& progress) {
    if (preload_) throw InvalidParameter("preload", "the model is preloaded already (build a new model)");
    if (!std::isfinite(request.value) || !(request.value > 0.0))
        throw InvalidParameter("preload", "must be a compression > 0 (a deflection in m or a force in N)");
    if (request.steps < 1 || request.steps > 1000) throw InvalidParameter("preload_steps", "must be in [1, 1000]");
    if (!(request.tolerance > 0.0) || request.tolerance >= 1e-2)
        throw InvalidParameter("preload_tolerance", "must be in (0, 1e-2)");
    if (request.max_iterations < 1) throw InvalidParameter("preload_iterations", "must be >= 1");
    if (!(request.gap_tolerance > 0.0) || request.gap_tolerance >= 1e-2)
        throw InvalidParameter("gap_tolerance", "must be in (0, 1e-2) (a fraction of the wire diameter)");
    if (request.max_active_set_iterations < 1) throw InvalidParameter("max_active_set_iterations", "must be >= 1");
    const bool force_target = request.target == PreloadRequest::Target::force;
    const bool contact = request.seats == PreloadRequest::Seats::contact;
    const double k_linear = static_stiffness().axial;
    if (request.target == PreloadRequest::Target::displacement && request.value >= spec_.free_height)
        throw InvalidParameter("preload", "the deflection must be below the free height");

    PreloadNewton newton(mesh_, spec_.material, K_, request, k_linear, progress);
    std::optional<SeatContact> seats;
    PreloadResult out;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3 * mesh_.node_count());
    const double goal = force_target ? request.value / k_linear : request.value;
    const TieTransformation rigid_ties{T_, free_dofs_, free_full_dofs_};
    if (contact) {
        seats.emplace(mesh_, spec_, request);
        // First guess: the 8 nodes nearest each plate and whatever lies within 2 % of the first
        // step of it are closed; the active set corrects that (a point contact alone would
        // leave the spring free to turn about it).
        seats->close_nearest(0.02 * goal / request.steps, 8);
    }
    // The last equilibrium (deflection, displacements, contact state): a sub-step that fails
    // starts again from it.
    double at = 0.0;
    Eigen::VectorXd u_at = zero;
    std::vector<SeatContact::Candidate> contact_at = seats ? seats->state() : std::vector<SeatContact::Candidate>{};
    auto go_back = [&] {
        if (!seats) return newton.constrain(rigid_ties, zero, u_at, -at);
        seats->restore(contact_at);
        newton.constrain(seats->tie(u_at, -at), seats->offset(), u_at, -at);
    };
    go_back();

    // Equilibrium at a top-seat deflection, the contact state settled by the active set. Each
    // contact state is first settled on the linear response about the last equilibrium (a
    // factorization per pass, and jumps that stay consistent with the tangent there), then
    // Newton solves it and the active set looks again at the equilibrium.
    constexpr int kLinearPasses = 8;
    // A closed node pulls when its plate force is below minus this (10x the Newton tolerance x the seat force).
    auto pull_tolerance = [&](double force, double delta) {
        return 10 * request.tolerance * std::max(std::abs(force), 1e-3 * k_linear * delta);
    };
    auto settle = [&](double delta, const std::string& what) {
        const double done = 0.05 + 0.9 * out.path_displacement.size() / (request.steps + 2.0);
        int passes = 0;
        for (;;) {
            if (seats) {
                const Eigen::VectorXd start = newton.start_state();
                const double start_top = newton.top_uz();
                const double tolerance = pull_tolerance(k_linear * delta, delta);  // at the linear seat force
                Eigen::VectorXd u, f;
                // A few passes: where they cycle (a node closing and opening in turn), Newton decides.
                for (int linear = 0; linear < kLinearPasses; ++linear) {
                    newton.linear_response(-delta, u, f);
                    if (!seats->update(u, f, -delta, tolerance)) break;
                    ++out.active_set_iterations;
                    newton.constrain(seats->tie(start, start_top), seats->offset(), start, start_top);
                }
            }
            const std::string label = !passes ? what : what + ", contact pass " + std::to_string(passes) + " (" +
                std::to_string(seats->closed_count(0)) + " + " + std::to_string(seats->closed_count(1)) + " closed)";
            const double force = newton.solve(-delta, label, done);
            if (!seats) return force;
            const Eigen::VectorXd u = newton.u_full();
            if (!seats->update(u, newton.internal_force(), -delta, pull_tolerance(force, delta))) return force;
            if (++passes > request.max_active_set_iterations)
                throw SolverError("preload: the seat contact did not settle in " +
                                  std::to_string(request.max_active_set_iterations) + " active-set iterations (" + what + ")");
            ++out.active_set_iterations;
            newton.constrain(seats->tie(u, -delta), seats->offset(), u, -delta);
        }
    };

    // From the last equilibrium to `delta`: sub-steps that halve where one fails (Newton or the
    // active set does not converge, or a tangent is indefinite) and double again after a
    // success, down to 1/2^kDeepestCut of the distance.
    constexpr int kDeepestCut = 10;
    auto reach = [&](double delta, const std::string& what) {
        const double full = delta - at;
        for (int cut = 0;;) {
            const double h = std::ldexp(full, -cut);
            const bool last = std::abs(delta - at) <= std::abs(h) * (1 + 1e-12);
            const double trial = last ? delta : at + h;
            const std::string label = last && cut == 0 ? what : what + ", sub-step to " + millimetres(trial);
            try {
                const double force = settle(trial, label);
                at = trial, u_at = newton.u_full();
                if (seats) contact_at = seats->state();
                if (last) return force;
                cut = std::max(0, cut - 1);
            } catch (const SolverError& e) {
                if (cut >= kDeepestCut)
                    throw SolverError(std::string(e.what()) + " (" + what + ", with the step cut to 1/" +
                                      std::to_string(1 << kDeepestCut) + ")");
                go_back(), ++cut, ++out.cutbacks;
            }
        }
    };

    // A load step's point on the force-deflection path; a frictionless failure says what is likely wrong.
    auto solve_at = [&](double delta, const std::string& what) {
        double force = 0.0;
        try {
            force = reach(delta, what);
        } catch (const SolverError& e) {
            if (!seats || request.friction != PreloadRequest::Friction::frictionless) throw;
            throw SolverError(std::string(e.what()) + "; frictionless contact seats: the spring may have no "
                              "equilibrium between frictionless plates (unground ends slide sideways), "
                              "use friction 'sticking'");
        }
        out.path_displacement.push_back(delta);
        out.path_force.push_back(force);
        if (seats) {
            out.path_bottom_contacts.push_back(seats->closed_count(0));
            out.path_top_contacts.push_back(seats->closed_count(1));
            out.path_seated.push_back(seats->least_closed_force(newton.internal_force()) >= -pull_tolerance(force, delta));
        }
        return force;
    };

    // Load steps in deflection (for a force target, towards the linear estimate first).
    double force = 0.0, delta = goal;
    for (int s = 1; s <= request.steps; ++s)
        force = solve_at(goal * s / request.steps, "preload step " + std::to_string(s) + "/" + std::to_string(request.steps));
    if (force_target) {
        // Newton on the deflection: d delta = (F - F(delta)) / k_t, k_t the condensed tangent.
        for (int it = 0; std::abs(force - request.value) > request.tolerance * request.value; ++it) {
            if (it >= request.max_iterations) throw SolverError("preload: the seat force did not converge");
            const double kt = newton.condensed_axial_tangent();
            if (!(kt > 0.0)) throw SolverError("preload: the tangent axial stiffness is not positive");
            delta += (request.value - force) / kt;
            if (!(delta > 0.0) || delta >= spec_.free_height)
                throw SolverError("preload: the force needs a deflection outside (0, free height)");
            force = solve_at(delta, "preload force correction " + std::to_string(it + 1));
        }
    }

    if (seats && !out.path_seated.back()) {
        const double pull = seats->least_closed_force(newton.internal_force());
        throw SolverError("preload: contact seats: at " + millimetres(delta) + " the spring is not seated: "
                          "it stands on one point of a plate, which keeps a second closed node that pulls with " +
                          newtons(-pull) + " (with one point per plate the spring could roll on its plates, "
                          "so there is no stable contact state): give a larger preload");
    }
    out.displacement = delta;
    out.force = force;
    out.steps = static_cast<int>(out.path_displacement.size());
    out.iterations = newton.iterations();
    out.u_full = newton.u_full();
    // With contact seats the contact state, frozen, becomes the seats: the plates' masters stay
    // the interface. With rigid ties the Newton's ties are the model's own.
    if (seats) seats->summarise(out.u_full, newton.internal_force(), -delta, out);
    linearise_about(newton.tangent(), newton.tie(), static_cast<bool>(seats));
    preload_ = std::make_unique<PreloadResult>(std::move(out));
    report_progress(progress, 1.0, "preload done");
    return *preload_;
}

// The tangent replaces K (and, new_ties, the contact state's ties replace the rigid ties):
// modes, statics about the state, Craig-Bampton and harmonic all linearise about it. `tie` is
// the model's own tie when new_ties is false.
void SolidModel::linearise_about(const SparseMatrix& tangent, const TieTransformation& tie, bool new_ties) {
    K_ = tangent;
    if (new_ties) {
        T_ = tie.T;
        free_dofs_ = tie.free_dofs;
        free_full_dofs_ = tie.free_full_dofs;
        TiedBlocks m = tie_reduce(M_, tie);
        Mff_ = std::move(m.free);
        Mb_ = std::move(m.border);
        Mr_.reset();
    }
    TiedBlocks k = tie_reduce(K_, tie);
    Kff_ = std::move(k.free);
    Kb_ = std::move(k.border);
    Kr_.reset();
    free_solver_.reset();
}

}  // namespace coilspring
