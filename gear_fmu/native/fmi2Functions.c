/*
 * fmi2Functions.c - the FMI 2.0 interface of gear-fmu's native runtime: co-simulation, and Model
 * Exchange for a model that offers it (GM_MODEL_EXCHANGE: the mesh; the companions are
 * co-simulation only).
 *
 * A thin wrapper over gearmesh.c: argument checks, logging, status mapping, memory and FMU
 * states. It knows nothing of gears; the model checks the call order and the values.
 * Written against the FMI 2.0 standard headers (fmi2Functions.h, shipped in the FMU's sources).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "config.h"
#include GM_MODEL_HEADER /* the model: gearmesh.h, or companion.h for a companion FMU */

typedef struct {
    gm_model model;
    fmi2CallbackFunctions functions;
    char *name;
    int logging_on;
    unsigned int categories; /* bit per status: OK (logAll), warning, discard, error */
    double setup_start_time;
    double last_successful_time;
} Instance;

static const char *const CATEGORY_NAMES[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                             "logStatusFatal"};
#define ALL_CATEGORIES 0x1Fu

static fmi2Status to_fmi2(gm_status status) {
    switch (status) {
    case GM_OK: return fmi2OK;
    case GM_WARNING: return fmi2Warning;
    case GM_DISCARD: return fmi2Discard;
    default: return fmi2Error;
    }
}

/* Pass a message to the host's logger whatever loggingOn says: the reason of every status above OK
   (as the Modelica Reference-FMUs log errors, so a host that left logging off still learns why a
   call failed) and the model's notices, which have status OK and come once per event (a torque
   above the table, a reversed speed), so a strict master runs on and the user still learns of
   them. With logging on the host's categories filter both. */
static void log_message(Instance *inst, fmi2Status status, const char *message) {
    char escaped[2048];
    size_t i = 0, j = 0;
    unsigned int category = status == fmi2OK ? 0u : (unsigned int)status;
    if (inst == NULL || inst->functions.logger == NULL || category > 4u) return;
    if (inst->logging_on && !(inst->categories & (1u << category)) && !(inst->categories & 1u)) return;
    /* The message is a printf format for the host: escape '%'. */
    while (message[i] != '\0' && j + 2 < sizeof escaped) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i++];
    }
    escaped[j] = '\0';
    inst->functions.logger(inst->functions.componentEnvironment, inst->name, status, CATEGORY_NAMES[category], escaped);
}

static void model_logger(void *context, gm_status status, const char *message) {
    log_message((Instance *)context, to_fmi2(status), message);
}

static fmi2Status refuse(Instance *inst, const char *message) {
    gm_log(&inst->model, GM_ERROR, "%s", message);
    return fmi2Error;
}

#define CHECK_INSTANCE(c)             \
    Instance *inst = (Instance *)(c); \
    if (inst == NULL) return fmi2Error

#define CHECK_ARRAY(array, n, function)                                                             \
    if ((n) > 0 && (array) == NULL) return refuse(inst, function ": a NULL array was passed with n > 0")

