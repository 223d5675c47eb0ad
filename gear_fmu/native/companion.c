/*
 * companion.c - the instance of a native companion FMU (motor, load, shaft): the gm_model.h
 * functions over a table of Real variables, with the same state machine, statuses and FMU-state
 * format as the mesh (gearmesh.c). The physics comes from the companion's own file (companion.h);
 * logging and FMU states are gm_state.c's.
 *
 * Statuses: a parameter set after initialisation, an output set, an unknown value reference or a
 * wrong type is Error, and so is NaN or inf on an input (no smaller step takes it); a non-positive
 * step and a step that ends non-finite are Discard with the state kept; a normal run returns OK from
 * every call.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "companion.h"

static const char *const NAMES[CP_VARIABLES] = CP_NAMES;
static const int CAUSALITY[CP_VARIABLES] = CP_CAUSALITIES;
static const double STARTS[CP_VARIABLES] = CP_STARTS;
/* Model Exchange: each state's and each derivative's value reference (-1 pads an empty list). */
static const int STATE_VRS[CP_STATES + 1] = CP_STATE_VRS;
static const int DERIVATIVE_VRS[CP_STATES + 1] = CP_DERIVATIVE_VRS;

void gm_instantiate(gm_model *m, gm_logger logger, void *log_context) {
    memset(&m->d, 0, sizeof m->d);
    m->logger = logger;
    m->log_context = log_context;
    memcpy(m->d.value, STARTS, sizeof STARTS);
    m->d.phase = GM_INSTANTIATED;
}

void gm_reset(gm_model *m) {
    int model_exchange = m->d.model_exchange; /* the interface outlives a reset */
    gm_instantiate(m, m->logger, m->log_context);
    m->d.model_exchange = model_exchange;
}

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
    m->d.event_mode = m->d.model_exchange; /* Model Exchange continues in event mode */
    return GM_OK;
}

/* A co-simulation step with the inputs u(t0 + s) = u + u' s + u'' s^2 / 2 (d->rate, d->accel):
   classical RK4 of the Model Exchange rates (cp_rates) on CP_RAMP_SUBSTEPS sub-steps, the inputs at
   each stage's time. The discrete states (the load's T_c) are those of the step's start time t0, as
   in cp_step. At the end the inputs take their end values u(t0 + h), so that outputs which follow
   an input directly (the motor's torque, the shaft's) are those of the step's end. 0, or 1 when
   the result is not finite (nothing written). */
#define CP_RAMP_SUBSTEPS 16

static double ramp_value(const gm_data *d, unsigned int vr, double s) {
    return d->value[vr] + s * (d->rate[vr] + 0.5 * d->accel[vr] * s);
}

static void ramp_rates(gm_data *w, const gm_data *d, double t0, double s, const double *x, double *dx) {
    unsigned int vr;
    for (vr = 0; vr < CP_VARIABLES; ++vr) {
        if (CAUSALITY[vr] == CP_INPUT) w->value[vr] = ramp_value(d, vr, s);
    }
    cp_set_states(w, x);
    cp_rates(w, t0, dx);
}

