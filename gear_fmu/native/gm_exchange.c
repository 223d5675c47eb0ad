/*
 * gm_exchange.c - Model Exchange of the gear-mesh model: the right-hand side, outputs and event
 * indicators at a state (gm_me_evaluate) with their forward-mode derivatives, the FMI calls of
 * continuous-time and event mode, and directional derivatives. The derivation is below.
 */
#include "gm_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/*
 * The host's solver integrates the states of gearmesh.h's GM_ME_* layout. The right-hand side is
 * the equation of the file's head in q, not in u as the sub-steps of advance integrate it, because
 * the gear speed, and so x', now varies in time: with V the velocity state,
 *
 *     q' = V (mass_model 0) or V - R_bg w_g (mass_model 1, V = R_bp w_p),      x' = z_g w_g,
 *     V' = (W - F) / m,    F = K_m(x) N(u) + c w,    u = q - epsilon(x),    w = q' - x' epsilon'(x),
 *
 * (for mass_model 1, J_p w_p' = T - R_bp F is V' = R_bp^2 (W - F) / J_p, the same with m = J_p / R_bp^2),
 * and the energy integrals of advance as rates: c w^2 (mesh loss), W (q' + R_bg w_g) = T w_p (input
 * power) and R_bg w_g F (output power). No epsilon'' enters: it came from converting q to u.
 *
 * The contact state N (drive flank, apart, back flank) is a discrete state: it holds between events,
 * so the right-hand side is smooth there, and changes in event mode, where u and w decide it as at an
 * edge of advance (entered). The event indicators u - b and -u - b (the flanks' overlap, > 0 in
 * contact) cross zero at the edges. The phase is not reduced modulo its period while the solver
 * integrates it; a step event re-initialises it by a whole number of periods once |x| passes
 * me_wrap_phase, so it keeps its absolute accuracy.
 *
 * Directional derivatives are the forward-mode derivatives of these expressions (me_evaluate), with the
 * coefficients' slope in |T| on the table's interval: K_m, epsilon and epsilon' move with x by their
 * series' own derivatives and with T by the series of the coefficient slopes (or, over the hunting
 * period, by the difference of the two torque rows times the weight's slope).
 */

/* K_m [N/m], dK_m/dx [N/m/rad], epsilon [m], d epsilon/dx [m/rad], d2 epsilon/dx2 [m/rad^2] at one phase */
typedef struct {
    double k, kx, e, ex, exx;
} mesh_series;

/* mesh_series of the Fourier coefficients coef (K0, a_n, b_n, e_0, e_n, f_n of n = 1..harmonics): the
   values are mesh_at's, bit for bit (the same terms in the same order). */
static void fourier_series(const double *coef, int harmonics, double x, mesh_series *out) {
    int base = 2 * harmonics + 1, n;
    double c1, s1, cn, sn, k = coef[0], kx = 0.0, e = coef[base], ex = 0.0, exx = 0.0;
    cos_sin(x, &c1, &s1);
    cn = c1;
    sn = s1;
    for (n = 1; n <= harmonics; ++n) {
        double a = coef[n], b = coef[harmonics + n], ea = coef[base + n], eb = coef[base + harmonics + n];
        double c_next = cn * c1 - sn * s1, s_next = sn * c1 + cn * s1;
        k += a * cn + b * sn;
        kx += (double)n * (b * cn - a * sn);
        e += ea * cn + eb * sn;
        ex += (double)n * (eb * cn - ea * sn);
        exx += -(double)(n * n) * (ea * cn + eb * sn);
        cn = c_next;
        sn = s_next;
    }
    out->k = k;
    out->kx = kx;
    out->e = e;
    out->ex = ex;
    out->exx = exx;
}

/* mesh_series of a hunting table: the derivatives of knot_interval's polynomials in s, times ds/dx. */
static void knot_series(const double *knots, const double *p, double x, mesh_series *out) {
    double cache[GM_KNOT_CACHE], rate = p[GM_KNOT_RATE], s;
    new_cache(cache);
    s = knot_interval(knots, p, x, cache);
    out->k = cache[1] + s * (cache[2] + s * (cache[3] + s * cache[4]));
    out->kx = (cache[2] + s * (2.0 * cache[3] + 3.0 * s * cache[4])) * rate;
    knot_unloaded(knots, p, cache, x, &out->e, &out->ex);
    out->exx = (cache[11] + s * (cache[12] + s * (cache[13] + s * cache[14]))) * (rate * rate);
}

