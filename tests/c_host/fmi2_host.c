/*
 * fmi2_host.c - a small FMI 2.0 co-simulation host in C, written for gear-fmu's tests.
 *
 * It loads a gear-mesh FMU's shared library with dlopen and drives it through the standard fmi2
 * calls only, as a system simulator would. Compiled at test time by tests/test_native.py and
 * run there in an empty environment (env -i: no Python, no PATH, no LD_PRELOAD).
 *
 *   fmi2_host trajectory LIB GUID FM TORQUE ZETA STEPS H OUT    outputs after each step, as doubles
 *   fmi2_host state LIB GUID OTHER_LIB OTHER_GUID               FMU-state round trips
 *   fmi2_host pairs LIB GUID OTHER_LIB OTHER_GUID               two instances and two pairs, interleaved
 *   fmi2_host threads LIB GUID                                  two instances stepped from two threads
 *   fmi2_host misuse LIB GUID                                   every misuse case: its status and log
 *   fmi2_host exit LIB GUID                                     load, step, free, exit normally
 *   fmi2_host bench LIB GUID STEPS [H]                          seconds per doStep alone, per set+doStep+get,
 *                                                               and for start-up (dlopen to the first step's end)
 *
 * The value references are the FMU's (gear_fmu/export/variables.py); test_native.py checks them against
 * modelDescription.xml.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

enum {
    VR_PINION_TORQUE = 0, VR_GEAR_SPEED = 1, VR_PINION_SPEED = 2, VR_GEAR_TORQUE = 3, VR_DTE = 4, VR_DTE_RATE = 5,
    VR_MESH_FORCE = 6, VR_MESH_STIFFNESS = 7, VR_CONTACT_STATE = 8, VR_MESH_FREQUENCY = 9, VR_DAMPING_RATIO = 10,
    VR_HALF_BACKLASH = 11, VR_ETC_ENABLED = 12, VR_HARMONICS = 14, VR_EQUIVALENT_MASS = 20
};
#define TEETH_GEAR 50.0 /* B-1.37 and B-1.77 */
#define PI 3.14159265358979323846

static const fmi2ValueReference OUT_VRS[] = {VR_DTE, VR_DTE_RATE, VR_MESH_FORCE, VR_PINION_SPEED,
                                             VR_GEAR_TORQUE, VR_MESH_STIFFNESS, VR_MESH_FREQUENCY};
#define N_OUT 7

typedef struct {
    void *lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetIntegerTYPE *get_integer;
    fmi2DoStepTYPE *do_step;
    fmi2GetRealStatusTYPE *get_real_status;
    fmi2GetBooleanStatusTYPE *get_boolean_status;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    const char *guid;
    char resources[4096]; /* file:// URI of the FMU's resources folder, next to binaries/ */
} Fmu;

static int messages = 0;             /* log messages received (single-threaded uses only) */
static char last_message[2048] = ""; /* the last one */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    (void)env, (void)name, (void)status, (void)category;
    va_start(args, message);
    vsnprintf(last_message, sizeof last_message, message, args);
    va_end(args);
    messages++;
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (f == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(3);
    }
    return f;
}

