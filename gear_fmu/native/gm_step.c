/*
 * gm_step.c - the co-simulation step (gm_do_step): over held inputs, the kernel's sub-stepped advance;
 * with input derivatives (fmi2SetRealInputDerivatives, orders 1 and 2), the inputs' polynomials over
 * the step, their sub-step limits, and the Model Exchange right-hand side integrated under RK4 with
 * located contact edges.
 */
#include "gm_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The sub-step limit from the natural frequency at the torque T [s] (fn_limited_step's, with K0 of T). */
static double fn_step_at(const gm_data *d, double torque) {
    double row[GM_COEF_SIZE];
    interpolate(gm_coefficient_table(d->etc_enabled), fabs(torque), row);
    return gm_fn_step_of(d, row[0]);
}

/* The inputs over a step with input derivatives (fmi2SetRealInputDerivatives, orders 1 and 2), at t
   into the step: T(t) = T + T' t + T'' t^2 / 2 [N m], w_g(t) likewise [rad/s], and the gear's angle
   turned since the step's start, int_0^t w_g = w_g t + w_g' t^2 / 2 + w_g'' t^3 / 6 [rad]. */
static double ramp_torque(const gm_data *d, double t) {
    return d->pinion_torque + t * (d->torque_rate + 0.5 * d->torque_accel * t);
}

static double ramp_speed(const gm_data *d, double t) { return d->gear_speed + t * (d->speed_rate + 0.5 * d->speed_accel * t); }

static double ramp_angle(const gm_data *d, double t) {
    return t * (d->gear_speed + t * (0.5 * d->speed_rate + d->speed_accel * t / 6.0));
}

/* 1 and the vertex time in *t_vertex when the parabola with first and second derivative rate and
   accel at 0 has its extremum inside (0, duration), else 0. */
static int vertex_in(double rate, double accel, double duration, double *t_vertex) {
    if (accel == 0.0) return 0;
    *t_vertex = -rate / accel;
    return *t_vertex > 0.0 && *t_vertex < duration;
}

/*
 * With input derivatives (fmi2SetRealInputDerivatives, orders 1 and 2) a step sees
 * T(t) = T + T' t + T'' t^2 / 2 and w_g(t) = w_g + w_g' t + w_g'' t^2 / 2, so the phase
 * x(t) = x0 + z_g (w_g t + w_g' t^2 / 2 + w_g'' t^3 / 6) (ramp_angle) is no longer evenly spaced on
 * the sub-step grid and the harmonic recurrence of advance does not apply; neither does
 * its u-form, whose epsilon'' x'^2 assumed x' constant. advance_ramp integrates the Model Exchange
 * right-hand side (me_evaluate, at the stage's T, w_g and x, the coefficients interpolated at T(t))
 * with classical RK4 on advance's sub-step grid (its limits at the inputs' extremes over the
 * step), the energy integrals as three more components, and each contact edge located on the cubic
 * Hermite interpolant of u = q - epsilon and its rate, as advance does. The Python runtime cannot receive
 * input derivatives (PythonFMU offers none), so this path is the native runtime's own.
 */

/* The scratch instance w at t into the step from the instance d, for the states y (q, V, D, W_in,
   W_out) in contact state mode; the rates in f and every quantity of me_evaluate in value. */
static void ramp_point(gm_data *w, const gm_data *d, double t, const double *y, int mode, double *f, double *value) {
    double torque = ramp_torque(d, t);
    double speed = ramp_speed(d, t);
    if (torque != w->last_torque) gm_load_coefficients(w, torque);
    w->state[GM_GEAR_SPEED] = speed;
    w->state[GM_DTE] = y[0];
    w->state[GM_DTE_RATE] = d->mass_model == 1 ? y[1] - GM_BASE_RADIUS_GEAR * speed : y[1];
    w->state[GM_PHASE] = d->state[GM_PHASE] + GM_TEETH_GEAR * ramp_angle(d, t);
    w->state[GM_CONTACT] = (double)mode;
    gm_me_evaluate(w, NULL, value, NULL);
    f[0] = value[MQ_DTE_RATE];
    f[1] = value[MQ_VELOCITY_RATE];
    f[2] = value[MQ_DISSIPATION];
    f[3] = value[MQ_INPUT_POWER];
    f[4] = value[MQ_OUTPUT_POWER];
}

