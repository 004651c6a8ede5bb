// FMI 3.0 co-simulation entry points over fmu::Instance. Headers from fmpy's c-code (BSD-2),
// found at build time (fmu/CMakeLists.txt). Model exchange, scheduled execution, clocks and
// the non-Float64 types are not offered: those calls fail with a logged message.
#include <cstring>
#include <new>

#include "fmi3Functions.h"
#include "fmu_instance.hpp"

using coilspring::fmu::Instance;
using coilspring::fmu::Status;

namespace {

struct Component {
    Instance instance;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log;
    Component(const char* name, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger)
        : instance(name ? name : "coilspring", [this](Status s, const char* category, const std::string& message) {
              if (log) log(environment, static_cast<fmi3Status>(s), category, message.c_str());
          }),
          environment(env), log(logger) {}
};

fmi3Status status(Status s) { return static_cast<fmi3Status>(s); }
Component* as(fmi3Instance c) { return static_cast<Component*>(c); }
#define CHECK_INSTANCE(c) \
    if (!(c)) return fmi3Error

fmi3Status unsupported(fmi3Instance c, const char* what) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.fail(Status::error, std::string(what) + ": not supported by this co-simulation FMU"));
}

}  // namespace

// Getters and setters of the types this FMU has no variables of: empty calls succeed.
#define NO_VARIABLES(Name, Type, Const)                                                                              \
    fmi3Status fmi3Get##Name(fmi3Instance c, const fmi3ValueReference[], size_t n, Type[], size_t) {                 \
        return n ? unsupported(c, "fmi3Get" #Name) : fmi3OK;                                                         \
    }                                                                                                                \
    fmi3Status fmi3Set##Name(fmi3Instance c, const fmi3ValueReference[], size_t n, Const Type[], size_t) {           \
        return n ? unsupported(c, "fmi3Set" #Name) : fmi3OK;                                                         \
    }

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t, const fmi3String[]) {
    CHECK_INSTANCE(c);
    as(c)->instance.debug_logging = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                          fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: this FMU supports co-simulation only");
    return nullptr;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String, fmi3String resourcePath, fmi3Boolean,
                                         fmi3Boolean loggingOn, fmi3Boolean, fmi3Boolean, const fmi3ValueReference[],
                                         size_t, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback) {
    Component* c = new (std::nothrow) Component(instanceName, env, log);
    if (!c) return nullptr;
    c->instance.debug_logging = loggingOn;
    if (!resourcePath) {
        c->instance.fail(Status::error, "fmi3InstantiateCoSimulation: resourcePath is missing");
        delete c;
        return nullptr;
    }
    std::string dir = resourcePath;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    if (c->instance.load(dir) != Status::ok) {
        delete c;
        return nullptr;
    }
    return c;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
    if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
    return nullptr;
}

void fmi3FreeInstance(fmi3Instance c) { delete as(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 startTime, fmi3Boolean,
                                       fmi3Float64) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.enter_initialization(startTime));
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.exit_initialization());
}
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return unsupported(c, "fmi3EnterEventMode"); }
fmi3Status fmi3Terminate(fmi3Instance c) {
    CHECK_INSTANCE(c);
    return fmi3OK;
}
fmi3Status fmi3Reset(fmi3Instance c) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.reset());
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[], size_t nValues) {
    CHECK_INSTANCE(c);
    if (nValues < nvr) return status(as(c)->instance.fail(Status::error, "fmi3GetFloat64: nValues < nValueReferences"));
    return status(as(c)->instance.get_reals(vr, nvr, values));
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[],
                          size_t nValues) {
    CHECK_INSTANCE(c);
    if (nValues < nvr) return status(as(c)->instance.fail(Status::error, "fmi3SetFloat64: nValues < nValueReferences"));
    return status(as(c)->instance.set_reals(vr, nvr, values));
}

