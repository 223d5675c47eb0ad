/*
 * fmi3Functions.c - the FMI 3.0 interface of gear-fmu's native runtime: co-simulation, and Model
 * Exchange for a model that offers it (GM_MODEL_EXCHANGE: the mesh; the companions are
 * co-simulation only).
 *
 * A thin wrapper over gearmesh.c, like fmi2Functions.c: argument checks, logging, status mapping,
 * memory and FMU states. Every FMI 3.0 function is exported; those of Scheduled Execution, clocks,
 * adjoint derivatives and the other base types answer fmi3Error with a log message.
 * Written against the FMI 3.0 standard headers (fmi3Functions.h, shipped in the FMU's sources).
 */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "config.h"
#include GM_MODEL_HEADER /* the model: gearmesh.h, or companion.h for a companion FMU */

typedef struct {
    gm_model model;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
    char *name;
    int logging_on;
    unsigned int categories; /* bit per status: OK (logAll), warning, discard, error */
} Instance;

static const char *const CATEGORY_NAMES[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                             "logStatusFatal"};
#define ALL_CATEGORIES 0x1Fu

static fmi3Status to_fmi3(gm_status status) {
    switch (status) {
    case GM_OK: return fmi3OK;
    case GM_WARNING: return fmi3Warning;
    case GM_DISCARD: return fmi3Discard;
    default: return fmi3Error;
    }
}

/* The reason of every status above OK and the model's notices (status OK, once per event) always
   reach the host (fmi2Functions.c's log_message); with logging on, filtered by its categories. */
static void model_logger(void *context, gm_status status, const char *message) {
    Instance *inst = (Instance *)context;
    unsigned int category = (unsigned int)to_fmi3(status);
    if (inst == NULL || inst->log_message == NULL) return;
    if (inst->logging_on && !(inst->categories & (1u << category)) && !(inst->categories & 1u)) return;
    inst->log_message(inst->environment, to_fmi3(status), CATEGORY_NAMES[category], message);
}

static fmi3Status refuse(Instance *inst, const char *message) {
    gm_log(&inst->model, GM_ERROR, "%s", message);
    return fmi3Error;
}

#define CHECK_INSTANCE(instance)             \
    Instance *inst = (Instance *)(instance); \
    if (inst == NULL) return fmi3Error

/* ------------------------------------------------------------------ version, logging, life */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    size_t i;
    unsigned int mask = 0u;
    CHECK_INSTANCE(instance);
    if (nCategories > 0 && categories == NULL) return refuse(inst, "fmi3SetDebugLogging: categories is NULL");
    for (i = 0; i < nCategories; ++i) {
        unsigned int k, found = 0u;
        for (k = 0; k < 5u && categories[i] != NULL; ++k) {
            if (strcmp(categories[i], CATEGORY_NAMES[k]) == 0) {
                mask |= 1u << k;
                found = 1u;
            }
        }
        if (!found) {
            gm_log(&inst->model, GM_ERROR, "fmi3SetDebugLogging: unknown log category %s (known: logAll, "
                   "logStatusWarning, logStatusDiscard, logStatusError, logStatusFatal)",
                   categories[i] != NULL ? categories[i] : "(NULL)");
            return fmi3Error;
        }
    }
    inst->logging_on = loggingOn ? 1 : 0;
    inst->categories = nCategories > 0 ? mask : ALL_CATEGORIES;
    return fmi3OK;
}

