/*
 * motor.c - a motor with a linear torque-speed curve, T = T_stall (1 - w / w_0)
 * (gear_fmu/companions/motor.py in C). The torque follows the speed input directly.
 */
#include <math.h>
#include <stdio.h>

#include "companion.h"

void cp_initialize(gm_data *d) { (void)d; }

int cp_parameter_problem(const gm_data *d, char *message, size_t size) {
    if (!isfinite(d->value[VR_STALL_TORQUE])) {
        snprintf(message, size, "stall_torque must be finite (got %g N.m)", d->value[VR_STALL_TORQUE]);
        return 1;
    }
    if (!(isfinite(d->value[VR_NO_LOAD_SPEED]) && d->value[VR_NO_LOAD_SPEED] > 0.0)) {
        snprintf(message, size, "no_load_speed must be finite and > 0 rad/s (got %g)", d->value[VR_NO_LOAD_SPEED]);
        return 1;
    }
    return 0;
}

int cp_step(gm_data *d, double t, double h) {
    (void)d, (void)t, (void)h;
    return 0;
}

double cp_output(const gm_data *d, unsigned int vr) {
    const double *v = d->value;
    if (vr == VR_TORQUE) return v[VR_STALL_TORQUE] * (1.0 - v[VR_SPEED] / v[VR_NO_LOAD_SPEED]);
    return v[vr];
}

/* ------------------------------------------------------------------ Model Exchange: no states */
void cp_get_states(const gm_data *d, double *x) { (void)d, (void)x; }

void cp_set_states(gm_data *d, const double *x) { (void)d, (void)x; }

void cp_rates(const gm_data *d, double t, double *dx) { (void)d, (void)t, (void)dx; }

double cp_event(gm_data *d, double t) {
    (void)d, (void)t;
    return NAN;
}