static void series_at(const gm_data *d, double x, mesh_series *out) {
    if (d->params[GM_KNOT_COUNT] > 0.0) {
        knot_series(gm_knots_of(d), d->params, x, out);
    } else {
        fourier_series(d->coef, d->active_harmonics, x, out);
    }
}

/* d mesh_series / dT [per N m] at the phase x and the torque T of the coefficients: zero where the
   table clamps |T| (below its first or above its last torque). */
static void torque_slope(const gm_data *d, double torque, double x, mesh_series *out) {
    const double *grid = gm_torque_grid();
    double a = fabs(torque), sign = torque > 0.0 ? 1.0 : (torque < 0.0 ? -1.0 : 0.0), weight, inv;
    int row, j;
    memset(out, 0, sizeof *out);
    if (a < grid[0] || a > grid[GM_TORQUE_POINTS - 1] || sign == 0.0) return;
    torque_bracket(a, &row, &weight);
    inv = sign / (grid[row + 1] - grid[row]);
    if (d->params[GM_KNOT_COUNT] > 0.0) {
        double p[GM_PARAM_SIZE];
        mesh_series lo, hi;
        memcpy(p, d->params, sizeof p);
        p[GM_KNOT_WEIGHT] = 0.0;
        knot_series(gm_knots_of(d), p, x, &lo);
        p[GM_KNOT_WEIGHT] = 1.0;
        knot_series(gm_knots_of(d), p, x, &hi);
        out->k = (hi.k - lo.k) * inv;
        out->kx = (hi.kx - lo.kx) * inv;
        out->e = (hi.e - lo.e) * inv;
        out->ex = (hi.ex - lo.ex) * inv;
        out->exx = (hi.exx - lo.exx) * inv;
    } else {
        const double(*table)[GM_COEF_SIZE] = gm_coefficient_table(d->etc_enabled);
        double buffer[GM_COEF_SIZE], slope[GM_COEF_SIZE];
        for (j = 0; j < GM_COEF_SIZE; ++j) buffer[j] = (table[row + 1][j] - table[row][j]) * inv;
        gm_select_harmonics(buffer, d->active_harmonics, d->unloaded_error_enabled, slope);
        fourier_series(slope, d->active_harmonics, x, out);
    }
}

/* dK0/dT [N/m per N m]: the slope of the table's mean stiffness (the damping's K0). */
static double mean_stiffness_slope(const gm_data *d, double torque) {
    const double *grid = gm_torque_grid();
    const double(*table)[GM_COEF_SIZE] = gm_coefficient_table(d->etc_enabled);
    double a = fabs(torque), sign = torque > 0.0 ? 1.0 : (torque < 0.0 ? -1.0 : 0.0), weight;
    int row;
    if (a < grid[0] || a > grid[GM_TORQUE_POINTS - 1] || sign == 0.0) return 0.0;
    torque_bracket(a, &row, &weight);
    return (table[row + 1][0] - table[row][0]) * sign / (grid[row + 1] - grid[row]);
}

/* The velocity state V [m/s] of the instance's state (q' and the gear speed its state holds). */
double gm_velocity_state(const gm_data *d) {
    if (d->mass_model == 1) return GM_BASE_RADIUS_GEAR * d->state[GM_GEAR_SPEED] + d->state[GM_DTE_RATE];
    return d->state[GM_DTE_RATE];
}

/* The right-hand side, the outputs and the event indicators (value[MQ_*]) at the instance's state,
   with the coefficients and parameters of the torque d->last_torque and the gear speed
   d->state[GM_GEAR_SPEED]; with seed (over KN_*), their derivatives along it in tangent[MQ_*]. */