/* A new instance, or NULL with the problem logged (problem: NULL when the arguments are fine). */
static Instance *new_instance(fmi3String instanceName, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                              fmi3LogMessageCallback logMessage, const char *problem) {
    Instance *inst;
    if (problem != NULL) {
        if (logMessage != NULL) logMessage(instanceEnvironment, fmi3Error, "logStatusError", problem);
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
    inst->environment = instanceEnvironment;
    inst->log_message = logMessage;
    inst->logging_on = loggingOn ? 1 : 0;
    inst->categories = ALL_CATEGORIES;
    gm_instantiate(&inst->model, model_logger, inst);
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage) {
    const char *problem = NULL;
    (void)resourcePath, (void)visible; /* the tables are compiled in: no resources are read */
#ifdef GM_MODEL_EXCHANGE
    Instance *inst;
    if (instanceName == NULL || instanceName[0] == '\0') {
        problem = "fmi3InstantiateModelExchange: the instance name must be a non-empty string";
    } else if (instantiationToken == NULL || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0) {
        problem = "fmi3InstantiateModelExchange: the instantiation token does not match this FMU's "
                  "modelDescription.xml (" INSTANTIATION_TOKEN ")";
    }
    inst = new_instance(instanceName, loggingOn, instanceEnvironment, logMessage, problem);
    if (inst != NULL) gm_use_model_exchange(&inst->model);
    return inst;
#else
    (void)instanceName, (void)instantiationToken;
    problem = "fmi3InstantiateModelExchange: this FMU is co-simulation only";
    return new_instance(instanceName, loggingOn, instanceEnvironment, logMessage, problem);
#endif
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment, fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    const char *problem = NULL;
    (void)resourcePath; /* the tables are compiled in: no resources are read */
    (void)visible, (void)earlyReturnAllowed, (void)requiredIntermediateVariables, (void)intermediateUpdate;
    if (instanceName == NULL || instanceName[0] == '\0') {
        problem = "fmi3InstantiateCoSimulation: the instance name must be a non-empty string";
    } else if (instantiationToken == NULL || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0) {
        problem = "fmi3InstantiateCoSimulation: the instantiation token does not match this FMU's "
                  "modelDescription.xml (" INSTANTIATION_TOKEN ")";
    } else if (eventModeUsed) {
        problem = "fmi3InstantiateCoSimulation: this FMU has no event mode (hasEventMode=false)";
    } else if (nRequiredIntermediateVariables > 0) {
        problem = "fmi3InstantiateCoSimulation: this FMU offers no intermediate variable access";
    }
    return new_instance(instanceName, loggingOn, instanceEnvironment, logMessage, problem);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible;
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    (void)loggingOn;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU is co-simulation only");
    }
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    Instance *inst = (Instance *)instance;
    if (inst == NULL) return;
    free(inst->name);
    free(inst);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    CHECK_INSTANCE(instance);
    (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
    return to_fmi3(gm_enter_initialization(&inst->model, startTime));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_exit_initialization(&inst->model));
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    if (inst->model.d.phase != GM_STEPPING) return refuse(inst, "fmi3EnterStepMode is only allowed after initialization");
#ifdef GM_MODEL_EXCHANGE
    if (inst->model.d.model_exchange) return refuse(inst, "fmi3EnterStepMode is a co-simulation function; this instance "
                                                          "was instantiated for Model Exchange");
#endif
    return fmi3OK; /* without event mode the instance is in step mode right after initialization */
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_terminate(&inst->model));
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    gm_reset(&inst->model);
    return fmi3OK;
}

/* ------------------------------------------------------------------ variables */

#define ACCESS_LOOP(name, element)                                                                        \
    size_t i;                                                                                             \
    CHECK_INSTANCE(instance);                                                                             \
    if (nValueReferences > 0 && (valueReferences == NULL || values == NULL))                              \
        return refuse(inst, name ": a NULL array was passed with nValueReferences > 0");                  \
    if (nValues != nValueReferences)                                                                      \
        return refuse(inst, name ": every variable of this FMU is a scalar, so nValues must equal nValueReferences"); \
    gm_status worst = GM_OK; /* a Warning (once, from Model Exchange's inputs) fills every value still */ \
    for (i = 0; i < nValueReferences; ++i) {                                                              \
        gm_status status;                                                                                 \
        element;                                                                                          \
        if (status > GM_WARNING) return to_fmi3(status);                                                  \
        if (status > worst) worst = status;                                                               \
    }                                                                                                     \
    return to_fmi3(worst)

/* A set of several variables is all or nothing: a refused element puts back the data as it was
   before the call (the elements before it included). A model's setter refuses an element before it
   changes anything and changes one field when it accepts, so a set of one needs no copy: the copy
   (about 750 bytes) is made only for sets of several, where it cost 15-30 ns a call in a C host. */
