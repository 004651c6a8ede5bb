// Bindings of the sparse solvers and the full-order solid model (issue 4). Thin: conversions,
// GIL release around the long calls, progress forwarding.
#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "coilspring/linalg/cholmod_solver.hpp"
#include "coilspring/models/solid/solid_model.hpp"
#include "coilspring/linalg/sparse_eigen.hpp"
#include "coilspring/io/vtu_export.hpp"

using namespace coilspring;

namespace {
// Takes the solution: its vectors become the numpy array's buffer, not a copy of it.
py::dict eigen_to_dict(EigenSolution&& s) {
    py::dict d;
    d["frequencies"] = s.frequencies_hz;
    d["eigenvalues"] = s.eigenvalues;
    d["vectors"] = py::cast(std::move(s.vectors));
    d["residuals"] = s.residuals;
    d["shift"] = s.shift;
    d["operator_applications"] = s.operator_applications;
    d["block_solves"] = s.block_solves;
    d["method"] = s.method;
    return d;
}

EigenRequest make_request(int count, double fmax, double shift) {
    EigenRequest r;
    r.count = count;
    r.max_frequency_hz = fmax;
    r.shift_hz = shift;
    return r;
}

py::dict static_to_dict(const StaticSolution& s) {
    py::dict d;
    d["displacement"] = s.displacement;
    d["reactions"] = Eigen::VectorXd(s.reactions);
    return d;
}
}  // namespace