#define GM_RAMP_STATES 5

/* One classical RK4 step of length h from t, with f0 the rates at (t, y); the result in out, and the
   rates and quantities at its end in f1 and value. */
static void ramp_rk4(gm_data *w, const gm_data *d, double t, double h, const double *y, const double *f0, int mode,
                     double *out, double *f1, double *value) {
    double k2[GM_RAMP_STATES], k3[GM_RAMP_STATES], k4[GM_RAMP_STATES], z[GM_RAMP_STATES];
    int j;
    for (j = 0; j < GM_RAMP_STATES; ++j) z[j] = y[j] + 0.5 * h * f0[j];
    ramp_point(w, d, t + 0.5 * h, z, mode, k2, value);
    for (j = 0; j < GM_RAMP_STATES; ++j) z[j] = y[j] + 0.5 * h * k2[j];
    ramp_point(w, d, t + 0.5 * h, z, mode, k3, value);
    for (j = 0; j < GM_RAMP_STATES; ++j) z[j] = y[j] + h * k3[j];
    ramp_point(w, d, t + h, z, mode, k4, value);
    for (j = 0; j < GM_RAMP_STATES; ++j) out[j] = y[j] + (h / 6.0) * ((f0[j] + k4[j]) + 2.0 * (k2[j] + k3[j]));
    ramp_point(w, d, t + h, out, mode, f1, value);
}

/* Integrate the step of duration [s] with the instance's input derivatives; returns the number of
   contact events, or -1 (the state untouched) when it does not end finite. On success the state,
   the outputs and the coefficients are those of the step's end; *status is Warning when the torque
   ended above the table (once per excursion). */