static Fmu load(const char *path, const char *guid) {
    Fmu f;
    f.lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (f.lib == NULL) {
        fprintf(stderr, "dlopen failed: %s\n", dlerror());
        exit(3);
    }
    f.instantiate = (fmi2InstantiateTYPE *)symbol(f.lib, "fmi2Instantiate");
    f.free_instance = (fmi2FreeInstanceTYPE *)symbol(f.lib, "fmi2FreeInstance");
    f.setup = (fmi2SetupExperimentTYPE *)symbol(f.lib, "fmi2SetupExperiment");
    f.enter_init = (fmi2EnterInitializationModeTYPE *)symbol(f.lib, "fmi2EnterInitializationMode");
    f.exit_init = (fmi2ExitInitializationModeTYPE *)symbol(f.lib, "fmi2ExitInitializationMode");
    f.terminate = (fmi2TerminateTYPE *)symbol(f.lib, "fmi2Terminate");
    f.reset = (fmi2ResetTYPE *)symbol(f.lib, "fmi2Reset");
    f.set_real = (fmi2SetRealTYPE *)symbol(f.lib, "fmi2SetReal");
    f.get_real = (fmi2GetRealTYPE *)symbol(f.lib, "fmi2GetReal");
    f.set_integer = (fmi2SetIntegerTYPE *)symbol(f.lib, "fmi2SetInteger");
    f.get_integer = (fmi2GetIntegerTYPE *)symbol(f.lib, "fmi2GetInteger");
    f.do_step = (fmi2DoStepTYPE *)symbol(f.lib, "fmi2DoStep");
    f.get_real_status = (fmi2GetRealStatusTYPE *)symbol(f.lib, "fmi2GetRealStatus");
    f.get_boolean_status = (fmi2GetBooleanStatusTYPE *)symbol(f.lib, "fmi2GetBooleanStatus");
    f.get_state = (fmi2GetFMUstateTYPE *)symbol(f.lib, "fmi2GetFMUstate");
    f.set_state = (fmi2SetFMUstateTYPE *)symbol(f.lib, "fmi2SetFMUstate");
    f.free_state = (fmi2FreeFMUstateTYPE *)symbol(f.lib, "fmi2FreeFMUstate");
    f.serialized_size = (fmi2SerializedFMUstateSizeTYPE *)symbol(f.lib, "fmi2SerializedFMUstateSize");
    f.serialize = (fmi2SerializeFMUstateTYPE *)symbol(f.lib, "fmi2SerializeFMUstate");
    f.deserialize = (fmi2DeSerializeFMUstateTYPE *)symbol(f.lib, "fmi2DeSerializeFMUstate");
    f.set_debug_logging = (fmi2SetDebugLoggingTYPE *)symbol(f.lib, "fmi2SetDebugLogging");
    f.guid = guid;
    {
        /* LIB is <fmu>/binaries/<platform>/<id>.so: the resources are <fmu>/resources */
        char folder[4000];
        char *cut;
        int k;
        strncpy(folder, path, sizeof folder - 1);
        folder[sizeof folder - 1] = '\0';
        for (k = 0; k < 3; ++k) {
            cut = strrchr(folder, '/');
            if (cut != NULL) *cut = '\0';
        }
        snprintf(f.resources, sizeof f.resources, "file://%s/resources", folder);
    }
    return f;
}

/* Instantiate, set the inputs and the damping ratio, initialise; exits on failure. */
static fmi2Component start(const Fmu *f, const char *name, double fm, double torque, double zeta) {
    fmi2ValueReference vrs[] = {VR_GEAR_SPEED, VR_PINION_TORQUE, VR_DAMPING_RATIO};
    double values[3];
    fmi2Component c = f->instantiate(name, fmi2CoSimulation, f->guid, f->resources, &CALLBACKS, fmi2False, fmi2True);
    values[0] = 2.0 * PI * fm / TEETH_GEAR;
    values[1] = torque;
    values[2] = zeta;
    if (c == NULL || f->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK || f->enter_init(c) != fmi2OK ||
        f->set_real(c, vrs, 3, values) != fmi2OK || f->exit_init(c) > fmi2Warning) {
        fprintf(stderr, "start failed: %s\n", last_message);
        exit(4);
    }
    return c;
}

/* n steps of h from time *t, the outputs after each step appended to out (n * N_OUT doubles). */
static int run(const Fmu *f, fmi2Component c, double *t, int n, double h, double *out) {
    int i;
    for (i = 0; i < n; ++i) {
        if (f->do_step(c, *t, h, fmi2True) != fmi2OK) return 1;
        *t += h;
        if (out != NULL && f->get_real(c, OUT_VRS, N_OUT, out + (size_t)i * N_OUT) != fmi2OK) return 1;
    }
    return 0;
}

