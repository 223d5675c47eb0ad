/*
 * gearmesh.c - the instance of the native gear-mesh FMU: its parameters and their checks, the
 * coefficients of a torque, initialisation, the inputs a step or a point takes, and co-simulation's
 * direct feedthrough.
 *
 * The integrator is gear_fmu/runtime/kernel.py written in C, operation for operation, and the
 * instance logic is gear_fmu/runtime/slave.py's: the same coefficient interpolation, sub-step rule,
 * static start and messages. tests/test_native.py checks the two runtimes against each other and
 * tests/test_dynamics.py checks the algorithm against an independent solver. The kernel is
 * gm_kernel.h; the other jobs of the model have files of their own (gm_internal.h lists them).
 *
 * Equation (Zheng et al. 2022, Eqs. 3.6-3.8), SI units:
 *
 *     m q'' + c (q' - epsilon') + K_m(x) N(q - epsilon(x)) = W,   W = T / R_bp,   x' = z_g omega_g,
 *     K_m(x) = K0 + sum_n (a_n cos n x + b_n sin n x),    c = 2 zeta sqrt(m_c K0),
 *     epsilon(x) = e_0 + sum_n (e_n cos n x + f_n sin n x)  (integrated on u = q - epsilon: kernel.py),
 *
 * m = m_e (mass_model 0, the paper's) or J_p / R_bp^2 (mass_model 1, the FMU holds the pinion; see
 * slave.py for the port semantics), m_c = m_e of the bodies or m (damping_reference 0 or 1),
 *
 * with N the dead zone of half-width b: q - b (drive flank, contact +1), 0 (apart, 0), q + b (back
 * flank, -1). K0, a_n, b_n are interpolated linearly in |T| on the build's torque grid.
 */
#include "gm_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The mass the kernel integrates [kg]: m_e (paper) or J_p / R_bp^2 (pinion), J_p with the extra inertia. */
static double integrated_mass(const gm_data *d) {
    double jp = GM_PINION_INERTIA + d->extra_pinion_inertia;
    double rp = GM_BASE_RADIUS_PINION, rg = GM_BASE_RADIUS_GEAR, jg = GM_GEAR_INERTIA;
    if (d->mass_model == 1) return jp / (rp * rp);
    if (d->extra_pinion_inertia == 0.0) return GM_EQUIVALENT_MASS; /* the table's m_e, bit for bit */
    return jp * jg / (jg * rp * rp + jp * rg * rg);
}

/* w_p = (R_bg w_g + q') / R_bp [rad/s]; the pinion model uses the gear speed its state was integrated with. */
double gm_pinion_speed(const gm_data *d) {
    double speed = d->mass_model == 1 ? d->state[GM_GEAR_SPEED] : d->gear_speed;
    return (GM_BASE_RADIUS_GEAR * speed + d->state[GM_DTE_RATE]) / GM_BASE_RADIUS_PINION;
}


/* The hunting table of the instance's ETC setting, or NULL for a one-cycle FMU. */
const double *gm_knots_of(const gm_data *d) {
    return gm_hunting_knots(d->etc_enabled);
}

/* A table row (GM_TABLE_HARMONICS harmonics) cut to the instance's n harmonics in coef's layout, epsilon's
   block zeroed without the unloaded error (the paper's Eq. 3.7) (slave.py's _load_coefficients). */
void gm_select_harmonics(double *buffer, int n, int unloaded_error_enabled, double *coef) {
    int block, j;
    if (!unloaded_error_enabled) {
        for (j = 2 * GM_TABLE_HARMONICS + 1; j < GM_COEF_SIZE; ++j) buffer[j] = 0.0;
    }
    for (block = 0; block < 2; ++block) { /* K_m, then epsilon */
        int src = block * (2 * GM_TABLE_HARMONICS + 1), dst = block * (2 * n + 1);
        coef[dst] = buffer[src];
        for (j = 1; j <= n; ++j) {
            coef[dst + j] = buffer[src + j];
            coef[dst + n + j] = buffer[src + GM_TABLE_HARMONICS + j];
        }
    }
}