static int advance_ramp(gm_model *m, double duration, gm_status *status) {
    gm_data *d = &m->d;
    gm_data w = *d; /* the scratch instance of each stage */
    double y[GM_RAMP_STATES], yn[GM_RAMP_STATES], f0[GM_RAMP_STATES], f1[GM_RAMP_STATES];
    double v0[MQ_COUNT], v1[MQ_COUNT], b = d->half_backlash, h, x, period = d->params[GM_PERIOD], speed;
    int mode = (int)d->state[GM_CONTACT], steps, i, j, events = 0;
    double ratio = duration / d->params[GM_MAX_STEP];
    if (!(ratio < 2.0e9)) return -1;
    steps = (int)ceil(ratio - 1e-9);
    if (steps < 1) steps = 1;
    h = duration / steps;
    y[0] = d->state[GM_DTE];
    y[1] = gm_velocity_state(d); /* with mass_model 1, w_p is continuous across a new gear speed */
    y[2] = d->state[GM_DISSIPATED];
    y[3] = d->state[GM_INPUT_WORK];
    y[4] = d->state[GM_OUTPUT_WORK];
    w.last_torque = NAN; /* the first stage loads the coefficients of its torque */
    ramp_point(&w, d, 0.0, y, mode, f0, v0);
    for (i = 0; i < steps; ++i) {
        double ta = i * h, t_in = 0.0;
        int new_mode, guard = 0;
        ramp_rk4(&w, d, ta, h, y, f0, mode, yn, f1, v1);
        new_mode = contact_state(v1[MQ_DEFLECTION], b);
        while (new_mode != mode && guard < GM_MAX_EVENTS_PER_STEP) {
            /* the edge on the Hermite interpolant of u, then the rest of the sub-step in the new state */
            double level = mode == 1 ? b : (mode == -1 ? -b : (v1[MQ_DEFLECTION] > b ? b : -b));
            double rest = h - t_in;
            double tau = crossing(v0[MQ_DEFLECTION], v0[MQ_DEFLECTION_RATE], v1[MQ_DEFLECTION], v1[MQ_DEFLECTION_RATE],
                                  rest, level);
            ramp_rk4(&w, d, ta + t_in, tau, y, f0, mode, yn, f1, v1);
            for (j = 0; j < GM_RAMP_STATES; ++j) y[j] = yn[j];
            mode = entered(level, v1[MQ_DEFLECTION_RATE], b);
            t_in += tau;
            events += 1;
            guard += 1;
            ramp_point(&w, d, ta + t_in, y, mode, f0, v0); /* the rates in the state entered */
            rest = h - t_in;
            if (rest <= 1e-12 * h) {
                for (j = 0; j < GM_RAMP_STATES; ++j) yn[j] = y[j];
                for (j = 0; j < GM_RAMP_STATES; ++j) f1[j] = f0[j];
                for (j = 0; j < MQ_COUNT; ++j) v1[j] = v0[j];
                new_mode = mode;
                break;
            }
            ramp_rk4(&w, d, ta + t_in, rest, y, f0, mode, yn, f1, v1);
            new_mode = contact_state(v1[MQ_DEFLECTION], b);
        }
        if (new_mode != mode) { /* more edges than a sub-step can hold: enter the state u shows */
            mode = new_mode;
            ramp_point(&w, d, ta + h, yn, mode, f1, v1);
        }
        for (j = 0; j < GM_RAMP_STATES; ++j) {
            y[j] = yn[j];
            f0[j] = f1[j];
            if (!isfinite(y[j])) return -1;
        }
        for (j = 0; j < MQ_COUNT; ++j) v0[j] = v1[j];
    }
    speed = ramp_speed(d, duration);
    x = d->state[GM_PHASE] + GM_TEETH_GEAR * ramp_angle(d, duration);
    if (!(isfinite(x) && isfinite(speed) && isfinite(v0[MQ_FORCE]) && isfinite(v0[MQ_STE]) &&
          isfinite(v0[MQ_STIFFNESS]) && isfinite(v0[MQ_POTENTIAL]) && isfinite(v0[MQ_UTE]))) {
        return -1;
    }
    d->state[GM_TIME] += duration;
    d->state[GM_DTE] = y[0];
    d->state[GM_GEAR_SPEED] = speed;
    d->state[GM_DTE_RATE] = d->mass_model == 1 ? y[1] - GM_BASE_RADIUS_GEAR * speed : y[1];
    d->state[GM_PHASE] = x - period * floor(x / period);
    d->state[GM_CONTACT] = (double)mode;
    d->state[GM_DISSIPATED] = y[2];
    d->state[GM_INPUT_WORK] = y[3];
    d->state[GM_OUTPUT_WORK] = y[4];
    d->state[GM_STIFFNESS] = v0[MQ_STIFFNESS];
    d->state[GM_FORCE] = v0[MQ_FORCE];
    d->state[GM_POTENTIAL] = v0[MQ_POTENTIAL];
    d->state[GM_UTE] = v0[MQ_UTE];
    d->state[GM_STE] = v0[MQ_STE];
    *status = gm_torque_coefficients(m, ramp_torque(d, duration));
    d->params[GM_PHASE_RATE] = GM_TEETH_GEAR * speed;
    d->params[GM_LINE_SPEED] = GM_BASE_RADIUS_GEAR * speed;
    return events;
}


/* The sub-step limits of a step with input derivatives, at the inputs' extremes over the step (its
   ends and a parabola's vertex inside it): *rate the largest |x'| [rad/s] and *fn_step the smallest
   natural-frequency limit [s] (gm_do_step's, which holds them otherwise). */
static void ramp_limits(const gm_data *d, double step_size, double *rate, double *fn_step) {
    double t_ends[3] = {step_size, 0.0, 0.0};
    int k, n_ends = 1 + vertex_in(d->speed_rate, d->speed_accel, step_size, &t_ends[1]);
    for (k = 0; k < n_ends; ++k) {
        double end = GM_TEETH_GEAR * ramp_speed(d, t_ends[k]);
        if (fabs(end) > fabs(*rate)) *rate = end;
    }
    n_ends = 1 + vertex_in(d->torque_rate, d->torque_accel, step_size, &t_ends[1]);
    for (k = 0; k < n_ends; ++k) *fn_step = python_fmin(*fn_step, fn_step_at(d, ramp_torque(d, t_ends[k])));
}

/* A communication step with input derivatives: the Model Exchange right-hand side under RK4
   (gm_advance_ramp) from current_time, the derivatives then cleared (FMI 2.0: they hold for one
   step); status is the status of the inputs taken. */