static int cmd_trajectory(char **argv) {
    Fmu f = load(argv[2], argv[3]);
    double fm = atof(argv[4]), torque = atof(argv[5]), zeta = atof(argv[6]), h = atof(argv[8]), t = 0.0;
    int n = atoi(argv[7]), i;
    double *out = (double *)malloc(sizeof(double) * (size_t)n * (N_OUT + 1));
    double row[N_OUT];
    fmi2Integer contact;
    fmi2ValueReference vr_contact = VR_CONTACT_STATE;
    FILE *file;
    fmi2Component c = start(&f, "trajectory", fm, torque, zeta);
    for (i = 0; i < n; ++i) {
        if (f.do_step(c, t, h, fmi2True) != fmi2OK) return 5;
        t += h;
        if (f.get_real(c, OUT_VRS, N_OUT, row) != fmi2OK || f.get_integer(c, &vr_contact, 1, &contact) != fmi2OK) return 5;
        memcpy(out + (size_t)i * (N_OUT + 1), row, sizeof row);
        out[(size_t)i * (N_OUT + 1) + N_OUT] = (double)contact;
    }
    file = fopen(argv[9], "wb");
    if (file == NULL || fwrite(out, sizeof(double), (size_t)n * (N_OUT + 1), file) != (size_t)n * (N_OUT + 1)) return 6;
    fclose(file);
    f.terminate(c);
    f.free_instance(c);
    free(out);
    dlclose(f.lib);
    printf("ok\n");
    return 0;
}

static int same(const double *a, const double *b, size_t n) { return memcmp(a, b, n * sizeof(double)) == 0; }

static int cmd_state(char **argv) {
    Fmu f = load(argv[2], argv[3]), other = load(argv[4], argv[5]);
    enum { N = 300 };
    static double first[N * N_OUT], again[N * N_OUT], third[N * N_OUT], fourth[N * N_OUT];
    double t = 0.0, t_saved, value = 60.0;
    fmi2FMUstate state = NULL, restored = NULL, foreign = NULL;
    fmi2ValueReference vr = VR_PINION_TORQUE;
    size_t size = 0, other_size = 0;
    int k;
    fmi2Byte *blob, *other_blob;
    fmi2Component c = start(&f, "state", 2650.0, 170.0, 0.02), o = start(&other, "other", 2000.0, 170.0, 0.04);
    if (run(&f, c, &t, 500, 1e-5, NULL)) return 5;
    if (f.get_state(c, &state) != fmi2OK) return 7;
    t_saved = t;
    if (run(&f, c, &t, N, 1e-5, first)) return 5;
    if (f.set_real(c, &vr, 1, &value) != fmi2OK || run(&f, c, &t, 50, 1e-5, NULL)) return 5;
    /* set the saved state: the same trajectory again */
    if (f.set_state(c, state) != fmi2OK) return 7;
    t = t_saved;
    if (run(&f, c, &t, N, 1e-5, again)) return 5;
    /* serialise, go elsewhere, deserialise: the same trajectory a third time */
    if (f.serialized_size(c, state, &size) != fmi2OK) return 7;
    blob = (fmi2Byte *)malloc(size);
    if (f.serialize(c, state, blob, size) != fmi2OK) return 7;
    if (f.set_real(c, &vr, 1, &value) != fmi2OK || run(&f, c, &t, 50, 1e-5, NULL)) return 5;
    if (f.deserialize(c, blob, size, &restored) != fmi2OK || f.set_state(c, restored) != fmi2OK) return 7;
    t = t_saved;
    if (run(&f, c, &t, N, 1e-5, third)) return 5;
    /* getting a state into an existing one overwrites it */
    if (f.get_state(c, &restored) != fmi2OK || f.set_state(c, restored) != fmi2OK) return 7;
    if (run(&f, c, &t, 10, 1e-5, fourth)) return 5;
    printf("set_state_bit_exact %d\n", same(first, again, (size_t)N * N_OUT));
    printf("serialize_bit_exact %d\n", same(first, third, (size_t)N * N_OUT));
    printf("serialized_size %lu\n", (unsigned long)size);
    /* refused: a truncated blob, a corrupted header, and another pair's state */
    messages = 0;
    k = (int)f.deserialize(c, blob, size - 1, &foreign);
    printf("truncated %d %d\n", k, messages);
    blob[0] ^= 0x55;
    messages = 0;
    k = (int)f.deserialize(c, blob, size, &foreign);
    printf("bad_magic %d %d\n", k, messages);
    blob[0] ^= 0x55;
    if (other.get_state(o, &foreign) != fmi2OK || other.serialized_size(o, foreign, &other_size) != fmi2OK) return 7;
    other_blob = (fmi2Byte *)malloc(other_size);
    if (other.serialize(o, foreign, other_blob, other_size) != fmi2OK) return 7;
    other.free_state(o, &foreign);
    messages = 0;
    k = (int)f.deserialize(c, other_blob, other_size, &foreign);
    printf("foreign %d %d %s\n", k, messages, strstr(last_message, "another FMU") != NULL ? "named" : "unnamed");
    printf("small_buffer %d\n", (int)f.serialize(c, state, blob, size - 8));
    f.free_state(c, &state);
    f.free_state(c, &restored);
    printf("freed_null %d\n", state == NULL && restored == NULL);
    f.free_instance(c);
    other.free_instance(o);
    free(blob);
    free(other_blob);
    return 0;
}