/* ------------------------------------------------------------------ version, logging, life */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    size_t i;
    unsigned int mask = 0u;
    CHECK_INSTANCE(c);
    CHECK_ARRAY(categories, nCategories, "fmi2SetDebugLogging");
    for (i = 0; i < nCategories; ++i) {
        unsigned int k, found = 0u;
        for (k = 0; k < 5u && categories[i] != NULL; ++k) {
            if (strcmp(categories[i], CATEGORY_NAMES[k]) == 0) {
                mask |= 1u << k;
                found = 1u;
            }
        }
        if (!found) {
            gm_log(&inst->model, GM_ERROR, "fmi2SetDebugLogging: unknown log category %s (known: logAll, "
                   "logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal)",
                   categories[i] != NULL ? categories[i] : "(NULL)");
            return fmi2Error;
        }
    }
    inst->logging_on = loggingOn ? 1 : 0;
    inst->categories = nCategories > 0 ? mask : ALL_CATEGORIES;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    const char *problem = NULL;
    (void)fmuResourceLocation; /* the tables are compiled in: no resources are read */
    (void)visible;
    if (functions == NULL) return NULL;
    if (instanceName == NULL || instanceName[0] == '\0') {
        problem = "fmi2Instantiate: the instance name must be a non-empty string";
    } else if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) {
        problem = "fmi2Instantiate: fmuType must be fmi2ModelExchange (0) or fmi2CoSimulation (1)";
#ifndef GM_MODEL_EXCHANGE
    } else if (fmuType != fmi2CoSimulation) {
        problem = "fmi2Instantiate: this FMU supports co-simulation only (fmuType must be fmi2CoSimulation)";
#endif
    } else if (fmuGUID == NULL || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        problem = "fmi2Instantiate: the GUID does not match this FMU's modelDescription.xml (" INSTANTIATION_TOKEN ")";
    }
    if (problem != NULL) {
        if (functions->logger != NULL) { /* why there is no instance, whatever loggingOn says */
            functions->logger(functions->componentEnvironment, instanceName != NULL ? instanceName : "?", fmi2Error,
                              "logStatusError", problem);
        }
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (inst == NULL) return NULL;
    inst->name = (char *)malloc(strlen(instanceName) + 1);
    if (inst->name == NULL) {
        free(inst);
        return NULL;
    }
    strcpy(inst->name, instanceName);
    inst->functions = *functions;
    inst->logging_on = loggingOn ? 1 : 0;
    inst->categories = ALL_CATEGORIES;
    gm_instantiate(&inst->model, model_logger, inst);
#ifdef GM_MODEL_EXCHANGE
    if (fmuType == fmi2ModelExchange) gm_use_model_exchange(&inst->model);
#endif
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return;
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    CHECK_INSTANCE(c);
    (void)toleranceDefined; /* fixed-step RK4: the tolerance does not apply */
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (inst->model.d.phase != GM_INSTANTIATED) {
        return refuse(inst, "fmi2SetupExperiment is only allowed after fmi2Instantiate or fmi2Reset");
    }
    if (!isfinite(startTime)) { /* refused here, not later at enterInitializationMode, as the Python runtime does */
        gm_log(&inst->model, GM_ERROR, "the start time must be finite (got %g)", startTime);
        return fmi2Error;
    }
    inst->setup_start_time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_enter_initialization(&inst->model, inst->setup_start_time));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    fmi2Status status;
    CHECK_INSTANCE(c);
    status = to_fmi2(gm_exit_initialization(&inst->model));
    if (status <= fmi2Warning) inst->last_successful_time = inst->model.d.state[GM_TIME];
    return status;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_terminate(&inst->model));
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK_INSTANCE(c);
    gm_reset(&inst->model);
    inst->setup_start_time = 0.0;
    inst->last_successful_time = 0.0;
    return fmi2OK;
}

/* ------------------------------------------------------------------ variables */

#define ACCESS_LOOP(call)                                      \
    size_t i;                                                  \
    CHECK_INSTANCE(c);                                         \
    CHECK_ARRAY(vr, nvr, "variable access");                   \
    CHECK_ARRAY(value, nvr, "variable access");                \
    gm_status worst = GM_OK; /* a Warning fills every value */ \
    for (i = 0; i < nvr; ++i) {                                \
        gm_status status = call;                               \
        if (status > GM_WARNING) return to_fmi2(status);       \
        if (status > worst) worst = status;                    \
    }                                                          \
    return to_fmi2(worst)

/* A set of several variables is all or nothing: a refused element puts back the data as it was
   before the call (the elements before it included). A model's setter refuses an element before it
   changes anything and changes one field when it accepts, so a set of one needs no copy: the copy
   (about 750 bytes) is made only for sets of several, where it cost 15-30 ns a call in a C host. */
