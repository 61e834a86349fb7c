/* FMI 2.0 co-simulation interface over the jaw model (jaw_model.h). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include "fmi2Functions.h"
#include "jaw_variables.h"

typedef struct {
    jm_model model;
    fmi2CallbackFunctions functions;
    char name[128];
    int logging_on;
    jm_phase phase;
    int failed;
} fmu2_instance;

typedef struct {
    unsigned long long tag, size;
    jm_state state;
} fmu2_snapshot;

#define FMU2_STATE_TAG 0x4a41575354415445ULL

static void log_message(fmu2_instance *fmu, fmi2Status status, const char *category, const char *message)
{
    if (!fmu->functions.logger) return;
    if (!fmu->logging_on && status < fmi2Warning) return;
    fmu->functions.logger(fmu->functions.componentEnvironment, fmu->name, status, category, "%s", message);
}

static fmi2Status fail(fmu2_instance *fmu, fmi2Status status, const char *message)
{
    log_message(fmu, status, status == fmi2Discard ? "logStatusDiscard" : "logStatusError", message);
    return status;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    ((fmu2_instance *)c)->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    fmu2_instance *fmu;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, JM_GUID) != 0) {
        if (functions->logger) {
            functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                              "logStatusError", "%s", "wrong FMU type or GUID");
        }
        return NULL;
    }
    fmu = (fmu2_instance *)functions->allocateMemory(1, sizeof(fmu2_instance));
    if (!fmu) return NULL;
    memset(fmu, 0, sizeof(*fmu));
    fmu->functions = *functions;
    snprintf(fmu->name, sizeof(fmu->name), "%s", instanceName ? instanceName : "");
    fmu->logging_on = loggingOn;
    fmu->phase = JM_PHASE_INSTANTIATED;
    jm_model_reset(&fmu->model);
    jm_model_start(&fmu->model);
    return fmu;
}

void fmi2FreeInstance(fmi2Component c)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    if (fmu) fmu->functions.freeMemory(fmu);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!isfinite(startTime)) return fail(fmu, fmi2Error, "start time is not finite");
    fmu->model.state.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    ((fmu2_instance *)c)->phase = JM_PHASE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    double start = fmu->model.state.time;
    jm_model_start(&fmu->model);
    fmu->model.state.time = start;
    fmu->phase = JM_PHASE_STEPPING;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    jm_model_reset(&fmu->model);
    jm_model_start(&fmu->model);
    fmu->phase = JM_PHASE_INSTANTIATED;
    fmu->failed = 0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (jm_get_real(&fmu->model, vr[i], &value[i]) != 0) return fail(fmu, fmi2Error, "unknown value reference");
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    fmi2Status status = fmi2OK;
    char message[256];
    size_t i;
    for (i = 0; i < nvr; i++) {
        jm_set_result result = jm_set_real(&fmu->model, vr[i], value[i], fmu->phase, message, sizeof(message));
        if (result == JM_SET_REJECTED) return fail(fmu, fmi2Error, message);
        if (result == JM_SET_CLAMPED) {
            log_message(fmu, fmi2Warning, "logStatusWarning", message);
            status = fmi2Warning;
        }
    }
    return status;
}

static fmi2Status no_variables(fmu2_instance *fmu, size_t nvr)
{
    return nvr == 0 ? fmi2OK : fail(fmu, fmi2Error, "the jaw FMU has only Real variables");
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{ (void)vr; (void)value; return no_variables((fmu2_instance *)c, nvr); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{ (void)vr; (void)value; return no_variables((fmu2_instance *)c, nvr); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{ (void)vr; (void)value; return no_variables((fmu2_instance *)c, nvr); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{ (void)vr; (void)value; return no_variables((fmu2_instance *)c, nvr); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{ (void)vr; (void)value; return no_variables((fmu2_instance *)c, nvr); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{ (void)vr; (void)value; return no_variables((fmu2_instance *)c, nvr); }

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    fmu2_snapshot *snapshot = (fmu2_snapshot *)*FMUstate;
    if (!snapshot) snapshot = (fmu2_snapshot *)fmu->functions.allocateMemory(1, sizeof(fmu2_snapshot));
    if (!snapshot) return fail(fmu, fmi2Error, "out of memory for the FMU state");
    snapshot->tag = FMU2_STATE_TAG;
    snapshot->size = sizeof(jm_state);
    snapshot->state = fmu->model.state;
    *FMUstate = snapshot;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    const fmu2_snapshot *snapshot = (const fmu2_snapshot *)FMUstate;
    if (!snapshot || snapshot->tag != FMU2_STATE_TAG) return fail(fmu, fmi2Error, "not an FMU state of this model");
    fmu->model.state = snapshot->state;
    fmu->model.outputs_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    if (FMUstate && *FMUstate) {
        fmu->functions.freeMemory(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)c;
    (void)FMUstate;
    *size = sizeof(fmu2_snapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    if (!FMUstate || size < sizeof(fmu2_snapshot)) return fail(fmu, fmi2Error, "buffer too small for the FMU state");
    memcpy(serializedState, FMUstate, sizeof(fmu2_snapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    fmu2_snapshot snapshot;
    if (size != sizeof(fmu2_snapshot)) return fail(fmu, fmi2Error, "serialized FMU state has the wrong size");
    memcpy(&snapshot, serializedState, sizeof(snapshot));
    if (snapshot.tag != FMU2_STATE_TAG || snapshot.size != sizeof(jm_state)) {
        return fail(fmu, fmi2Error, "serialized FMU state is not of this model");
    }
    if (!*FMUstate) *FMUstate = fmu->functions.allocateMemory(1, sizeof(fmu2_snapshot));
    if (!*FMUstate) return fail(fmu, fmi2Error, "out of memory for the FMU state");
    memcpy(*FMUstate, &snapshot, sizeof(snapshot));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fail((fmu2_instance *)c, fmi2Error, "directional derivatives are not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((fmu2_instance *)c, fmi2Error, "input derivatives are not supported");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((fmu2_instance *)c, fmi2Error, "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    char message[160];
    (void)noSetFMUStatePriorToCurrentPoint;
    if (fmu->phase != JM_PHASE_STEPPING) return fail(fmu, fmi2Error, "fmi2DoStep called before initialization ended");
    if (!isfinite(currentCommunicationPoint) || !isfinite(communicationStepSize) || communicationStepSize <= 0.0) {
        snprintf(message, sizeof(message), "invalid communication step %g at %g", communicationStepSize, currentCommunicationPoint);
        return fail(fmu, fmi2Error, message);
    }
    fmu->model.state.time = currentCommunicationPoint;
    if (jm_model_advance(&fmu->model, communicationStepSize) != 0) {
        snprintf(message, sizeof(message), "the state would not be finite after t = %g; step discarded", currentCommunicationPoint);
        return fail(fmu, fmi2Discard, message);
    }
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return fail((fmu2_instance *)c, fmi2Error, "fmi2DoStep never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return fail((fmu2_instance *)c, fmi2Discard, "asynchronous status is not provided");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    if (s != fmi2LastSuccessfulTime) return fail(fmu, fmi2Discard, "status kind not provided");
    *value = fmu->model.state.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{ (void)s; (void)value; return fail((fmu2_instance *)c, fmi2Discard, "status kind not provided"); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    fmu2_instance *fmu = (fmu2_instance *)c;
    if (s != fmi2Terminated) return fail(fmu, fmi2Discard, "status kind not provided");
    *value = fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{ (void)s; (void)value; return fail((fmu2_instance *)c, fmi2Discard, "status kind not provided"); }

/* Model-exchange entry points of the common header: this FMU is co-simulation only. */
fmi2Status fmi2EnterEventMode(fmi2Component c) { return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) { (void)info; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint, fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{ (void)noSetFMUStatePriorToCurrentPoint; (void)enterEventMode; (void)terminateSimulation; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) { (void)time; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) { (void)x; (void)nx; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) { (void)derivatives; (void)nx; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) { (void)eventIndicators; (void)ni; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) { (void)x; (void)nx; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) { (void)x_nominal; (void)nx; return fail((fmu2_instance *)c, fmi2Error, "co-simulation only"); }
