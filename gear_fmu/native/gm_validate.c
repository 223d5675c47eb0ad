/*
 * gm_validate.c - the check of a deserialised instance (gm_data_problem, the model's hook for
 * gm_state.c): every field against what this FMU could have saved.
 */
#include "gm_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int is_flag(int value) { return value == 0 || value == 1; }

static int all_finite(const double *values, int n) {
    int j;
    for (j = 0; j < n; ++j) {
        if (!isfinite(values[j])) return 0;
    }
    return 1;
}

/* The names of the state and parameter entries (gearmesh.h), for the messages. */
static const char *const state_names[GM_STATE_SIZE] = {
    "time", "dte", "dte_rate", "mesh phase", "contact state", "mesh_stiffness", "mesh_force",
    "mesh_dissipated_energy", "input_work", "output_work", "mesh_potential_energy", "held gear_speed",
    "unloaded_transmission_error", "static_transmission_error"};
static const char *const param_names[GM_PARAM_SIZE] = {
    "integrated mass", "mesh_damping", "mesh load", "phase rate", "half backlash (kernel)",
    "damping-when-apart flag (kernel)", "sub-step limit", "line speed", "knot count", "knot rate", "phase period",
    "knot row", "knot weight", "knot epsilon flag"};

/* The phase, the parameters and inputs, the flags and the scalar fields. */
static int fields_problem(const gm_data *d, char *message, size_t size) {
    int j;
    if (!(d->phase >= GM_INSTANTIATED && d->phase <= GM_TERMINATED)) {
        snprintf(message, size, "instance phase must be 0..3 (got %d)", (int)d->phase);
        return 1;
    }
    if (d->phase >= GM_STEPPING) {
        if (gm_parameter_problem(d, message, size)) return 1;
    } else {
        /* before initialisation a parameter may still be out of range (exitInitializationMode refuses
           it), but no field may be NaN or infinite */
        const double values[] = {d->pinion_torque, d->gear_speed, d->damping_ratio, d->half_backlash,
                                 d->initial_dte, d->initial_dte_rate, d->initial_mesh_phase, d->extra_pinion_inertia};
        static const char *names[] = {"pinion_torque", "gear_speed", "damping_ratio", "half_backlash", "initial_dte",
                                      "initial_dte_rate", "initial_mesh_phase", "extra_pinion_inertia"};
        for (j = 0; j < 8; ++j) {
            if (!isfinite(values[j])) {
                snprintf(message, size, "%s must be finite (got %g)", names[j], values[j]);
                return 1;
            }
        }
    }
    if (!(is_flag(d->model_exchange) && is_flag(d->event_mode) && (d->model_exchange || !d->event_mode))) {
        snprintf(message, size, "the interface flag and the event-mode flag must be 0 or 1, event mode only in Model "
                 "Exchange");
        return 1;
    }
    if (!(is_flag(d->etc_enabled) && is_flag(d->damping_when_apart) && is_flag(d->static_start) &&
          is_flag(d->warned_reverse) && is_flag(d->unloaded_error_enabled))) {
        snprintf(message, size, "etc_enabled, damping_when_apart, static_start, unloaded_error_enabled and the reversal "
                 "flag must be 0 or 1");
        return 1;
    }
    if (!(d->active_harmonics >= 1 && d->active_harmonics <= GM_TABLE_HARMONICS)) {
        snprintf(message, size, "active harmonics must be in [1, %d] (got %d)", GM_TABLE_HARMONICS, d->active_harmonics);
        return 1;
    }
    if (!(d->clamp >= -1 && d->clamp <= 1)) {
        snprintf(message, size, "table clamp flag must be -1, 0 or 1 (got %d)", d->clamp);
        return 1;
    }
    if (!isfinite(d->start_time)) {
        snprintf(message, size, "start time must be finite (got %g)", d->start_time);
        return 1;
    }
    if (!(isfinite(d->torque_rate) && isfinite(d->speed_rate) && isfinite(d->torque_accel) && isfinite(d->speed_accel))) {
        snprintf(message, size, "the input derivatives must be finite (got %g N.m/s, %g rad/s2, %g N.m/s2, %g rad/s3)",
                 d->torque_rate, d->speed_rate, d->torque_accel, d->speed_accel);
        return 1;
    }
    if (!(isfinite(d->gear_angle) && isfinite(d->phase_offset))) {
        snprintf(message, size, "the gear angle and the phase offset must be finite (got %g, %g)", d->gear_angle,
                 d->phase_offset);
        return 1;
    }
    if (!(isfinite(d->output_torque) && isfinite(d->output_speed))) {
        snprintf(message, size, "the inputs of the outputs must be finite (got %g N.m, %g rad/s)", d->output_torque,
                 d->output_speed);
        return 1;
    }
    if (!isfinite(d->last_torque)) {
        snprintf(message, size, "torque of the coefficients must be finite (got %g)", d->last_torque);
        return 1;
    }
    if (!(isfinite(d->fn_step) && d->fn_step > 0.0)) {
        snprintf(message, size, "sub-step limit from f_n must be finite and > 0 s (got %g)", d->fn_step);
        return 1;
    }
    return 0;
}

