/*
 * companion.h - the motor, load and shaft companions of gear-fmu's native runtime.
 *
 * A companion is a small mechanical FMU whose variables are all Reals: parameters (fixed before
 * initialisation), inputs and outputs, each at the index of its value reference. companion.c holds
 * the instance (state machine, access by value reference, FMU states) behind gm_model.h, so the
 * mesh's own FMI wrappers serve it unchanged; one physics file per companion (motor.c, load.c,
 * shaft.c) gives the equations. The Python twins are the modules of gear_fmu/companions, operation for
 * operation (tests/test_companions.py compares them bit for bit).
 *
 * config.h, generated per companion by gear_fmu.export.companion_export, names the model and its token
 * and lists the variables: CP_VARIABLES, VR_<NAME>, and the initialisers CP_NAMES, CP_CAUSALITIES,
 * CP_STARTS.
 */
#ifndef COMPANION_H
#define COMPANION_H

#include "config.h"

/* Model Exchange (gm_model.h): CP_STATES continuous states (config.h: CP_STATE_VRS, and each one's
   derivative variable CP_DERIVATIVE_VRS), no event indicators; time events from cp_event. */
#define GM_MODEL_EXCHANGE 1
#define GM_CONTINUOUS_STATES CP_STATES
#define GM_EVENT_INDICATORS 0
/* Co-simulation with input derivatives (orders 1 and 2) on every input (companion.c's ramp_step). */
#define GM_INPUT_DERIVATIVES 1

#include "gm_model.h"

enum { GM_TIME = 0, GM_STATE_SIZE = 1 };
enum { CP_PARAMETER = 0, CP_INPUT = 1, CP_OUTPUT = 2, CP_LOCAL = 3 };
#define CP_INTERNAL 2 /* hidden states of a companion (the shaft's twist, the load's step flag in ME) */

typedef struct {
    gm_phase phase;
    double start_time;                /* [s] */
    double state[GM_STATE_SIZE];      /* state[GM_TIME]: the time reached [s] */
    double value[CP_VARIABLES];       /* every variable, by value reference (SI units) */
    double internal[CP_INTERNAL];
    double rate[CP_VARIABLES];        /* an input's first derivative over the next doStep (0: held) */
    double accel[CP_VARIABLES];       /* and its second derivative */
    int model_exchange;               /* 1: the host integrates the states */
    int event_mode;                   /* Model Exchange: 1 in event mode */
} gm_data;

struct gm_model {
    gm_data d;
    gm_logger logger;
    void *log_context;
};

/* The serialised state's format (gm_state.c) and the check of deserialised data (companion.c). */
#define GM_SERIAL_MAGIC "GEARCMP"
#define GM_SERIAL_VERSION 3u /* 2: Model Exchange; 3: input derivatives */
GM_HIDDEN_BEGIN
int gm_data_problem(const gm_data *d, char *message, size_t size);

/* What each companion's physics file provides. */
/* The states at exitInitializationMode, from the parameters. */
void cp_initialize(gm_data *d);
/* Write the first problem with the parameters into message; 0 when they are valid. */
int cp_parameter_problem(const gm_data *d, char *message, size_t size);
/* Advance the held inputs over [t, t + h]; 0, or -1 when the result is not finite (nothing written). */
int cp_step(gm_data *d, double t, double h);
/* An output's value now (from the states and the inputs). */
double cp_output(const gm_data *d, unsigned int vr);
/* Model Exchange: the CP_STATES states into x, from x, their rates at time t [s] into dx (with the
   discrete states as they are), and the event iteration at time t: the discrete states, and the next
   time event [s] (NaN: none). */
void cp_get_states(const gm_data *d, double *x);
void cp_set_states(gm_data *d, const double *x);
void cp_rates(const gm_data *d, double t, double *dx);
double cp_event(gm_data *d, double t);
GM_HIDDEN_END

#endif