static int cmd_pairs(char **argv) {
    Fmu a = load(argv[2], argv[3]), b = load(argv[4], argv[5]);
    enum { N = 2000 };
    static double alone_a[N * N_OUT], alone_b[N * N_OUT], mixed_a1[N * N_OUT], mixed_a2[N * N_OUT], mixed_b[N * N_OUT];
    double t = 0.0, ta1 = 0.0, ta2 = 0.0, tb = 0.0;
    int i;
    fmi2Component c;
    fmi2Component a1, a2, b1;
    c = start(&a, "alone_a", 2000.0, 170.0, 0.04);
    if (run(&a, c, &t, N, 1e-5, alone_a)) return 5;
    a.free_instance(c);
    t = 0.0;
    c = start(&b, "alone_b", 2000.0, 170.0, 0.04);
    if (run(&b, c, &t, N, 1e-5, alone_b)) return 5;
    b.free_instance(c);
    a1 = start(&a, "a1", 2000.0, 170.0, 0.04);
    a2 = start(&a, "a2", 2000.0, 40.0, 0.04);
    b1 = start(&b, "b1", 2000.0, 170.0, 0.04);
    for (i = 0; i < N; ++i) {
        if (run(&a, a1, &ta1, 1, 1e-5, mixed_a1 + (size_t)i * N_OUT) || run(&a, a2, &ta2, 1, 1e-5, mixed_a2 + (size_t)i * N_OUT) ||
            run(&b, b1, &tb, 1, 1e-5, mixed_b + (size_t)i * N_OUT)) return 5;
    }
    printf("instance_a1_bit_exact %d\n", same(alone_a, mixed_a1, (size_t)N * N_OUT));
    printf("pair_b_bit_exact %d\n", same(alone_b, mixed_b, (size_t)N * N_OUT));
    printf("pairs_differ %d\n", !same(alone_a, alone_b, (size_t)N * N_OUT));
    printf("instance_a2_differs %d\n", !same(alone_a, mixed_a2, (size_t)N * N_OUT));
    a.free_instance(a1);
    a.free_instance(a2);
    b.free_instance(b1);
    dlclose(a.lib);
    dlclose(b.lib);
    return 0;
}

typedef struct {
    const Fmu *fmu;
    double torque;
    double *out;
    int failed;
} Job;

enum { THREAD_STEPS = 20000 };

