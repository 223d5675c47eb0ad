/*
 * launcher_host.c - a plain C host (no Python linked or preloaded) for the Python runtime's launcher.
 *
 *   launcher_host LIB GUID URI run STEPS        instantiate with the resource URI as given, run STEPS
 *                                               steps of 1e-5 s at 100 N.m; prints "null" or
 *                                               "ok <dte> <mesh_force>" (%.17g)
 *   launcher_host LIB GUID URI lifecycle        calls out of order; prints "name=status" for each
 *   launcher_host LIB GUID URI cycles N         N instantiate/step/free cycles; prints the resident
 *                                               set size [kB] after N/10 and after N cycles
 *
 * Every message the FMU logs goes to stderr as "[status] message". Compiled by tests/test_launcher.py.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { VR_PINION_TORQUE = 0, VR_GEAR_SPEED = 1, VR_DTE = 4, VR_MESH_FORCE = 6 };

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    va_list args;
    (void)env, (void)name, (void)category;
    fprintf(stderr, "[%d] ", (int)status);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

#define LOAD(name) fmi2##name##TYPE *name = (fmi2##name##TYPE *)dlsym(lib, "fmi2" #name)

static long resident_kb(void) {
    char line[256];
    long kb = -1;
    FILE *f = fopen("/proc/self/status", "r");
    if (f == NULL) return -1;
    while (fgets(line, sizeof line, f) != NULL) {
        if (strncmp(line, "VmRSS:", 6) == 0) kb = strtol(line + 6, NULL, 10);
    }
    fclose(f);
    return kb;
}

int main(int argc, char **argv) {
    void *lib;
    const char *guid, *uri, *mode;
    fmi2Component c;
    fmi2ValueReference torque_vr = VR_PINION_TORQUE, out_vrs[2] = {VR_DTE, VR_MESH_FORCE};
    fmi2Real torque = 100.0, out[2];
    int i;
    if (argc < 5) {
        fprintf(stderr, "usage: launcher_host LIB GUID URI run STEPS | lifecycle | cycles N\n");
        return 2;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        printf("dlopen failed: %s\n", dlerror());
        return 1;
    }
    guid = argv[2], uri = argv[3], mode = argv[4];
    {
        LOAD(Instantiate);
        LOAD(FreeInstance);
        LOAD(SetupExperiment);
        LOAD(EnterInitializationMode);
        LOAD(ExitInitializationMode);
        LOAD(Terminate);
        LOAD(SetReal);
        LOAD(GetReal);
        LOAD(DoStep);
        if (strcmp(mode, "run") == 0) {
            int steps = argc > 5 ? atoi(argv[5]) : 10;
            c = Instantiate("run", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
            if (c == NULL) {
                printf("null\n");
                return 0;
            }
            if (SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) || EnterInitializationMode(c) ||
                SetReal(c, &torque_vr, 1, &torque) || ExitInitializationMode(c)) {
                printf("initialization failed\n");
                return 1;
            }
            for (i = 0; i < steps; ++i) {
                if (DoStep(c, i * 1e-5, 1e-5, fmi2True) != fmi2OK) {
                    printf("doStep %d failed\n", i);
                    return 1;
                }
            }
            GetReal(c, out_vrs, 2, out);
            Terminate(c);
            FreeInstance(c);
            printf("ok %.17g %.17g\n", out[0], out[1]);
            return 0;
        }
        if (strcmp(mode, "lifecycle") == 0) {
            fmi2Real nan_value = NAN;
            c = Instantiate("life", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
            if (c == NULL) {
                printf("null\n");
                return 1;
            }
            printf("doStep_before_init=%d ", DoStep(c, 0.0, 1e-5, fmi2True));
            printf("exit_before_enter=%d ", ExitInitializationMode(c));
            printf("terminate_before_init=%d ", Terminate(c));
            printf("setup_nan=%d ", SetupExperiment(c, fmi2False, 0.0, nan_value, fmi2False, 0.0));
            printf("setup=%d ", SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
            printf("enter=%d ", EnterInitializationMode(c));
            printf("enter_again=%d ", EnterInitializationMode(c));
            printf("exit=%d ", ExitInitializationMode(c));
            for (i = 0; i < 100; ++i) DoStep(c, i * 1e-5, 1e-5, fmi2True);
            GetReal(c, out_vrs, 2, out);
            printf("setup_mid_run=%d ", SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
            printf("enter_mid_run=%d ", EnterInitializationMode(c));
            printf("exit_mid_run=%d ", ExitInitializationMode(c));
            {
                fmi2Real again[2];
                GetReal(c, out_vrs, 2, again);
                printf("state_kept=%d ", again[0] == out[0] && again[1] == out[1]);
            }
            printf("doStep_on=%d ", DoStep(c, 100 * 1e-5, 1e-5, fmi2True));
            printf("terminate=%d ", Terminate(c));
            printf("doStep_after_terminate=%d ", DoStep(c, 101 * 1e-5, 1e-5, fmi2True));
            printf("setReal_after_terminate=%d ", SetReal(c, &torque_vr, 1, &torque));
            printf("getReal_after_terminate=%d\n", GetReal(c, out_vrs, 2, out));
            FreeInstance(c);
            return 0;
        }
        if (strcmp(mode, "cycles") == 0) {
            int n = argc > 5 ? atoi(argv[5]) : 100;
            long early = -1;
            for (i = 0; i < n; ++i) {
                int k;
                c = Instantiate("cycle", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
                if (c == NULL) {
                    printf("null at cycle %d\n", i);
                    return 1;
                }
                SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
                EnterInitializationMode(c);
                ExitInitializationMode(c);
                for (k = 0; k < 10; ++k) DoStep(c, k * 1e-5, 1e-5, fmi2True);
                Terminate(c);
                FreeInstance(c);
                if (i + 1 == n / 10) early = resident_kb();
            }
            printf("rss %ld %ld\n", early, resident_kb());
            return 0;
        }
    }
    fprintf(stderr, "unknown mode %s\n", mode);
    return 2;
}
