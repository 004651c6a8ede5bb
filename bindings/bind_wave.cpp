#include "bindings.hpp"

#include "coilspring/models/wave/wave_model.hpp"

using namespace coilspring;

// Exact dynamic stiffness of the helix (wave method); the Python face is coilspring.wave.
void bind_wave(py::module_& m) {
    py::class_<WaveMode>(m, "WaveMode")
        .def_readonly("frequency_hz", &WaveMode::frequency_hz)
        .def_readonly("theta", &WaveMode::theta)
        .def_readonly("positions", &WaveMode::positions)
        .def_readonly("translations", &WaveMode::translations)
        .def_readonly("rotations", &WaveMode::rotations)
        .def_readonly("masses", &WaveMode::masses)
        .def_property_readonly("label", [](const WaveMode& w) { return w.energy.label; })
        .def_property_readonly("energy_fractions", [](const WaveMode& w) {
            return Eigen::Vector3d(w.energy.axial, w.energy.twist, w.energy.lateral);
        });

    py::class_<WaveModel>(m, "WaveModel")
        .def(py::init<const SpringSpec&, bool>(), py::arg("spec"), py::arg("rigid_end_zones") = true)
        .def_property_readonly("flexible_theta_begin", &WaveModel::flexible_theta_begin)
        .def_property_readonly("flexible_theta_end", &WaveModel::flexible_theta_end)
        .def_property_readonly("bottom_master", &WaveModel::bottom_master)
        .def_property_readonly("top_master", &WaveModel::top_master)
        .def("master_stiffness", &WaveModel::master_stiffness, py::arg("omega"), py::arg("eta") = -1.0,
             py::arg("omega_ref") = 0.0)
        .def("harmonic", [](const WaveModel& w, const Eigen::VectorXd& f, const py::object& progress) {
            Eigen::VectorXcd point, transfer;
            {
                auto cb = wrap_progress(progress);
                py::gil_scoped_release release;
                w.harmonic(f, point, transfer, cb);
            }
            return py::make_tuple(point, transfer);
        }, py::arg("frequencies"), py::arg("progress") = py::none())
        .def("static_stiffness", &WaveModel::static_stiffness)
        .def("count_below", &WaveModel::count_below, py::arg("omega"))
        .def("natural_frequencies", [](const WaveModel& w, int count, double fmax, const py::object& progress) {
            auto cb = wrap_progress(progress);
            py::gil_scoped_release release;
            return w.natural_frequencies(count, fmax, cb);
        }, py::arg("count") = 0, py::arg("max_frequency") = 0.0, py::arg("progress") = py::none())
        .def("mode_shape", &WaveModel::mode_shape, py::arg("frequency"), py::arg("points_per_coil") = 24,
             py::call_guard<py::gil_scoped_release>())
        .def("segments_at", &WaveModel::segments_at, py::arg("omega"))
        .def("set_min_segments_per_coil", &WaveModel::set_min_segments_per_coil, py::arg("n"));
}
