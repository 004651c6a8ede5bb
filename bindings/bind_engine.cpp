#include "bindings.hpp"

#include "coilspring/dynamics/dynamics.hpp"

using namespace coilspring;

namespace {

// Evaluates s, s', s'' of an excitation at many times (for plots, linear springs, checks).
py::tuple evaluate(const Excitation& e, const Eigen::Ref<const Eigen::VectorXd>& t) {
    Eigen::VectorXd s(t.size()), ds(t.size()), dds(t.size());
    for (Eigen::Index i = 0; i < t.size(); ++i) {
        const MotionSample m = e.at(t(i));
        s(i) = m.value, ds(i) = m.velocity, dds(i) = m.acceleration;
    }
    return py::make_tuple(s, ds, dds);
}

// A writeable numpy view of an output series (column-major, as Eigen keeps it), kept alive by
// the output object: a ride reads its columns without copying tens of MB.
py::array series_view(const Eigen::MatrixXd& series, const py::object& owner) {
    const auto rows = static_cast<py::ssize_t>(series.rows()), cols = static_cast<py::ssize_t>(series.cols());
    const auto item = static_cast<py::ssize_t>(sizeof(double));
    return py::array_t<double>({rows, cols}, {item, item * rows}, series.data(), owner);
}

Eigen::VectorXd frequencies_at(const Excitation& e, const Eigen::Ref<const Eigen::VectorXd>& t) {
    Eigen::VectorXd f(t.size());
    for (Eigen::Index i = 0; i < t.size(); ++i) f(i) = e.frequency(t(i));
    return f;
}

}  // namespace