#define SET_LOOP(name, element)                                                                           \
    size_t i;                                                                                             \
    gm_data before;                                                                                       \
    CHECK_INSTANCE(instance);                                                                             \
    if (nValueReferences > 0 && (valueReferences == NULL || values == NULL))                              \
        return refuse(inst, name ": a NULL array was passed with nValueReferences > 0");                  \
    if (nValues != nValueReferences)                                                                      \
        return refuse(inst, name ": every variable of this FMU is a scalar, so nValues must equal nValueReferences"); \
    gm_status worst = GM_OK;                                                                              \
    if (nValueReferences > 1) before = inst->model.d;                                                     \
    for (i = 0; i < nValueReferences; ++i) {                                                              \
        gm_status status;                                                                                 \
        element;                                                                                          \
        if (status > GM_WARNING) {                                                                        \
            if (nValueReferences > 1) inst->model.d = before;                                             \
            return to_fmi3(status);                                                                       \
        }                                                                                                 \
        if (status > worst) worst = status;                                                               \
    }                                                                                                     \
    return to_fmi3(worst)

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues) {
    ACCESS_LOOP("fmi3GetFloat64", status = gm_get_real(&inst->model, valueReferences[i], &values[i]));
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues) {
    ACCESS_LOOP("fmi3GetInt32", int v = 0; status = gm_get_integer(&inst->model, valueReferences[i], &v);
                values[i] = (fmi3Int32)v);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Boolean values[], size_t nValues) {
    ACCESS_LOOP("fmi3GetBoolean", int v = 0; status = gm_get_boolean(&inst->model, valueReferences[i], &v);
                values[i] = v ? fmi3True : fmi3False);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues) {
    SET_LOOP("fmi3SetFloat64", status = gm_set_real(&inst->model, valueReferences[i], values[i]));
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues) {
    SET_LOOP("fmi3SetInt32", status = gm_set_integer(&inst->model, valueReferences[i], (int)values[i]));
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Boolean values[], size_t nValues) {
    SET_LOOP("fmi3SetBoolean", status = gm_set_boolean(&inst->model, valueReferences[i], values[i] ? 1 : 0));
}

/* The base types this FMU has no variables of. */
#define NO_VARIABLES(function, type, qualifier)                                                            \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[],                 \
                        size_t nValueReferences, qualifier type values[], size_t nValues) {                \
        CHECK_INSTANCE(instance);                                                                          \
        (void)valueReferences, (void)values, (void)nValues;                                                \
        return nValueReferences == 0 ? fmi3OK : refuse(inst, #function ": this FMU has no " #type " variables"); \
    }

NO_VARIABLES(fmi3GetFloat32, fmi3Float32, )
NO_VARIABLES(fmi3GetInt8, fmi3Int8, )
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8, )
NO_VARIABLES(fmi3GetInt16, fmi3Int16, )
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, )
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, )
NO_VARIABLES(fmi3GetInt64, fmi3Int64, )
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, )
NO_VARIABLES(fmi3GetString, fmi3String, )
NO_VARIABLES(fmi3SetFloat32, fmi3Float32, const)
NO_VARIABLES(fmi3SetInt8, fmi3Int8, const)
NO_VARIABLES(fmi3SetUInt8, fmi3UInt8, const)
NO_VARIABLES(fmi3SetInt16, fmi3Int16, const)
NO_VARIABLES(fmi3SetUInt16, fmi3UInt16, const)
NO_VARIABLES(fmi3SetUInt32, fmi3UInt32, const)
NO_VARIABLES(fmi3SetInt64, fmi3Int64, const)
NO_VARIABLES(fmi3SetUInt64, fmi3UInt64, const)
NO_VARIABLES(fmi3SetString, fmi3String, const)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    CHECK_INSTANCE(instance);
    (void)valueReferences, (void)valueSizes, (void)values, (void)nValues;
    return nValueReferences == 0 ? fmi3OK : refuse(inst, "fmi3GetBinary: this FMU has no Binary variables");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    CHECK_INSTANCE(instance);
    (void)valueReferences, (void)valueSizes, (void)values, (void)nValues;
    return nValueReferences == 0 ? fmi3OK : refuse(inst, "fmi3SetBinary: this FMU has no Binary variables");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) {
    CHECK_INSTANCE(instance);
    (void)valueReferences, (void)values;
    return nValueReferences == 0 ? fmi3OK : refuse(inst, "fmi3GetClock: this FMU has no clocks");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) {
    CHECK_INSTANCE(instance);
    (void)valueReferences, (void)values;
    return nValueReferences == 0 ? fmi3OK : refuse(inst, "fmi3SetClock: this FMU has no clocks");
}

/* ------------------------------------------------------------------ FMU state (gearmesh.c) */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_state_save(&inst->model, (void **)FMUState));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    fmi3Status status;
    CHECK_INSTANCE(instance);
    status = to_fmi3(gm_state_restore(&inst->model, FMUState));
    return status;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    CHECK_INSTANCE(instance);
    if (FMUState == NULL) return fmi3OK;
    gm_state_free(*FMUState);
    *FMUState = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    CHECK_INSTANCE(instance);
    (void)FMUState;
    if (size == NULL) return refuse(inst, "fmi3SerializedFMUStateSize: size is NULL");
    *size = gm_serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_state_serialize(&inst->model, FMUState, (unsigned char *)serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size, fmi3FMUState *FMUState) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_state_deserialize(&inst->model, (const unsigned char *)serializedState, size, (void **)FMUState));
}