/* Interpolate K0, a_n, b_n at |T| and set damping and load; returns the clamp flag. */
int gm_load_coefficients(gm_data *d, double torque) {
    double buffer[GM_COEF_SIZE];
    int n = d->harmonics;
    int flag = interpolate(gm_coefficient_table(d->etc_enabled), fabs(torque), buffer);
    double *p = d->params;
    gm_select_harmonics(buffer, n, d->unloaded_error_enabled, d->coef);
    {
        double mass = integrated_mass(d);
        double reference = d->damping_reference == 1 ? mass : GM_EQUIVALENT_MASS;
        p[GM_MASS] = mass;
        p[GM_DAMPING] = 2.0 * d->damping_ratio * sqrt(reference * python_fmax(d->coef[0], 0.0));
    }
    p[GM_LOAD] = torque / GM_BASE_RADIUS_PINION;
    p[GM_HALF_BACKLASH] = d->half_backlash;
    p[GM_DAMP_APART] = d->damping_when_apart ? 1.0 : 0.0;
#if GM_HUNTING_KNOTS > 0
    { /* the hunting table of this ETC setting, blended in |T| as coef is (slave.py) */
        int row;
        double weight;
        torque_bracket(fabs(torque), &row, &weight);
        p[GM_KNOT_COUNT] = (double)GM_HUNTING_KNOTS;
        p[GM_KNOT_RATE] = GM_KNOTS_PER_CYCLE / GM_TWO_PI;
        p[GM_PERIOD] = GM_TWO_PI * GM_HUNTING_CYCLES;
        p[GM_KNOT_ROW] = (double)row;
        p[GM_KNOT_WEIGHT] = weight;
        p[GM_KNOT_EPSILON] = d->unloaded_error_enabled ? 1.0 : 0.0;
    }
#else
    p[GM_KNOT_COUNT] = 0.0; /* the Fourier path: every knot entry has its one value */
    p[GM_KNOT_RATE] = 0.0;
    p[GM_PERIOD] = GM_TWO_PI;
    p[GM_KNOT_ROW] = 0.0;
    p[GM_KNOT_WEIGHT] = 0.0;
    p[GM_KNOT_EPSILON] = 0.0;
#endif
    d->last_torque = torque;
    return flag;
}

/* Sub-step limit from the natural frequency, 1 / (steps_per_cycle f_n) [s]. */
double gm_fn_step_of(const gm_data *d, double k0) {
    double fn = sqrt(python_fmax(k0, 1.0) / d->params[GM_MASS]) / GM_TWO_PI;
    return 1.0 / (d->steps_per_cycle * fn);
}

double gm_fn_limited_step(const gm_data *d) { return gm_fn_step_of(d, d->coef[0]); }

