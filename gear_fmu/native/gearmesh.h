/*
 * gearmesh.h - the spur-gear mesh model of gear-fmu's native runtime.
 *
 * The backlash gear equation of Zheng et al. 2022 (Eqs. 3.6-3.8),
 *
 *     m q'' + c (q' - epsilon') + K_m(x) N(q - epsilon(x)) = T / R_bp,    x' = z_g omega_g,
 *
 * with m = m_e (mass_model 0, the paper's) or J_p / R_bp^2 (mass_model 1: the FMU holds the pinion,
 * the gear speed is held over a communication step and q' jumps with it, omega_p continuous),
 * integrated by the same algorithm as gear_fmu/runtime/kernel.py (RK4 sub-steps that tile the
 * communication step, contact edges |q| = b located on the step's cubic Hermite interpolant), with
 * the instance's variables, their value references and the instance's state machine.
 *
 * This file knows nothing of FMI: fmi2Functions.c and fmi3Functions.c are thin wrappers over it.
 * It knows nothing of a particular gear pair either: config.h (sizes, value references, token) and
 * tables.h (the Fourier tables as constant arrays) are generated per pair by gear_fmu.export.native_export.
 *
 * Portable C99: no global mutable state, so any number of instances of any number of pairs can run
 * in one process, each instance stepped from its own thread.
 */
#ifndef GEARMESH_H
#define GEARMESH_H

#include "config.h"

/* Model Exchange (gm_model.h reads GM_MODEL_EXCHANGE): the continuous states in the order of
   modelDescription.xml's Derivatives, q [m], the velocity state V [m/s] (dq/dt with mass_model 0,
   R_bp w_p with 1), the mesh phase x [rad] and the energy integrals [J]; the event indicators are the
   flanks' overlaps u - b and -u - b [m] at the contact edges (u = q - epsilon). */
#define GM_MODEL_EXCHANGE 1
enum { GM_ME_DTE = 0, GM_ME_VELOCITY, GM_ME_PHASE, GM_ME_DISSIPATED, GM_ME_INPUT_WORK, GM_ME_OUTPUT_WORK,
       GM_CONTINUOUS_STATES };
#define GM_EVENT_INDICATORS 2
/* Co-simulation with first-order input derivatives (fmi2SetRealInputDerivatives, gm_model.h). */
#define GM_INPUT_DERIVATIVES 1

#include "gm_model.h"

/* Layout of the integrator state vector, as in kernel.py. */
enum { GM_TIME = 0, GM_DTE, GM_DTE_RATE, GM_PHASE, GM_CONTACT, GM_STIFFNESS, GM_FORCE,
       GM_DISSIPATED, GM_INPUT_WORK, GM_OUTPUT_WORK, GM_POTENTIAL, GM_GEAR_SPEED, GM_UTE, GM_STE, GM_STATE_SIZE };
/* Layout of the integrator parameter vector, as in kernel.py (the GM_KNOT_* entries place a
   hunting-period FMU's tabulated excitation; GM_KNOT_COUNT 0 selects the Fourier path). */
enum { GM_MASS = 0, GM_DAMPING, GM_LOAD, GM_PHASE_RATE, GM_HALF_BACKLASH, GM_DAMP_APART, GM_MAX_STEP,
       GM_LINE_SPEED, GM_KNOT_COUNT, GM_KNOT_RATE, GM_PERIOD, GM_KNOT_ROW, GM_KNOT_WEIGHT, GM_KNOT_EPSILON,
       GM_PARAM_SIZE };
/* Per knot of a hunting table: K_m, h K_m', epsilon, h epsilon', h^2 epsilon'' (kernel.py's KNOT_VALUES). */
#define GM_KNOT_VALUES 5
#define GM_KNOT_CACHE 15

/* K0, K_n cos, K_n sin, then epsilon's e_0, e_n, f_n (kernel.py's layout) */
#define GM_COEF_SIZE (4 * GM_TABLE_HARMONICS + 2)

/* Everything an FMU state holds: plain data, copied as a whole by gm_get_state / gm_set_state. */
typedef struct {
    gm_phase phase;
    /* inputs */
    double pinion_torque;          /* T [N m] */
    double gear_speed;             /* omega_g [rad/s] */
    /* parameters */
    double damping_ratio;          /* zeta [-] */
    double half_backlash;          /* b [m] */
    int etc_enabled;
    int unloaded_error_enabled;    /* 0: epsilon = 0 (the paper's Eq. 3.7) */
    int damping_when_apart;
    int harmonics;                 /* N used, 1..GM_TABLE_HARMONICS */
    int steps_per_cycle;
    int static_start;
    double initial_dte;            /* [m] */
    double initial_dte_rate;       /* [m/s] */
    double initial_mesh_phase;     /* [rad] */
    int mass_model;                /* 0 paper (m_e), 1 pinion (J_p / R_bp^2, the FMU holds the pinion) */
    int damping_reference;         /* 0 the pair's m_e, 1 the integrated mass */
    double extra_pinion_inertia;   /* [kg m^2] */
    /* integrator */
    double start_time;             /* [s] */
    double state[GM_STATE_SIZE];
    double params[GM_PARAM_SIZE];
    double coef[GM_COEF_SIZE];     /* K0, a_1..a_N, b_1..b_N, e_0, e_1..e_N, f_1..f_N of the active N */
    int active_harmonics;
    int clamp;                     /* -1 / +1 while |T| lies below / above the table, else 0 */
    int warned_reverse;
    double last_torque;            /* T the coefficients were interpolated at [N m] (NaN: none) */
    double fn_step;                /* sub-step limit from f_n [s] */
    int model_exchange;            /* 1: the host integrates the states (Model Exchange), 0: doStep */
    int event_mode;                /* Model Exchange: 1 in event mode, 0 in continuous-time mode */
    double torque_rate;            /* dT/dt over the next step only [N m/s] (0: T held) */
    double speed_rate;             /* d w_g / dt over the next step only [rad/s^2] (0: w_g held) */
    double torque_accel;           /* d2T/dt2 over the next step only [N m/s^2] (0: a ramp or held) */
    double speed_accel;            /* d2 w_g / dt2 over the next step only [rad/s^3] */
    double output_torque;          /* co-simulation: the pinion_torque and gear_speed set when the outputs */
    double output_speed;           /* were last computed [N m], [rad/s]; a new value brings them up to date */
    double gear_angle;             /* co-simulation: theta_g since t = 0, the accepted steps' int w_g dt [rad] */
    double phase_offset;           /* Model Exchange: the whole periods wrapped off the phase state, less its
                                      initial value, so that theta_g = (x + phase_offset) / z_g [rad] */
} gm_data;

struct gm_model {
    gm_data d;
    gm_logger logger;
    void *log_context;
};

/* The serialised state's format (gm_state.c) and the check of deserialised data (gearmesh.c). */
#define GM_SERIAL_MAGIC "GEARFMU"
#define GM_SERIAL_VERSION 8u /* 3: the unloaded transmission error; 4: the hunting-period knots; 5: Model Exchange,
                                 input derivatives; 6: second-order input derivatives; 7: the inputs of the outputs;
                                 8: the gear angle */
GM_HIDDEN_BEGIN
int gm_data_problem(const gm_data *d, char *message, size_t size);
GM_HIDDEN_END

#endif
