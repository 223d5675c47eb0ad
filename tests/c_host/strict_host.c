/*
 * strict_host.c - a strict FMI 2.0 co-simulation master in portable C99, written for gear-fmu's tests.
 *
 * Strict as the Modelica Association's reference simulator and the toolbox's FMU container are: it
 * stops at the first call that returns anything but fmi2OK. It is stricter still in one point: a
 * message logged with a status other than fmi2OK also stops it, so an FMU that logs a warning but
 * returns OK (as PythonFMU slaves do) fails here too.
 *
 * It builds for Linux (dlopen) and for Windows (LoadLibrary; run under wine in the tests), so the
 * same master drives the FMU's binary on every platform the tests can run.
 *
 *   strict_host LIB GUID INPUTS OUTPUTS VRS [SAVE_ROW STATE_FILE] [r<vr>=<value> | i<vr>=<value> ...]
 *   strict_host LIB GUID INPUTS OUTPUTS VRS resume STATE_FILE FROM_ROW
 *
 * INPUTS is a binary file of rows (h, pinion_torque, gear_speed) as little-endian doubles: each row
 * sets the two inputs and takes one doStep of h [s]. The first row's inputs are also the start
 * values set before initialisation. OUTPUTS receives, after each step, the Real outputs VRS (a
 * comma-separated list of value references) as doubles, the bits as the FMU returned them.
 * With SAVE_ROW, the FMU state after that many rows is serialised into STATE_FILE. With resume,
 * STATE_FILE is deserialised into a new instance, which then runs the rows from FROM_ROW on.
 * Parameters are set before initialisation: r12=0.001 sets Real 12, i16=1 Integer 16.
 *
 * Exit status 0 when every call returned fmi2OK (it prints "ok N"), 1 when the FMU returned another
 * status or logged a non-OK message (it prints which call and the message), 3 on a usage error.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#if defined(_WIN32)
#include <windows.h>
typedef HMODULE library;
static library open_library(const char *path) { return LoadLibraryA(path); }
static void *library_symbol(library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
static void close_library(library lib) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
typedef void *library;
static library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(library lib, const char *name) { return dlsym(lib, name); }
static void close_library(library lib) { dlclose(lib); }
#endif

#define VR_PINION_TORQUE 0u
#define VR_GEAR_SPEED 1u
#define MAX_VRS 32
#define MAX_SETS 32

static int bad_messages = 0;
static char bad_message[2048] = "";

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env, (void)name, (void)category;
    if (status != fmi2OK) {
        va_list args;
        va_start(args, message);
        vsnprintf(bad_message, sizeof bad_message, message, args);
        va_end(args);
        bad_messages++;
    }
}

static void *checked_symbol(library lib, const char *name) {
    void *f = library_symbol(lib, name);
    if (f == NULL) {
        printf("missing symbol %s\n", name);
        exit(3);
    }
    return f;
}

/* Stop unless the call returned fmi2OK and logged nothing above OK. */
static void check(const char *call, int row, fmi2Status status) {
    if (status == fmi2OK && bad_messages == 0) return;
    printf("stopped: %s at row %d returned status %d; logged: %s\n", call, row, (int)status,
           bad_messages ? bad_message : "(nothing)");
    exit(1);
}

static double *read_rows(const char *path, long *rows) {
    FILE *f = fopen(path, "rb");
    long size;
    double *data;
    if (f == NULL) {
        printf("cannot open %s\n", path);
        exit(3);
    }
    fseek(f, 0, SEEK_END);
    size = ftell(f);
    fseek(f, 0, SEEK_SET);
    data = (double *)malloc((size_t)size + sizeof(double));
    if (data == NULL || fread(data, 1, (size_t)size, f) != (size_t)size) {
        printf("cannot read %s\n", path);
        exit(3);
    }
    fclose(f);
    *rows = size / (long)(3 * sizeof(double));
    return data;
}

