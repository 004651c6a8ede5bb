// Set-up shared by the engine's integrators (CVODE and exact): option and drive checks, the
// simulated duration, the start state and the output buffers.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "coilspring/common/errors.hpp"
#include "coilspring/common/memory.hpp"
#include "dynamics/dynamics_internal.hpp"

namespace coilspring::detail {
namespace {
std::string format_count(double v) {
    std::ostringstream s;
    s.precision(4);
    s << v;
    return s.str();
}
}  // namespace

void validate_options(const SimulationOptions& o, Eigen::Index n) {
    if (!std::isfinite(o.rtol) || o.rtol <= 0.0 || o.rtol >= 1.0) throw InvalidParameter("rtol", "must be in (0, 1)");
    if (!std::isfinite(o.atol_displacement) || o.atol_displacement < 0.0)
        throw InvalidParameter("atol_displacement", "must be >= 0 (0 = automatic)");
    if (!std::isfinite(o.atol_velocity) || o.atol_velocity < 0.0)
        throw InvalidParameter("atol_velocity", "must be >= 0 (0 = automatic)");
    if (!std::isfinite(o.sample_rate) || o.sample_rate <= 0.0) throw InvalidParameter("sample_rate", "must be > 0 Hz");
    if (!std::isfinite(o.duration) || o.duration < 0.0) throw InvalidParameter("duration", "must be >= 0 s (0 = that of the drives)");
    if (o.max_order < 0 || o.max_order > 12) throw InvalidParameter("max_order", "must be in 0..12 (0 = default)");
    if (o.method != Method::adams && o.max_order > 5) throw InvalidParameter("max_order", "must be <= 5 for BDF");
    if (!std::isfinite(o.max_step) || o.max_step < 0.0) throw InvalidParameter("max_step", "must be >= 0 s (0 = none)");
    if (o.max_steps <= 0) throw InvalidParameter("max_steps", "must be > 0");
    if (o.initial_displacement.size() != 0 && o.initial_displacement.size() != n)
        throw InvalidParameter("initial_displacement", "must be empty or have one entry per free DOF");
    if (o.initial_velocity.size() != 0 && o.initial_velocity.size() != n)
        throw InvalidParameter("initial_velocity", "must be empty or have one entry per free DOF");
    if (!o.initial_displacement.allFinite() || !o.initial_velocity.allFinite())
        throw InvalidParameter("initial_displacement", "must be finite");
}

double simulation_duration(const std::vector<Drive>& drives, Eigen::Index m, const SimulationOptions& options) {
    double duration = options.duration;
    for (std::size_t d = 0; d < drives.size(); ++d) {
        const std::string name = "drives[" + std::to_string(d) + "]";
        if (!drives[d].motion) throw InvalidParameter(name + ".motion", "must be set");
        if (drives[d].shape.size() != m) throw InvalidParameter(name + ".shape", "must have one entry per prescribed DOF");
        if (!drives[d].shape.allFinite()) throw InvalidParameter(name + ".shape", "must be finite");
        if (options.duration == 0.0) duration = std::max(duration, drives[d].motion->duration());
    }
    if (!(duration > 0.0)) throw InvalidParameter("duration", "must be > 0 s when there are no drives");
    return duration;
}

StartState start_state(const PartitionedSystem& system, const std::vector<Drive>& drives,
                       const std::vector<GapContact>& contacts, const SimulationOptions& options) {
    const Eigen::Index n = system.free_count(), m = system.prescribed_count();
    StartState s;
    s.x_p = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd v_p = Eigen::VectorXd::Zero(m);
    for (const Drive& d : drives) {
        const MotionSample ms = d.motion->at(0.0);
        s.x_p += d.shape * ms.value, v_p += d.shape * ms.velocity;
    }
    if (options.initial_displacement.size() == 0 && options.initial_velocity.size() == 0) {
        StaticState st = static_state(system, s.x_p, v_p, contacts);
        s.q = st.q, s.v = st.v, s.active = st.active;
    } else {
        s.q = options.initial_displacement.size() ? options.initial_displacement : Eigen::VectorXd::Zero(n);
        s.v = options.initial_velocity.size() ? options.initial_velocity : Eigen::VectorXd::Zero(n);
        s.active.assign(contacts.size(), 0);
        for (std::size_t c = 0; c < contacts.size(); ++c) s.active[c] = gap_value(contacts[c], s.q, s.x_p) < 0.0;
    }
    return s;
}

SimulationOutput output_buffers(double duration, const SimulationOptions& options, Eigen::Index n, Eigen::Index m) {
    // Check the size before allocating (issue 20): t, frequency and reactions per sample (and
    // prescribed, states and velocities when stored), 8 bytes each.
    const double sample_count = std::floor(duration * options.sample_rate * (1.0 + 1e-12)) + 1.0;
    const double m_series = (options.store_prescribed ? 2.0 : 1.0) * double(m);
    const double per_sample = 8.0 * (2.0 + m_series + (options.store_states ? 2.0 * double(n) : 0.0));
    require_memory("duration", sample_count * per_sample,
                   "the output time series (" + format_count(sample_count) + " samples = duration x sample_rate)",
                   "lower duration or sample_rate" + std::string(options.store_states ? ", or do not store states" : ""));
    const Eigen::Index samples = static_cast<Eigen::Index>(sample_count);
    SimulationOutput out;
    out.t = Eigen::VectorXd::LinSpaced(samples, 0.0, static_cast<double>(samples - 1) / options.sample_rate);
    out.prescribed.resize(samples, options.store_prescribed ? m : 0);
    out.reactions.resize(samples, m);
    out.frequency.resize(samples);
    if (options.store_states) out.states.resize(samples, n), out.velocities.resize(samples, n);
    for (Eigen::MatrixXd* series : {&out.prescribed, &out.reactions, &out.states, &out.velocities})
        advise_huge_pages(series->data(), sizeof(double) * static_cast<std::size_t>(series->size()));
    return out;
}

void keep_samples(SimulationOutput& out, Eigen::Index samples) {
    if (samples >= out.t.size()) return;
    const Eigen::Index m = out.prescribed.cols(), n = out.states.cols();
    out.t.conservativeResize(samples);
    out.prescribed.conservativeResize(samples, m);
    out.reactions.conservativeResize(samples, m);
    out.frequency.conservativeResize(samples);
    if (out.states.size()) out.states.conservativeResize(samples, n), out.velocities.conservativeResize(samples, n);
}

}  // namespace coilspring::detail
