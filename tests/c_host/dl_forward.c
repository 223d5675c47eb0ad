/*
 * dl_forward.c - the FMI 2.0 functions call_fuzz.c calls, forwarded to an FMU's shared library
 * loaded with dlopen from $FUZZ_FMU_LIBRARY: the call fuzzer, written against a statically linked
 * FMU, then drives any FMU as a host does (the Python runtime's launcher, tests/test_call_fuzz.py).
 * A function the library does not export returns fmi2Error, as a host would refuse to call it.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"

static void *symbol(const char *name) {
    static void *library = NULL;
    if (library == NULL) {
        const char *path = getenv("FUZZ_FMU_LIBRARY");
        library = path != NULL ? dlopen(path, RTLD_NOW | RTLD_LOCAL) : NULL;
        if (library == NULL) {
            printf("dl_forward: cannot load $FUZZ_FMU_LIBRARY (%s): %s\n", path ? path : "unset", dlerror());
            exit(2);
        }
    }
    return dlsym(library, name);
}

#define FORWARD(name, params, args)                              \
    fmi2Status name params {                                     \
        static name##TYPE *f = NULL;                             \
        if (f == NULL) *(void **)(&f) = symbol(#name);           \
        return f != NULL ? f args : fmi2Error;                   \
    }

fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String r, const fmi2CallbackFunctions *cb,
                              fmi2Boolean v, fmi2Boolean l) {
    static fmi2InstantiateTYPE *f = NULL;
    if (f == NULL) *(void **)(&f) = symbol("fmi2Instantiate");
    return f(n, t, g, r, cb, v, l);
}

void fmi2FreeInstance(fmi2Component c) {
    static fmi2FreeInstanceTYPE *f = NULL;
    if (f == NULL) *(void **)(&f) = symbol("fmi2FreeInstance");
    f(c);
}

FORWARD(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String k[]), (c, on, n, k))
FORWARD(fmi2SetupExperiment, (fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1),
        (c, td, tol, t0, sd, t1))
FORWARD(fmi2EnterInitializationMode, (fmi2Component c), (c))
FORWARD(fmi2ExitInitializationMode, (fmi2Component c), (c))
FORWARD(fmi2Terminate, (fmi2Component c), (c))
FORWARD(fmi2Reset, (fmi2Component c), (c))
FORWARD(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v))
FORWARD(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (c, vr, n, v))
FORWARD(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (c, vr, n, v))
FORWARD(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (c, vr, n, v))
FORWARD(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]), (c, vr, n, v))
FORWARD(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]), (c, vr, n, v))
FORWARD(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))
FORWARD(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (c, s))
FORWARD(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))
FORWARD(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *n), (c, s, n))
FORWARD(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n), (c, s, b, n))
FORWARD(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s), (c, b, n, s))
FORWARD(fmi2SetRealInputDerivatives,
        (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]),
        (c, vr, n, o, v))
FORWARD(fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean b), (c, t, h, b))
FORWARD(fmi2SetTime, (fmi2Component c, fmi2Real t), (c, t))
FORWARD(fmi2SetContinuousStates, (fmi2Component c, const fmi2Real x[], size_t n), (c, x, n))
FORWARD(fmi2EnterEventMode, (fmi2Component c), (c))
FORWARD(fmi2NewDiscreteStates, (fmi2Component c, fmi2EventInfo *e), (c, e))
FORWARD(fmi2EnterContinuousTimeMode, (fmi2Component c), (c))
FORWARD(fmi2CompletedIntegratorStep, (fmi2Component c, fmi2Boolean a, fmi2Boolean *b, fmi2Boolean *d), (c, a, b, d))
FORWARD(fmi2GetDerivatives, (fmi2Component c, fmi2Real x[], size_t n), (c, x, n))
FORWARD(fmi2GetEventIndicators, (fmi2Component c, fmi2Real z[], size_t n), (c, z, n))
FORWARD(fmi2GetContinuousStates, (fmi2Component c, fmi2Real x[], size_t n), (c, x, n))
FORWARD(fmi2GetNominalsOfContinuousStates, (fmi2Component c, fmi2Real x[], size_t n), (c, x, n))