void gm_me_evaluate(const gm_data *d, const double *seed, double *value, double *tangent) {
    const double *p = d->params;
    const double rp = GM_BASE_RADIUS_PINION, rg = GM_BASE_RADIUS_GEAR;
    double speed = d->state[GM_GEAR_SPEED], rate = GM_TEETH_GEAR * speed, b = p[GM_HALF_BACKLASH];
    double q = d->state[GM_DTE], qd = d->state[GM_DTE_RATE], x = d->state[GM_PHASE], load = p[GM_LOAD];
    double mass = p[GM_MASS], jp = GM_PINION_INERTIA + d->extra_pinion_inertia;
    int mode = (int)d->state[GM_CONTACT];
    double c = damping_of(mode, p), u, w, overlap, force, wp;
    mesh_series s;
    series_at(d, x, &s);
    u = q - s.e;
    w = qd - rate * s.ex;
    overlap = mode == 1 ? u - b : (mode == -1 ? u + b : 0.0);
    force = s.k * overlap + c * w;
    wp = (rg * speed + qd) / rp;
    value[MQ_DTE_RATE] = qd;
    value[MQ_VELOCITY_RATE] = (load - force) / mass;
    value[MQ_PHASE_RATE] = rate;
    value[MQ_DISSIPATION] = c * w * w;
    value[MQ_INPUT_POWER] = load * (qd + rg * speed);
    value[MQ_OUTPUT_POWER] = rg * speed * force;
    value[MQ_PINION_SPEED] = wp;
    value[MQ_GEAR_TORQUE] = rg * force;
    value[MQ_FORCE] = force;
    value[MQ_STIFFNESS] = s.k;
    value[MQ_POTENTIAL] = 0.5 * s.k * overlap * overlap;
    value[MQ_KINETIC] = 0.5 * jp * wp * wp;
    value[MQ_DAMPING] = p[GM_DAMPING];
    value[MQ_UTE] = s.e;
    value[MQ_STE] = load != 0.0 ? s.e + (copysign(b, load) + load / s.k) : s.e;
    value[MQ_DRIVE_OVERLAP] = u - b;
    value[MQ_BACK_OVERLAP] = -u - b;
    value[MQ_DEFLECTION] = u;
    value[MQ_DEFLECTION_RATE] = w;
    if (seed != NULL) {
        double dq = seed[GM_ME_DTE], dv = seed[GM_ME_VELOCITY], dx = seed[GM_ME_PHASE];
        double dt = seed[KN_TORQUE], ds = seed[KN_SPEED];
        double reference = d->damping_reference == 1 ? mass : GM_EQUIVALENT_MASS, k0 = d->coef[0];
        double dc_full = k0 > 0.0 ? d->damping_ratio * reference * mean_stiffness_slope(d, d->last_torque) * dt /
                                        sqrt(reference * k0)
                                  : 0.0;
        double dc = c != 0.0 ? dc_full : 0.0;
        double dk, de, dex, dload = dt / rp, drate = GM_TEETH_GEAR * ds, dqd, du, dw, doverlap, dforce, dwp;
        mesh_series st;
        torque_slope(d, d->last_torque, x, &st);
        dk = s.kx * dx + st.k * dt;
        de = s.ex * dx + st.e * dt;
        dex = s.exx * dx + st.ex * dt;
        dqd = d->mass_model == 1 ? dv - rg * ds : dv;
        du = dq - de;
        dw = (dqd - drate * s.ex) - rate * dex;
        doverlap = mode != 0 ? du : 0.0;
        dforce = (dk * overlap + s.k * doverlap) + (dc * w + c * dw);
        dwp = (rg * ds + dqd) / rp;
        tangent[MQ_DTE_RATE] = dqd;
        tangent[MQ_VELOCITY_RATE] = (dload - dforce) / mass;
        tangent[MQ_PHASE_RATE] = drate;
        tangent[MQ_DISSIPATION] = dc * w * w + 2.0 * c * w * dw;
        tangent[MQ_INPUT_POWER] = dload * (qd + rg * speed) + load * (dqd + rg * ds);
        tangent[MQ_OUTPUT_POWER] = rg * (ds * force + speed * dforce);
        tangent[MQ_PINION_SPEED] = dwp;
        tangent[MQ_GEAR_TORQUE] = rg * dforce;
        tangent[MQ_FORCE] = dforce;
        tangent[MQ_STIFFNESS] = dk;
        tangent[MQ_POTENTIAL] = 0.5 * dk * overlap * overlap + s.k * overlap * doverlap;
        tangent[MQ_KINETIC] = jp * wp * dwp;
        tangent[MQ_DAMPING] = dc_full;
        tangent[MQ_UTE] = de;
        tangent[MQ_STE] = load != 0.0 ? de + (dload / s.k - load * dk / (s.k * s.k)) : de;
        tangent[MQ_DRIVE_OVERLAP] = du;
        tangent[MQ_BACK_OVERLAP] = -du;
        tangent[MQ_DEFLECTION] = du;
        tangent[MQ_DEFLECTION_RATE] = dw;
    }
}