void bind_solid(py::module_& m) {
    m.def(
        "solve_eigen",
        [](const SparseMatrix& K, const SparseMatrix& M, int count, double fmax, double shift, py::object progress) {
            auto cb = wrap_progress(progress);
            EigenSolution s;
            {
                py::gil_scoped_release release;
                s = solve_eigen(K, M, make_request(count, fmax, shift), cb);
            }
            return eigen_to_dict(std::move(s));
        },
        py::arg("K"), py::arg("M"), py::arg("count") = 0, py::arg("max_frequency") = 0.0, py::arg("shift") = -1.0,
        py::arg("progress") = py::none(),
        "Shift-invert (block) Lanczos on CHOLMOD for K x = w^2 M x (scipy.sparse K, M).");

    py::class_<SolidMeshOptions>(m, "SolidMeshOptions")
        .def(py::init<>())
        .def_readwrite("section_divisions", &SolidMeshOptions::section_divisions)
        .def_readwrite("segments_per_coil", &SolidMeshOptions::segments_per_coil)
        .def_readwrite("outer_ring_fraction", &SolidMeshOptions::outer_ring_fraction)
        .def_readwrite("outer_ring_layers", &SolidMeshOptions::outer_ring_layers)
        .def_readwrite("element_size", &SolidMeshOptions::element_size)
        .def_readwrite("grind_flats", &SolidMeshOptions::grind_flats)
        .def("validate", &SolidMeshOptions::validate);

    py::class_<MeshStatistics>(m, "MeshStatistics")
        .def_readonly("nodes", &MeshStatistics::nodes)
        .def_readonly("elements", &MeshStatistics::elements)
        .def_readonly("dofs", &MeshStatistics::dofs)
        .def_readonly("min_quality", &MeshStatistics::min_quality)
        .def_readonly("max_quality", &MeshStatistics::max_quality)
        .def_readonly("min_jacobian_ratio", &MeshStatistics::min_jacobian_ratio)
        .def("summary", &MeshStatistics::summary);

    py::class_<SolidModel>(m, "SolidModel")
        .def(py::init([](const SpringSpec& spec, const SolidMeshOptions& options, py::object progress) {
                 auto cb = wrap_progress(progress);
                 py::gil_scoped_release release;
                 return std::make_unique<SolidModel>(spec, options, cb);
             }),
             py::arg("spec"), py::arg("options"), py::arg("progress") = py::none())
        .def_property_readonly("nodes", [](const SolidModel& s) { return s.mesh().nodes; })
        .def_property_readonly("elements", [](const SolidModel& s) { return s.mesh().elements; })
        .def_property_readonly("theta", [](const SolidModel& s) { return s.mesh().theta; })
        .def_property_readonly("rho", [](const SolidModel& s) { return s.mesh().rho; })
        .def_property_readonly("psi", [](const SolidModel& s) { return s.mesh().psi; })
        .def_property_readonly("bottom_seat", [](const SolidModel& s) { return s.mesh().bottom_seat; })
        .def_property_readonly("top_seat", [](const SolidModel& s) { return s.mesh().top_seat; })
        .def_property_readonly("bottom_flat", [](const SolidModel& s) { return s.mesh().bottom_flat; })
        .def_property_readonly("top_flat", [](const SolidModel& s) { return s.mesh().top_flat; })
        .def_property_readonly("surface", [](const SolidModel& s) { return s.mesh().surface; })
        .def_property_readonly("stations", [](const SolidModel& s) { return s.mesh().stations; })
        .def_property_readonly("statistics", [](const SolidModel& s) { return s.mesh().statistics; })
        .def_property_readonly("nodal_masses", &SolidModel::nodal_masses)
        .def_property_readonly("free_dof_count", &SolidModel::free_dof_count)
        .def_property_readonly("master_dofs", &SolidModel::master_dofs)
        .def_property_readonly("timings", [](const SolidModel& s) {
            py::dict d;
            d["mesh"] = s.timings().mesh_seconds;
            d["assembly"] = s.timings().assembly_seconds;
            d["reduction"] = s.timings().reduction_seconds;
            return d;
        })
        .def("nearest_surface_node", [](const SolidModel& s, double theta, double psi) {
            return s.mesh().nearest_surface_node(theta, psi);
        })
        .def("stiffness", &SolidModel::stiffness)
        .def("mass", &SolidModel::mass)
        .def("tie_transformation", &SolidModel::tie_transformation)
        .def("reduced_stiffness", &SolidModel::reduced_stiffness)
        .def("reduced_mass", &SolidModel::reduced_mass)
        .def("static_response", [](const SolidModel& s, const MasterVector& x) {
            StaticSolution r;
            {
                py::gil_scoped_release release;
                r = s.static_response(x);
            }
            return static_to_dict(r);
        })
        .def("static_stiffness", [](const SolidModel& s) {
            StaticStiffness k;
            {
                py::gil_scoped_release release;
                k = s.static_stiffness();
            }
            py::dict d;
            d["axial"] = k.axial;
            d["lateral"] = k.lateral;
            d["axial_case"] = static_to_dict(k.axial_case);
            d["lateral_case"] = static_to_dict(k.lateral_case);
            return d;
        })
        .def(
            "modes",
            [](const SolidModel& s, int count, double fmax, double shift, py::object progress) {
                auto cb = wrap_progress(progress);
                SolidModes md;
                {
                    py::gil_scoped_release release;
                    md = s.modes(make_request(count, fmax, shift), cb);
                }
                py::dict d = eigen_to_dict(std::move(md.eigen));
                d["shapes"] = py::cast(std::move(md.shapes));  // 3 N x modes: moved, not copied
                d["labels"] = md.labels;
                d["energy_fractions"] = md.energy_fractions;
                return d;
            },
            py::arg("count") = 0, py::arg("max_frequency") = 0.0, py::arg("shift") = -1.0,
            py::arg("progress") = py::none())
        .def("nodal_stress", [](const SolidModel& s, const Eigen::VectorXd& u) {
            py::gil_scoped_release release;
            return Eigen::MatrixXd(s.nodal_stress(u));
        })
        .def("stress_operator", &SolidModel::stress_operator)
        .def("surface_stress", [](const SolidModel& s, double theta, double psi, const Eigen::VectorXd& u) {
            return Eigen::VectorXd(s.surface_stress(theta, psi, u));
        })
        .def("surface_stress_in_element", [](const SolidModel& s, double theta, double psi, const Eigen::VectorXd& u) {
            return Eigen::VectorXd(s.surface_stress_in_element(theta, psi, u));
        })
        .def("surface_point", [](const SolidModel& s, double theta, double psi) {
            const SurfacePoint sp = s.surface_point(theta, psi);
            py::dict d;
            d["theta"] = sp.theta;
            d["psi"] = sp.psi;
            d["position"] = Eigen::VectorXd(sp.position);
            d["element"] = sp.element;
            d["xi"] = Eigen::VectorXd(sp.xi);
            d["nodes"] = Eigen::VectorXi(sp.nodes);
            d["weights"] = Eigen::VectorXd(sp.weights);
            d["axis"] = Eigen::VectorXd(sp.axis);
            d["normal"] = Eigen::VectorXd(sp.normal);
            d["hoop"] = Eigen::VectorXd(sp.hoop);
            return d;
        }, py::arg("theta"), py::arg("psi"))
        .def(
            "apply_preload",
            [](SolidModel& s, const std::string& target, double value, int steps, double tolerance,
               int max_iterations, const std::string& seats, const std::string& friction, double gap_tolerance,
               py::object progress) {
                PreloadRequest r;
                if (target == "force") r.target = PreloadRequest::Target::force;
                else if (target != "displacement")
                    throw InvalidParameter("preload", "the target must be 'displacement' or 'force'");
                if (seats == "contact") r.seats = PreloadRequest::Seats::contact;
                else if (seats != "tied") throw InvalidParameter("seats", "must be 'tied' or 'contact'");
                if (friction == "frictionless") r.friction = PreloadRequest::Friction::frictionless;
                else if (friction != "sticking") throw InvalidParameter("friction", "must be 'sticking' or 'frictionless'");
                r.gap_tolerance = gap_tolerance;
                r.value = value;
                r.steps = steps;
                r.tolerance = tolerance;
                r.max_iterations = max_iterations;
                auto cb = wrap_progress(progress);
                PreloadResult res;
                {
                    py::gil_scoped_release release;
                    res = s.apply_preload(r, cb);
                }
                py::dict d;
                d["displacement"] = res.displacement;
                d["force"] = res.force;
                d["steps"] = res.steps;
                d["iterations"] = res.iterations;
                d["cutbacks"] = res.cutbacks;
                d["path_displacement"] = res.path_displacement;
                d["path_force"] = res.path_force;
                d["displacement_field"] = py::cast(std::move(res.u_full));
                if (res.contact_seats) {
                    d["bottom_contact"] = res.bottom_contact;
                    d["top_contact"] = res.top_contact;
                    d["bottom_contact_force"] = res.bottom_contact_force;
                    d["top_contact_force"] = res.top_contact_force;
                    d["path_bottom_contacts"] = res.path_bottom_contacts;
                    d["path_top_contacts"] = res.path_top_contacts;
                    d["path_seated"] = res.path_seated;
                    d["max_penetration"] = res.max_penetration;
                    d["active_set_iterations"] = res.active_set_iterations;
                }
                return d;
            },
            py::arg("target"), py::arg("value"), py::arg("steps") = 4, py::arg("tolerance") = 1e-9,
            py::arg("max_iterations") = 25, py::arg("seats") = "tied", py::arg("friction") = "sticking",
            py::arg("gap_tolerance") = 1e-6, py::arg("progress") = py::none())
        .def("export_vtu", [](const SolidModel& s, const std::string& path,
                              const std::map<std::string, Eigen::MatrixXd>& fields) {
            write_vtu(path, s.mesh(), fields);
        });

    m.def("von_mises", [](const Eigen::MatrixXd& stress) {
        if (stress.cols() != 6) throw InvalidParameter("stress", "must have 6 columns (xx, yy, zz, xy, yz, zx)");
        return von_mises(StressRows(stress));
    });
}
