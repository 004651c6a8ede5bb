// HermiteStepper (hermite_stepper.hpp): the exact integrator driven one caller's step at a time,
// each prescribed DOF a drive whose motion is the step's cubic Hermite segment.
#include "coilspring/dynamics/hermite_stepper.hpp"

#include <cmath>
#include <string>

#include "coilspring/common/errors.hpp"
#include "dynamics/dynamics_internal.hpp"
#include "dynamics/exact_integrator.hpp"

namespace coilspring {
namespace {

// s(t) on [t0, t0 + h]: the cubic Hermite interpolant of (x0, v0) and (x1, v1); clamped outside.
class HermiteSegment : public Excitation {
public:
    double t0 = 0.0, h = 1.0, x0 = 0.0, v0 = 0.0, x1 = 0.0, v1 = 0.0;

    MotionSample at(double t) const override {
        const double s = std::min(1.0, std::max(0.0, (t - t0) / h));
        const double s2 = s * s, s3 = s2 * s;
        const double dx0 = h * v0, dx1 = h * v1;
        MotionSample m;
        m.value = (2 * s3 - 3 * s2 + 1) * x0 + (s3 - 2 * s2 + s) * dx0 + (-2 * s3 + 3 * s2) * x1 + (s3 - s2) * dx1;
        m.velocity = ((6 * s2 - 6 * s) * x0 + (3 * s2 - 4 * s + 1) * dx0 + (-6 * s2 + 6 * s) * x1 + (3 * s2 - 2 * s) * dx1) / h;
        m.acceleration = ((12 * s - 6) * x0 + (6 * s - 4) * dx0 + (-12 * s + 6) * x1 + (6 * s - 2) * dx1) / (h * h);
        return m;
    }
    double duration() const override { return 1e300; }
    // The signal scale of the integrator's interpolation check: the cubic is reproduced to
    // round-off, so any fixed scale well above round-off works (1 m, 1 rad).
    double max_abs_value() const override { return 1.0; }
};

}  // namespace

struct HermiteStepper::Impl {
    PartitionedSystem system;
    std::vector<GapContact> contacts;
    SimulationOptions options;
    std::vector<std::shared_ptr<HermiteSegment>> segments;
    std::vector<Drive> drives;
    std::unique_ptr<detail::ExactIntegrator> integrator;
    Eigen::VectorXd x, v;               // prescribed motion at the current time
    Eigen::VectorXd x0, v0;             // step(): the motion at the step's start
    Eigen::VectorXd R;                  // reactions()
    bool started = false;
    long events = 0;                    // contact events since start()