/* Write the first problem with the parameters into message; returns 0 when they are valid. */
int gm_parameter_problem(const gm_data *d, char *message, size_t size) {
    const double backlash_max = 0.1 * GM_MODULE;
    if (!(isfinite(d->damping_ratio) && 0.0 <= d->damping_ratio && d->damping_ratio < 1.0)) {
        snprintf(message, size, "damping_ratio must be in [0, 1) (got %.17g)", d->damping_ratio);
    } else if (!(isfinite(d->half_backlash) && 0.0 <= d->half_backlash && d->half_backlash <= backlash_max)) {
        snprintf(message, size, "half_backlash must be in [0, %g] m (got %.17g)", backlash_max, d->half_backlash);
#if GM_LOOSE_WITHOUT_ETC > 0
    } else if (!d->etc_enabled) {
        snprintf(message, size,
                 "etc_enabled = false is not available in this FMU: without extended contact no tooth pair carries "
                 "the load at %d of the hunting period's positions (a spall in single contact); keep it true",
                 GM_LOOSE_WITHOUT_ETC);
#endif
#if GM_HUNTING_KNOTS > 0
    } else if (d->harmonics != GM_TABLE_HARMONICS) {
        snprintf(message, size,
                 "harmonics must be %d in a hunting-period FMU (its tables hold mesh orders up to %d, fixed at build "
                 "time) (got %d)",
                 GM_TABLE_HARMONICS, GM_TABLE_HARMONICS, d->harmonics);
#endif
    } else if (!(1 <= d->harmonics && d->harmonics <= GM_TABLE_HARMONICS)) {
        snprintf(message, size, "harmonics must be in [1, %d] (got %d)", GM_TABLE_HARMONICS, d->harmonics);
    } else if (!(8 <= d->steps_per_cycle && d->steps_per_cycle <= 4096)) {
        snprintf(message, size, "steps_per_cycle must be in [8, 4096] (got %d)", d->steps_per_cycle);
    } else if (!(d->mass_model == 0 || d->mass_model == 1)) {
        snprintf(message, size, "mass_model must be 0 (paper) or 1 (pinion) (got %d)", d->mass_model);
    } else if (!(d->damping_reference == 0 || d->damping_reference == 1)) {
        snprintf(message, size, "damping_reference must be 0 (pair) or 1 (integrated mass) (got %d)", d->damping_reference);
    } else if (!(isfinite(d->extra_pinion_inertia) && 0.0 <= d->extra_pinion_inertia && d->extra_pinion_inertia <= 1000.0)) {
        snprintf(message, size, "extra_pinion_inertia must be in [0, 1000] kg.m2 (got %.17g)", d->extra_pinion_inertia);
    } else if (!isfinite(d->initial_dte)) {
        snprintf(message, size, "initial_dte must be finite (got %g)", d->initial_dte);
    } else if (!isfinite(d->initial_dte_rate)) {
        snprintf(message, size, "initial_dte_rate must be finite (got %g)", d->initial_dte_rate);
    } else if (!isfinite(d->initial_mesh_phase)) {
        snprintf(message, size, "initial_mesh_phase must be finite (got %g)", d->initial_mesh_phase);
    } else if (!isfinite(d->pinion_torque)) {
        snprintf(message, size, "pinion_torque must be finite (got %g)", d->pinion_torque);
    } else if (!isfinite(d->gear_speed)) {
        snprintf(message, size, "gear_speed must be finite (got %g)", d->gear_speed);
    } else {
        return 0;
    }
    return 1;
}

/* The initial state from the current parameters and inputs (valid ones). */
void gm_initialize_state(gm_data *d) {
    double *s = d->state;
    int n = d->harmonics, j;
    double b = d->half_backlash, rate, k, e, de;
    for (j = 0; j < GM_COEF_SIZE; ++j) d->coef[j] = 0.0;
    d->active_harmonics = n;
    d->clamp = gm_load_coefficients(d, d->pinion_torque);
    for (j = 0; j < GM_STATE_SIZE; ++j) s[j] = 0.0;
    s[GM_PHASE] = python_mod(d->initial_mesh_phase, d->params[GM_PERIOD]);
    d->gear_angle = 0.0;
    d->phase_offset = -s[GM_PHASE];
    rate = GM_TEETH_GEAR * d->gear_speed;
    d->params[GM_PHASE_RATE] = rate;
    mesh_at(d->coef, n, d->params, gm_knots_of(d), s[GM_PHASE], &k, &e, &de);
    if (d->static_start) { /* the quasi-static state: u = s b + W / K_m, u' = 0 */
        double load = d->params[GM_LOAD];
        s[GM_DTE] = load != 0.0 ? e + (copysign(b, load) + load / k) : e;
        s[GM_DTE_RATE] = rate * de;
    } else {
        s[GM_DTE] = d->initial_dte;
        s[GM_DTE_RATE] = d->initial_dte_rate;
    }
    s[GM_CONTACT] = (double)contact_state(s[GM_DTE] - e, b);
    s[GM_GEAR_SPEED] = d->gear_speed;
    outputs(s, d->coef, n, d->params, gm_knots_of(d));
}

/* |T| above the table's last torque: the harmonics of that torque are held, which understates the
   extended contact of a heavier load; a notice with status OK, once per excursion, so a strict
   master runs on (see slave.py's _note_clamp). Below the first torque (a start from rest, a load
   reversal through zero) the first point's coefficients hold quietly. */
