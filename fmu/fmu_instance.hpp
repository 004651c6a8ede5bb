#pragma once
// The FMU's model instance, shared by the FMI 2.0 and 3.0 entry points (fmi2.cpp, fmi3.cpp):
// a SpringElement on resources/model.csrm and the value-reference scheme of docs/fmu.md.
// Every call returns a Status (the numbers of fmi2Status and fmi3Status agree) and logs why.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "coilspring/force_element/spring_element.hpp"

namespace coilspring::fmu {

enum class Status { ok = 0, warning = 1, discard = 2, error = 3, fatal = 4 };

// Value references (docs/fmu.md): seat DOF i of the model (0-based, model order).
constexpr unsigned kDisplacement = 1, kVelocity = 101, kForce = 201, kStress = 1001;
constexpr unsigned kClosedContacts = 4001, kPreloadDeflection = 3001, kPreloadForce = 3002;

class Instance {
public:
    using Logger = std::function<void(Status, const char* category, const std::string& message)>;
    Instance(std::string name, Logger logger) : name_(std::move(name)), log_(std::move(logger)) {}

    // Reads resources/model.csrm and resources/start_values.txt from the resource folder.
    Status load(const std::string& resource_dir);
    Status enter_initialization(double start_time);
    Status exit_initialization();
    Status do_step(double t, double h);
    Status reset();

    Status get_real(unsigned vr, double& value);
    Status set_real(unsigned vr, double value);
    // The same over arrays (fmi2GetReal / fmi3GetFloat64 ...): stops at the first failure.
    Status get_reals(const unsigned* vr, std::size_t n, double* values);
    Status set_reals(const unsigned* vr, std::size_t n, const double* values);
    // d(forces)/d(displacements) along dv_known: the model's static stiffness.
    Status directional_derivative(const unsigned* unknowns, std::size_t n_unknown, const unsigned* knowns,
                                  std::size_t n_known, const double* dv_known, double* dv_unknown);

    struct Snapshot {
        std::vector<double> element;
        Eigen::VectorXd x, v;
        double preload_deflection, preload_force, start_time;
        bool initialized;
    };
    Status get_state(Snapshot& s);
    Status set_state(const Snapshot& s);
    static std::vector<double> flatten(const Snapshot& s);
    Status unflatten(const double* data, std::size_t n, Snapshot& s);

    // The FMU-state calls of both FMI versions on an opaque handle (a Snapshot*); `call` names
    // the FMI function in the logged message.
    Status get_fmu_state(void** state, const char* call);
    Status set_fmu_state(const void* state, const char* call);
    static void free_fmu_state(void** state);
    Status serialized_size(const void* state, std::size_t* size, const char* call);
    Status serialize(const void* state, unsigned char* data, std::size_t size, const char* call);
    Status deserialize(const unsigned char* data, std::size_t size, void** state, const char* call);

    Status fail(Status s, const std::string& message) {
        if (log_) log_(s, s == Status::error || s == Status::fatal ? "logStatusError" : "logStatusWarning", message);
        return s;
    }
    void info(const std::string& message) {
        if (log_ && debug_logging) log_(Status::ok, "logAll", message);
    }
    bool debug_logging = false;
    const std::string& name() const { return name_; }

private:
    template <class F> Status guarded(const char* what, F&& f);

    std::string name_;
    Logger log_;
    std::unique_ptr<SpringElement> element_;
    Eigen::VectorXd x_, v_;                  // inputs: seat motion (end of the next step)
    double preload_deflection_ = 0.0, preload_force_ = 0.0, start_time_ = 0.0;
    double default_deflection_ = 0.0, default_force_ = 0.0;
    bool initialized_ = false;
};

}  // namespace coilspring::fmu