void bind_engine(py::module_& m) {
    py::class_<PartitionedSystem>(m, "PartitionedSystem")
        .def(py::init<>())
        .def_readwrite("M_ff", &PartitionedSystem::M_ff)
        .def_readwrite("C_ff", &PartitionedSystem::C_ff)
        .def_readwrite("K_ff", &PartitionedSystem::K_ff)
        .def_readwrite("M_fp", &PartitionedSystem::M_fp)
        .def_readwrite("C_fp", &PartitionedSystem::C_fp)
        .def_readwrite("K_fp", &PartitionedSystem::K_fp)
        .def_readwrite("M_pp", &PartitionedSystem::M_pp)
        .def_readwrite("C_pp", &PartitionedSystem::C_pp)
        .def_readwrite("K_pp", &PartitionedSystem::K_pp)
        .def_property_readonly("free_count", &PartitionedSystem::free_count)
        .def_property_readonly("prescribed_count", &PartitionedSystem::prescribed_count)
        .def("validate", &PartitionedSystem::validate);

    py::class_<GapContact>(m, "GapContact")
        .def(py::init<>())
        .def(py::init([](double gap0, Eigen::VectorXd a_free, Eigen::VectorXd a_prescribed, double stiffness) {
                 return GapContact{gap0, std::move(a_free), std::move(a_prescribed), stiffness};
             }),
             py::arg("gap0"), py::arg("a_free"), py::arg("a_prescribed"), py::arg("stiffness"))
        .def_readwrite("gap0", &GapContact::gap0)
        .def_readwrite("a_free", &GapContact::a_free)
        .def_readwrite("a_prescribed", &GapContact::a_prescribed)
        .def_readwrite("stiffness", &GapContact::stiffness);

    py::class_<Excitation, std::shared_ptr<Excitation>>(m, "Excitation")
        .def_property_readonly("duration", &Excitation::duration)
        .def_property_readonly("max_frequency", &Excitation::max_frequency)
        .def("evaluate", &evaluate, py::arg("t"), "(s, s', s'') at the times t")
        .def("frequency", &frequencies_at, py::arg("t"))
        .def("breakpoints", &Excitation::breakpoints);

    py::class_<SineExcitation, Excitation, std::shared_ptr<SineExcitation>> sine(m, "SineExcitation");
    py::enum_<SineExcitation::Law>(sine, "Law")
        .value("fixed", SineExcitation::Law::fixed)
        .value("linear", SineExcitation::Law::linear)
        .value("log", SineExcitation::Law::log);
    sine.def(py::init<SineExcitation::Law, double, double, double, double, double, double>(), py::arg("law"),
             py::arg("amplitude"), py::arg("f_start"), py::arg("f_end"), py::arg("duration"), py::arg("preload") = 0.0,
             py::arg("fade_in") = 0.0)
        .def("phase", &SineExcitation::phase);

    py::class_<SteppedSineExcitation, Excitation, std::shared_ptr<SteppedSineExcitation>>(m, "SteppedSineExcitation")
        .def(py::init<double, std::vector<double>, double, double>(), py::arg("amplitude"), py::arg("frequencies"),
             py::arg("dwell"), py::arg("preload") = 0.0);

    py::class_<SampledExcitation, Excitation, std::shared_ptr<SampledExcitation>>(m, "SampledExcitation")
        .def(py::init<Eigen::VectorXd, Eigen::VectorXd>(), py::arg("t"), py::arg("s"));

    py::class_<Drive>(m, "Drive")
        .def(py::init([](Eigen::VectorXd shape, std::shared_ptr<Excitation> motion) {
                 return Drive{std::move(shape), std::move(motion)};
             }),
             py::arg("shape"), py::arg("motion"))
        .def_readwrite("shape", &Drive::shape);

    py::enum_<JacobianKind>(m, "JacobianKind")
        .value("automatic", JacobianKind::automatic)
        .value("dense", JacobianKind::dense)
        .value("band", JacobianKind::band)
        .value("reduced", JacobianKind::reduced);
    py::enum_<Method>(m, "IntegrationMethod")
        .value("bdf", Method::bdf)
        .value("adams", Method::adams)
        .value("exact", Method::exact)
        .value("automatic", Method::automatic);

    py::class_<SimulationOptions>(m, "SimulationOptions")
        .def(py::init<>())
        .def_readwrite("rtol", &SimulationOptions::rtol)
        .def_readwrite("atol_displacement", &SimulationOptions::atol_displacement)
        .def_readwrite("atol_velocity", &SimulationOptions::atol_velocity)
        .def_readwrite("sample_rate", &SimulationOptions::sample_rate)
        .def_readwrite("duration", &SimulationOptions::duration)
        .def_readwrite("jacobian", &SimulationOptions::jacobian)
        .def_readwrite("method", &SimulationOptions::method)
        .def_readwrite("max_order", &SimulationOptions::max_order)
        .def_readwrite("max_step", &SimulationOptions::max_step)
        .def_readwrite("max_steps", &SimulationOptions::max_steps)
        .def_readwrite("initial_displacement", &SimulationOptions::initial_displacement)
        .def_readwrite("initial_velocity", &SimulationOptions::initial_velocity)
        .def_readwrite("store_states", &SimulationOptions::store_states)
        .def_readwrite("store_prescribed", &SimulationOptions::store_prescribed)
        .def_readwrite("block_steps", &SimulationOptions::block_steps)
        .def_readwrite("free_intervals", &SimulationOptions::free_intervals)
        .def_readwrite("skip_unexcited_modes", &SimulationOptions::skip_unexcited_modes);

    py::class_<ContactEvent>(m, "ContactEvent")
        .def_readonly("time", &ContactEvent::time)
        .def_readonly("element", &ContactEvent::element)
        .def_readonly("closing", &ContactEvent::closing);

    py::class_<IntegratorStats>(m, "IntegratorStats")
        .def_readonly("steps", &IntegratorStats::steps)
        .def_readonly("rhs_evaluations", &IntegratorStats::rhs_evaluations)
        .def_readonly("jacobian_evaluations", &IntegratorStats::jacobian_evaluations)
        .def_readonly("linear_setups", &IntegratorStats::linear_setups)
        .def_readonly("error_test_failures", &IntegratorStats::error_test_failures)
        .def_readonly("nonlinear_iterations", &IntegratorStats::nonlinear_iterations)
        .def_readonly("nonlinear_failures", &IntegratorStats::nonlinear_failures)
        .def_readonly("root_evaluations", &IntegratorStats::root_evaluations)
        .def_readonly("restarts", &IntegratorStats::restarts)
        .def_readonly("last_order", &IntegratorStats::last_order)
        .def_readonly("last_step", &IntegratorStats::last_step)
        .def_readonly("wall_seconds", &IntegratorStats::wall_seconds)
        .def_readonly("jacobian", &IntegratorStats::jacobian);

    py::class_<SimulationOutput>(m, "SimulationOutput")
        .def_readonly("t", &SimulationOutput::t)
        .def_property_readonly("prescribed", [](py::object self) { return series_view(self.cast<SimulationOutput&>().prescribed, self); })
        .def_property_readonly("reactions", [](py::object self) { return series_view(self.cast<SimulationOutput&>().reactions, self); })
        .def_readonly("states", &SimulationOutput::states)
        .def_readonly("velocities", &SimulationOutput::velocities)
        .def_readonly("frequency", &SimulationOutput::frequency)
        .def_readonly("events", &SimulationOutput::events)
        .def_readonly("stats", &SimulationOutput::stats);

    m.def(
        "simulate",
        [](const PartitionedSystem& system, const std::vector<Drive>& drives, const std::vector<GapContact>& contacts,
           SimulationOptions options, const py::object& progress) {
            options.progress = wrap_progress(progress);  // copied and dropped with the GIL held
            SimulationOutput out;
            {
                py::gil_scoped_release release;
                out = simulate(system, drives, contacts, options);
            }
            options.progress = nullptr;
            return out;
        },
        py::arg("system"), py::arg("drives"), py::arg("contacts"), py::arg("options"), py::arg("progress") = py::none());

    m.def("static_equilibrium", &static_equilibrium, py::arg("system"), py::arg("x_p"), py::arg("contacts"));
    m.def("condensed_dynamic_stiffness", &condensed_dynamic_stiffness, py::arg("system"), py::arg("omega"),
          py::arg("loss_factor"));

    py::class_<HarmonicStiffness>(m, "HarmonicStiffness")
        .def_readonly("frequencies", &HarmonicStiffness::frequencies)
        .def_readonly("point", &HarmonicStiffness::point)
        .def_readonly("transfer", &HarmonicStiffness::transfer);
    m.def(
        "harmonic_stiffness",
        [](const PartitionedSystem& system, const Eigen::VectorXd& frequencies, double loss_factor, Eigen::Index top,
           Eigen::Index bottom, bool use_viscous, const py::object& progress) {
            auto callback = wrap_progress(progress);
            py::gil_scoped_release release;
            return harmonic_stiffness(system, frequencies, loss_factor, top, bottom, use_viscous, callback);
        },
        py::arg("system"), py::arg("frequencies"), py::arg("loss_factor"), py::arg("top"), py::arg("bottom"),
        py::arg("use_viscous") = true, py::arg("progress") = py::none());
}