/* ------------------------------------------------------------------ co-simulation */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    double last_time;
    gm_status status;
    CHECK_INSTANCE(instance);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL || lastSuccessfulTime == NULL) {
        return refuse(inst, "fmi3DoStep: eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime "
                      "must not be NULL");
    }
    status = gm_do_step(&inst->model, currentCommunicationPoint, communicationStepSize, &last_time);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False; /* a refused step never ends the simulation: the host may retry */
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = last_time;
    return to_fmi3(status);
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    CHECK_INSTANCE(instance);
    (void)valueReferences, (void)nValueReferences, (void)orders, (void)values, (void)nValues;
    return refuse(inst, "fmi3GetOutputDerivatives is not supported (maxOutputDerivativeOrder=0)");
}

/* ------------------------------------------------------------------ not offered */

#define NOT_OFFERED(what) \
    CHECK_INSTANCE(instance); \
    return refuse(inst, what " is not supported by this co-simulation FMU")

#ifdef GM_MODEL_EXCHANGE
fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_enter_event_mode(&inst->model));
}
#else
fmi3Status fmi3EnterEventMode(fmi3Instance instance) { NOT_OFFERED("fmi3EnterEventMode (hasEventMode=false)"); }
#endif

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference, (void)nDependencies;
    NOT_OFFERED("fmi3GetNumberOfVariableDependencies (see ModelStructure)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent, (void)elementIndicesOfDependent, (void)independents, (void)elementIndicesOfIndependents;
    (void)dependencyKinds, (void)nDependencies;
    NOT_OFFERED("fmi3GetVariableDependencies (see ModelStructure)");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
#ifdef GM_MODEL_EXCHANGE
    CHECK_INSTANCE(instance);
    if ((nUnknowns > 0 && (unknowns == NULL || sensitivity == NULL)) || (nKnowns > 0 && (knowns == NULL || seed == NULL))) {
        return refuse(inst, "fmi3GetDirectionalDerivative: a NULL array was passed with a nonzero size");
    }
    if (nSeed != nKnowns || nSensitivity != nUnknowns) {
        return refuse(inst, "fmi3GetDirectionalDerivative: every variable of this FMU is a scalar, so nSeed must equal "
                      "nKnowns and nSensitivity nUnknowns");
    }
    return to_fmi3(gm_directional_derivative(&inst->model, unknowns, nUnknowns, knowns, nKnowns, seed, sensitivity));
#else
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    NOT_OFFERED("fmi3GetDirectionalDerivative");
#endif
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns, (void)nUnknowns, (void)knowns, (void)nKnowns, (void)seed, (void)nSeed, (void)sensitivity;
    (void)nSensitivity;
    NOT_OFFERED("fmi3GetAdjointDerivative");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { NOT_OFFERED("fmi3EnterConfigurationMode"); }

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { NOT_OFFERED("fmi3ExitConfigurationMode"); }

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences, (void)nValueReferences, (void)intervals, (void)qualifiers;
    NOT_OFFERED("fmi3GetIntervalDecimal (no clocks)");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions, (void)qualifiers;
    NOT_OFFERED("fmi3GetIntervalFraction (no clocks)");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[]) {
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    NOT_OFFERED("fmi3GetShiftDecimal (no clocks)");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    NOT_OFFERED("fmi3GetShiftFraction (no clocks)");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[]) {
    (void)valueReferences, (void)nValueReferences, (void)intervals;
    NOT_OFFERED("fmi3SetIntervalDecimal (no clocks)");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    NOT_OFFERED("fmi3SetIntervalFraction (no clocks)");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[]) {
    (void)valueReferences, (void)nValueReferences, (void)shifts;
    NOT_OFFERED("fmi3SetShiftDecimal (no clocks)");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)valueReferences, (void)nValueReferences, (void)counters, (void)resolutions;
    NOT_OFFERED("fmi3SetShiftFraction (no clocks)");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { NOT_OFFERED("fmi3EvaluateDiscreteStates"); }