/* The phase past which a step event takes whole periods off it [rad]: the period times the smallest
   count that spans 1024 mesh cycles, so the event comes about once per 1024 cycles. */
static double me_wrap_phase(const gm_data *d) {
    double period = d->params[GM_PERIOD];
    double cycles = period / GM_TWO_PI;
    return period * ceil(1024.0 / cycles - 1e-9);
}


/* Bring the coefficients and the held gear speed to the current inputs (as gm_do_step does at the
   start of a step): Error for an input that is not finite, Warning once per excursion above the
   torque table, else OK. */
static gm_status me_sync(gm_model *m) { return gm_sync_inputs(m, ""); }

/* me_sync, then me_evaluate without a seed, the outputs stored in the state as advance stores them. */
gm_status gm_me_refresh(gm_model *m, double *value) {
    gm_data *d = &m->d;
    gm_status status = me_sync(m);
    if (status > GM_WARNING) return status;
    gm_me_evaluate(d, NULL, value, NULL);
    d->state[GM_STIFFNESS] = value[MQ_STIFFNESS];
    d->state[GM_FORCE] = value[MQ_FORCE];
    d->state[GM_POTENTIAL] = value[MQ_POTENTIAL];
    d->state[GM_UTE] = value[MQ_UTE];
    d->state[GM_STE] = value[MQ_STE];
    return status;
}

gm_status gm_update_discrete_states(gm_model *m, int *values_changed, double *next_event_time) {
    gm_data *d = &m->d;
    double value[MQ_COUNT], wrap, b = d->half_backlash, u, w;
    mesh_series s;
    int mode;
    gm_status status = gm_me_allowed(m, "the discrete-state update (newDiscreteStates, updateDiscreteStates)", 1, 0);
    *values_changed = 0;
    *next_event_time = NAN; /* the mesh has no time events */
    if (status != GM_OK) return status;
    wrap = me_wrap_phase(d);
    if (fabs(d->state[GM_PHASE]) >= wrap) { /* whole periods off the phase: the excitation is unchanged */
        double turns = wrap * floor(d->state[GM_PHASE] / wrap);
        d->state[GM_PHASE] = d->state[GM_PHASE] - turns;
        d->phase_offset = d->phase_offset + turns; /* theta_g goes on (gm_variables.c) */
        *values_changed = 1;
    }
    status = me_sync(m);
    if (status > GM_WARNING) return status;
    /* the contact state u and w give, on an edge the one entered (advance's rule) */
    series_at(d, d->state[GM_PHASE], &s);
    u = d->state[GM_DTE] - s.e;
    w = d->state[GM_DTE_RATE] - GM_TEETH_GEAR * d->state[GM_GEAR_SPEED] * s.ex;
    mode = contact_state(u, b);
    if (u == b || u == -b) mode = entered(u, w, b);
    d->state[GM_CONTACT] = (double)mode;
    gm_me_refresh(m, value); /* the outputs of the new contact state (the inputs are already synchronised) */
    return status;
}

gm_status gm_completed_integrator_step(gm_model *m, int *enter_event_mode) {
    gm_status status = gm_me_allowed(m, "completedIntegratorStep", 0, 1);
    *enter_event_mode = 0;
    if (status != GM_OK) return status;
    *enter_event_mode = fabs(m->d.state[GM_PHASE]) >= me_wrap_phase(&m->d);
    return GM_OK;
}

/* Before exitInitializationMode the states are those the current parameters give (refresh_calculated). */