static void *thread_run(void *arg) {
    Job *job = (Job *)arg;
    double t = 0.0;
    fmi2Component c = start(job->fmu, "thread", 2650.0, job->torque, 0.02);
    job->failed = run(job->fmu, c, &t, THREAD_STEPS, 1e-5, job->out);
    job->fmu->free_instance(c);
    return NULL;
}

static int cmd_threads(char **argv) {
    Fmu f = load(argv[2], argv[3]);
    size_t n = (size_t)THREAD_STEPS * N_OUT;
    double *seq1 = (double *)malloc(n * sizeof(double)), *seq2 = (double *)malloc(n * sizeof(double));
    double *par1 = (double *)malloc(n * sizeof(double)), *par2 = (double *)malloc(n * sizeof(double));
    Job jobs[2];
    pthread_t threads[2];
    int k;
    jobs[0].fmu = jobs[1].fmu = &f;
    jobs[0].torque = 170.0;
    jobs[1].torque = 120.0;
    jobs[0].out = seq1;
    jobs[1].out = seq2;
    thread_run(&jobs[0]);
    thread_run(&jobs[1]);
    jobs[0].out = par1;
    jobs[1].out = par2;
    for (k = 0; k < 2; ++k) pthread_create(&threads[k], NULL, thread_run, &jobs[k]);
    for (k = 0; k < 2; ++k) pthread_join(threads[k], NULL);
    printf("threads_ok %d\n", !jobs[0].failed && !jobs[1].failed);
    printf("thread_1_bit_exact %d\n", same(seq1, par1, n));
    printf("thread_2_bit_exact %d\n", same(seq2, par2, n));
    printf("threads_differ %d\n", !same(par1, par2, n));
    free(seq1), free(seq2), free(par1), free(par2);
    return 0;
}

/* Print one misuse case: its name, the status and whether a message was logged. */
static void report(const char *name, int status) {
    printf("%s %d %d %s\n", name, status, messages, messages ? last_message : "-");
    messages = 0;
    last_message[0] = '\0';
}

