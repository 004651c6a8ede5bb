#include "bindings.hpp"

#include "coilspring/common/errors.hpp"

coilspring::ProgressCallback wrap_progress(const py::object& callback) {
    return [callback](double fraction, const std::string& stage) -> bool {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
            PyErr_Clear();
            return false;
        }
        if (callback.is_none()) return true;
        try {
            py::object keep_going = callback(fraction, stage);
            return keep_going.is_none() || keep_going.cast<bool>();
        } catch (py::error_already_set& e) {
            e.discard_as_unraisable("coilspring progress callback");
            return false;
        }
    };
}

PYBIND11_MODULE(_core, m) {
    m.doc() = "coilspring C++ core (thin bindings; use the coilspring package API)";
    auto invalid = py::register_exception<coilspring::InvalidParameter>(m, "InvalidParameterError", PyExc_ValueError);
    py::register_exception<coilspring::SolverError>(m, "SolverError", PyExc_RuntimeError);
    py::register_exception<coilspring::Cancelled>(m, "Cancelled", PyExc_KeyboardInterrupt);
    (void)invalid;
    bind_spec(m);
    bind_engine(m);
    bind_chain(m);
    bind_solid(m);
    bind_flexible(m);
    bind_beam(m);
    bind_wave(m);
    bind_force_element(m);
}