#ifdef GM_MODEL_EXCHANGE

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    int values_changed = 0;
    double next = 0.0;
    gm_status status;
    CHECK_INSTANCE(instance);
    if (discreteStatesNeedUpdate == NULL || terminateSimulation == NULL || nominalsOfContinuousStatesChanged == NULL ||
        valuesOfContinuousStatesChanged == NULL || nextEventTimeDefined == NULL || nextEventTime == NULL) {
        return refuse(inst, "fmi3UpdateDiscreteStates: no output argument may be NULL");
    }
    status = gm_update_discrete_states(&inst->model, &values_changed, &next);
    *discreteStatesNeedUpdate = fmi3False; /* one pass settles the contact state */
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = values_changed ? fmi3True : fmi3False;
    *nextEventTimeDefined = next == next ? fmi3True : fmi3False; /* NaN: no time event */
    *nextEventTime = next == next ? next : 0.0;
    return to_fmi3(status);
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_enter_continuous_time_mode(&inst->model));
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    int event = 0;
    gm_status status;
    CHECK_INSTANCE(instance);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (enterEventMode == NULL || terminateSimulation == NULL) {
        return refuse(inst, "fmi3CompletedIntegratorStep: enterEventMode and terminateSimulation must not be NULL");
    }
    status = gm_completed_integrator_step(&inst->model, &event);
    *enterEventMode = event ? fmi3True : fmi3False;
    *terminateSimulation = fmi3False;
    return to_fmi3(status);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    CHECK_INSTANCE(instance);
    return to_fmi3(gm_set_time(&inst->model, time));
}

#define ME_ARRAY(array, n, name) \
    if ((n) > 0 && (array) == NULL) return refuse(inst, name ": a NULL array was passed with a nonzero size")

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates) {
    CHECK_INSTANCE(instance);
    ME_ARRAY(continuousStates, nContinuousStates, "fmi3SetContinuousStates");
    return to_fmi3(gm_set_continuous_states(&inst->model, continuousStates, nContinuousStates));
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates) {
    CHECK_INSTANCE(instance);
    ME_ARRAY(derivatives, nContinuousStates, "fmi3GetContinuousStateDerivatives");
    return to_fmi3(gm_get_derivatives(&inst->model, derivatives, nContinuousStates));
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    CHECK_INSTANCE(instance);
    ME_ARRAY(eventIndicators, nEventIndicators, "fmi3GetEventIndicators");
    return to_fmi3(gm_get_event_indicators(&inst->model, eventIndicators, nEventIndicators));
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    CHECK_INSTANCE(instance);
    ME_ARRAY(continuousStates, nContinuousStates, "fmi3GetContinuousStates");
    return to_fmi3(gm_get_continuous_states(&inst->model, continuousStates, nContinuousStates));
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
    CHECK_INSTANCE(instance);
    ME_ARRAY(nominals, nContinuousStates, "fmi3GetNominalsOfContinuousStates");
    return to_fmi3(gm_get_nominals(&inst->model, nominals, nContinuousStates));
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    CHECK_INSTANCE(instance);
    if (nEventIndicators == NULL) return refuse(inst, "fmi3GetNumberOfEventIndicators: nEventIndicators is NULL");
    *nEventIndicators = GM_EVENT_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    CHECK_INSTANCE(instance);
    if (nContinuousStates == NULL) return refuse(inst, "fmi3GetNumberOfContinuousStates: nContinuousStates is NULL");
    *nContinuousStates = GM_CONTINUOUS_STATES;
    return fmi3OK;
}

#else /* a co-simulation-only model */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    (void)discreteStatesNeedUpdate, (void)terminateSimulation, (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged, (void)nextEventTimeDefined, (void)nextEventTime;
    NOT_OFFERED("fmi3UpdateDiscreteStates (hasEventMode=false)");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { NOT_OFFERED("Model Exchange"); }

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint, (void)enterEventMode, (void)terminateSimulation;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    (void)time;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates) {
    (void)continuousStates, (void)nContinuousStates;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates) {
    (void)derivatives, (void)nContinuousStates;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    (void)eventIndicators, (void)nEventIndicators;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    (void)continuousStates, (void)nContinuousStates;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
    (void)nominals, (void)nContinuousStates;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    (void)nEventIndicators;
    NOT_OFFERED("Model Exchange");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    (void)nContinuousStates;
    NOT_OFFERED("Model Exchange");
}

#endif

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference, (void)activationTime;
    NOT_OFFERED("Scheduled Execution");
}