static gm_status ramp_step(gm_model *m, double current_time, double step_size, double *last_time, gm_status status) {
    gm_data *d = &m->d;
    gm_status end = GM_OK;
    double turned = ramp_angle(d, step_size); /* int w_g dt over the step, before the inputs move on */
    d->state[GM_TIME] = current_time;
    if (advance_ramp(m, step_size, &end) < 0) {
        d->state[GM_TIME] = *last_time;
        gm_log(m, GM_DISCARD, "the integration diverged in the step at t = %g s; step refused, state kept", current_time);
        return GM_DISCARD;
    }
    d->gear_angle = d->gear_angle + turned;
    d->torque_rate = 0.0; /* FMI 2.0: the derivatives hold for one step */
    d->speed_rate = 0.0;
    d->torque_accel = 0.0;
    d->speed_accel = 0.0;
    d->output_torque = d->pinion_torque; /* the outputs are those of the inputs' trajectory */
    d->output_speed = d->gear_speed;
    *last_time = d->state[GM_TIME];
    return end > status ? end : status;
}

/* One communication step (doStep): the kernel's advance over the held inputs, or with input
   derivatives the Model Exchange right-hand side under RK4 (ramp_step); the state is kept when the
   step is refused or diverges. */
gm_status gm_do_step(gm_model *m, double current_time, double step_size, double *last_time) {
    gm_data *d = &m->d;
    gm_status status;
    double *p = d->params;
    double rate, fm_step, fn_step;
    int ramp;
    *last_time = d->state[GM_TIME];
    if (d->model_exchange) {
        gm_log(m, GM_ERROR, "doStep is a co-simulation function; this instance was instantiated for Model Exchange");
        return GM_ERROR;
    }
    status = gm_step_problem(m, current_time, step_size);
    if (status != GM_OK) return status;
    status = gm_take_inputs(m, "; step refused, state kept");
    if (status > GM_WARNING) return status;
    ramp = d->torque_rate != 0.0 || d->speed_rate != 0.0 || d->torque_accel != 0.0 || d->speed_accel != 0.0;
    rate = p[GM_PHASE_RATE];
    fn_step = d->fn_step;
    if (ramp) ramp_limits(d, step_size, &rate, &fn_step); /* at the inputs' extremes over the step */
    fm_step = rate != 0.0 ? GM_TWO_PI / (d->steps_per_cycle * fabs(rate)) : HUGE_VAL;
    p[GM_MAX_STEP] = python_fmin(fm_step, fn_step);
    if (step_size > GM_MAX_SUBSTEPS_PER_CALL * p[GM_MAX_STEP]) { /* no division: the limit may be 0 */
        gm_log(m, GM_DISCARD,
               "communication step %g s needs more than %.0f sub-steps (sub-step %.3g s); use a step below %.3g s",
               step_size, GM_MAX_SUBSTEPS_PER_CALL, p[GM_MAX_STEP], GM_MAX_SUBSTEPS_PER_CALL * p[GM_MAX_STEP]);
        return GM_DISCARD;
    }
    if (ramp) return ramp_step(m, current_time, step_size, last_time, status);
    {
        /* The kernel writes the state back only when the step ended finite. */
        double saved_time = d->state[GM_TIME], saved_rate = d->state[GM_DTE_RATE], saved_speed = d->state[GM_GEAR_SPEED];
        d->state[GM_TIME] = current_time;
        gm_hold_gear_speed(d);
        if (advance(d->state, d->coef, d->active_harmonics, p, gm_knots_of(d), step_size) < 0) {
            d->state[GM_TIME] = saved_time;
            d->state[GM_DTE_RATE] = saved_rate;
            d->state[GM_GEAR_SPEED] = saved_speed;
            gm_log(m, GM_DISCARD, "the integration diverged in the step at t = %g s; step refused, state kept", current_time);
            return GM_DISCARD;
        }
        d->gear_angle = d->gear_angle + step_size * d->gear_speed; /* slave_stepping.py's _gear_angle */
    }
    d->output_torque = d->pinion_torque;
    d->output_speed = d->gear_speed;
    *last_time = d->state[GM_TIME];
    return status;
}
