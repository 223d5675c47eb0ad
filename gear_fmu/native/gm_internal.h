/*
 * gm_internal.h - what the files of the gear-mesh model share among themselves and with no one else:
 * the kernel (gm_kernel.h), the functions one file calls in another, and Python's min, max and
 * modulo, which the instance logic of gear_fmu/runtime/slave.py uses and the C code follows bit for
 * bit. Not an interface: the FMI wrappers see gm_model.h only. gm_names.h gives each of these
 * functions the FMU's own name, as it does the interface's.
 *
 * The model's files (the same code as one file, split by job; gear_fmu.export.native_export's
 * MODEL_UNITS), each calling only those above it in this list: gm_tables.c the tables; gearmesh.c
 * the instance and its inputs; gm_exchange.c Model Exchange; gm_step.c the co-simulation step,
 * with and without input derivatives; gm_variables.c the variables; gm_validate.c the check of a
 * restored state; gm_state.c the life cycle and FMU states every model shares.
 */
#ifndef GM_INTERNAL_H
#define GM_INTERNAL_H

#include <stddef.h>

#include "gm_kernel.h"

#define GM_MAX_SUBSTEPS_PER_CALL 2000000.0

/* The largest |mesh phase| [rad] a Model Exchange state may hold: 1e12 rad, where the spacing of
   doubles (1.2e-4 rad) approaches the excitation's detail. A step event takes the whole periods off
   the phase at the first wrap, but a solver's trial stages may go far beyond before it rejects the
   step (scipy's RK45 tried 4.9e6 rad in the drivetrain's run-up), so the limit is not a few wraps;
   knot_interval keeps its index in the table for any finite phase. */
#define GM_ME_PHASE_LIMIT 1e12

static GM_UNUSED double python_fmax(double a, double b) { return b > a ? b : a; } /* Python's max(a, b) */
static GM_UNUSED double python_fmin(double a, double b) { return b < a ? b : a; } /* Python's min(a, b) */

/* Python's float modulo: the result takes the sign of the divisor. */
static GM_UNUSED double python_mod(double x, double y) {
    double r = fmod(x, y);
    if (r != 0.0) {
        if ((y < 0.0) != (r < 0.0)) r += y;
    } else {
        r = copysign(0.0, y);
    }
    return r;
}

/* The quantities of me_evaluate. */
enum { MQ_DTE_RATE = 0, MQ_VELOCITY_RATE, MQ_PHASE_RATE, MQ_DISSIPATION, MQ_INPUT_POWER, MQ_OUTPUT_POWER,
       MQ_PINION_SPEED, MQ_GEAR_TORQUE, MQ_FORCE, MQ_STIFFNESS, MQ_POTENTIAL, MQ_KINETIC, MQ_DAMPING, MQ_UTE,
       MQ_STE, MQ_DRIVE_OVERLAP, MQ_BACK_OVERLAP, MQ_DEFLECTION, MQ_DEFLECTION_RATE, MQ_COUNT };
/* The knowns of a directional derivative: the continuous states (GM_ME_*), then the two inputs. */
enum { KN_TORQUE = GM_CONTINUOUS_STATES, KN_SPEED, KN_COUNT };

GM_HIDDEN_BEGIN
/* gearmesh.c, the instance */
/* Outputs before the first step are calculated from the current parameters and inputs. */
gm_status gm_refresh_calculated(gm_model *m);
/* The inputs of the step ahead (co-simulation) or of the point the solver asks for (Model Exchange):
   Error for one that is not finite (refusal names the consequence), else the coefficients of a new
   torque and the phase rate of the gear speed. */
gm_status gm_take_inputs(gm_model *m, const char *refusal);
/* Hold the set gear speed in the state (with the pinion mass model, the jump of q' it makes). */
void gm_hold_gear_speed(gm_data *d);
/* w_p = (R_bg w_g + q') / R_bp [rad/s]; the pinion model uses the gear speed its state was integrated with. */
double gm_pinion_speed(const gm_data *d);
/* The hunting table of the instance's ETC setting, or NULL for a one-cycle FMU. */
const double *gm_knots_of(const gm_data *d);
/* A table row (GM_TABLE_HARMONICS harmonics) cut to the instance's n harmonics in coef's layout, epsilon's
   block zeroed without the unloaded error (the paper's Eq. 3.7) (slave.py's _load_coefficients). */
void gm_select_harmonics(double *buffer, int n, int unloaded_error_enabled, double *coef);
/* Interpolate K0, a_n, b_n at |T| and set damping and load; returns the clamp flag. */
int gm_load_coefficients(gm_data *d, double torque);
/* Sub-step limit from the natural frequency, 1 / (steps_per_cycle f_n) [s]. */
double gm_fn_step_of(const gm_data *d, double k0);
double gm_fn_limited_step(const gm_data *d);
/* Write the first problem with the parameters into message; returns 0 when they are valid. */
int gm_parameter_problem(const gm_data *d, char *message, size_t size);
/* The initial state from the current parameters and inputs (valid ones). */
void gm_initialize_state(gm_data *d);
/* The coefficients of torque T, with the clamp notice of take_inputs (once per excursion above the table). */
gm_status gm_torque_coefficients(gm_model *m, double torque);
/* take_inputs, then hold_gear_speed: the inputs as a step starts from them (Model Exchange's points,
   co-simulation's outputs read after a new input). */
gm_status gm_sync_inputs(gm_model *m, const char *refusal);
/* Co-simulation's direct feedthrough, the one Model Exchange has (and the one ModelStructure
   declares for both): an output read after a new pinion_torque or gear_speed, before the next
   doStep, is the output at the current state with the new inputs, as doStep would start from it.
   The inputs are taken as doStep takes them (the coefficients of the new torque; with the pinion
   mass model, the jump q' = R_bp w_p - R_bg w_g of a new gear speed, w_p being the state), and the
   outputs are stored as initialisation stores them. Error, and the last step's outputs kept, for an
   input that is not finite. The next doStep then finds its inputs taken, so its result is the same
   bit for bit whether or not the outputs were read in between (slave.py's _feed_through). */
gm_status gm_cs_feed_through(gm_model *m);

/* gm_exchange.c, Model Exchange */
/* The velocity state V [m/s] of the instance's state (q' and the gear speed its state holds). */
double gm_velocity_state(const gm_data *d);
/* The right-hand side, the outputs and the event indicators (value[MQ_*]) at the instance's state,
   with the coefficients and parameters of the torque d->last_torque and the gear speed
   d->state[GM_GEAR_SPEED]; with seed (over KN_*), their derivatives along it in tangent[MQ_*]. */
void gm_me_evaluate(const gm_data *d, const double *seed, double *value, double *tangent);
/* me_sync, then me_evaluate without a seed, the outputs stored in the state as advance stores them. */
gm_status gm_me_refresh(gm_model *m, double *value);

/* gm_variables.c, the variables */
gm_status gm_unknown(const gm_model *m, const char *type, unsigned int vr);
/* May a variable of this kind be set now? Logs and returns GM_ERROR when not. */
gm_status gm_settable(const gm_model *m, const char *name, int is_parameter);
GM_HIDDEN_END

#endif
