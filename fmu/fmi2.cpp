// FMI 2.0 co-simulation entry points over fmu::Instance. Headers from fmpy's c-code (BSD-2),
// found at build time (fmu/CMakeLists.txt). Model exchange is not offered: those calls fail.
#include <cstdarg>
#include <cstring>
#include <new>

#include "fmi2Functions.h"
#include "fmu_instance.hpp"
#include "resource_path.hpp"

using coilspring::fmu::Instance;
using coilspring::fmu::Status;

namespace {

struct Component {
    Instance instance;
    fmi2CallbackFunctions callbacks;
    Component(const char* name, const fmi2CallbackFunctions* f)
        : instance(name ? name : "coilspring", [this](Status s, const char* category, const std::string& message) {
              if (!callbacks.logger) return;
              // The message is the format string (with '%' doubled), so that a logger that does
              // not format its arguments shows it as well as one that does.
              std::string format;
              for (char ch : message) format += ch == '%' ? std::string("%%") : std::string(1, ch);
              callbacks.logger(callbacks.componentEnvironment, instance.name().c_str(), static_cast<fmi2Status>(s),
                               category, format.c_str());
          }),
          callbacks(*f) {}
};

fmi2Status status(Status s) { return static_cast<fmi2Status>(s); }
Component* as(fmi2Component c) { return static_cast<Component*>(c); }
#define CHECK_COMPONENT(c) \
    if (!(c)) return fmi2Error

fmi2Status unsupported(fmi2Component c, const char* what) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.fail(Status::error, std::string(what) + ": not supported by this co-simulation FMU"));
}

}  // namespace

// Getter and setter of a type without variables: a call with none succeeds, others fail.
#define NO_VARIABLES(Name, Type)                                                                      \
    fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference[], size_t nvr, Type[]) {       \
        return nvr ? unsupported(c, "fmi2Get" #Name) : fmi2OK;                                        \
    }                                                                                                 \
    fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference[], size_t nvr, const Type[]) { \
        return nvr ? unsupported(c, "fmi2Set" #Name) : fmi2OK;                                        \
    }

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t, const fmi2String[]) {
    CHECK_COMPONENT(c);
    as(c)->instance.debug_logging = loggingOn != fmi2False;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String, fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions* functions, fmi2Boolean, fmi2Boolean loggingOn) {
    if (!functions) return nullptr;
    Component* c = new (std::nothrow) Component(instanceName, functions);
    if (!c) return nullptr;
    c->instance.debug_logging = loggingOn != fmi2False;
    if (fmuType != fmi2CoSimulation) {
        c->instance.fail(Status::error, "fmi2Instantiate: this FMU supports co-simulation only");
        delete c;
        return nullptr;
    }
    if (!fmuResourceLocation) {
        c->instance.fail(Status::error, "fmi2Instantiate: fmuResourceLocation is missing");
        delete c;
        return nullptr;
    }
    if (c->instance.load(coilspring::fmu::path_from_uri(fmuResourceLocation)) != Status::ok) {
        delete c;
        return nullptr;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component c) { delete as(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real startTime, fmi2Boolean, fmi2Real) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.enter_initialization(startTime));
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK_COMPONENT(c);
    return fmi2OK;
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.exit_initialization());
}
fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK_COMPONENT(c);
    return fmi2OK;
}
fmi2Status fmi2Reset(fmi2Component c) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.reset());
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.get_reals(vr, nvr, value));
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.set_reals(vr, nvr, value));
}
// The types this FMU has no variables of: empty calls succeed.
NO_VARIABLES(Integer, fmi2Integer)
NO_VARIABLES(Boolean, fmi2Boolean)
NO_VARIABLES(String, fmi2String)

// FMU state: one implementation for both FMI versions (Instance::get_fmu_state ...).
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.get_fmu_state(state, "fmi2GetFMUstate"));
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.set_fmu_state(state, "fmi2SetFMUstate"));
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
    CHECK_COMPONENT(c);
    Instance::free_fmu_state(state);
    return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.serialized_size(state, size, "fmi2SerializedFMUstateSize"));
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte data[], size_t size) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.serialize(state, reinterpret_cast<unsigned char*>(data), size, "fmi2SerializeFMUstate"));
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[], size_t size, fmi2FMUstate* state) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.deserialize(reinterpret_cast<const unsigned char*>(data), size, state,
                                              "fmi2DeSerializeFMUstate"));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.directional_derivative(vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown));
}

// Model exchange: not offered.
fmi2Status fmi2EnterEventMode(fmi2Component c) { return unsupported(c, "fmi2EnterEventMode"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo*) { return unsupported(c, "fmi2NewDiscreteStates"); }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return unsupported(c, "fmi2EnterContinuousTimeMode"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean*, fmi2Boolean*) {
    return unsupported(c, "fmi2CompletedIntegratorStep");
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real) { return unsupported(c, "fmi2SetTime"); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real[], size_t) { return unsupported(c, "fmi2SetContinuousStates"); }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real[], size_t) { return unsupported(c, "fmi2GetDerivatives"); }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real[], size_t) { return unsupported(c, "fmi2GetEventIndicators"); }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real[], size_t) { return unsupported(c, "fmi2GetContinuousStates"); }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real[], size_t) {
    return unsupported(c, "fmi2GetNominalsOfContinuousStates");
}

// Co-simulation.
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[], const fmi2Real[]) {
    return unsupported(c, "fmi2SetRealInputDerivatives (canInterpolateInputs is false)");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[], fmi2Real[]) {
    return unsupported(c, "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0)");
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize, fmi2Boolean) {
    CHECK_COMPONENT(c);
    return status(as(c)->instance.do_step(currentCommunicationPoint, communicationStepSize));
}
fmi2Status fmi2CancelStep(fmi2Component c) { return unsupported(c, "fmi2CancelStep (steps are synchronous)"); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) { return unsupported(c, "fmi2GetStatus"); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind, fmi2Real*) { return unsupported(c, "fmi2GetRealStatus"); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
    return unsupported(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind, fmi2Boolean*) {
    return unsupported(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
    return unsupported(c, "fmi2GetStringStatus");
}

}  // extern "C"