#define SET_LOOP(call)                                         \
    size_t i;                                                  \
    gm_data before;                                            \
    CHECK_INSTANCE(c);                                         \
    CHECK_ARRAY(vr, nvr, "variable access");                   \
    CHECK_ARRAY(value, nvr, "variable access");                \
    gm_status worst = GM_OK;                                   \
    if (nvr > 1) before = inst->model.d;                       \
    for (i = 0; i < nvr; ++i) {                                \
        gm_status status = call;                               \
        if (status > GM_WARNING) {                             \
            if (nvr > 1) inst->model.d = before;               \
            return to_fmi2(status);                            \
        }                                                      \
        if (status > worst) worst = status;                    \
    }                                                          \
    return to_fmi2(worst)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    ACCESS_LOOP(gm_get_real(&inst->model, vr[i], &value[i]));
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    ACCESS_LOOP(gm_get_integer(&inst->model, vr[i], &value[i]));
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    ACCESS_LOOP(gm_get_boolean(&inst->model, vr[i], &value[i]));
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    SET_LOOP(gm_set_real(&inst->model, vr[i], value[i]));
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    SET_LOOP(gm_set_integer(&inst->model, vr[i], value[i]));
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    SET_LOOP(gm_set_boolean(&inst->model, vr[i], value[i]));
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2GetString: this FMU has no String variables");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : refuse(inst, "fmi2SetString: this FMU has no String variables");
}

/* ------------------------------------------------------------------ FMU state (gearmesh.c) */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_state_save(&inst->model, (void **)FMUstate));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    fmi2Status status;
    CHECK_INSTANCE(c);
    status = to_fmi2(gm_state_restore(&inst->model, FMUstate));
    if (status == fmi2OK) inst->last_successful_time = inst->model.d.state[GM_TIME];
    return status;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    CHECK_INSTANCE(c);
    if (FMUstate == NULL) return fmi2OK;
    gm_state_free(*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    CHECK_INSTANCE(c);
    (void)FMUstate;
    if (size == NULL) return refuse(inst, "fmi2SerializedFMUstateSize: size is NULL");
    *size = gm_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_state_serialize(&inst->model, FMUstate, (unsigned char *)serializedState, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_state_deserialize(&inst->model, (const unsigned char *)serializedState, size, (void **)FMUstate));
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    CHECK_INSTANCE(c);
#ifdef GM_MODEL_EXCHANGE
    CHECK_ARRAY(vUnknown_ref, nUnknown, "fmi2GetDirectionalDerivative");
    CHECK_ARRAY(dvUnknown, nUnknown, "fmi2GetDirectionalDerivative");
    CHECK_ARRAY(vKnown_ref, nKnown, "fmi2GetDirectionalDerivative");
    CHECK_ARRAY(dvKnown, nKnown, "fmi2GetDirectionalDerivative");
    return to_fmi2(gm_directional_derivative(&inst->model, vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown));
#else
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return refuse(inst, "fmi2GetDirectionalDerivative is not supported (providesDirectionalDerivative=false)");
#endif
}

/* ------------------------------------------------------------------ co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    CHECK_INSTANCE(c);
#ifdef GM_INPUT_DERIVATIVES
    {
        size_t i;
        CHECK_ARRAY(vr, nvr, "fmi2SetRealInputDerivatives");
        CHECK_ARRAY(order, nvr, "fmi2SetRealInputDerivatives");
        CHECK_ARRAY(value, nvr, "fmi2SetRealInputDerivatives");
        for (i = 0; i < nvr; ++i) {
            gm_status status = gm_set_input_derivative(&inst->model, vr[i], order[i], value[i]);
            if (status != GM_OK) return to_fmi2(status);
        }
        return fmi2OK;
    }
#else
    (void)vr, (void)nvr, (void)order, (void)value;
    return refuse(inst, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs=false)");
#endif
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    CHECK_INSTANCE(c);
    (void)vr, (void)nvr, (void)order, (void)value;
    return refuse(inst, "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder=0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    double last_time;
    gm_status status;
    CHECK_INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    status = gm_do_step(&inst->model, currentCommunicationPoint, communicationStepSize, &last_time);
    inst->last_successful_time = last_time;
    return to_fmi2(status);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK_INSTANCE(c);
    return refuse(inst, "fmi2CancelStep: doStep never runs asynchronously here, so there is nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)value;
    return fmi2Discard; /* no asynchronous step: no status to report */
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK_INSTANCE(c);
    if (value == NULL) return refuse(inst, "fmi2GetRealStatus: value is NULL");
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = inst->last_successful_time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    CHECK_INSTANCE(c);
    if (value == NULL) return refuse(inst, "fmi2GetBooleanStatus: value is NULL");
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False; /* a refused step never ends the simulation: the host may retry or go on */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)value;
    return fmi2Discard;
}

