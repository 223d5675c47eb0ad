/*
 * companion.c - the instance of a native companion FMU (motor, load, shaft): the gm_model.h
 * functions over a table of Real variables, with the same state machine, statuses and FMU-state
 * format as the mesh (gearmesh.c). The physics comes from the companion's own file (companion.h);
 * logging and FMU states are gm_state.c's.
 *
 * Statuses: a parameter set after initialisation, an output set, an unknown value reference or a
 * wrong type is Error; NaN or inf on an input, a non-positive step, a step that ends non-finite are
 * Discard with the state kept; a normal run returns OK from every call.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "companion.h"

static const char *const NAMES[CP_VARIABLES] = CP_NAMES;
static const int CAUSALITY[CP_VARIABLES] = CP_CAUSALITIES;
static const double STARTS[CP_VARIABLES] = CP_STARTS;

void gm_instantiate(gm_model *m, gm_logger logger, void *log_context) {
    memset(&m->d, 0, sizeof m->d);
    m->logger = logger;
    m->log_context = log_context;
    memcpy(m->d.value, STARTS, sizeof STARTS);
    m->d.phase = GM_INSTANTIATED;
}

void gm_reset(gm_model *m) { gm_instantiate(m, m->logger, m->log_context); }

gm_status gm_exit_initialization(gm_model *m) {
    char problem[512];
    if (m->d.phase != GM_INITIALIZATION) {
        gm_log(m, GM_ERROR, "exitInitializationMode is only allowed in initialization mode");
        return GM_ERROR;
    }
    if (cp_parameter_problem(&m->d, problem, sizeof problem)) {
        gm_log(m, GM_ERROR, "invalid parameter: %s; the instance stays in initialization mode", problem);
        return GM_ERROR;
    }
    cp_initialize(&m->d);
    m->d.state[GM_TIME] = m->d.start_time;
    m->d.phase = GM_STEPPING;
    return GM_OK;
}

gm_status gm_do_step(gm_model *m, double current_time, double step_size, double *last_time) {
    gm_data *d = &m->d;
    gm_status status;
    unsigned int vr;
    *last_time = d->state[GM_TIME];
    status = gm_step_problem(m, current_time, step_size);
    if (status != GM_OK) return status;
    for (vr = 0; vr < CP_VARIABLES; ++vr) {
        if (CAUSALITY[vr] == CP_INPUT && !isfinite(d->value[vr])) {
            gm_log(m, GM_DISCARD, "input %s must be finite (got %g); step refused, state kept", NAMES[vr], d->value[vr]);
            return GM_DISCARD;
        }
    }
    if (cp_step(d, current_time, step_size) != 0) {
        gm_log(m, GM_DISCARD, "the step at t = %g s ended with a non-finite value; step refused, state kept", current_time);
        return GM_DISCARD;
    }
    d->state[GM_TIME] = current_time + step_size;
    *last_time = d->state[GM_TIME];
    return GM_OK;
}

static gm_status unknown(const gm_model *m, const char *type, unsigned int vr) {
    gm_log(m, GM_ERROR, "value reference %u is not %s variable of this FMU", vr, type);
    return GM_ERROR;
}

gm_status gm_get_real(gm_model *m, unsigned int vr, double *value) {
    if (vr >= CP_VARIABLES) return unknown(m, "a Real", vr);
    *value = CAUSALITY[vr] == CP_OUTPUT ? cp_output(&m->d, vr) : m->d.value[vr];
    return GM_OK;
}

gm_status gm_set_real(gm_model *m, unsigned int vr, double value) {
    if (vr >= CP_VARIABLES) return unknown(m, "a Real", vr);
    if (CAUSALITY[vr] == CP_OUTPUT) {
        gm_log(m, GM_ERROR, "%s is an output and cannot be set", NAMES[vr]);
        return GM_ERROR;
    }
    if (m->d.phase == GM_TERMINATED) {
        gm_log(m, GM_ERROR, "%s cannot be set after terminate", NAMES[vr]);
        return GM_ERROR;
    }
    if (CAUSALITY[vr] == CP_PARAMETER && m->d.phase == GM_STEPPING) {
        gm_log(m, GM_ERROR, "parameter %s is fixed after initialization; the value is kept", NAMES[vr]);
        return GM_ERROR;
    }
    m->d.value[vr] = value;
    return GM_OK;
}

gm_status gm_get_integer(gm_model *m, unsigned int vr, int *value) {
    (void)value;
    return unknown(m, "an Integer", vr);
}

gm_status gm_get_boolean(gm_model *m, unsigned int vr, int *value) {
    (void)value;
    return unknown(m, "a Boolean", vr);
}

gm_status gm_set_integer(gm_model *m, unsigned int vr, int value) {
    (void)value;
    return unknown(m, "an Integer", vr);
}

gm_status gm_set_boolean(gm_model *m, unsigned int vr, int value) {
    (void)value;
    return unknown(m, "a Boolean", vr);
}

/* ------------------------------------------------------------------ FMU states */

/* Deserialised data (gm_state.c's hook): every field finite, the phase in range and, once
   initialised, valid parameters. */
int gm_data_problem(const gm_data *d, char *message, size_t size) {
    int j;
    if (!(d->phase >= GM_INSTANTIATED && d->phase <= GM_TERMINATED)) {
        snprintf(message, size, "instance phase must be 0..3 (got %d)", (int)d->phase);
        return 1;
    }
    if (!(isfinite(d->start_time) && isfinite(d->state[GM_TIME]))) {
        snprintf(message, size, "the start time and the time must be finite");
        return 1;
    }
    for (j = 0; j < CP_VARIABLES; ++j) {
        if (!isfinite(d->value[j])) {
            snprintf(message, size, "%s must be finite (got %g)", NAMES[j], d->value[j]);
            return 1;
        }
    }
    for (j = 0; j < CP_INTERNAL; ++j) {
        if (!isfinite(d->internal[j])) {
            snprintf(message, size, "internal state %d must be finite (got %g)", j, d->internal[j]);
            return 1;
        }
    }
    return d->phase >= GM_STEPPING && cp_parameter_problem(d, message, size);
}