int main(int argc, char **argv) {
    library lib;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    fmi2ValueReference vrs[MAX_VRS];
    double values[MAX_VRS];
    double *rows;
    long n_rows, row, first = 0, save_row = -1;
    int n_vrs = 0, arg = 6;
    const char *state_file = NULL, *resume_file = NULL;
    double t = 0.0;
    FILE *out;
    char *cursor;
    char resources[4096];

    if (argc < 6) {
        printf("usage: strict_host LIB GUID INPUTS OUTPUTS VRS [SAVE_ROW STATE_FILE | resume STATE_FILE FROM_ROW] "
               "[r<vr>=<value> | i<vr>=<value> ...]\n");
        return 3;
    }
    for (cursor = argv[5]; *cursor != '\0' && n_vrs < MAX_VRS;) {
        vrs[n_vrs++] = (fmi2ValueReference)strtoul(cursor, &cursor, 10);
        if (*cursor == ',') cursor++;
    }
    if (argc >= 9 && strcmp(argv[6], "resume") == 0) {
        resume_file = argv[7];
        first = atol(argv[8]);
        arg = 9;
    } else if (argc >= 8 && argv[6][0] != 'r' && argv[6][0] != 'i') {
        save_row = atol(argv[6]);
        state_file = argv[7];
        arg = 8;
    }
    rows = read_rows(argv[3], &n_rows);
    lib = open_library(argv[1]);
    if (lib == NULL) {
        printf("cannot load %s\n", argv[1]);
        return 3;
    }
    instantiate = (fmi2InstantiateTYPE *)checked_symbol(lib, "fmi2Instantiate");
    free_instance = (fmi2FreeInstanceTYPE *)checked_symbol(lib, "fmi2FreeInstance");
    setup = (fmi2SetupExperimentTYPE *)checked_symbol(lib, "fmi2SetupExperiment");
    enter_init = (fmi2EnterInitializationModeTYPE *)checked_symbol(lib, "fmi2EnterInitializationMode");
    exit_init = (fmi2ExitInitializationModeTYPE *)checked_symbol(lib, "fmi2ExitInitializationMode");
    terminate = (fmi2TerminateTYPE *)checked_symbol(lib, "fmi2Terminate");
    set_real = (fmi2SetRealTYPE *)checked_symbol(lib, "fmi2SetReal");
    get_real = (fmi2GetRealTYPE *)checked_symbol(lib, "fmi2GetReal");
    set_integer = (fmi2SetIntegerTYPE *)checked_symbol(lib, "fmi2SetInteger");
    do_step = (fmi2DoStepTYPE *)checked_symbol(lib, "fmi2DoStep");
    get_state = (fmi2GetFMUstateTYPE *)checked_symbol(lib, "fmi2GetFMUstate");
    set_state = (fmi2SetFMUstateTYPE *)checked_symbol(lib, "fmi2SetFMUstate");
    free_state = (fmi2FreeFMUstateTYPE *)checked_symbol(lib, "fmi2FreeFMUstate");
    serialized_size = (fmi2SerializedFMUstateSizeTYPE *)checked_symbol(lib, "fmi2SerializedFMUstateSize");
    serialize = (fmi2SerializeFMUstateTYPE *)checked_symbol(lib, "fmi2SerializeFMUstate");
    deserialize = (fmi2DeSerializeFMUstateTYPE *)checked_symbol(lib, "fmi2DeSerializeFMUstate");

    {
        /* LIB is <fmu>/binaries/<platform>/<id>.<ext>: the resources are <fmu>/resources */
        char folder[4000];
        char *cut;
        int k;
        strncpy(folder, argv[1], sizeof folder - 1);
        folder[sizeof folder - 1] = '\0';
        for (cursor = folder; *cursor != '\0'; ++cursor) {
            if (*cursor == '\\') *cursor = '/';
        }
        for (k = 0; k < 3; ++k) {
            cut = strrchr(folder, '/');
            if (cut != NULL) *cut = '\0';
        }
        snprintf(resources, sizeof resources, "file://%s%s/resources", folder[0] == '/' ? "" : "/", folder);
    }
    c = instantiate("mesh", fmi2CoSimulation, argv[2], resources, &callbacks, fmi2False, fmi2True);
    if (c == NULL) {
        printf("stopped: fmi2Instantiate returned NULL; logged: %s\n", bad_message);
        return 1;
    }
    check("fmi2SetupExperiment", -1, setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    for (; arg < argc; ++arg) {
        fmi2ValueReference vr = (fmi2ValueReference)strtoul(argv[arg] + 1, &cursor, 10);
        if (*cursor != '=') {
            printf("bad parameter %s\n", argv[arg]);
            return 3;
        }
        if (argv[arg][0] == 'r') {
            double value = strtod(cursor + 1, NULL);
            check("fmi2SetReal (parameter)", -1, set_real(c, &vr, 1, &value));
        } else {
            fmi2Integer value = atoi(cursor + 1);
            check("fmi2SetInteger (parameter)", -1, set_integer(c, &vr, 1, &value));
        }
    }
    if (n_rows > 0) {
        fmi2ValueReference inputs[2] = {VR_PINION_TORQUE, VR_GEAR_SPEED};
        check("fmi2SetReal (start values)", -1, set_real(c, inputs, 2, rows + 3 * first + 1));
    }
    check("fmi2EnterInitializationMode", -1, enter_init(c));
    check("fmi2ExitInitializationMode", -1, exit_init(c));
    if (resume_file != NULL) {
        FILE *f = fopen(resume_file, "rb");
        fmi2Byte buffer[65536];
        size_t size;
        fmi2FMUstate state = NULL;
        if (f == NULL) {
            printf("cannot open %s\n", resume_file);
            return 3;
        }
        size = fread(buffer, 1, sizeof buffer, f);
        fclose(f);
        check("fmi2DeSerializeFMUstate", (int)first, deserialize(c, buffer, size, &state));
        check("fmi2SetFMUstate", (int)first, set_state(c, state));
        check("fmi2FreeFMUstate", (int)first, free_state(c, &state));
        t = 0.0;
        for (row = 0; row < first; ++row) t += rows[3 * row];
    }
    out = fopen(argv[4], "wb");
    if (out == NULL) {
        printf("cannot write %s\n", argv[4]);
        return 3;
    }
    for (row = first; row < n_rows; ++row) {
        fmi2ValueReference inputs[2] = {VR_PINION_TORQUE, VR_GEAR_SPEED};
        double h = rows[3 * row];
        check("fmi2SetReal", (int)row, set_real(c, inputs, 2, rows + 3 * row + 1));
        check("fmi2DoStep", (int)row, do_step(c, t, h, fmi2True));
        t += h;
        check("fmi2GetReal", (int)row, get_real(c, vrs, (size_t)n_vrs, values));
        fwrite(values, sizeof(double), (size_t)n_vrs, out);
        if (row + 1 == save_row) {
            fmi2FMUstate state = NULL;
            size_t size = 0;
            fmi2Byte *buffer;
            FILE *f;
            check("fmi2GetFMUstate", (int)row, get_state(c, &state));
            check("fmi2SerializedFMUstateSize", (int)row, serialized_size(c, state, &size));
            buffer = (fmi2Byte *)malloc(size);
            check("fmi2SerializeFMUstate", (int)row, serialize(c, state, buffer, size));
            f = fopen(state_file, "wb");
            if (f == NULL || fwrite(buffer, 1, size, f) != size) {
                printf("cannot write %s\n", state_file);
                return 3;
            }
            fclose(f);
            free(buffer);
            check("fmi2FreeFMUstate", (int)row, free_state(c, &state));
        }
    }
    fclose(out);
    check("fmi2Terminate", (int)n_rows, terminate(c));
    free_instance(c);
    close_library(lib);
    free(rows);
    printf("ok %ld\n", n_rows - first);
    return 0;
}