static gm_status me_readable(gm_model *m, const char *name, size_t n, size_t expected) {
    gm_status status = gm_me_readable(m, name, n, expected);
    if (status != GM_OK) return status;
    return gm_refresh_calculated(m);
}

gm_status gm_get_continuous_states(gm_model *m, double *x, size_t nx) {
    const gm_data *d = &m->d;
    gm_status status = me_readable(m, "getContinuousStates (number of states)", nx, GM_CONTINUOUS_STATES);
    if (status != GM_OK) return status;
    x[GM_ME_DTE] = d->state[GM_DTE];
    x[GM_ME_VELOCITY] = gm_velocity_state(d);
    x[GM_ME_PHASE] = d->state[GM_PHASE];
    x[GM_ME_DISSIPATED] = d->state[GM_DISSIPATED];
    x[GM_ME_INPUT_WORK] = d->state[GM_INPUT_WORK];
    x[GM_ME_OUTPUT_WORK] = d->state[GM_OUTPUT_WORK];
    {
        int j;
        for (j = 0; j < GM_CONTINUOUS_STATES; ++j) {
            if (!isfinite(x[j])) { /* the velocity state R_bp w_p of a gear speed past the range of a double */
                gm_log(m, GM_ERROR, "getContinuousStates: state %d is not finite (%g) at gear_speed = %g rad/s", j, x[j],
                       d->gear_speed);
                return GM_ERROR;
            }
        }
    }
    return GM_OK;
}

gm_status gm_set_continuous_states(gm_model *m, const double *x, size_t nx) {
    static const char *names[GM_CONTINUOUS_STATES] = {"dte", "velocity_state", "mesh_phase", "mesh_dissipated_energy",
                                                      "input_work", "output_work"};
    gm_data *d = &m->d;
    gm_status status = gm_me_allowed(m, "setContinuousStates", 0, 1);
    int j;
    if (status != GM_OK) return status;
    status = gm_me_readable(m, "setContinuousStates (number of states)", nx, GM_CONTINUOUS_STATES);
    if (status != GM_OK) return status;
    for (j = 0; j < GM_CONTINUOUS_STATES; ++j) {
        if (!isfinite(x[j])) {
            gm_log(m, GM_DISCARD, "setContinuousStates: state %s must be finite (got %g); the states are kept", names[j],
                   x[j]);
            return GM_DISCARD;
        }
    }
    if (!(fabs(x[GM_ME_PHASE]) <= GM_ME_PHASE_LIMIT)) {
        gm_log(m, GM_DISCARD, "setContinuousStates: state mesh_phase must be in [-%.17g, %.17g] rad (got %g); the "
               "states are kept", GM_ME_PHASE_LIMIT, GM_ME_PHASE_LIMIT, x[GM_ME_PHASE]);
        return GM_DISCARD;
    }
    {
        double rate = d->mass_model == 1 ? x[GM_ME_VELOCITY] - GM_BASE_RADIUS_GEAR * d->gear_speed : x[GM_ME_VELOCITY];
        if (!isfinite(rate)) {
            gm_log(m, GM_DISCARD, "setContinuousStates: velocity_state %g at gear_speed %g rad/s gives a non-finite dte "
                   "rate; the states are kept", x[GM_ME_VELOCITY], d->gear_speed);
            return GM_DISCARD;
        }
        d->state[GM_DTE_RATE] = rate;
    }
    d->state[GM_DTE] = x[GM_ME_DTE];
    d->state[GM_GEAR_SPEED] = d->gear_speed;
    d->state[GM_PHASE] = x[GM_ME_PHASE];
    d->state[GM_DISSIPATED] = x[GM_ME_DISSIPATED];
    d->state[GM_INPUT_WORK] = x[GM_ME_INPUT_WORK];
    d->state[GM_OUTPUT_WORK] = x[GM_ME_OUTPUT_WORK];
    return GM_OK;
}