static void note_clamp(const gm_model *m, double torque) {
    gm_log(m, GM_OK,
           "pinion_torque |T| = %.17g N.m is above the stiffness table [%.17g, %.17g] N.m: the stiffness harmonics "
           "of %.17g N.m are held (the load itself is applied in full); rebuild with a wider --torque-range",
           fabs(torque), gm_torque_grid()[0], gm_torque_grid()[GM_TORQUE_POINTS - 1], gm_torque_grid()[GM_TORQUE_POINTS - 1]);
}

void gm_instantiate(gm_model *m, gm_logger logger, void *log_context) {
    gm_data *d = &m->d;
    memset(d, 0, sizeof *d);
    m->logger = logger;
    m->log_context = log_context;
    d->phase = GM_INSTANTIATED;
    d->pinion_torque = GM_START_PINION_TORQUE;
    d->gear_speed = GM_START_GEAR_SPEED;
    d->damping_ratio = GM_START_DAMPING_RATIO;
    d->half_backlash = GM_START_HALF_BACKLASH;
    d->etc_enabled = GM_START_ETC_ENABLED;
    d->unloaded_error_enabled = GM_START_UNLOADED_ERROR_ENABLED;
    d->damping_when_apart = GM_START_DAMPING_WHEN_APART;
    d->harmonics = GM_START_HARMONICS;
    d->steps_per_cycle = GM_START_STEPS_PER_CYCLE;
    d->static_start = GM_START_STATIC_START;
    d->initial_dte = GM_START_INITIAL_DTE;
    d->initial_dte_rate = GM_START_INITIAL_DTE_RATE;
    d->initial_mesh_phase = GM_START_INITIAL_MESH_PHASE;
    d->mass_model = GM_START_MASS_MODEL;
    d->damping_reference = GM_START_DAMPING_REFERENCE;
    d->extra_pinion_inertia = GM_START_EXTRA_PINION_INERTIA;
    gm_initialize_state(d);
    d->fn_step = gm_fn_limited_step(d);
}

void gm_reset(gm_model *m) {
    int model_exchange = m->d.model_exchange; /* the interface of the instance outlives a reset */
    gm_instantiate(m, m->logger, m->log_context);
    m->d.model_exchange = model_exchange;
}

gm_status gm_exit_initialization(gm_model *m) {
    gm_data *d = &m->d;
    char problem[512];
    if (d->phase != GM_INITIALIZATION) {
        gm_log(m, GM_ERROR, "exitInitializationMode is only allowed in initialization mode");
        return GM_ERROR;
    }
    if (gm_parameter_problem(d, problem, sizeof problem)) {
        gm_log(m, GM_ERROR, "invalid parameter: %s; the instance stays in initialization mode", problem);
        return GM_ERROR;
    }
    {
        gm_data before = *d;
        int j;
        gm_initialize_state(d);
        for (j = 0; j < GM_STATE_SIZE; ++j) {
            if (!isfinite(d->state[j])) {
                *d = before;
                gm_log(m, GM_ERROR, "the start state is not finite at pinion_torque = %g N.m and gear_speed = %g rad/s "
                       "(the inputs are beyond what the mesh can represent); the instance stays in initialization mode",
                       d->pinion_torque, d->gear_speed);
                return GM_ERROR;
            }
        }
    }
    d->state[GM_TIME] = d->start_time;
    d->fn_step = gm_fn_limited_step(d);
    d->output_torque = d->pinion_torque;
    d->output_speed = d->gear_speed;
    d->phase = GM_STEPPING;
    d->event_mode = d->model_exchange; /* Model Exchange continues in event mode */
    if (d->clamp > 0) note_clamp(m, d->pinion_torque); /* above the table: a notice; below it, quiet */
    return GM_OK;
}

/* The coefficients of torque T, with the clamp notice of take_inputs (once per excursion above the table). */
gm_status gm_torque_coefficients(gm_model *m, double torque) {
    gm_data *d = &m->d;
    int flag = gm_load_coefficients(d, torque);
    if (flag > 0 && d->clamp <= 0) note_clamp(m, torque); /* once per excursion above the table */
    d->clamp = flag;
    d->fn_step = gm_fn_limited_step(d);
    return GM_OK;
}

/* The inputs of the step ahead (co-simulation) or of the point the solver asks for (Model Exchange):
   Error for one that is not finite (refusal names the consequence), the coefficients of a new
   torque with a Warning once per excursion above the table, a notice for a reversed speed, and the
   phase rate and line speed of the gear speed. */