/* The integrator state and parameters and the coefficients: finite and in range. */
static int arrays_problem(const gm_data *d, char *message, size_t size) {
    const double *p = d->params;
    int j;
    for (j = 0; j < GM_STATE_SIZE; ++j) {
        if (!isfinite(d->state[j])) {
            snprintf(message, size, "%s must be finite (got %g)", state_names[j], d->state[j]);
            return 1;
        }
    }
    for (j = 0; j < GM_PARAM_SIZE; ++j) {
        if (!isfinite(p[j])) {
            snprintf(message, size, "%s must be finite (got %g)", param_names[j], p[j]);
            return 1;
        }
    }
    if (!all_finite(d->coef, GM_COEF_SIZE)) {
        snprintf(message, size, "mesh stiffness coefficients must be finite");
        return 1;
    }
    if (!(d->state[GM_CONTACT] == -1.0 || d->state[GM_CONTACT] == 0.0 || d->state[GM_CONTACT] == 1.0)) {
        snprintf(message, size, "contact state must be -1, 0 or 1 (got %g)", d->state[GM_CONTACT]);
        return 1;
    }
    if (!d->model_exchange && !(d->state[GM_PHASE] >= 0.0 && d->state[GM_PHASE] <= GM_TWO_PI * GM_HUNTING_CYCLES)) {
        /* (a Model Exchange phase runs on; a step event takes whole periods off it) */
        snprintf(message, size, "mesh phase must be in [0, %g] rad (2 pi per mesh cycle, %d cycle(s)) (got %g)",
                 GM_TWO_PI * GM_HUNTING_CYCLES, GM_HUNTING_CYCLES, d->state[GM_PHASE]);
        return 1;
    }
    if (d->model_exchange && !(fabs(d->state[GM_PHASE]) <= GM_ME_PHASE_LIMIT)) {
        /* a Model Exchange phase runs on between step events, but not without bound (GM_ME_PHASE_LIMIT) */
        snprintf(message, size, "Model Exchange mesh phase must be in [-%.17g, %.17g] rad (got %g)", GM_ME_PHASE_LIMIT,
                 GM_ME_PHASE_LIMIT, d->state[GM_PHASE]);
        return 1;
    }
    if (!(p[GM_MASS] > 0.0)) {
        snprintf(message, size, "integrated mass must be > 0 kg (got %g)", p[GM_MASS]);
        return 1;
    }
    if (!(p[GM_MAX_STEP] >= 0.0)) { /* 0 until the first step sets it */
        snprintf(message, size, "sub-step limit must be >= 0 s (got %g)", p[GM_MAX_STEP]);
        return 1;
    }
    return 0;
}

/* Once stepping: the coefficients, parameters, clamp flag and sub-step limit that the saved torque gives,
   bit for bit. */
static int derived_problem(const gm_data *d, char *message, size_t size) {
    const double *p = d->params;
    int j;
    if (d->phase >= GM_STEPPING) {
        gm_data check = *d;
        int flag;
        if (d->active_harmonics != d->harmonics) {
            snprintf(message, size, "active harmonics (%d) must equal harmonics (%d) once initialised",
                     d->active_harmonics, d->harmonics);
            return 1;
        }
        flag = gm_load_coefficients(&check, d->last_torque);
        if (memcmp(check.coef, d->coef, sizeof d->coef) != 0) {
            snprintf(message, size, "mesh stiffness coefficients differ from the table's at |T| = %g N.m",
                     fabs(d->last_torque));
            return 1;
        }
        for (j = 0; j < GM_PARAM_SIZE; ++j) {
            if (j == GM_MAX_STEP || j == GM_LINE_SPEED) continue; /* set by each step */
            if (j != GM_PHASE_RATE && memcmp(&check.params[j], &p[j], sizeof p[j]) != 0) {
                snprintf(message, size, "%s differs from the value the parameters give (%.17g, saved %.17g)",
                         param_names[j], check.params[j], p[j]);
                return 1;
            }
        }
        if (flag != d->clamp) {
            snprintf(message, size, "table clamp flag %d differs from the saved torque's (%d)", d->clamp, flag);
            return 1;
        }
        if (gm_fn_limited_step(&check) != d->fn_step) {
            snprintf(message, size, "sub-step limit from f_n differs from the value the parameters give");
            return 1;
        }
    }
    return 0;
}

/* Once stepping in co-simulation: a contact state that fits u = q - epsilon. */
static int contact_problem(const gm_data *d, char *message, size_t size) {
    const double *p = d->params;
    if (d->phase >= GM_STEPPING && !d->model_exchange) {
        /* (in Model Exchange the contact state holds between events, whatever u does)
           u = q - epsilon decides the contact state (after the knot parameters are known to be the
           tables': mesh_at indexes the knots with them); on an edge (within the rounding of the
           conversion q = u + epsilon) the state entered is kept */
        double e, de, u;
        double k;
        mesh_at(d->coef, d->active_harmonics, p, gm_knots_of(d), d->state[GM_PHASE], &k, &e, &de);
        u = d->state[GM_DTE] - e;
        if (!(d->state[GM_CONTACT] == (double)contact_state(u, d->half_backlash) ||
              fabs(fabs(u) - d->half_backlash) <= 1e-12 * (fabs(d->state[GM_DTE]) + fabs(e) + d->half_backlash))) {
            snprintf(message, size, "contact state %g does not fit dte - epsilon = %g m with half_backlash %g m",
                     d->state[GM_CONTACT], u, d->half_backlash);
            return 1;
        }
    }
    return 0;
}

/* Write the first problem with a deserialised instance into message; returns 0 when it is one this
   FMU could have saved (the model's hook for gm_state.c). Every field is checked: the parameters and
   inputs as at initialisation (parameter_problem), the flags, the integrator state and parameters for
   finiteness and range, and, once the instance steps, the coefficients, mass, damping, load and
   sub-step limit against what the tables give at the saved torque, bit for bit (derived values that
   a state cannot change). */
int gm_data_problem(const gm_data *d, char *message, size_t size) {
    return fields_problem(d, message, size) || arrays_problem(d, message, size) || derived_problem(d, message, size) ||
           contact_problem(d, message, size);
}