/* The value and the ME evaluation of the current point, for a function that reads them. */
static gm_status me_point(gm_model *m, const char *name, size_t n, size_t expected, double *value) {
    gm_status status = me_readable(m, name, n, expected);
    if (status != GM_OK) return status;
    status = gm_me_refresh(m, value);
    if (status > GM_WARNING) return status;
    {
        int j;
        for (j = 0; j < MQ_COUNT; ++j) {
            if (!isfinite(value[j])) {
                gm_log(m, GM_DISCARD, "%.*s: the right-hand side is not finite at t = %g s (the states diverged)",
                       (int)strcspn(name, " ("), name, m->d.state[GM_TIME]);
                return GM_DISCARD;
            }
        }
    }
    return status;
}

gm_status gm_get_derivatives(gm_model *m, double *dx, size_t nx) {
    double value[MQ_COUNT];
    gm_status status = me_point(m, "getDerivatives (number of states)", nx, GM_CONTINUOUS_STATES, value);
    if (status > GM_WARNING) return status;
    dx[GM_ME_DTE] = value[MQ_DTE_RATE];
    dx[GM_ME_VELOCITY] = value[MQ_VELOCITY_RATE];
    dx[GM_ME_PHASE] = value[MQ_PHASE_RATE];
    dx[GM_ME_DISSIPATED] = value[MQ_DISSIPATION];
    dx[GM_ME_INPUT_WORK] = value[MQ_INPUT_POWER];
    dx[GM_ME_OUTPUT_WORK] = value[MQ_OUTPUT_POWER];
    return status;
}

gm_status gm_get_event_indicators(gm_model *m, double *z, size_t nz) {
    double value[MQ_COUNT];
    gm_status status = me_point(m, "getEventIndicators (number of indicators)", nz, GM_EVENT_INDICATORS, value);
    if (status > GM_WARNING) return status;
    z[0] = value[MQ_DRIVE_OVERLAP];
    z[1] = value[MQ_BACK_OVERLAP];
    return status;
}

/* Nominal magnitudes of the states: q the static deflection plus the backlash (at least 1 um), V its
   rate at the natural frequency, 1 rad, 1 J. The solver's absolute tolerances scale with them. */
gm_status gm_get_nominals(gm_model *m, double *nominal, size_t nx) {
    const gm_data *d = &m->d;
    gm_status status = me_readable(m, "getNominalsOfContinuousStates (number of states)", nx, GM_CONTINUOUS_STATES);
    double k0, q_nominal, omega_n;
    if (status != GM_OK) return status;
    k0 = python_fmax(d->coef[0], 1.0);
    q_nominal = python_fmax(1e-6, d->half_backlash + fabs(d->params[GM_LOAD]) / k0);
    omega_n = sqrt(k0 / d->params[GM_MASS]);
    /* a scale: inputs past the range of a double (a torque of 1e308 N.m) leave 1 */
    nominal[GM_ME_DTE] = isfinite(q_nominal) ? q_nominal : 1.0;
    nominal[GM_ME_VELOCITY] = isfinite(omega_n * q_nominal) && omega_n * q_nominal > 0.0 ? omega_n * q_nominal : 1.0;
    nominal[GM_ME_PHASE] = 1.0;
    nominal[GM_ME_DISSIPATED] = 1.0;
    nominal[GM_ME_INPUT_WORK] = 1.0;
    nominal[GM_ME_OUTPUT_WORK] = 1.0;
    return GM_OK;
}

/* The known index of a value reference (KN_*), or -1. */
static int known_index(unsigned int vr) {
    switch (vr) {
    case VR_DTE: return GM_ME_DTE;
    case VR_VELOCITY_STATE: return GM_ME_VELOCITY;
    case VR_MESH_PHASE: return GM_ME_PHASE;
    case VR_MESH_DISSIPATED_ENERGY: return GM_ME_DISSIPATED;
    case VR_INPUT_WORK: return GM_ME_INPUT_WORK;
    case VR_OUTPUT_WORK: return GM_ME_OUTPUT_WORK;
    case VR_PINION_TORQUE: return KN_TORQUE;
    case VR_GEAR_SPEED: return KN_SPEED;
    default: return -1;
    }
}

