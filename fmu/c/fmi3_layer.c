/* FMI 3.0 co-simulation interface over the jaw model (jaw_model.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "fmi3Functions.h"
#include "jaw_variables.h"

typedef struct {
    jm_model model;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;
    int logging_on;
    jm_phase phase;
} fmu3_instance;

typedef struct {
    unsigned long long tag, size;
    jm_state state;
} fmu3_snapshot;

#define FMU3_STATE_TAG 0x4a41575354415445ULL

static void log_message(fmu3_instance *fmu, fmi3Status status, const char *category, const char *message)
{
    if (!fmu->logger) return;
    if (!fmu->logging_on && status < fmi3Warning) return;
    fmu->logger(fmu->environment, status, category, message);
}

static fmi3Status fail(fmu3_instance *fmu, fmi3Status status, const char *message)
{
    log_message(fmu, status, status == fmi3Discard ? "logStatusDiscard" : "logStatusError", message);
    return status;
}

static fmi3Status unsupported(fmu3_instance *fmu, const char *function)
{
    char message[128];
    snprintf(message, sizeof(message), "%s is not supported by this co-simulation FMU", function);
    return fail(fmu, fmi3Error, message);
}

static fmi3Status only_float64(fmu3_instance *fmu, size_t count)
{
    return count == 0 ? fmi3OK : fail(fmu, fmi3Error, "the jaw FMU has only Float64 variables");
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories, const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    ((fmu3_instance *)instance)->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                          fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "model exchange is not supported");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                               fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "scheduled execution is not supported");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
                                         fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    fmu3_instance *fmu;
    (void)instanceName; (void)resourcePath; (void)visible; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables; (void)intermediateUpdate;
    if (!instantiationToken || strcmp(instantiationToken, JM_GUID) != 0 || eventModeUsed) {
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "wrong instantiation token or event mode requested");
        return NULL;
    }
    fmu = (fmu3_instance *)calloc(1, sizeof(fmu3_instance));
    if (!fmu) return NULL;
    fmu->environment = instanceEnvironment;
    fmu->logger = logMessage;
    fmu->logging_on = loggingOn;
    fmu->phase = JM_PHASE_INSTANTIATED;
    jm_model_reset(&fmu->model);
    jm_model_start(&fmu->model);
    return fmu;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    free(instance);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!isfinite(startTime)) return fail(fmu, fmi3Error, "start time is not finite");
    fmu->model.state.time = startTime;
    fmu->phase = JM_PHASE_INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    double start = fmu->model.state.time;
    jm_model_start(&fmu->model);
    fmu->model.state.time = start;
    fmu->phase = JM_PHASE_STEPPING;
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    (void)instance;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    jm_model_reset(&fmu->model);
    jm_model_start(&fmu->model);
    fmu->phase = JM_PHASE_INSTANTIATED;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    size_t i;
    if (nValues != nValueReferences) return fail(fmu, fmi3Error, "all jaw FMU variables are scalars");
    for (i = 0; i < nValueReferences; i++) {
        if (jm_get_real(&fmu->model, valueReferences[i], &values[i]) != 0) return fail(fmu, fmi3Error, "unknown value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    fmi3Status status = fmi3OK;
    char message[256];
    size_t i;
    if (nValues != nValueReferences) return fail(fmu, fmi3Error, "all jaw FMU variables are scalars");
    for (i = 0; i < nValueReferences; i++) {
        jm_set_result result = jm_set_real(&fmu->model, valueReferences[i], values[i], fmu->phase, message, sizeof(message));
        if (result == JM_SET_REJECTED) return fail(fmu, fmi3Error, message);
        if (result == JM_SET_CLAMPED) {
            log_message(fmu, fmi3Warning, "logStatusWarning", message);
            status = fmi3Warning;
        }
    }
    return status;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    fmu3_snapshot *snapshot = (fmu3_snapshot *)*FMUState;
    if (!snapshot) snapshot = (fmu3_snapshot *)calloc(1, sizeof(fmu3_snapshot));
    if (!snapshot) return fail(fmu, fmi3Error, "out of memory for the FMU state");
    snapshot->tag = FMU3_STATE_TAG;
    snapshot->size = sizeof(jm_state);
    snapshot->state = fmu->model.state;
    *FMUState = snapshot;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    const fmu3_snapshot *snapshot = (const fmu3_snapshot *)FMUState;
    if (!snapshot || snapshot->tag != FMU3_STATE_TAG) return fail(fmu, fmi3Error, "not an FMU state of this model");
    fmu->model.state = snapshot->state;
    fmu->model.outputs_valid = 0;
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)instance;
    if (FMUState && *FMUState) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    (void)instance;
    (void)FMUState;
    *size = sizeof(fmu3_snapshot);
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    if (!FMUState || size < sizeof(fmu3_snapshot)) return fail(fmu, fmi3Error, "buffer too small for the FMU state");
    memcpy(serializedState, FMUState, sizeof(fmu3_snapshot));
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size, fmi3FMUState *FMUState)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    fmu3_snapshot snapshot;
    if (size != sizeof(fmu3_snapshot)) return fail(fmu, fmi3Error, "serialized FMU state has the wrong size");
    memcpy(&snapshot, serializedState, sizeof(snapshot));
    if (snapshot.tag != FMU3_STATE_TAG || snapshot.size != sizeof(jm_state)) {
        return fail(fmu, fmi3Error, "serialized FMU state is not of this model");
    }
    if (!*FMUState) *FMUState = calloc(1, sizeof(fmu3_snapshot));
    if (!*FMUState) return fail(fmu, fmi3Error, "out of memory for the FMU state");
    memcpy(*FMUState, &snapshot, sizeof(snapshot));
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    fmu3_instance *fmu = (fmu3_instance *)instance;
    char message[160];
    (void)noSetFMUStatePriorToCurrentPoint;
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = fmu->model.state.time;
    if (fmu->phase != JM_PHASE_STEPPING) return fail(fmu, fmi3Error, "fmi3DoStep called before initialization ended");
    if (!isfinite(currentCommunicationPoint) || !isfinite(communicationStepSize) || communicationStepSize <= 0.0) {
        snprintf(message, sizeof(message), "invalid communication step %g at %g", communicationStepSize, currentCommunicationPoint);
        return fail(fmu, fmi3Error, message);
    }
    fmu->model.state.time = currentCommunicationPoint;
    if (jm_model_advance(&fmu->model, communicationStepSize) != 0) {
        snprintf(message, sizeof(message), "the state would not be finite after t = %g; step discarded", currentCommunicationPoint);
        return fail(fmu, fmi3Discard, message);
    }
    *lastSuccessfulTime = fmu->model.state.time;
    return fmi3OK;
}

/* Entry points of the FMI 3 header that a co-simulation FMU without clocks, events or
 * model exchange does not provide. */
fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{  return unsupported((fmu3_instance *)instance, "fmi3EnterEventMode"); }
fmi3Status fmi3GetFloat32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float32 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int8 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt8 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int16 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetUInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt16 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt32 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int64 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3String values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)valueSizes; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Clock values[])
{ (void)valueReferences; (void)nValueReferences; (void)values; return unsupported((fmu3_instance *)instance, "fmi3GetClock"); }
fmi3Status fmi3SetFloat32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float32 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int8 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetUInt8(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt8 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int16 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetUInt16(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt16 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetUInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt32 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int64 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetUInt64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3String values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)valueSizes; (void)values; (void)nValues; return only_float64((fmu3_instance *)instance, nValueReferences); }
fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Clock values[])
{ (void)valueReferences; (void)nValueReferences; (void)values; return unsupported((fmu3_instance *)instance, "fmi3SetClock"); }
fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference, size_t* nDependencies)
{ (void)valueReference; (void)nDependencies; return unsupported((fmu3_instance *)instance, "fmi3GetNumberOfVariableDependencies"); }
fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[], fmi3ValueReference independents[], size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{ (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies; return unsupported((fmu3_instance *)instance, "fmi3GetVariableDependencies"); }
fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{ (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity; (void)nSensitivity; return unsupported((fmu3_instance *)instance, "fmi3GetDirectionalDerivative"); }
fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{ (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity; (void)nSensitivity; return unsupported((fmu3_instance *)instance, "fmi3GetAdjointDerivative"); }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{  return unsupported((fmu3_instance *)instance, "fmi3EnterConfigurationMode"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{  return unsupported((fmu3_instance *)instance, "fmi3ExitConfigurationMode"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{ (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers; return unsupported((fmu3_instance *)instance, "fmi3GetIntervalDecimal"); }
fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{ (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; (void)qualifiers; return unsupported((fmu3_instance *)instance, "fmi3GetIntervalFraction"); }
fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 shifts[])
{ (void)valueReferences; (void)nValueReferences; (void)shifts; return unsupported((fmu3_instance *)instance, "fmi3GetShiftDecimal"); }
fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{ (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; return unsupported((fmu3_instance *)instance, "fmi3GetShiftFraction"); }
fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 intervals[])
{ (void)valueReferences; (void)nValueReferences; (void)intervals; return unsupported((fmu3_instance *)instance, "fmi3SetIntervalDecimal"); }
fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{ (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; return unsupported((fmu3_instance *)instance, "fmi3SetIntervalFraction"); }
fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 shifts[])
{ (void)valueReferences; (void)nValueReferences; (void)shifts; return unsupported((fmu3_instance *)instance, "fmi3SetShiftDecimal"); }
fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{ (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; return unsupported((fmu3_instance *)instance, "fmi3SetShiftFraction"); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{  return unsupported((fmu3_instance *)instance, "fmi3EvaluateDiscreteStates"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate, fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged, fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime)
{ (void)discreteStatesNeedUpdate; (void)terminateSimulation; (void)nominalsOfContinuousStatesChanged; (void)valuesOfContinuousStatesChanged; (void)nextEventTimeDefined; (void)nextEventTime; return unsupported((fmu3_instance *)instance, "fmi3UpdateDiscreteStates"); }
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{  return unsupported((fmu3_instance *)instance, "fmi3EnterContinuousTimeMode"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation)
{ (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation; return unsupported((fmu3_instance *)instance, "fmi3CompletedIntegratorStep"); }
fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{ (void)time; return unsupported((fmu3_instance *)instance, "fmi3SetTime"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates)
{ (void)continuousStates; (void)nContinuousStates; return unsupported((fmu3_instance *)instance, "fmi3SetContinuousStates"); }
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates)
{ (void)derivatives; (void)nContinuousStates; return unsupported((fmu3_instance *)instance, "fmi3GetContinuousStateDerivatives"); }
fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{ (void)eventIndicators; (void)nEventIndicators; return unsupported((fmu3_instance *)instance, "fmi3GetEventIndicators"); }
fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{ (void)continuousStates; (void)nContinuousStates; return unsupported((fmu3_instance *)instance, "fmi3GetContinuousStates"); }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates)
{ (void)nominals; (void)nContinuousStates; return unsupported((fmu3_instance *)instance, "fmi3GetNominalsOfContinuousStates"); }
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t* nEventIndicators)
{ (void)nEventIndicators; return unsupported((fmu3_instance *)instance, "fmi3GetNumberOfEventIndicators"); }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t* nContinuousStates)
{ (void)nContinuousStates; return unsupported((fmu3_instance *)instance, "fmi3GetNumberOfContinuousStates"); }
fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
{ (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues; return unsupported((fmu3_instance *)instance, "fmi3GetOutputDerivatives"); }
fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime)
{ (void)clockReference; (void)activationTime; return unsupported((fmu3_instance *)instance, "fmi3ActivateModelPartition"); }