/* ------------------------------------------------------------------ model exchange */

#ifdef GM_MODEL_EXCHANGE

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_enter_event_mode(&inst->model));
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *fmi2eventInfo) {
    int values_changed = 0;
    double next = 0.0;
    gm_status status;
    CHECK_INSTANCE(c);
    if (fmi2eventInfo == NULL) return refuse(inst, "fmi2NewDiscreteStates: fmi2eventInfo is NULL");
    status = gm_update_discrete_states(&inst->model, &values_changed, &next);
    fmi2eventInfo->newDiscreteStatesNeeded = fmi2False; /* one pass settles the contact state */
    fmi2eventInfo->terminateSimulation = fmi2False;
    fmi2eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    fmi2eventInfo->valuesOfContinuousStatesChanged = values_changed ? fmi2True : fmi2False;
    fmi2eventInfo->nextEventTimeDefined = next == next ? fmi2True : fmi2False; /* NaN: no time event */
    fmi2eventInfo->nextEventTime = next == next ? next : 0.0;
    return to_fmi2(status);
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_enter_continuous_time_mode(&inst->model));
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    int event = 0;
    gm_status status;
    CHECK_INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (enterEventMode == NULL || terminateSimulation == NULL) {
        return refuse(inst, "fmi2CompletedIntegratorStep: enterEventMode and terminateSimulation must not be NULL");
    }
    status = gm_completed_integrator_step(&inst->model, &event);
    *enterEventMode = event ? fmi2True : fmi2False;
    *terminateSimulation = fmi2False;
    return to_fmi2(status);
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    CHECK_INSTANCE(c);
    return to_fmi2(gm_set_time(&inst->model, time));
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    CHECK_INSTANCE(c);
    CHECK_ARRAY(x, nx, "fmi2SetContinuousStates");
    return to_fmi2(gm_set_continuous_states(&inst->model, x, nx));
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    CHECK_INSTANCE(c);
    CHECK_ARRAY(derivatives, nx, "fmi2GetDerivatives");
    return to_fmi2(gm_get_derivatives(&inst->model, derivatives, nx));
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    CHECK_INSTANCE(c);
    CHECK_ARRAY(eventIndicators, ni, "fmi2GetEventIndicators");
    return to_fmi2(gm_get_event_indicators(&inst->model, eventIndicators, ni));
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    CHECK_INSTANCE(c);
    CHECK_ARRAY(x, nx, "fmi2GetContinuousStates");
    return to_fmi2(gm_get_continuous_states(&inst->model, x, nx));
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    CHECK_INSTANCE(c);
    CHECK_ARRAY(x_nominal, nx, "fmi2GetNominalsOfContinuousStates");
    return to_fmi2(gm_get_nominals(&inst->model, x_nominal, nx));
}

#else /* a co-simulation-only model */

#define NOT_ME(c) \
    CHECK_INSTANCE(c); \
    return refuse(inst, "this FMU is co-simulation only: Model Exchange functions are not supported")

fmi2Status fmi2EnterEventMode(fmi2Component c) { NOT_ME(c); }
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *fmi2eventInfo) {
    (void)fmi2eventInfo;
    NOT_ME(c);
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { NOT_ME(c); }
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    NOT_ME(c);
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    (void)time;
    NOT_ME(c);
}
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    (void)x, (void)nx;
    NOT_ME(c);
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    (void)derivatives, (void)nx;
    NOT_ME(c);
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    (void)eventIndicators, (void)ni;
    NOT_ME(c);
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    (void)x, (void)nx;
    NOT_ME(c);
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    (void)x_nominal, (void)nx;
    NOT_ME(c);
}

#endif
