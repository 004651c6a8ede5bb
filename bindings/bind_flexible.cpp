#include "bindings.hpp"

#include <pybind11/complex.h>

#include "coilspring/modal/craig_bampton.hpp"
#include "coilspring/models/flexible/flexible_spring.hpp"
#include "coilspring/modal/modal_stress.hpp"
#include "coilspring/modal/reduced_harmonic.hpp"

using namespace coilspring;

void bind_flexible_spring(py::module_& m);

// Craig-Bampton reduction, modal stress recovery and harmonic solves (issue 5).
void bind_flexible(py::module_& m) {
    py::class_<CraigBamptonReduction>(m, "CraigBamptonReduction")
        .def_readonly("boundary", &CraigBamptonReduction::boundary)
        .def_readonly("interior", &CraigBamptonReduction::interior)
        .def_readonly("basis", &CraigBamptonReduction::basis)
        .def_readonly("stiffness", &CraigBamptonReduction::stiffness)
        .def_readonly("mass", &CraigBamptonReduction::mass)
        .def_readonly("frequencies_hz", &CraigBamptonReduction::frequencies_hz)
        .def_readonly("residuals", &CraigBamptonReduction::residuals)
        .def_property_readonly("boundary_count", &CraigBamptonReduction::boundary_count)
        .def_property_readonly("mode_count", &CraigBamptonReduction::mode_count);

    m.def(
        "craig_bampton",
        [](const SparseMatrix& K, const SparseMatrix& M, const std::vector<int>& boundary, int mode_count,
           double max_frequency_hz, const std::vector<int>& fixed, int dense_limit, const py::object& progress) {
            CraigBamptonOptions o;
            o.mode_count = mode_count;
            o.max_frequency_hz = max_frequency_hz;
            o.fixed = fixed;
            o.dense_limit = dense_limit;
            auto cb = wrap_progress(progress);
            py::gil_scoped_release release;
            return craig_bampton(K, M, boundary, o, cb);
        },
        py::arg("K"), py::arg("M"), py::arg("boundary"), py::arg("mode_count") = 0,
        py::arg("max_frequency_hz") = 1000.0, py::arg("fixed") = std::vector<int>{}, py::arg("dense_limit") = 200,
        py::arg("progress") = py::none());

    py::class_<ModalTransform>(m, "ModalTransform")
        .def_readonly("transform", &ModalTransform::transform)
        .def_readonly("eigenvalues", &ModalTransform::eigenvalues)
        .def_readonly("frequencies_hz", &ModalTransform::frequencies_hz);
    m.def("diagonalise", &diagonalise, py::arg("mass"), py::arg("stiffness"), py::arg("free"));

    m.def(
        "stress_modes",
        [](const SparseMatrix& S, const Eigen::MatrixXd& basis) {
            py::gil_scoped_release release;
            return stress_modes(S, basis);
        },
        py::arg("stress_operator"), py::arg("displacement_basis"));
    m.def("select_points", &select_points, py::arg("stress_modes"), py::arg("points"));
    m.def("recover_stress", &recover_stress, py::arg("stress_modes"), py::arg("states"),
          py::call_guard<py::gil_scoped_release>());
    m.def("recovered_von_mises", &recovered_von_mises, py::arg("components"));
    m.def("recovered_principal", &recovered_principal, py::arg("components"));
    py::class_<CyclicStress>(m, "CyclicStress")
        .def_readonly("von_mises", &CyclicStress::von_mises)
        .def_readonly("max_principal", &CyclicStress::max_principal)
        .def_readonly("min_principal", &CyclicStress::min_principal);
    m.def("cyclic_stress", &cyclic_stress, py::arg("amplitudes"), py::arg("phases") = 72,
          py::call_guard<py::gil_scoped_release>());
    m.def("cyclic_stress_of_states", &cyclic_stress_of_states, py::arg("stress_modes"), py::arg("states"),
          py::arg("phases") = 72, py::call_guard<py::gil_scoped_release>());

    py::class_<HarmonicSolution>(m, "HarmonicSolution")
        .def_readonly("frequencies_hz", &HarmonicSolution::frequencies_hz)
        .def_readonly("point", &HarmonicSolution::point)
        .def_readonly("transfer", &HarmonicSolution::transfer)
        .def_readonly("states", &HarmonicSolution::states);
    m.def(
        "harmonic_reduced",
        [](const Eigen::MatrixXd& M, const Eigen::MatrixXd& K, const Eigen::MatrixXd& C, double eta,
           const std::vector<int>& prescribed, int drive, int bottom, const Eigen::VectorXd& f,
           const py::object& progress) {
            auto cb = wrap_progress(progress);
            py::gil_scoped_release release;
            return harmonic_reduced(M, K, C, eta, HarmonicDrive{prescribed, drive, bottom}, f, cb);
        },
        py::arg("M"), py::arg("K"), py::arg("C"), py::arg("loss_factor"), py::arg("prescribed"), py::arg("drive"),
        py::arg("bottom"), py::arg("frequencies"), py::arg("progress") = py::none());
    m.def(
        "harmonic_full",
        [](const SparseMatrix& M, const SparseMatrix& K, double eta, const std::vector<int>& prescribed, int drive,
           int bottom, const Eigen::VectorXd& f, const py::object& progress) {
            auto cb = wrap_progress(progress);
            py::gil_scoped_release release;
            return harmonic_full(M, K, eta, HarmonicDrive{prescribed, drive, bottom}, f, cb);
        },
        py::arg("M"), py::arg("K"), py::arg("loss_factor"), py::arg("prescribed"), py::arg("drive"),
        py::arg("bottom"), py::arg("frequencies"), py::arg("progress") = py::none());
    bind_flexible_spring(m);
}