static int ramp_step(gm_data *d, double t0, double duration) {
    gm_data w = *d;
    double x[CP_STATES + 1], y[CP_STATES + 1], k1[CP_STATES + 1], k2[CP_STATES + 1], k3[CP_STATES + 1],
        k4[CP_STATES + 1];
    double h = duration / CP_RAMP_SUBSTEPS;
    int i, j;
    unsigned int vr;
    cp_get_states(d, x);
    for (i = 0; i < CP_RAMP_SUBSTEPS; ++i) {
        double s = i * h;
        ramp_rates(&w, d, t0, s, x, k1);
        for (j = 0; j < CP_STATES; ++j) y[j] = x[j] + 0.5 * h * k1[j];
        ramp_rates(&w, d, t0, s + 0.5 * h, y, k2);
        for (j = 0; j < CP_STATES; ++j) y[j] = x[j] + 0.5 * h * k2[j];
        ramp_rates(&w, d, t0, s + 0.5 * h, y, k3);
        for (j = 0; j < CP_STATES; ++j) y[j] = x[j] + h * k3[j];
        ramp_rates(&w, d, t0, s + h, y, k4);
        for (j = 0; j < CP_STATES; ++j) x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    for (j = 0; j < CP_STATES; ++j) {
        if (!isfinite(x[j])) return 1;
    }
    for (vr = 0; vr < CP_VARIABLES; ++vr) {
        if (CAUSALITY[vr] == CP_INPUT && !isfinite(ramp_value(d, vr, duration))) return 1;
    }
    for (vr = 0; vr < CP_VARIABLES; ++vr) {
        if (CAUSALITY[vr] == CP_INPUT) d->value[vr] = ramp_value(d, vr, duration);
    }
    cp_set_states(d, x);
    return 0;
}

gm_status gm_set_input_derivative(gm_model *m, unsigned int vr, int order, double value) {
    if (vr >= CP_VARIABLES || CAUSALITY[vr] != CP_INPUT) {
        gm_log(m, GM_ERROR, "value reference %u has no input derivative: it is not an input of this FMU", vr);
        return GM_ERROR;
    }
    if (m->d.phase == GM_TERMINATED) {
        gm_log(m, GM_ERROR, "the derivative of %s cannot be set after terminate", NAMES[vr]);
        return GM_ERROR;
    }
    if (gm_input_derivative_allowed(m, NAMES[vr], order, value) != GM_OK) return GM_ERROR;
    *(order == 1 ? &m->d.rate[vr] : &m->d.accel[vr]) = value;
    return GM_OK;
}

gm_status gm_do_step(gm_model *m, double current_time, double step_size, double *last_time) {
    gm_data *d = &m->d;
    gm_status status;
    unsigned int vr;
    *last_time = d->state[GM_TIME];
    if (d->model_exchange) {
        gm_log(m, GM_ERROR, "doStep is a co-simulation function; this instance was instantiated for Model Exchange");
        return GM_ERROR;
    }
    status = gm_step_problem(m, current_time, step_size);
    if (status != GM_OK) return status;
    for (vr = 0; vr < CP_VARIABLES; ++vr) {
        if (CAUSALITY[vr] == CP_INPUT && !isfinite(d->value[vr])) { /* Error, as the mesh: no retry takes it */
            gm_log(m, GM_ERROR, "input %s must be finite (got %g); step refused, state kept", NAMES[vr], d->value[vr]);
            return GM_ERROR;
        }
    }
    for (vr = 0; vr < CP_VARIABLES && d->rate[vr] == 0.0 && d->accel[vr] == 0.0; ++vr) {
    }
    if (vr < CP_VARIABLES) { /* the inputs follow their derivatives over this step */
        int diverged = ramp_step(d, current_time, step_size);
        memset(d->rate, 0, sizeof d->rate); /* FMI 2.0: the derivatives hold for one step */
        memset(d->accel, 0, sizeof d->accel);
        if (diverged) {
            gm_log(m, GM_DISCARD, "the step at t = %g s ended with a non-finite value; step refused, state kept",
                   current_time);
            return GM_DISCARD;
        }
    } else if (cp_step(d, current_time, step_size) != 0) {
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

/* A local's value: a state (the shaft's twist) or a state's derivative, at the instance's time. */
static double local_value(const gm_data *d, unsigned int vr) {
    double x[CP_STATES + 1], dx[CP_STATES + 1];
    int i;
    cp_get_states(d, x);
    cp_rates(d, d->state[GM_TIME], dx);
    for (i = 0; i < CP_STATES; ++i) {
        if (STATE_VRS[i] == (int)vr) return x[i];
        if (DERIVATIVE_VRS[i] == (int)vr) return dx[i];
    }
    return d->value[vr];
}

gm_status gm_get_real(gm_model *m, unsigned int vr, double *value) {
    if (vr >= CP_VARIABLES) return unknown(m, "a Real", vr);
    if (CAUSALITY[vr] == CP_LOCAL) {
        *value = local_value(&m->d, vr);
    } else {
        *value = CAUSALITY[vr] == CP_OUTPUT ? cp_output(&m->d, vr) : m->d.value[vr];
    }
    if (CAUSALITY[vr] != CP_INPUT && CAUSALITY[vr] != CP_PARAMETER && !isfinite(*value)) {
        /* an output that reads a non-finite input: an Error, never a NaN returned with OK */
        gm_log(m, GM_ERROR, "%s is not finite (got %g): an input it reads is not finite; set finite inputs", NAMES[vr],
               *value);
        return GM_ERROR;
    }
    return GM_OK;
}

gm_status gm_set_real(gm_model *m, unsigned int vr, double value) {
    if (vr >= CP_VARIABLES) return unknown(m, "a Real", vr);
    if (CAUSALITY[vr] == CP_OUTPUT || CAUSALITY[vr] == CP_LOCAL) {
        gm_log(m, GM_ERROR, "%s is %s and cannot be set", NAMES[vr], CAUSALITY[vr] == CP_OUTPUT ? "an output" : "a local");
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
    if (!((d->model_exchange == 0 || d->model_exchange == 1) && (d->event_mode == 0 || d->event_mode == d->model_exchange))) {
        snprintf(message, size, "the interface and event-mode flags must be 0 or 1, event mode only in Model Exchange");
        return 1;
    }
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
    for (j = 0; j < CP_VARIABLES; ++j) {
        if (!(isfinite(d->rate[j]) && isfinite(d->accel[j])) ||
            ((d->rate[j] != 0.0 || d->accel[j] != 0.0) && CAUSALITY[j] != CP_INPUT)) {
            snprintf(message, size, "the derivatives of %s must be finite, and 0 unless it is an input (got %g, %g)",
                     NAMES[j], d->rate[j], d->accel[j]);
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

/* ------------------------------------------------------------------ Model Exchange */

gm_status gm_update_discrete_states(gm_model *m, int *values_changed, double *next_event_time) {
    gm_status status = gm_me_allowed(m, "the discrete-state update (newDiscreteStates)", 1, 0);
    *values_changed = 0;
    *next_event_time = NAN;
    if (status != GM_OK) return status;
    *next_event_time = cp_event(&m->d, m->d.state[GM_TIME]);
    return GM_OK;
}

gm_status gm_completed_integrator_step(gm_model *m, int *enter_event_mode) {
    *enter_event_mode = 0;
    return gm_me_allowed(m, "completedIntegratorStep", 0, 0);
}

gm_status gm_get_continuous_states(gm_model *m, double *x, size_t nx) {
    gm_status status = gm_me_readable(m, "getContinuousStates (number of states)", nx, CP_STATES);
    if (status != GM_OK) return status;
    if (m->d.phase < GM_STEPPING) cp_initialize(&m->d); /* before initialisation: the states the parameters give */
    cp_get_states(&m->d, x);
    return GM_OK;
}

gm_status gm_set_continuous_states(gm_model *m, const double *x, size_t nx) {
    gm_status status = gm_me_allowed(m, "setContinuousStates", 0, 1);
    size_t i;
    if (status != GM_OK) return status;
    status = gm_me_readable(m, "setContinuousStates (number of states)", nx, CP_STATES);
    if (status != GM_OK) return status;
    for (i = 0; i < nx; ++i) {
        if (!isfinite(x[i])) {
            gm_log(m, GM_DISCARD, "setContinuousStates: state %s must be finite (got %g); the states are kept",
                   NAMES[STATE_VRS[i]], x[i]);
            return GM_DISCARD;
        }
    }
    cp_set_states(&m->d, x);
    return GM_OK;
}

gm_status gm_get_derivatives(gm_model *m, double *dx, size_t nx) {
    gm_status status = gm_me_readable(m, "getDerivatives (number of states)", nx, CP_STATES);
    unsigned int vr;
    size_t i;
    if (status != GM_OK) return status;
    for (vr = 0; vr < CP_VARIABLES; ++vr) {
        if (CAUSALITY[vr] == CP_INPUT && !isfinite(m->d.value[vr])) {
            gm_log(m, GM_ERROR, "input %s must be finite (got %g)", NAMES[vr], m->d.value[vr]);
            return GM_ERROR;
        }
    }
    cp_rates(&m->d, m->d.state[GM_TIME], dx);
    for (i = 0; i < nx; ++i) {
        if (!isfinite(dx[i])) {
            gm_log(m, GM_DISCARD, "getDerivatives: the rate of %s is not finite at t = %g s", NAMES[STATE_VRS[i]],
                   m->d.state[GM_TIME]);
            return GM_DISCARD;
        }
    }
    return GM_OK;
}

gm_status gm_get_event_indicators(gm_model *m, double *z, size_t nz) {
    (void)z;
    return gm_me_readable(m, "getEventIndicators (number of indicators)", nz, 0);
}

gm_status gm_get_nominals(gm_model *m, double *nominal, size_t nx) {
    gm_status status = gm_me_readable(m, "getNominalsOfContinuousStates (number of states)", nx, CP_STATES);
    size_t i;
    if (status != GM_OK) return status;
    for (i = 0; i < nx; ++i) nominal[i] = 1.0;
    return GM_OK;
}

gm_status gm_directional_derivative(gm_model *m, const unsigned int *unknowns, size_t n_unknowns,
                                    const unsigned int *knowns, size_t n_knowns, const double *seed, double *out) {
    (void)unknowns, (void)n_unknowns, (void)knowns, (void)n_knowns, (void)seed, (void)out;
    gm_log(m, GM_ERROR, "the companions offer no directional derivatives (providesDirectionalDerivative=false)");
    return GM_ERROR;
}
