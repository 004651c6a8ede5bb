// Bindings of the reduced-model file and the force element (SpringElement). Thin: types only.
#include "bindings.hpp"

#include "coilspring/force_element/spring_element.hpp"
#include "coilspring/io/reduced_model_file.hpp"

using namespace coilspring;

void bind_force_element(py::module_& m) {
    m.attr("REDUCED_MODEL_FORMAT_VERSION") = kReducedModelFormatVersion;
    py::class_<StateSpaceRealization>(m, "StateSpaceRealization")
        .def(py::init<>())
        .def_readwrite("poles", &StateSpaceRealization::poles)
        .def_readwrite("input", &StateSpaceRealization::input)
        .def_readwrite("output", &StateSpaceRealization::output);
    py::class_<ReducedModel>(m, "ReducedModel")
        .def(py::init<>())
        .def_readwrite("kind", &ReducedModel::kind)
        .def_readwrite("description", &ReducedModel::description)
        .def_readwrite("system", &ReducedModel::system)
        .def_readwrite("contacts", &ReducedModel::contacts)
        .def_readwrite("seat_dofs", &ReducedModel::seat_dofs)
        .def_readwrite("point_names", &ReducedModel::point_names)
        .def_readwrite("stress", &ReducedModel::stress)
        .def_readwrite("state_space", &ReducedModel::state_space)
        .def("validate", &ReducedModel::validate);
    m.def("write_reduced_model", &write_reduced_model, py::arg("path"), py::arg("model"));
    m.def("read_reduced_model", &read_reduced_model, py::arg("path"));

    py::class_<SpringElement>(m, "SpringElement")
        .def(py::init<ReducedModel, double>(), py::arg("model"), py::arg("rtol") = 1e-10)
        .def_static("from_file", &SpringElement::from_file, py::arg("path"), py::arg("rtol") = 1e-10)
        .def_property_readonly("seat_dofs", &SpringElement::seat_dofs)
        .def_property_readonly("point_names", [](const SpringElement& e) { return e.model().point_names; })
        .def_property_readonly("contact_count", &SpringElement::contact_count)
        .def_property_readonly("kind", [](const SpringElement& e) { return e.model().kind; })
        .def("seat_dof", &SpringElement::seat_dof)
        .def("set_preload_deflection", &SpringElement::set_preload_deflection)
        .def("set_preload_force", &SpringElement::set_preload_force)
        .def_property_readonly("preload_deflection", &SpringElement::preload_deflection)
        .def("reset", &SpringElement::reset, py::arg("t0") = 0.0)
        .def("set_seat_motion", &SpringElement::set_seat_motion)
        .def("do_step", &SpringElement::do_step)
        .def_property_readonly("time", &SpringElement::time)
        .def("seat_forces", &SpringElement::seat_forces)
        .def("stress", &SpringElement::stress)
        .def_property_readonly("closed_contacts", &SpringElement::closed_contacts)
        .def_property_readonly("contact_events", &SpringElement::contact_events)
        .def("force_jacobian", &SpringElement::force_jacobian)
        .def("serialize", &SpringElement::serialize)
        .def("deserialize", &SpringElement::deserialize)
        // Steps through sampled seat motion (samples x seat DOFs, at the end of each step) in
        // C++, returning the seat forces after each step (samples x seat DOFs) and the stress
        // (samples x points x 7): for tests and benchmarks without a Python loop per step.
        .def("run", [](SpringElement& e, double h, const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) {
            const Eigen::Index n = X.rows(), m = e.seat_dof_count(), P = e.point_count();
            if (X.cols() != m || V.cols() != m || V.rows() != n)
                throw InvalidParameter("X, V", "must be samples x " + std::to_string(m) + " arrays of the same shape");
            Eigen::MatrixXd F(n, m), S(n, 7 * P);
            {
                py::gil_scoped_release release;
                for (Eigen::Index k = 0; k < n; ++k) {
                    e.set_seat_motion(X.row(k).transpose(), V.row(k).transpose());
                    e.do_step(e.time(), h);
                    F.row(k) = e.seat_forces().transpose();
                    if (P) {
                        const Eigen::MatrixXd s = e.stress();
                        for (Eigen::Index p = 0; p < P; ++p) S.row(k).segment(7 * p, 7) = s.row(p);
                    }
                }
            }
            return py::make_tuple(F, S);
        }, py::arg("h"), py::arg("X"), py::arg("V"));
}
