#include "bindings.hpp"

#include "coilspring/models/chain/chain_model.hpp"

using namespace coilspring;

void bind_chain(py::module_& m) {
    py::class_<ChainOptions> options(m, "ChainOptions");
    py::enum_<ChainOptions::DampingModel>(options, "DampingModel")
        .value("modal", ChainOptions::DampingModel::modal)
        .value("element", ChainOptions::DampingModel::element);
    options.def(py::init<>())
        .def_readwrite("n_masses", &ChainOptions::n_masses)
        .def_readwrite("rate", &ChainOptions::rate)
        .def_readwrite("active_mass", &ChainOptions::active_mass)
        .def_readwrite("seat_mass", &ChainOptions::seat_mass)
        .def_readwrite("damping_model", &ChainOptions::damping_model)
        .def_readwrite("damping_ratio", &ChainOptions::damping_ratio)
        .def_readwrite("contact", &ChainOptions::contact)
        .def_readwrite("contact_stiffness", &ChainOptions::contact_stiffness)
        .def_readwrite("contact_tolerance", &ChainOptions::contact_tolerance)
        .def_readwrite("element_gaps", &ChainOptions::element_gaps);

    py::class_<ChainPreload>(m, "ChainPreload")
        .def_readonly("displacement", &ChainPreload::displacement)
        .def_readonly("force", &ChainPreload::force)
        .def_readonly("tangent_stiffness", &ChainPreload::tangent_stiffness)
        .def_readonly("q", &ChainPreload::q)
        .def_readonly("closed", &ChainPreload::closed);

    py::class_<ChainModes>(m, "ChainModes")
        .def_readonly("frequencies", &ChainModes::frequencies)
        .def_readonly("shapes", &ChainModes::shapes);

    py::class_<ChainModel>(m, "ChainModel")
        .def(py::init<const SpringSpec&, const ChainOptions&>(), py::arg("spec"), py::arg("options"))
        .def_property_readonly("n_masses", &ChainModel::n_masses)
        .def_property_readonly("rate", &ChainModel::rate)
        .def_property_readonly("active_mass", &ChainModel::active_mass)
        .def_property_readonly("seat_mass", &ChainModel::seat_mass)
        .def_property_readonly("element_stiffness", &ChainModel::element_stiffness)
        .def_property_readonly("node_mass", &ChainModel::node_mass)
        .def_property_readonly("element_damping", &ChainModel::element_damping)
        .def_property_readonly("solid_gap", &ChainModel::solid_gap)
        .def_property_readonly("contact_stiffness", &ChainModel::contact_stiffness)
        .def_property_readonly("positions", &ChainModel::positions)
        .def_property_readonly("system", &ChainModel::system)
        .def_property_readonly("contacts", &ChainModel::contacts)
        .def_property_readonly("gaps", &ChainModel::gaps)
        .def("static_state", &ChainModel::static_state, py::arg("kind"), py::arg("value"))
        .def("apply_preload", &ChainModel::apply_preload, py::arg("kind"), py::arg("value"),
             py::return_value_policy::copy)
        .def_property_readonly("preloaded", &ChainModel::preloaded)
        .def("static_stiffness", &ChainModel::static_stiffness)
        .def("modes", &ChainModel::modes)
        .def(
            "harmonic",
            [](const ChainModel& c, const Eigen::VectorXd& f, double eta, bool viscous, const py::object& progress) {
                auto callback = wrap_progress(progress);
                py::gil_scoped_release release;
                return c.harmonic(f, eta, viscous, callback);
            },
            py::arg("frequencies"), py::arg("loss_factor"), py::arg("use_viscous"), py::arg("progress") = py::none());
}
