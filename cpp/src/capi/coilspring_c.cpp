// The C ABI (coilspring/coilspring.h) over SpringElement: every call catches everything and
// turns it into a status and a thread-local last-error message.
#include "coilspring/coilspring.h"

#include <exception>
#include <new>
#include <string>

#include "coilspring/common/errors.hpp"
#include "coilspring/force_element/spring_element.hpp"

struct cs_element {
    std::unique_ptr<coilspring::SpringElement> element;
};

namespace {

thread_local std::string last_error;

template <class F> cs_status guarded(F&& f) {
    try {
        f();
        // A success leaves the last failure's message (cs_last_error: "the last failed call"):
        // not touching the thread-local string keeps a TLS lookup off every step.
        return CS_OK;
    } catch (const coilspring::InvalidParameter& e) {
        last_error = e.what();
        return std::string(e.parameter()).rfind("reduced-model file", 0) == 0 ? CS_FILE_ERROR : CS_INVALID_ARGUMENT;
    } catch (const coilspring::SolverError& e) {
        last_error = e.what();
        return CS_SOLVER_ERROR;
    } catch (const std::bad_alloc&) {
        last_error = "out of memory";
        return CS_INTERNAL_ERROR;
    } catch (const std::exception& e) {
        last_error = e.what();
        return CS_INTERNAL_ERROR;
    } catch (...) {
        last_error = "unknown error";
        return CS_INTERNAL_ERROR;
    }
}

void need(const void* p, const char* name) {
    if (!p) throw coilspring::InvalidParameter(name, "must not be NULL");
}

}  // namespace

extern "C" {

const char* cs_version(void) { return "0.1.0"; }
int cs_abi_version(void) { return COILSPRING_C_ABI_VERSION; }
const char* cs_last_error(void) { return last_error.c_str(); }

cs_status cs_element_open(const char* path, cs_element** out) {
    return guarded([&] {
        need(path, "path"), need(out, "out");
        *out = nullptr;
        auto h = std::make_unique<cs_element>();
        h->element = coilspring::SpringElement::from_file(path);
        *out = h.release();
    });
}

void cs_element_free(cs_element* e) { delete e; }

cs_status cs_element_seat_dof_count(const cs_element* e, int* count) {
    return guarded([&] { need(e, "element"), need(count, "count"); *count = static_cast<int>(e->element->seat_dof_count()); });
}
cs_status cs_element_seat_dof_name(const cs_element* e, int index, const char** name) {
    return guarded([&] {
        need(e, "element"), need(name, "name");
        if (index < 0 || index >= e->element->seat_dof_count()) throw coilspring::InvalidParameter("index", "out of range");
        *name = e->element->seat_dofs()[index].c_str();
    });
}
cs_status cs_element_point_count(const cs_element* e, int* count) {
    return guarded([&] { need(e, "element"), need(count, "count"); *count = static_cast<int>(e->element->point_count()); });
}
cs_status cs_element_point_name(const cs_element* e, int index, const char** name) {
    return guarded([&] {
        need(e, "element"), need(name, "name");
        if (index < 0 || index >= e->element->point_count()) throw coilspring::InvalidParameter("index", "out of range");
        *name = e->element->model().point_names[index].c_str();
    });
}
cs_status cs_element_contact_count(const cs_element* e, int* count) {
    return guarded([&] { need(e, "element"), need(count, "count"); *count = e->element->contact_count(); });
}
cs_status cs_element_kind(const cs_element* e, const char** kind) {
    return guarded([&] { need(e, "element"), need(kind, "kind"); *kind = e->element->model().kind.c_str(); });
}

cs_status cs_element_set_preload_deflection(cs_element* e, double deflection) {
    return guarded([&] { need(e, "element"); e->element->set_preload_deflection(deflection); });
}
cs_status cs_element_set_preload_force(cs_element* e, double force) {
    return guarded([&] { need(e, "element"); e->element->set_preload_force(force); });
}
cs_status cs_element_preload_deflection(const cs_element* e, double* deflection) {
    return guarded([&] { need(e, "element"), need(deflection, "deflection"); *deflection = e->element->preload_deflection(); });
}

cs_status cs_element_set_seat_motion(cs_element* e, const double* x, const double* v) {
    return guarded([&] {
        need(e, "element"), need(x, "x"), need(v, "v");
        const Eigen::Index m = e->element->seat_dof_count();
        e->element->set_seat_motion(Eigen::Map<const Eigen::VectorXd>(x, m), Eigen::Map<const Eigen::VectorXd>(v, m));
    });
}
cs_status cs_element_reset(cs_element* e, double t0) {
    return guarded([&] { need(e, "element"); e->element->reset(t0); });
}
cs_status cs_element_do_step(cs_element* e, double t, double h) {
    return guarded([&] { need(e, "element"); e->element->do_step(t, h); });
}
cs_status cs_element_time(const cs_element* e, double* t) {
    return guarded([&] { need(e, "element"), need(t, "t"); *t = e->element->time(); });
}

cs_status cs_element_seat_forces(cs_element* e, double* forces) {
    return guarded([&] {
        need(e, "element"), need(forces, "forces");
        const Eigen::VectorXd& f = e->element->seat_forces();
        Eigen::Map<Eigen::VectorXd>(forces, f.size()) = f;
    });
}
cs_status cs_element_stress(const cs_element* e, double* stress) {
    return guarded([&] {
        need(e, "element");
        const Eigen::MatrixXd& s = e->element->stress();
        if (s.rows() == 0) return;
        need(stress, "stress");
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>>(stress, s.rows(), 7) = s;
    });
}
cs_status cs_element_closed_contacts(const cs_element* e, int* closed) {
    return guarded([&] { need(e, "element"), need(closed, "closed"); *closed = e->element->closed_contacts(); });
}
cs_status cs_element_contact_events(const cs_element* e, long* events) {
    return guarded([&] { need(e, "element"), need(events, "events"); *events = e->element->contact_events(); });
}
cs_status cs_element_force_jacobian(const cs_element* e, double* jacobian) {
    return guarded([&] {
        need(e, "element"), need(jacobian, "jacobian");
        const Eigen::MatrixXd J = e->element->force_jacobian();
        Eigen::Map<Eigen::MatrixXd>(jacobian, J.rows(), J.cols()) = J;
    });
}

cs_status cs_element_state_size(const cs_element* e, size_t* size) {
    return guarded([&] { need(e, "element"), need(size, "size"); *size = e->element->serialize().size(); });
}
cs_status cs_element_get_state(const cs_element* e, double* state, size_t size) {
    return guarded([&] {
        need(e, "element"), need(state, "state");
        const std::vector<double> s = e->element->serialize();
        if (size != s.size()) throw coilspring::InvalidParameter("size", "must be " + std::to_string(s.size()));
        std::copy(s.begin(), s.end(), state);
    });
}
cs_status cs_element_set_state(cs_element* e, const double* state, size_t size) {
    return guarded([&] {
        need(e, "element"), need(state, "state");
        e->element->deserialize(std::vector<double>(state, state + size));
    });
}

}  // extern "C"