static int cmd_misuse(char **argv) {
    Fmu f = load(argv[2], argv[3]);
    fmi2Component c, quiet;
    fmi2ValueReference vr;
    double value, t = 0.0, last = -1.0;
    fmi2Integer integer;
    fmi2Boolean terminated = fmi2True;
    const char *bad_category = "noSuchCategory";
    fmi2FMUstate state = NULL;
    fmi2Byte garbage[64];

    c = f.instantiate("m", fmi2CoSimulation, "{not-the-guid}", "", &CALLBACKS, fmi2False, fmi2True);
    report("wrong_guid_null", c == NULL);
    c = f.instantiate("m", (fmi2Type)7, f.guid, "", &CALLBACKS, fmi2False, fmi2True);
    report("bad_fmu_type_null", c == NULL);
    c = f.instantiate("m", fmi2CoSimulation, f.guid, "file:/odd%C3%BCpath/x", &CALLBACKS, fmi2False, fmi2True);
    report("odd_resource_uri_ok", c != NULL);
    f.free_instance(c);
    report("null_instance", f.do_step(NULL, 0.0, 1e-4, fmi2True));
    f.free_instance(NULL);

    c = f.instantiate("m", fmi2CoSimulation, f.guid, NULL, &CALLBACKS, fmi2False, fmi2True);
    report("exit_before_enter", f.exit_init(c));
    report("step_before_init", f.do_step(c, 0.0, 1e-4, fmi2True));
    f.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    f.enter_init(c);
    report("enter_twice", f.enter_init(c));
    vr = VR_HALF_BACKLASH;
    value = -1.0;
    f.set_real(c, &vr, 1, &value);
    report("invalid_parameter", f.exit_init(c));
    vr = VR_DTE;
    report("calculated_output_with_invalid_parameter", f.get_real(c, &vr, 1, &value));
    value = 1e-5;
    vr = VR_HALF_BACKLASH;
    f.set_real(c, &vr, 1, &value);
    report("fixed_then_exit", f.exit_init(c));
    vr = VR_DTE;
    value = 1.0;
    report("set_output", f.set_real(c, &vr, 1, &value));
    vr = VR_EQUIVALENT_MASS;
    report("set_constant", f.set_real(c, &vr, 1, &value));
    vr = 999;
    report("unknown_vr_get", f.get_real(c, &vr, 1, &value));
    report("unknown_vr_set", f.set_real(c, &vr, 1, &value));
    vr = VR_PINION_TORQUE;
    integer = 3;
    report("wrong_type", f.set_integer(c, &vr, 1, &integer));
    report("null_array", f.get_real(c, NULL, 2, &value));
    vr = VR_DAMPING_RATIO;
    value = 0.5;
    report("parameter_after_init", f.set_real(c, &vr, 1, &value));
    f.get_real(c, &vr, 1, &value);
    report("parameter_kept", value == 0.04);
    report("bad_log_category", f.set_debug_logging(c, fmi2True, 1, &bad_category));

    if (run(&f, c, &t, 100, 1e-5, NULL)) return 5;
    vr = VR_PINION_TORQUE;
    value = NAN;
    f.set_real(c, &vr, 1, &value);
    report("nan_torque", f.do_step(c, t, 1e-5, fmi2True));
    f.get_real_status(c, fmi2LastSuccessfulTime, &last);
    f.get_boolean_status(c, fmi2Terminated, &terminated);
    report("last_successful_time_kept", fabs(last - t) < 1e-15);
    report("terminated_not_set", terminated == fmi2False);
    value = INFINITY;
    f.set_real(c, &vr, 1, &value);
    report("inf_torque", f.do_step(c, t, 1e-5, fmi2True));
    value = 170.0;
    f.set_real(c, &vr, 1, &value);
    vr = VR_GEAR_SPEED;
    value = NAN;
    f.set_real(c, &vr, 1, &value);
    report("nan_speed", f.do_step(c, t, 1e-5, fmi2True));
    value = 2.0 * PI * 2000.0 / TEETH_GEAR;
    f.set_real(c, &vr, 1, &value);
    report("zero_step", f.do_step(c, t, 0.0, fmi2True));
    report("negative_step", f.do_step(c, t, -1e-5, fmi2True));
    report("nan_step", f.do_step(c, t, NAN, fmi2True));
    report("nan_time", f.do_step(c, NAN, 1e-5, fmi2True));
    report("huge_step", f.do_step(c, t, 1e6, fmi2True));
    report("recovered", f.do_step(c, t, 1e-5, fmi2True));
    t += 1e-5;
    f.get_real_status(c, fmi2LastSuccessfulTime, &last);
    report("last_successful_time_advanced", fabs(last - t) < 1e-15);
    vr = VR_PINION_TORQUE;
    value = 500.0;
    f.set_real(c, &vr, 1, &value);
    report("torque_outside_table", f.do_step(c, t, 1e-5, fmi2True));
    t += 1e-5;
    report("clamp_warned_once", f.do_step(c, t, 1e-5, fmi2True));
    t += 1e-5;
    memset(garbage, 7, sizeof garbage);
    report("deserialize_garbage", f.deserialize(c, garbage, sizeof garbage, &state));
    report("deserialize_null", f.deserialize(c, NULL, 0, &state));
    report("set_state_null", f.set_state(c, NULL));
    report("terminate", f.terminate(c));
    report("step_after_terminate", f.do_step(c, t, 1e-5, fmi2True));
    report("set_after_terminate", f.set_real(c, &vr, 1, &value));
    report("get_after_terminate", f.get_real(c, &vr, 1, &value));
    report("reset", f.reset(c));
    f.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    f.enter_init(c);
    report("init_after_reset", f.exit_init(c));
    t = 0.0;
    report("steps_after_reset", run(&f, c, &t, 1000, 1e-5, NULL));
    f.free_instance(c);

    /* A fresh instance after an invalid parameter: 1000 steps, and the process lives on. */
    c = f.instantiate("again", fmi2CoSimulation, f.guid, "", &CALLBACKS, fmi2False, fmi2True);
    f.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    f.enter_init(c);
    vr = VR_HARMONICS;
    integer = 9;
    f.set_integer(c, &vr, 1, &integer);
    report("invalid_harmonics", f.exit_init(c));
    f.free_instance(c);
    c = start(&f, "fresh", 2000.0, 170.0, 0.04);
    t = 0.0;
    report("fresh_instance_1000_steps", run(&f, c, &t, 1000, 1e-5, NULL));
    f.free_instance(c);

    /* With logging off, an error still logs its reason (notices are left out). */
    quiet = f.instantiate("quiet", fmi2CoSimulation, f.guid, "", &CALLBACKS, fmi2False, fmi2False);
    vr = VR_DTE;
    value = 1.0;
    report("quiet_set_output", f.set_real(quiet, &vr, 1, &value));
    report("quiet_step_before_init", f.do_step(quiet, 0.0, 1e-4, fmi2True));
    f.set_debug_logging(quiet, fmi2True, 0, NULL);
    report("logging_switched_on", f.set_real(quiet, &vr, 1, &value));
    f.free_instance(quiet);
    dlclose(f.lib);
    return 0;
}

