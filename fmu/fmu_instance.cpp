// The FMU model instance (fmu_instance.hpp).
#include "fmu_instance.hpp"

#include <cmath>
#include <cstring>
#include <exception>
#include <new>
#include <fstream>
#include <sstream>

#include "coilspring/common/errors.hpp"

namespace coilspring::fmu {

template <class F> Status Instance::guarded(const char* what, F&& f) {
    try {
        return f();
    } catch (const std::exception& e) {
        return fail(Status::error, std::string(what) + ": " + e.what());
    } catch (...) {
        return fail(Status::error, std::string(what) + ": unknown error");
    }
}

Status Instance::load(const std::string& dir) {
    return guarded("instantiate", [&] {
        element_ = SpringElement::from_file(dir + "/model.csrm");
        const Eigen::Index m = element_->seat_dof_count();
        x_ = v_ = Eigen::VectorXd::Zero(m);
        std::ifstream in(dir + "/start_values.txt");
        if (!in) return fail(Status::error, "instantiate: resource '" + dir + "/start_values.txt' is missing");
        for (std::string key; in >> key;) {
            double value = 0.0;
            if (!(in >> value)) return fail(Status::error, "instantiate: start_values.txt: no number after " + key);
            if (key == "preload_deflection") default_deflection_ = value;
            else if (key == "preload_force") default_force_ = value;
        }
        preload_deflection_ = default_deflection_, preload_force_ = default_force_;
        info("loaded " + element_->model().kind + " model with " + std::to_string(m) + " seat DOFs");
        return Status::ok;
    });
}

Status Instance::enter_initialization(double start_time) {
    if (!std::isfinite(start_time)) return fail(Status::error, "startTime: must be finite");
    start_time_ = start_time;
    return Status::ok;
}

Status Instance::exit_initialization() {
    return guarded("exit initialization", [&] {
        if (preload_force_ != 0.0) element_->set_preload_force(preload_force_);
        else element_->set_preload_deflection(preload_deflection_);
        element_->set_seat_motion(x_, v_);
        element_->reset(start_time_);
        initialized_ = true;
        return Status::ok;
    });
}

Status Instance::do_step(double t, double h) {
    if (!initialized_) return fail(Status::error, "doStep: the FMU is not initialized");
    if (!(std::isfinite(h) && h > 0.0))
        return fail(Status::error, "communicationStepSize: must be finite and > 0 s, got " + std::to_string(h));
    return guarded("doStep", [&] {
        element_->set_seat_motion(x_, v_);
        element_->do_step(t, h);
        return Status::ok;
    });
}

Status Instance::reset() {
    initialized_ = false;
    x_.setZero(), v_.setZero();
    preload_deflection_ = default_deflection_, preload_force_ = default_force_;
    return guarded("reset", [&] {
        element_->set_seat_motion(x_, v_);
        element_->set_preload_deflection(0.0);
        element_->reset(0.0);
        return Status::ok;
    });
}

Status Instance::get_real(unsigned vr, double& value) {
    const Eigen::Index m = x_.size(), P = element_->point_count();
    if (vr >= kDisplacement && vr < kDisplacement + m) return value = x_(vr - kDisplacement), Status::ok;
    if (vr >= kVelocity && vr < kVelocity + m) return value = v_(vr - kVelocity), Status::ok;
    if (vr == 0) return value = element_->time(), Status::ok;  // FMI 3's independent variable
    if (vr == kPreloadDeflection) return value = preload_deflection_, Status::ok;
    if (vr == kPreloadForce) return value = preload_force_, Status::ok;
    return guarded("getReal", [&] {
        if (vr >= kForce && vr < kForce + m) return value = element_->seat_forces()(vr - kForce), Status::ok;
        if (vr >= kStress && vr < kStress + 7 * P) {
            const unsigned k = vr - kStress;
            return value = element_->stress()(k / 7, k % 7), Status::ok;
        }
        if (vr == kClosedContacts) return value = element_->closed_contacts(), Status::ok;
        return fail(Status::error, "getReal: unknown value reference " + std::to_string(vr));
    });
}

Status Instance::set_real(unsigned vr, double value) {
    const Eigen::Index m = x_.size();
    const bool motion = (vr >= kDisplacement && vr < kDisplacement + m) || (vr >= kVelocity && vr < kVelocity + m);
    if (motion && !std::isfinite(value))
        return fail(Status::error, "setReal: seat motion (value reference " + std::to_string(vr) +
                                       ") must be finite, got " + std::to_string(value));
    if (vr >= kDisplacement && vr < kDisplacement + m) return x_(vr - kDisplacement) = value, Status::ok;
    if (vr >= kVelocity && vr < kVelocity + m) return v_(vr - kVelocity) = value, Status::ok;
    if (vr == kPreloadDeflection || vr == kPreloadForce) {
        if (initialized_) return fail(Status::error, "setReal: the preload is a parameter, fixed after initialization");
        if (!std::isfinite(value)) return fail(Status::error, "setReal: the preload must be finite");
        (vr == kPreloadDeflection ? preload_deflection_ : preload_force_) = value;
        return Status::ok;
    }
    return fail(Status::error, "setReal: value reference " + std::to_string(vr) + " is not an input or parameter");
}

Status Instance::get_reals(const unsigned* vr, std::size_t n, double* values) {
    if (n && (!vr || !values)) return fail(Status::error, "get: NULL value references or values");
    for (std::size_t i = 0; i < n; ++i)
        if (const Status s = get_real(vr[i], values[i]); s != Status::ok) return s;
    return Status::ok;
}

Status Instance::set_reals(const unsigned* vr, std::size_t n, const double* values) {
    if (n && (!vr || !values)) return fail(Status::error, "set: NULL value references or values");
    for (std::size_t i = 0; i < n; ++i)
        if (const Status s = set_real(vr[i], values[i]); s != Status::ok) return s;
    return Status::ok;
}

Status Instance::directional_derivative(const unsigned* unknowns, std::size_t n_unknown, const unsigned* knowns,
                                        std::size_t n_known, const double* dv_known, double* dv_unknown) {
    return guarded("getDirectionalDerivative", [&] {
        const Eigen::MatrixXd J = element_->force_jacobian();
        const Eigen::Index m = x_.size();
        for (std::size_t i = 0; i < n_unknown; ++i) {
            if (!(unknowns[i] >= kForce && unknowns[i] < kForce + m))
                return fail(Status::error, "getDirectionalDerivative: only seat forces are unknowns (value reference " +
                                               std::to_string(unknowns[i]) + ")");
            double d = 0.0;
            for (std::size_t j = 0; j < n_known; ++j) {
                const unsigned k = knowns[j];
                if (k >= kDisplacement && k < kDisplacement + m) d += J(unknowns[i] - kForce, k - kDisplacement) * dv_known[j];
                else if (!(k >= kVelocity && k < kVelocity + m))  // velocities: no static stiffness
                    return fail(Status::error, "getDirectionalDerivative: value reference " + std::to_string(k) +
                                                   " is not a seat input");
            }
            dv_unknown[i] = d;
        }
        return Status::ok;
    });
}

Status Instance::get_state(Snapshot& s) {
    return guarded("getFMUstate", [&] {
        s = {element_->serialize(), x_, v_, preload_deflection_, preload_force_, start_time_, initialized_};
        return Status::ok;
    });
}

Status Instance::set_state(const Snapshot& s) {
    return guarded("setFMUstate", [&] {
        if (s.x.size() != x_.size()) return fail(Status::error, "setFMUstate: the state is of another model");
        element_->deserialize(s.element);
        x_ = s.x, v_ = s.v;
        preload_deflection_ = s.preload_deflection, preload_force_ = s.preload_force, start_time_ = s.start_time;
        initialized_ = s.initialized;
        return Status::ok;
    });
}

// Layout: m, element size, element..., x, v, deflection, force, start time, initialized.
std::vector<double> Instance::flatten(const Snapshot& s) {
    std::vector<double> d = {static_cast<double>(s.x.size()), static_cast<double>(s.element.size())};
    d.insert(d.end(), s.element.begin(), s.element.end());
    d.insert(d.end(), s.x.data(), s.x.data() + s.x.size());
    d.insert(d.end(), s.v.data(), s.v.data() + s.v.size());
    d.push_back(s.preload_deflection), d.push_back(s.preload_force), d.push_back(s.start_time);
    d.push_back(s.initialized ? 1.0 : 0.0);
    return d;
}

Status Instance::unflatten(const double* d, std::size_t n, Snapshot& s) {
    if (n < 2 || d[0] != static_cast<double>(x_.size()) || !(d[1] >= 0.0) ||
        n != 2 + static_cast<std::size_t>(d[1]) + 2 * x_.size() + 4)
        return fail(Status::error, "deSerializeFMUstate: not a serialized state of this FMU");
    const std::size_t ne = static_cast<std::size_t>(d[1]), m = static_cast<std::size_t>(x_.size());
    s.element.assign(d + 2, d + 2 + ne);
    s.x = Eigen::Map<const Eigen::VectorXd>(d + 2 + ne, m);
    s.v = Eigen::Map<const Eigen::VectorXd>(d + 2 + ne + m, m);
    s.preload_deflection = d[2 + ne + 2 * m], s.preload_force = d[3 + ne + 2 * m], s.start_time = d[4 + ne + 2 * m];
    s.initialized = d[5 + ne + 2 * m] != 0.0;
    return Status::ok;
}

Status Instance::get_fmu_state(void** state, const char* call) {
    if (!state) return fail(Status::error, std::string(call) + ": the state pointer is NULL");
    auto* s = static_cast<Snapshot*>(*state);  // an existing state is overwritten
    if (!s) s = new (std::nothrow) Snapshot();
    if (!s) return fail(Status::error, std::string(call) + ": out of memory");
    const Status r = get_state(*s);
    *state = s;
    return r;
}

Status Instance::set_fmu_state(const void* state, const char* call) {
    if (!state) return fail(Status::error, std::string(call) + ": the state is NULL");
    return set_state(*static_cast<const Snapshot*>(state));
}

void Instance::free_fmu_state(void** state) {
    if (state) delete static_cast<Snapshot*>(*state), *state = nullptr;
}

Status Instance::serialized_size(const void* state, std::size_t* size, const char* call) {
    if (!state || !size) return fail(Status::error, std::string(call) + ": NULL argument");
    *size = sizeof(double) * flatten(*static_cast<const Snapshot*>(state)).size();
    return Status::ok;
}

Status Instance::serialize(const void* state, unsigned char* data, std::size_t size, const char* call) {
    if (!state || !data) return fail(Status::error, std::string(call) + ": NULL argument");
    const std::vector<double> d = flatten(*static_cast<const Snapshot*>(state));
    if (size != sizeof(double) * d.size()) return fail(Status::error, std::string(call) + ": wrong buffer size");
    std::memcpy(data, d.data(), size);
    return Status::ok;
}

Status Instance::deserialize(const unsigned char* data, std::size_t size, void** state, const char* call) {
    if (!state || !data || size % sizeof(double)) return fail(Status::error, std::string(call) + ": not a serialized state");
    std::vector<double> d(size / sizeof(double));
    std::memcpy(d.data(), data, size);
    auto* s = new (std::nothrow) Snapshot();
    if (!s) return fail(Status::error, std::string(call) + ": out of memory");
    const Status r = unflatten(d.data(), d.size(), *s);
    if (r != Status::ok) {
        delete s;
        return r;
    }
    *state = s;
    return Status::ok;
}

}  // namespace coilspring::fmu