/* d unknown along seed from me_evaluate's tangent, or 0 with *ok = 0 for a variable that is no unknown. */
static double unknown_tangent(unsigned int vr, const double *seed, const double *tangent, int *ok) {
    *ok = 1;
    switch (vr) {
    case VR_DTE: return seed[GM_ME_DTE];
    case VR_VELOCITY_STATE: return seed[GM_ME_VELOCITY];
    case VR_MESH_PHASE: return seed[GM_ME_PHASE];
    case VR_MESH_DISSIPATED_ENERGY: return seed[GM_ME_DISSIPATED];
    case VR_INPUT_WORK: return seed[GM_ME_INPUT_WORK];
    case VR_OUTPUT_WORK: return seed[GM_ME_OUTPUT_WORK];
    case VR_DTE_RATE: return tangent[MQ_DTE_RATE];
    case VR_DER_VELOCITY_STATE: return tangent[MQ_VELOCITY_RATE];
    case VR_DER_MESH_PHASE: return tangent[MQ_PHASE_RATE];
    case VR_DER_MESH_DISSIPATED_ENERGY: return tangent[MQ_DISSIPATION];
    case VR_DER_INPUT_WORK: return tangent[MQ_INPUT_POWER];
    case VR_DER_OUTPUT_WORK: return tangent[MQ_OUTPUT_POWER];
    case VR_PINION_SPEED: return tangent[MQ_PINION_SPEED];
    case VR_GEAR_TORQUE: return tangent[MQ_GEAR_TORQUE];
    case VR_MESH_FORCE: return tangent[MQ_FORCE];
    case VR_MESH_STIFFNESS: return tangent[MQ_STIFFNESS];
    case VR_MESH_POTENTIAL_ENERGY: return tangent[MQ_POTENTIAL];
    case VR_PINION_KINETIC_ENERGY: return tangent[MQ_KINETIC];
    case VR_MESH_DAMPING: return tangent[MQ_DAMPING];
    case VR_UNLOADED_TRANSMISSION_ERROR: return tangent[MQ_UTE];
    case VR_STATIC_TRANSMISSION_ERROR: return tangent[MQ_STE];
    case VR_GEAR_ANGLE: return seed[GM_ME_PHASE] / GM_TEETH_GEAR;
    case VR_DRIVE_FLANK_OVERLAP: return tangent[MQ_DRIVE_OVERLAP];
    case VR_BACK_FLANK_OVERLAP: return tangent[MQ_BACK_OVERLAP];
    case VR_MESH_FREQUENCY: return GM_TEETH_GEAR * seed[KN_SPEED] / GM_TWO_PI;
    default: *ok = 0; return 0.0;
    }
}

gm_status gm_directional_derivative(gm_model *m, const unsigned int *unknowns, size_t n_unknowns,
                                    const unsigned int *knowns, size_t n_knowns, const double *seed, double *out) {
    double value[MQ_COUNT], tangent[MQ_COUNT], direction[KN_COUNT] = {0.0};
    gm_status status;
    size_t i;
    if (!m->d.model_exchange) {
        gm_log(m, GM_ERROR, "directional derivatives are offered in Model Exchange; this instance was instantiated for "
               "co-simulation");
        return GM_ERROR;
    }
    for (i = 0; i < n_knowns; ++i) {
        int k = known_index(knowns[i]);
        if (k < 0) {
            gm_log(m, GM_ERROR, "getDirectionalDerivative: value reference %u is not a known (a continuous state, "
                   "pinion_torque or gear_speed)", knowns[i]);
            return GM_ERROR;
        }
        if (!isfinite(seed[i])) {
            gm_log(m, GM_ERROR, "getDirectionalDerivative: the seed of value reference %u must be finite (got %g)",
                   knowns[i], seed[i]);
            return GM_ERROR;
        }
        direction[k] += seed[i];
    }
    status = me_point(m, "getDirectionalDerivative", 0, 0, value);
    if (status > GM_WARNING) return status;
    gm_me_evaluate(&m->d, direction, value, tangent);
    for (i = 0; i < n_unknowns; ++i) {
        int ok;
        out[i] = unknown_tangent(unknowns[i], direction, tangent, &ok);
        if (!ok) {
            gm_log(m, GM_ERROR, "getDirectionalDerivative: value reference %u is not an unknown (a derivative, an "
                   "output or a state) with a derivative", unknowns[i]);
            return GM_ERROR;
        }
    }
    return status;
}