static int cmd_exit(char **argv) {
    Fmu f = load(argv[2], argv[3]);
    double t = 0.0;
    fmi2Component c = start(&f, "exit", 2650.0, 170.0, 0.04);
    if (run(&f, c, &t, 200, 1e-5, NULL)) return 5;
    f.terminate(c);
    f.free_instance(c);
    printf("ok\n");
    return 0; /* a normal exit: atexit handlers and library destructors run */
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmd_bench(char **argv) {
    double t0 = now(), startup, t = 0.0, step_only, cycle, row[N_OUT], torque = 170.0;
    double h = argv[5] != NULL ? atof(argv[5]) : 1e-4;
    Fmu f = load(argv[2], argv[3]);
    int n = atoi(argv[4]), i;
    fmi2ValueReference vr = VR_PINION_TORQUE;
    fmi2Component c = start(&f, "bench", 2908.0, 170.0, 0.04);
    f.do_step(c, t, h, fmi2True);
    t += h;
    startup = now() - t0; /* dlopen, instantiate, initialise, first step */
    t0 = now();
    for (i = 0; i < n; ++i, t += h) f.do_step(c, t, h, fmi2True);
    step_only = (now() - t0) / n;
    t0 = now();
    for (i = 0; i < n; ++i, t += h) {
        f.set_real(c, &vr, 1, &torque);
        f.do_step(c, t, h, fmi2True);
        f.get_real(c, OUT_VRS, N_OUT, row);
    }
    cycle = (now() - t0) / n;
    printf("%.9e %.9e %.9e\n", step_only, cycle, startup);
    fflush(stdout);
    f.free_instance(c);
    return 0;
}

int main(int argc, char **argv) {
    if (argc >= 10 && strcmp(argv[1], "trajectory") == 0) return cmd_trajectory(argv);
    if (argc >= 6 && strcmp(argv[1], "state") == 0) return cmd_state(argv);
    if (argc >= 6 && strcmp(argv[1], "pairs") == 0) return cmd_pairs(argv);
    if (argc >= 4 && strcmp(argv[1], "threads") == 0) return cmd_threads(argv);
    if (argc >= 4 && strcmp(argv[1], "misuse") == 0) return cmd_misuse(argv);
    if (argc >= 4 && strcmp(argv[1], "exit") == 0) return cmd_exit(argv);
    if (argc >= 5 && strcmp(argv[1], "bench") == 0) return cmd_bench(argv);
    fprintf(stderr, "usage: fmi2_host trajectory|state|pairs|threads|misuse|exit|bench ...\n");
    return 2;
}