NO_VARIABLES(Float32, fmi3Float32, const)
NO_VARIABLES(Int8, fmi3Int8, const)
NO_VARIABLES(UInt8, fmi3UInt8, const)
NO_VARIABLES(Int16, fmi3Int16, const)
NO_VARIABLES(UInt16, fmi3UInt16, const)
NO_VARIABLES(Int32, fmi3Int32, const)
NO_VARIABLES(UInt32, fmi3UInt32, const)
NO_VARIABLES(Int64, fmi3Int64, const)
NO_VARIABLES(UInt64, fmi3UInt64, const)
NO_VARIABLES(Boolean, fmi3Boolean, const)
NO_VARIABLES(String, fmi3String, const)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, size_t[], fmi3Binary[], size_t) {
    return n ? unsupported(c, "fmi3GetBinary") : fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference[], size_t n, const size_t[], const fmi3Binary[], size_t) {
    return n ? unsupported(c, "fmi3SetBinary") : fmi3OK;
}
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference[], size_t n, fmi3Clock[]) {
    return n ? unsupported(c, "fmi3GetClock") : fmi3OK;
}
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference[], size_t n, const fmi3Clock[]) {
    return n ? unsupported(c, "fmi3SetClock") : fmi3OK;
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t*) {
    return unsupported(c, "fmi3GetNumberOfVariableDependencies (see modelDescription.xml)");
}
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[],
                                       fmi3DependencyKind[], size_t) {
    return unsupported(c, "fmi3GetVariableDependencies (see modelDescription.xml)");
}

// FMU state: one implementation for both FMI versions (Instance::get_fmu_state ...).
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState* state) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.get_fmu_state(state, "fmi3GetFMUState"));
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.set_fmu_state(state, "fmi3SetFMUState"));
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState* state) {
    CHECK_INSTANCE(c);
    Instance::free_fmu_state(state);
    return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t* size) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.serialized_size(state, size, "fmi3SerializedFMUStateSize"));
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte data[], size_t size) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.serialize(state, data, size, "fmi3SerializeFMUState"));
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte data[], size_t size, fmi3FMUState* state) {
    CHECK_INSTANCE(c);
    return status(as(c)->instance.deserialize(data, size, state, "fmi3DeserializeFMUState"));
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    CHECK_INSTANCE(c);
    if (nSeed < nKnowns || nSensitivity < nUnknowns)
        return status(as(c)->instance.fail(Status::error, "fmi3GetDirectionalDerivative: seed or sensitivity too short"));
    return status(as(c)->instance.directional_derivative(unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity));
}
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3ValueReference[],
                                    size_t, const fmi3Float64[], size_t, fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return unsupported(c, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[]) {
    return unsupported(c, "fmi3GetIntervalDecimal");
}
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[],
                                   fmi3IntervalQualifier[]) {
    return unsupported(c, "fmi3GetIntervalFraction");
}
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3Float64[]) {
    return unsupported(c, "fmi3GetShiftDecimal");
}
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[]) {
    return unsupported(c, "fmi3GetShiftFraction");
}
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
    return unsupported(c, "fmi3SetIntervalDecimal");
}
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) {
    return unsupported(c, "fmi3SetIntervalFraction");
}
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Float64[]) {
    return unsupported(c, "fmi3SetShiftDecimal");
}
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[]) {
    return unsupported(c, "fmi3SetShiftFraction");
}
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return unsupported(c, "fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                                    fmi3Float64*) {
    return unsupported(c, "fmi3UpdateDiscreteStates");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return unsupported(c, "fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean, fmi3Boolean*, fmi3Boolean*) {
    return unsupported(c, "fmi3CompletedIntegratorStep");
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64) { return unsupported(c, "fmi3SetTime"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64[], size_t) { return unsupported(c, "fmi3SetContinuousStates"); }
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetContinuousStateDerivatives");
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64[], size_t) { return unsupported(c, "fmi3GetEventIndicators"); }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64[], size_t) { return unsupported(c, "fmi3GetContinuousStates"); }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetNominalsOfContinuousStates");
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t*) { return unsupported(c, "fmi3GetNumberOfEventIndicators"); }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t*) { return unsupported(c, "fmi3GetNumberOfContinuousStates"); }

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    CHECK_INSTANCE(c);
    return fmi3OK;
}
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t) {
    return unsupported(c, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder is 0)");
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize, fmi3Boolean,
                      fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn,
                      fmi3Float64* lastSuccessfulTime) {
    CHECK_INSTANCE(c);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    const Status s = as(c)->instance.do_step(currentCommunicationPoint, communicationStepSize);
    if (lastSuccessfulTime)
        *lastSuccessfulTime = s == Status::ok ? currentCommunicationPoint + communicationStepSize : currentCommunicationPoint;
    return status(s);
}
fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference, fmi3Float64) {
    return unsupported(c, "fmi3ActivateModelPartition");
}

}  // extern "C"
