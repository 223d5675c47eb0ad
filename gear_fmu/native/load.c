/*
 * load.c - a load inertia with viscous and constant resisting torque, J w' = T - c w - T_c
 * (gear_fmu/companions/load.py in C, whose docstring derives the exact step).
 *
 * Over a step with the input T held: w(t) = s + (w0 - s) exp(-t / tau), s = (T - T_c) / c,
 * tau = J / c, and the energy integrals int w dt, int w^2 dt of that solution; for c = 0 the
 * uniformly accelerated motion. T_c steps to load_step_torque at load_step_time.
 */
#include <math.h>
#include <stdio.h>

#include "companion.h"

void cp_initialize(gm_data *d) {
    d->value[VR_SPEED] = d->value[VR_INITIAL_SPEED];
    d->value[VR_WORK] = 0.0;
    d->value[VR_INPUT_WORK] = 0.0;
    d->internal[0] = 0.0; /* Model Exchange: T_c has not stepped */
}

int cp_parameter_problem(const gm_data *d, char *message, size_t size) {
    const double *v = d->value;
    if (!(isfinite(v[VR_INERTIA]) && v[VR_INERTIA] > 0.0)) {
        snprintf(message, size, "inertia must be finite and > 0 kg.m2 (got %g)", v[VR_INERTIA]);
    } else if (!(isfinite(v[VR_VISCOUS]) && v[VR_VISCOUS] >= 0.0)) {
        snprintf(message, size, "viscous must be finite and >= 0 N.m.s/rad (got %g)", v[VR_VISCOUS]);
    } else if (!isfinite(v[VR_LOAD_TORQUE])) {
        snprintf(message, size, "load_torque must be finite (got %g N.m)", v[VR_LOAD_TORQUE]);
    } else if (!isfinite(v[VR_LOAD_STEP_TIME])) {
        snprintf(message, size, "load_step_time must be finite (got %g s)", v[VR_LOAD_STEP_TIME]);
    } else if (!isfinite(v[VR_LOAD_STEP_TORQUE])) {
        snprintf(message, size, "load_step_torque must be finite (got %g N.m)", v[VR_LOAD_STEP_TORQUE]);
    } else if (!isfinite(v[VR_INITIAL_SPEED])) {
        snprintf(message, size, "initial_speed must be finite (got %g rad/s)", v[VR_INITIAL_SPEED]);
    } else {
        return 0;
    }
    return 1;
}

int cp_step(gm_data *d, double t, double h) {
    double *v = d->value;
    double resisting = t >= v[VR_LOAD_STEP_TIME] - 1e-12 ? v[VR_LOAD_STEP_TORQUE] : v[VR_LOAD_TORQUE];
    double drive = v[VR_TORQUE] - resisting;
    double w0 = v[VR_SPEED], c = v[VR_VISCOUS], j = v[VR_INERTIA];
    double speed, mean, square, work, input_work;
    if (c > 0.0) {
        double tau = j / c;
        double s = drive / c;
        double e1 = -expm1(-h / tau);
        double e2 = -expm1(-2.0 * h / tau);
        speed = s + (w0 - s) * (1.0 - e1);
        mean = s * h + (w0 - s) * tau * e1;
        square = s * s * h + 2.0 * s * (w0 - s) * tau * e1 + (w0 - s) * (w0 - s) * 0.5 * tau * e2;
    } else {
        double a = drive / j;
        speed = w0 + a * h;
        mean = w0 * h + 0.5 * a * h * h;
        square = w0 * w0 * h + w0 * a * h * h + a * a * (h * h * h) / 3.0;
    }
    work = v[VR_WORK] + (c * square + resisting * mean);
    input_work = v[VR_INPUT_WORK] + v[VR_TORQUE] * mean;
    if (!(isfinite(speed) && isfinite(work) && isfinite(input_work))) return -1;
    v[VR_SPEED] = speed;
    v[VR_WORK] = work;
    v[VR_INPUT_WORK] = input_work;
    return 0;
}

double cp_output(const gm_data *d, unsigned int vr) {
    const double *v = d->value;
    if (vr == VR_KINETIC_ENERGY) return 0.5 * v[VR_INERTIA] * (v[VR_SPEED] * v[VR_SPEED]);
    return v[vr];
}

/* ------------------------------------------------------------------ Model Exchange */
/* States w, the work of the load and of the driving torque; J w' = T - c w - T_c with T_c a discrete
   state that steps at the time event load_step_time (d->internal[STEPPED]). */
#define STEPPED 0

static double resisting(const gm_data *d, double t) {
    const double *v = d->value;
    int stepped = d->model_exchange ? d->internal[STEPPED] > 0.0 : t >= v[VR_LOAD_STEP_TIME] - 1e-12;
    return stepped ? v[VR_LOAD_STEP_TORQUE] : v[VR_LOAD_TORQUE];
}

void cp_get_states(const gm_data *d, double *x) {
    x[0] = d->value[VR_SPEED];
    x[1] = d->value[VR_WORK];
    x[2] = d->value[VR_INPUT_WORK];
}

void cp_set_states(gm_data *d, const double *x) {
    d->value[VR_SPEED] = x[0];
    d->value[VR_WORK] = x[1];
    d->value[VR_INPUT_WORK] = x[2];
}

void cp_rates(const gm_data *d, double t, double *dx) {
    const double *v = d->value;
    double w = v[VR_SPEED], tc = resisting(d, t);
    dx[0] = (v[VR_TORQUE] - v[VR_VISCOUS] * w - tc) / v[VR_INERTIA];
    dx[1] = v[VR_VISCOUS] * (w * w) + tc * w;
    dx[2] = v[VR_TORQUE] * w;
}

double cp_event(gm_data *d, double t) {
    if (t >= d->value[VR_LOAD_STEP_TIME] - 1e-12) d->internal[STEPPED] = 1.0;
    return d->internal[STEPPED] > 0.0 ? NAN : d->value[VR_LOAD_STEP_TIME];
}
