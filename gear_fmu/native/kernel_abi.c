/*
 * kernel_abi.c - the native FMU's integrator kernel (gm_kernel.h) as a plain shared library for the
 * PythonFMU slave, linked with gm_tables.c.
 *
 * gm_kernel.h holds gear_fmu/runtime/kernel.py written in C, operation for operation (tests/test_native.py
 * checks the two bit for bit). This file exports that kernel with the Python kernel's calling
 * convention (state, coefficients, harmonics, parameters as flat double arrays; the layouts of
 * gearmesh.h), so the PythonFMU slave can call it through ctypes instead of compiling kernel.py with
 * numba in every process: start-up drops from a numba import and compile (or cache load) to a dlopen.
 * gear_fmu.export.build compiles it with the pair's config.h and tables.h into the FMU's resources; the slave
 * falls back to kernel.py (numba or interpreted) when the library does not load on the host.
 */
#include "gm_kernel.h" /* the kernel only: no instance, no FMI, no Model Exchange */

#if defined(_WIN32)
#define GK_EXPORT __declspec(dllexport)
#else
#define GK_EXPORT __attribute__((visibility("default")))
#endif

/* The layout this library was compiled for; the slave checks it against kernel.py's before use. */
GK_EXPORT int gk_layout(int *sizes) {
    sizes[0] = GM_STATE_SIZE;
    sizes[1] = GM_PARAM_SIZE;
    sizes[2] = GM_TABLE_HARMONICS;
    sizes[3] = GM_TORQUE_POINTS;
    return 4; /* version of this interface (2: gk_bound_advance; 3: the unloaded transmission error; 4: knots) */
}

/* knots: a hunting FMU's table of the instance's ETC setting (the slave's copy of the FMU's .npy
   resource), or any pointer when p[GM_KNOT_COUNT] is 0. */
GK_EXPORT int gk_advance(double *state, const double *coef, int harmonics, const double *p, const double *knots,
                         double duration) {
    return advance(state, coef, harmonics, p, knots, duration);
}

/* advance on one instance's arrays, their addresses given once: the slave's per-step call then
   passes two arguments instead of five, which is most of what a ctypes call costs. */
typedef struct {
    double *state;
    const double *coef;
    const double *p;
    long long harmonics;
    const double *knots;
} gk_binding;

GK_EXPORT int gk_bound_advance(const gk_binding *binding, double duration) {
    return advance(binding->state, binding->coef, (int)binding->harmonics, binding->p, binding->knots, duration);
}

GK_EXPORT void gk_outputs(double *state, const double *coef, int harmonics, const double *p, const double *knots) {
    outputs(state, coef, harmonics, p, knots);
}

/* kernel.py's mesh_at: out[0] K_m [N/m], out[1] epsilon [m], out[2] d epsilon / dx [m/rad]. */
GK_EXPORT void gk_mesh_at(const double *coef, int harmonics, const double *p, const double *knots, double x,
                          double *out) {
    mesh_at(coef, harmonics, p, knots, x, &out[0], &out[1], &out[2]);
}

GK_EXPORT double gk_stiffness(const double *coef, int harmonics, double x) { return stiffness(coef, harmonics, x); }

/* kernel.py's unloaded_error: epsilon(x) [m] and d epsilon / dx [m/rad]. */
GK_EXPORT void gk_unloaded_error(const double *coef, int harmonics, double x, double *e, double *de) {
    unloaded_error(coef, harmonics, x, e, de);
}

/* kernel.py's interpolate on the compiled tables: etc != 0 selects the table with extended contact. */
GK_EXPORT int gk_interpolate(int etc, double value, double *out) {
    return interpolate(gm_coefficient_table(etc), value, out);
}

/* kernel.py's sweep_point: transient_cycles steps of one period, then samples steps of
   period / samples_per_cycle with q and the contact state after each; 0, or -1 if a step diverged. */
GK_EXPORT int gk_sweep_point(double *state, const double *coef, int harmonics, const double *p, const double *knots,
                             double period,
                             int transient_cycles, int samples_per_cycle, int samples, double *q_out,
                             long long *contact_out) {
    double h = period / samples_per_cycle;
    int i;
    for (i = 0; i < transient_cycles; ++i) {
        if (advance(state, coef, harmonics, p, knots, period) < 0) return -1;
    }
    for (i = 0; i < samples; ++i) {
        if (advance(state, coef, harmonics, p, knots, h) < 0) return -1;
        q_out[i] = state[GM_DTE];
        contact_out[i] = (long long)(int)state[GM_CONTACT];
    }
    return 0;
}

/* The kernel's portable cosine and sine (kernel.py's cos_sin), for the tests' bit-for-bit check. */
GK_EXPORT void gk_cos_sin(double x, double *c, double *s) { cos_sin(x, c, s); }