    void set_segment(double t0, double h, const Eigen::VectorXd& x0, const Eigen::VectorXd& v0,
                     const Eigen::VectorXd& x1, const Eigen::VectorXd& v1) {
        for (std::size_t i = 0; i < segments.size(); ++i) {
            HermiteSegment& s = *segments[i];
            s.t0 = t0, s.h = h, s.x0 = x0(i), s.v0 = v0(i), s.x1 = x1(i), s.v1 = v1(i);
        }
        x = x1, v = v1;
    }
    double time() const { return segments.empty() ? t_no_drive : segments[0]->t0 + segments[0]->h; }
    double t_no_drive = 0.0;
};

HermiteStepper::HermiteStepper(PartitionedSystem system, std::vector<GapContact> contacts, double rtol)
    : impl_(std::make_unique<Impl>()) {
    system.validate();
    detail::validate_contacts(contacts, system.free_count(), system.prescribed_count());
    if (!(rtol > 0.0 && rtol < 1e-3)) throw InvalidParameter("rtol", "must be in (0, 1e-3)");
    Impl& I = *impl_;
    I.system = std::move(system);
    I.contacts = std::move(contacts);
    I.options.rtol = rtol;
    I.options.method = Method::exact;
    I.options.max_steps = std::numeric_limits<long>::max();
    const Eigen::Index m = I.system.prescribed_count();
    for (Eigen::Index i = 0; i < m; ++i) {
        auto seg = std::make_shared<HermiteSegment>();
        I.segments.push_back(seg);
        I.drives.push_back({Eigen::VectorXd::Unit(m, i), seg});
    }
    I.x = I.v = Eigen::VectorXd::Zero(m);
    try {
        I.integrator = std::make_unique<detail::ExactIntegrator>(I.system, I.drives, I.contacts, I.options, 1e300);
    } catch (const detail::NotDiagonalizable& e) {
        throw SolverError(std::string("force element: ") + e.what());
    }
}

HermiteStepper::~HermiteStepper() = default;

Eigen::Index HermiteStepper::free_count() const { return impl_->system.free_count(); }
Eigen::Index HermiteStepper::prescribed_count() const { return impl_->system.prescribed_count(); }
int HermiteStepper::contact_count() const { return static_cast<int>(impl_->contacts.size()); }
const PartitionedSystem& HermiteStepper::system() const { return impl_->system; }
const std::vector<GapContact>& HermiteStepper::contacts() const { return impl_->contacts; }

static void check_motion(const Eigen::VectorXd& x, const Eigen::VectorXd& v, Eigen::Index m) {
    if (x.size() != m) throw InvalidParameter("seat displacement", "must have " + std::to_string(m) + " entries");
    if (v.size() != m) throw InvalidParameter("seat velocity", "must have " + std::to_string(m) + " entries");
    if (!x.allFinite()) throw InvalidParameter("seat displacement", "must be finite");
    if (!v.allFinite()) throw InvalidParameter("seat velocity", "must be finite");
}

void HermiteStepper::start(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v) {
    Impl& I = *impl_;
    if (!std::isfinite(t)) throw InvalidParameter("start time", "must be finite");
    check_motion(x, v, prescribed_count());
    // A linear motion ending at t with (x, v): the acceleration is zero there.
    I.set_segment(t - 1.0, 1.0, x - v, v, x, v);
    I.t_no_drive = t;
    const detail::StaticState st = detail::static_state(I.system, x, v, I.contacts);
    try {
        I.integrator->begin(t, st.q, st.v, st.active);
    } catch (const detail::NotDiagonalizable& e) {
        throw SolverError(std::string("force element: ") + e.what());
    }
    I.integrator->clear_events();
    I.events = 0;
    I.started = true;
}

void HermiteStepper::step(double h, const Eigen::VectorXd& x1, const Eigen::VectorXd& v1) {
    Impl& I = *impl_;
    if (!I.started) throw InvalidParameter("step", "start() must come first");
    if (!(std::isfinite(h) && h > 0.0)) throw InvalidParameter("step size", "must be finite and > 0 s");
    check_motion(x1, v1, prescribed_count());
    const double t0 = I.time();
    I.x0 = I.x, I.v0 = I.v;  // no allocation after the first step
    I.set_segment(t0, h, I.x0, I.v0, x1, v1);
    I.t_no_drive = t0 + h;
    try {
        I.integrator->step_cubic(t0, h, I.x0, I.v0, x1, v1);
        I.events += static_cast<long>(I.integrator->event_count());
        I.integrator->clear_events();  // counted, not kept: a long run must not grow
    } catch (const detail::NotDiagonalizable& e) {
        throw SolverError(std::string("force element: ") + e.what());
    }
}

double HermiteStepper::time() const { return impl_->time(); }
const Eigen::VectorXd& HermiteStepper::prescribed_displacement() const { return impl_->x; }
const Eigen::VectorXd& HermiteStepper::prescribed_velocity() const { return impl_->v; }

Eigen::VectorXd HermiteStepper::reactions() {
    impl_->integrator->reactions(time(), impl_->R);
    return impl_->R;
}
const Eigen::VectorXd& HermiteStepper::reactions_now() {
    impl_->integrator->reactions(time(), impl_->R);
    return impl_->R;
}
void HermiteStepper::free_displacement(Eigen::VectorXd& q) const { impl_->integrator->free_displacement(q); }
Eigen::VectorXd HermiteStepper::free_displacement() const { return impl_->integrator->free_displacement(); }
Eigen::VectorXd HermiteStepper::free_velocity() const { return impl_->integrator->free_velocity(); }
const std::vector<char>& HermiteStepper::active_contacts() const { return impl_->integrator->active(); }
long HermiteStepper::contact_events() const {
    return impl_->events;
}
void HermiteStepper::set_free_steps(bool on) { impl_->options.free_intervals = on; }
long HermiteStepper::free_steps() const { return impl_->integrator->free_steps(); }

StepperState HermiteStepper::state() const {
    const Impl& I = *impl_;
    if (!I.started) throw InvalidParameter("state", "start() must come first");
    StepperState s;
    s.active = I.integrator->active();
    s.modal = I.integrator->modal_state();
    const Eigen::Index m = prescribed_count();
    s.x0.resize(m), s.v0.resize(m), s.x1.resize(m), s.v1.resize(m);
    for (Eigen::Index i = 0; i < m; ++i) {
        const HermiteSegment& g = *I.segments[i];
        s.x0(i) = g.x0, s.v0(i) = g.v0, s.x1(i) = g.x1, s.v1(i) = g.v1;
    }
    s.t0 = m ? I.segments[0]->t0 : I.t_no_drive - 1.0;
    s.h = m ? I.segments[0]->h : 1.0;
    return s;
}

void HermiteStepper::set_state(const StepperState& s) {
    Impl& I = *impl_;
    const Eigen::Index m = prescribed_count();
    if (s.active.size() != I.contacts.size()) throw InvalidParameter("state.active", "must have one entry per contact");
    if (s.x0.size() != m || s.v0.size() != m || s.x1.size() != m || s.v1.size() != m)
        throw InvalidParameter("state", "seat motion must have one entry per prescribed DOF");
    if (!(std::isfinite(s.t0) && std::isfinite(s.h) && s.h > 0.0) || !s.modal.allFinite() || !s.x0.allFinite() ||
        !s.v0.allFinite() || !s.x1.allFinite() || !s.v1.allFinite())
        throw InvalidParameter("state", "must be finite with h > 0");
    I.set_segment(s.t0, s.h, s.x0, s.v0, s.x1, s.v1);
    I.t_no_drive = s.t0 + s.h;
    I.integrator->set_modal_state(s.t0 + s.h, s.active, s.modal);
    I.started = true;
}

}  // namespace coilspring
