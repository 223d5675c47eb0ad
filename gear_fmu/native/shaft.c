/*
 * shaft.c - an intermediate shaft with a gear on it, J w' = T - T_s, T_s = k phi + c (w - w_out),
 * phi' = w - w_out (gear_fmu/companions/shaft.py in C): classical RK4 on 16 sub-steps of each
 * communication step for the held inputs. The shaft torque follows output_speed directly.
 */
#include <math.h>
#include <stdio.h>

#include "companion.h"

#define SHAFT_SUBSTEPS 16
#define TWIST 0 /* d->internal[TWIST]: phi [rad] */

void cp_initialize(gm_data *d) {
    d->value[VR_SPEED] = d->value[VR_INITIAL_SPEED];
    d->internal[TWIST] = d->value[VR_INITIAL_TWIST];
}

int cp_parameter_problem(const gm_data *d, char *message, size_t size) {
    const double *v = d->value;
    if (!(isfinite(v[VR_INERTIA]) && v[VR_INERTIA] > 0.0)) {
        snprintf(message, size, "inertia must be finite and > 0 kg.m2 (got %g)", v[VR_INERTIA]);
    } else if (!(isfinite(v[VR_STIFFNESS]) && v[VR_STIFFNESS] >= 0.0)) {
        snprintf(message, size, "stiffness must be finite and >= 0 N.m/rad (got %g)", v[VR_STIFFNESS]);
    } else if (!(isfinite(v[VR_DAMPING]) && v[VR_DAMPING] >= 0.0)) {
        snprintf(message, size, "damping must be finite and >= 0 N.m.s/rad (got %g)", v[VR_DAMPING]);
    } else if (!isfinite(v[VR_INITIAL_TWIST])) {
        snprintf(message, size, "initial_twist must be finite (got %g rad)", v[VR_INITIAL_TWIST]);
    } else if (!isfinite(v[VR_INITIAL_SPEED])) {
        snprintf(message, size, "initial_speed must be finite (got %g rad/s)", v[VR_INITIAL_SPEED]);
    } else {
        return 0;
    }
    return 1;
}

/* w' [rad/s^2] and phi' [rad/s] at the speed w and twist phi. */
static void rates(const double *v, double w, double phi, double *dw, double *dphi) {
    double shaft = v[VR_STIFFNESS] * phi + v[VR_DAMPING] * (w - v[VR_OUTPUT_SPEED]);
    *dw = (v[VR_TORQUE] - shaft) / v[VR_INERTIA];
    *dphi = w - v[VR_OUTPUT_SPEED];
}

int cp_step(gm_data *d, double t, double h_step) {
    const double *v = d->value;
    double h = h_step / SHAFT_SUBSTEPS, w = v[VR_SPEED], phi = d->internal[TWIST];
    int i;
    (void)t;
    for (i = 0; i < SHAFT_SUBSTEPS; ++i) {
        double a1, b1, a2, b2, a3, b3, a4, b4;
        rates(v, w, phi, &a1, &b1);
        rates(v, w + 0.5 * h * a1, phi + 0.5 * h * b1, &a2, &b2);
        rates(v, w + 0.5 * h * a2, phi + 0.5 * h * b2, &a3, &b3);
        rates(v, w + h * a3, phi + h * b3, &a4, &b4);
        w += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        phi += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
    }
    if (!(isfinite(w) && isfinite(phi))) return -1;
    d->value[VR_SPEED] = w;
    d->internal[TWIST] = phi;
    return 0;
}

double cp_output(const gm_data *d, unsigned int vr) {
    const double *v = d->value;
    if (vr == VR_SHAFT_TORQUE) {
        return v[VR_STIFFNESS] * d->internal[TWIST] + v[VR_DAMPING] * (v[VR_SPEED] - v[VR_OUTPUT_SPEED]);
    }
    return v[vr];
}

/* ------------------------------------------------------------------ Model Exchange */
/* States w and the twist phi, with the rates of the co-simulation sub-steps. */
void cp_get_states(const gm_data *d, double *x) {
    x[0] = d->value[VR_SPEED];
    x[1] = d->internal[TWIST];
}

void cp_set_states(gm_data *d, const double *x) {
    d->value[VR_SPEED] = x[0];
    d->internal[TWIST] = x[1];
}

void cp_rates(const gm_data *d, double t, double *dx) {
    (void)t;
    rates(d->value, d->value[VR_SPEED], d->internal[TWIST], &dx[0], &dx[1]);
}

double cp_event(gm_data *d, double t) {
    (void)d, (void)t;
    return NAN;
}
