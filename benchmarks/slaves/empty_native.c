/*
 * empty_native.c - the floor for benchmarks/bench_fmu.py: the gearmesh.h model API with a step
 * that does nothing. Compiled with the native runtime's own fmi2Functions.c, config.h and flags in
 * place of gearmesh.c, so the difference to the real FMU is the physics alone.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gearmesh.h"

#define N_VALUES 32

/* The variables live in the state vector's spare room: the first N_VALUES doubles of gm_data. */
static double *values(gm_model *m) { return (double *)(void *)&m->d; }

void gm_log(const gm_model *m, gm_status status, const char *format, ...) {
    if (m != NULL && m->logger != NULL) m->logger(m->log_context, status, format);
}

void gm_instantiate(gm_model *m, gm_logger logger, void *log_context) {
    memset(&m->d, 0, sizeof m->d);
    m->logger = logger;
    m->log_context = log_context;
}

void gm_reset(gm_model *m) { gm_instantiate(m, m->logger, m->log_context); }

gm_status gm_enter_initialization(gm_model *m, double start_time) {
    (void)m, (void)start_time;
    return GM_OK;
}

gm_status gm_exit_initialization(gm_model *m) {
    (void)m;
    return GM_OK;
}

gm_status gm_terminate(gm_model *m) {
    (void)m;
    return GM_OK;
}

gm_status gm_do_step(gm_model *m, double current_time, double step_size, double *last_time) {
    (void)m;
    *last_time = current_time + step_size;
    return GM_OK;
}

static gm_status get(gm_model *m, unsigned int vr, double *value) {
    if (vr >= N_VALUES) return GM_ERROR;
    *value = values(m)[vr];
    return GM_OK;
}

static gm_status set(gm_model *m, unsigned int vr, double value) {
    if (vr >= N_VALUES) return GM_ERROR;
    values(m)[vr] = value;
    return GM_OK;
}

gm_status gm_get_real(gm_model *m, unsigned int vr, double *value) { return get(m, vr, value); }

gm_status gm_get_integer(gm_model *m, unsigned int vr, int *value) {
    double v = 0.0;
    gm_status s = get(m, vr, &v);
    *value = (int)v;
    return s;
}

gm_status gm_get_boolean(gm_model *m, unsigned int vr, int *value) { return gm_get_integer(m, vr, value); }
gm_status gm_set_real(gm_model *m, unsigned int vr, double value) { return set(m, vr, value); }
gm_status gm_set_integer(gm_model *m, unsigned int vr, int value) { return set(m, vr, (double)value); }
gm_status gm_set_boolean(gm_model *m, unsigned int vr, int value) { return set(m, vr, (double)value); }

size_t gm_serialized_size(void) { return sizeof(gm_data); }

gm_status gm_state_save(const gm_model *m, void **state) {
    if (state == NULL) return GM_ERROR;
    if (*state == NULL) *state = malloc(sizeof(gm_data));
    if (*state == NULL) return GM_ERROR;
    memcpy(*state, &m->d, sizeof m->d);
    return GM_OK;
}

gm_status gm_state_restore(gm_model *m, const void *state) {
    if (state == NULL) return GM_ERROR;
    memcpy(&m->d, state, sizeof m->d);
    return GM_OK;
}

void gm_state_free(void *state) { free(state); }

gm_status gm_state_serialize(const gm_model *m, const void *state, unsigned char *out, size_t size) {
    (void)m;
    if (state == NULL || size < sizeof(gm_data)) return GM_ERROR;
    memcpy(out, state, sizeof(gm_data));
    return GM_OK;
}

gm_status gm_state_deserialize(gm_model *m, const unsigned char *in, size_t size, void **state) {
    gm_model reader = *m;
    if (size != sizeof(gm_data)) return GM_ERROR;
    memcpy(&reader.d, in, sizeof reader.d);
    return gm_state_save(&reader, state);
}

/* Model Exchange (gearmesh.h offers it): states and derivatives of nothing, the floor of an ME host. */
void gm_use_model_exchange(gm_model *m) { (void)m; }

gm_status gm_enter_event_mode(gm_model *m) {
    (void)m;
    return GM_OK;
}

gm_status gm_update_discrete_states(gm_model *m, int *values_changed, double *next_event_time) {
    (void)m;
    *values_changed = 0;
    *next_event_time = NAN;
    return GM_OK;
}

gm_status gm_enter_continuous_time_mode(gm_model *m) {
    (void)m;
    return GM_OK;
}

gm_status gm_completed_integrator_step(gm_model *m, int *enter_event_mode) {
    (void)m;
    *enter_event_mode = 0;
    return GM_OK;
}

gm_status gm_set_time(gm_model *m, double time) {
    (void)m, (void)time;
    return GM_OK;
}

static gm_status zeros(double *x, size_t n) {
    size_t i;
    for (i = 0; i < n; ++i) x[i] = 0.0;
    return GM_OK;
}

gm_status gm_get_continuous_states(gm_model *m, double *x, size_t nx) {
    (void)m;
    return zeros(x, nx);
}

gm_status gm_set_continuous_states(gm_model *m, const double *x, size_t nx) {
    (void)m, (void)x, (void)nx;
    return GM_OK;
}

gm_status gm_get_derivatives(gm_model *m, double *dx, size_t nx) {
    (void)m;
    return zeros(dx, nx);
}

gm_status gm_get_event_indicators(gm_model *m, double *z, size_t nz) {
    (void)m;
    return zeros(z, nz);
}

gm_status gm_get_nominals(gm_model *m, double *nominal, size_t nx) {
    size_t i;
    (void)m;
    for (i = 0; i < nx; ++i) nominal[i] = 1.0;
    return GM_OK;
}

gm_status gm_directional_derivative(gm_model *m, const unsigned int *unknowns, size_t n_unknowns,
                                    const unsigned int *knowns, size_t n_knowns, const double *seed, double *out) {
    (void)m, (void)unknowns, (void)knowns, (void)n_knowns, (void)seed;
    return zeros(out, n_unknowns);
}

gm_status gm_set_input_derivative(gm_model *m, unsigned int vr, int order, double value) {
    (void)m, (void)vr, (void)order, (void)value;
    return GM_OK;
}