// The flexible solid spring (needs the SolidModel class bound by bind_solid).
void bind_flexible_spring(py::module_& m) {
    py::class_<FlexibleSpring>(m, "FlexibleSpring")
        .def(py::init([](const SolidModel& solid, double max_frequency_hz, int mode_count,
                         const std::vector<int>& interface_master_dofs, const std::vector<int>& extra_nodes,
                         bool stress_modes, const py::object& progress) {
                 FlexibleOptions o;
                 o.max_frequency_hz = max_frequency_hz;
                 o.mode_count = mode_count;
                 o.interface_master_dofs = interface_master_dofs;
                 o.extra_nodes = extra_nodes;
                 o.stress_modes = stress_modes;
                 auto cb = wrap_progress(progress);
                 py::gil_scoped_release release;
                 return std::make_unique<FlexibleSpring>(solid, o, cb);
             }),
             py::arg("solid"), py::arg("max_frequency_hz") = 1000.0, py::arg("mode_count") = 0,
             py::arg("interface_master_dofs") = std::vector<int>{}, py::arg("extra_nodes") = std::vector<int>{},
             py::arg("stress_modes") = true, py::arg("progress") = py::none(), py::keep_alive<1, 2>())
        .def_property_readonly("reduction", &FlexibleSpring::reduction, py::return_value_policy::reference_internal)
        .def_property_readonly("mass", &FlexibleSpring::mass, py::return_value_policy::reference_internal)
        .def_property_readonly("stiffness", &FlexibleSpring::stiffness, py::return_value_policy::reference_internal)
        .def_property_readonly("frequencies_hz", &FlexibleSpring::frequencies_hz)
        .def_property_readonly("size", &FlexibleSpring::size)
        .def_property_readonly("interface_count", &FlexibleSpring::interface_count)
        .def("master_coordinate", &FlexibleSpring::master_coordinate, py::arg("master_dof"))
        .def_property_readonly("kept_master_dofs", &FlexibleSpring::kept_master_dofs)
        .def_property_readonly("extra_nodes", &FlexibleSpring::extra_nodes)
        .def_property_readonly("stress_modes", &FlexibleSpring::stress_modes, py::return_value_policy::reference_internal)
        .def("point_stress_modes", &FlexibleSpring::point_stress_modes, py::arg("nodes"),
             py::call_guard<py::gil_scoped_release>())
        .def("displacement_rows", &FlexibleSpring::displacement_rows, py::arg("nodes"))
        .def("displacement_basis", &FlexibleSpring::displacement_basis, py::call_guard<py::gil_scoped_release>())
        .def("mode_energies", &FlexibleSpring::mode_energies)
        .def_property_readonly("reduction_seconds", [](const FlexibleSpring& f) { return f.timings().reduction_seconds; })
        .def_property_readonly("stress_seconds", [](const FlexibleSpring& f) { return f.timings().stress_seconds; })
        .def("surface_node", [](const FlexibleSpring& f, double theta, double psi) {
            return f.solid().mesh().nearest_surface_node(theta, psi);
        }, py::arg("theta"), py::arg("psi"))
        .def_property_readonly("nodes", [](const FlexibleSpring& f) { return Eigen::MatrixXd(f.solid().mesh().nodes); })
        .def_property_readonly("elements", [](const FlexibleSpring& f) {
            return Eigen::Matrix<int, Eigen::Dynamic, 10, Eigen::RowMajor>(f.solid().mesh().elements);
        })
        .def_property_readonly("node_theta", [](const FlexibleSpring& f) { return Eigen::VectorXd(f.solid().mesh().theta); });

    py::class_<FrequencyComparison>(m, "FrequencyComparison")
        .def_readonly("full_hz", &FrequencyComparison::full_hz)
        .def_readonly("reduced_hz", &FrequencyComparison::reduced_hz);
    m.def(
        "compare_frequencies",
        [](const FlexibleSpring& f, const std::vector<int>& held, double fmax, const py::object& progress) {
            auto cb = wrap_progress(progress);
            py::gil_scoped_release release;
            return compare_frequencies(f.solid(), f, held, fmax, cb);
        },
        py::arg("flexible"), py::arg("held"), py::arg("max_frequency_hz"), py::arg("progress") = py::none());
    py::class_<StaticComparison>(m, "StaticComparison")
        .def_readonly("full_axial", &StaticComparison::full_axial)
        .def_readonly("reduced_axial", &StaticComparison::reduced_axial)
        .def_readonly("full_lateral", &StaticComparison::full_lateral)
        .def_readonly("reduced_lateral", &StaticComparison::reduced_lateral);
    m.def(
        "compare_static",
        [](const FlexibleSpring& f) {
            py::gil_scoped_release release;
            return compare_static(f.solid(), f);
        },
        py::arg("flexible"));
    py::class_<FullHarmonic>(m, "FullHarmonic")
        .def_readonly("response", &FullHarmonic::response)
        .def_readonly("stress", &FullHarmonic::stress);
    m.def(
        "full_order_harmonic",
        [](const FlexibleSpring& f, double eta, const Eigen::VectorXd& freqs, const std::vector<int>& nodes,
           const py::object& progress) {
            auto cb = wrap_progress(progress);
            py::gil_scoped_release release;
            return full_order_harmonic(f.solid(), eta, freqs, nodes, cb);
        },
        py::arg("flexible"), py::arg("loss_factor"), py::arg("frequencies"), py::arg("stress_nodes"),
        py::arg("progress") = py::none());
}