gm_status gm_take_inputs(gm_model *m, const char *refusal) {
    gm_data *d = &m->d;
    double *p = d->params;
    double torque = d->pinion_torque, speed = d->gear_speed;
    gm_status status = GM_OK;
    /* Error, not Discard: no smaller step can take a non-finite input, and a master that retries a
       Discarded step (fmpy does) would retry it forever; the state is kept, so a master that sets a
       finite input, or an FMU state, continues */
    if (!isfinite(torque)) {
        gm_log(m, GM_ERROR, "input pinion_torque must be finite (got %g)%s", torque, refusal);
        return GM_ERROR;
    }
    if (!isfinite(speed)) {
        gm_log(m, GM_ERROR, "input gear_speed must be finite (got %g)%s", speed, refusal);
        return GM_ERROR;
    }
    if (torque != d->last_torque) status = gm_torque_coefficients(m, torque);
    if (speed < 0.0 && !d->warned_reverse) { /* a reversal is normal operation: a notice, status OK */
        d->warned_reverse = 1;
        gm_log(m, GM_OK, "gear_speed is negative: the mesh phase runs backwards (reversed rotation)");
    }
    p[GM_PHASE_RATE] = GM_TEETH_GEAR * speed;
    p[GM_LINE_SPEED] = GM_BASE_RADIUS_GEAR * speed;
    return status;
}

/* Hold the set gear speed in the state, the one the kernel integrates with. With the pinion mass
   model w_p is the state, so a new gear speed changes q' = R_bp w_p - R_bg w_g at once
   (slave.py's _hold_gear_speed). */
void gm_hold_gear_speed(gm_data *d) {
    double speed = d->gear_speed;
    if (d->mass_model == 1 && speed != d->state[GM_GEAR_SPEED]) {
        d->state[GM_DTE_RATE] = d->state[GM_DTE_RATE] - GM_BASE_RADIUS_GEAR * (speed - d->state[GM_GEAR_SPEED]);
    }
    d->state[GM_GEAR_SPEED] = speed;
}

/* take_inputs, then hold_gear_speed: the inputs as a step starts from them (Model Exchange's points,
   co-simulation's outputs read after a new input). */
gm_status gm_sync_inputs(gm_model *m, const char *refusal) {
    gm_status status = gm_take_inputs(m, refusal);
    if (status <= GM_WARNING) gm_hold_gear_speed(&m->d);
    return status;
}

/* Outputs before the first step are calculated from the current parameters and inputs. */
gm_status gm_refresh_calculated(gm_model *m) {
    char problem[512];
    if (m->d.phase >= GM_STEPPING) return GM_OK;
    if (gm_parameter_problem(&m->d, problem, sizeof problem)) {
        gm_log(m, GM_ERROR, "outputs cannot be calculated: invalid parameter: %s", problem);
        return GM_ERROR;
    }
    gm_initialize_state(&m->d);
    m->d.state[GM_TIME] = m->d.start_time;
    return GM_OK;
}

/* Co-simulation's direct feedthrough, the one Model Exchange has (and the one ModelStructure
   declares for both): an output read after a new pinion_torque or gear_speed, before the next
   doStep, is the output at the current state with the new inputs, as doStep would start from it.
   The inputs are taken as doStep takes them (the coefficients of the new torque; with the pinion
   mass model, the jump q' = R_bp w_p - R_bg w_g of a new gear speed, w_p being the state), and the
   outputs are stored as initialisation stores them. Error, and the last step's outputs kept, for an
   input that is not finite. The next doStep then finds its inputs taken, so its result is the same
   bit for bit whether or not the outputs were read in between (slave.py's _feed_through). */
gm_status gm_cs_feed_through(gm_model *m) {
    gm_data *d = &m->d;
    gm_status status = gm_sync_inputs(m, "; the outputs are those of the last step");
    if (status > GM_WARNING) return status;
    outputs(d->state, d->coef, d->active_harmonics, d->params, gm_knots_of(d));
    d->output_torque = d->pinion_torque;
    d->output_speed = d->gear_speed;
    return status;
}
