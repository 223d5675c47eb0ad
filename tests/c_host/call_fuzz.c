/*
 * call_fuzz.c - random FMI 2.0 call sequences against a native FMU (co-simulation and Model Exchange).
 *
 * Compiled at test time (tests/test_call_fuzz.py) with a native FMU's own sources, under
 * -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all where the compiler
 * has them, so a crash or any undefined behaviour ends the run with a non-zero exit.
 *
 *   call_fuzz SEQUENCES SEED VARIABLES [me]
 *
 * Linked with tests/c_host/dl_forward.c instead of the sources, it drives the FMU library named by
 * $FUZZ_FMU_LIBRARY, instantiated with $FUZZ_RESOURCE_URI four times in five (the Python runtime).
 *
 * Each sequence instantiates (co-simulation, or Model Exchange with "me"; now and then with a wrong
 * GUID, an odd resource URI or no logger) and makes up to 60 calls drawn at random from every FMI
 * 2.0 function of the interface, in any order (the wrong ones included), with arguments drawn from
 * pools of ordinary, edge and absurd values: value references 0..VARIABLES+2 of any type, NaN, +-inf,
 * +-1e300, denormals, zero, negative and huge step sizes, FMU states of this or another instance,
 * corrupted serialised states. After every call that returns fmi2OK, every Real variable read with
 * fmi2OK must be finite, as must the derivatives, event indicators, states and nominals returned
 * with fmi2OK. It prints "sequences S calls C ok O" and exits 0, or prints the first violation and
 * exits 1.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "config.h"

#define FUZZ_CALLS
#include "fuzz_random.h"

static void quiet(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...) {
    (void)e, (void)n, (void)s, (void)c, (void)m;
}

static long calls = 0, oks = 0;
static int variables = 40;
static int model_exchange = 0;

static void violation(const char *what, int vr, double value) {
    printf("VIOLATION after %ld calls: %s (value reference %d, value %g)\n", calls, what, vr, value);
    exit(1);
}

/* Every Real read with OK is finite. */
static void check_reals(fmi2Component c) {
    int vr;
    for (vr = 0; vr <= variables; ++vr) {
        fmi2ValueReference r = (fmi2ValueReference)vr;
        fmi2Real v = 0.0;
        if (fmi2GetReal(c, &r, 1, &v) == fmi2OK && !isfinite(v)) violation("fmi2GetReal returned OK with a non-finite value", vr, v);
    }
}

#define NX 6
#define NZ 2

static void check_arrays(fmi2Component c) {
    fmi2Real x[NX], z[NZ];
    int j;
    if (!model_exchange) return;
    if (fmi2GetDerivatives(c, x, NX) == fmi2OK)
        for (j = 0; j < NX; ++j) if (!isfinite(x[j])) violation("fmi2GetDerivatives returned OK with a non-finite value", j, x[j]);
    if (fmi2GetContinuousStates(c, x, NX) == fmi2OK)
        for (j = 0; j < NX; ++j) if (!isfinite(x[j])) violation("fmi2GetContinuousStates returned OK with a non-finite value", j, x[j]);
    if (fmi2GetNominalsOfContinuousStates(c, x, NX) == fmi2OK)
        for (j = 0; j < NX; ++j) if (!(isfinite(x[j]) && x[j] > 0.0)) violation("a nominal returned with OK is not finite and > 0", j, x[j]);
    if (fmi2GetEventIndicators(c, z, NZ) == fmi2OK)
        for (j = 0; j < NZ; ++j) if (!isfinite(z[j])) violation("fmi2GetEventIndicators returned OK with a non-finite value", j, z[j]);
}

static fmi2Status counted(fmi2Status status) {
    calls += 1;
    if (status == fmi2OK) oks += 1;
    return status;
}

static fmi2Component instantiate(const fmi2CallbackFunctions *cb) {
    static const char *uris[] = {"file:///tmp/resources", "file:/tmp/resources", "file://localhost/tmp/resources", "",
                                 "not a uri"};
    const char *resources = getenv("FUZZ_RESOURCE_URI"); /* an FMU that reads its resources (dl_forward.c) */
    const char *uri = uris[pick(5)];
    const char *guid = pick(20) == 0 ? "{wrong}" : INSTANTIATION_TOKEN;
    fmi2Type type = model_exchange ? fmi2ModelExchange : fmi2CoSimulation;
    if (pick(30) == 0) type = model_exchange ? fmi2CoSimulation : fmi2ModelExchange;
    calls += 1;
    if (resources != NULL && pick(5) != 0) uri = resources;
    return fmi2Instantiate(pick(30) == 0 ? NULL : "fuzz", type, guid, uri, cb, fmi2False, pick(2));
}

static void one_sequence(void) {
    fmi2CallbackFunctions cb = {quiet, NULL, NULL, NULL, NULL};
    fmi2CallbackFunctions silent = {NULL, NULL, NULL, NULL, NULL};
    fmi2Component c = instantiate(pick(10) == 0 ? &silent : &cb);
    fmi2FMUstate saved[2] = {NULL, NULL};
    fmi2Byte *blob = NULL;
    size_t blob_size = 0;
    double t = 0.0;
    int k, n = 1 + (int)pick(60);
    if (c == NULL) return;
    for (k = 0; k < n; ++k) {
        fmi2Status status = fmi2Error;
        unsigned int op = pick(model_exchange ? 30 : 22);
        switch (op) {
        case 0: status = counted(fmi2SetupExperiment(c, pick(2), any_value(), pick(3) ? 0.0 : any_value(), pick(2), any_value())); break;
        case 1: case 2: status = counted(fmi2EnterInitializationMode(c)); break;
        case 3: case 4: status = counted(fmi2ExitInitializationMode(c)); break;
        case 5: case 6: case 7: { /* a set of 1..4 Reals */
            fmi2ValueReference r[4];
            fmi2Real v[4];
            size_t j, m = 1 + pick(4);
            for (j = 0; j < m; ++j) {
                r[j] = (fmi2ValueReference)pick((unsigned int)variables + 3);
                v[j] = any_value();
            }
            status = counted(fmi2SetReal(c, r, m, v));
            break;
        }
        case 8: {
            fmi2ValueReference r = (fmi2ValueReference)pick((unsigned int)variables + 3);
            fmi2Integer v = (fmi2Integer)(pick(5) == 0 ? (int)next_random() : (int)pick(12) - 2);
            status = counted(fmi2SetInteger(c, &r, 1, &v));
            break;
        }
        case 9: {
            fmi2ValueReference r = (fmi2ValueReference)pick((unsigned int)variables + 3);
            fmi2Boolean v = (fmi2Boolean)pick(3);
            status = counted(fmi2SetBoolean(c, &r, 1, &v));
            break;
        }
        case 10: {
            fmi2ValueReference r = (fmi2ValueReference)pick((unsigned int)variables + 3);
            fmi2Integer vi = 0;
            fmi2Boolean vb = 0;
            status = counted(pick(2) ? fmi2GetInteger(c, &r, 1, &vi) : fmi2GetBoolean(c, &r, 1, &vb));
            break;
        }
        case 11: case 12: case 13: { /* CS: a step (an ME instance must refuse it) */
            double h = any_step(), at = pick(8) == 0 ? any_value() : t;
            status = counted(fmi2DoStep(c, at, h, pick(2)));
            if (status == fmi2OK) t = at + h;
            break;
        }
        case 14: {
            int i = (int)pick(2);
            status = counted(fmi2GetFMUstate(c, &saved[i]));
            break;
        }
        case 15: {
            int i = (int)pick(2);
            if (saved[i] != NULL) status = counted(fmi2SetFMUstate(c, saved[i]));
            break;
        }
        case 16: { /* serialise a saved state, or deserialise a (corrupted) copy */
            int i = (int)pick(2);
            if (saved[i] != NULL && pick(2)) {
                size_t size = 0;
                if (counted(fmi2SerializedFMUstateSize(c, saved[i], &size)) == fmi2OK && size > 0 && size < 1u << 20) {
                    free(blob);
                    blob = (fmi2Byte *)malloc(size);
                    blob_size = size;
                    status = counted(fmi2SerializeFMUstate(c, saved[i], blob, size));
                }
            } else if (blob != NULL) {
                fmi2FMUstate state = NULL;
                if (pick(2)) { /* corrupt one byte or an aligned double */
                    if (pick(2)) {
                        blob[pick((unsigned int)blob_size)] ^= (fmi2Byte)(1u << pick(8));
                    } else if (blob_size >= 96) {
                        double v = VALUES[pick(N_VALUES)];
                        memcpy(blob + 80 + 8 * pick((unsigned int)((blob_size - 80) / 8)), &v, sizeof v);
                    }
                }
                status = counted(fmi2DeSerializeFMUstate(c, blob, pick(10) ? blob_size : pick((unsigned int)blob_size + 1), &state));
                if (status == fmi2OK) {
                    counted(fmi2SetFMUstate(c, state));
                    counted(fmi2FreeFMUstate(c, &state));
                }
            }
            break;
        }
        case 17: {
            int i = (int)pick(2);
            if (saved[i] != NULL) {
                status = counted(fmi2FreeFMUstate(c, &saved[i]));
                saved[i] = NULL;
            }
            break;
        }
        case 18: status = counted(fmi2Reset(c)); t = 0.0; break;
        case 19: status = counted(fmi2Terminate(c)); break;
        case 20: { /* input derivatives (CS), of any order */
            fmi2ValueReference r = (fmi2ValueReference)pick((unsigned int)variables + 3);
            fmi2Integer order = (fmi2Integer)pick(4);
            fmi2Real v = any_value();
            status = counted(fmi2SetRealInputDerivatives(c, &r, 1, &order, &v));
            break;
        }
        case 21: status = counted(fmi2SetDebugLogging(c, pick(2), 0, NULL)); break;
        /* Model Exchange */
        case 22: status = counted(fmi2EnterEventMode(c)); break;
        case 23: {
            fmi2EventInfo info;
            status = counted(fmi2NewDiscreteStates(c, &info));
            break;
        }
        case 24: status = counted(fmi2EnterContinuousTimeMode(c)); break;
        case 25: {
            fmi2Boolean enter = 0, terminate = 0;
            status = counted(fmi2CompletedIntegratorStep(c, pick(2), &enter, &terminate));
            break;
        }
        case 26: t = pick(4) ? t + 1e-5 : any_value(); status = counted(fmi2SetTime(c, t)); break;
        case 27: case 28: { /* the states moved a little, or to wild values */
            fmi2Real x[NX];
            int j;
            if (fmi2GetContinuousStates(c, x, NX) != fmi2OK) memset(x, 0, sizeof x);
            for (j = 0; j < NX; ++j) {
                if (pick(3) == 0) x[j] = any_value();
                else x[j] += 1e-7 * ((double)pick(2001) - 1000.0) * (j == 2 ? 1e4 : 1.0);
            }
            status = counted(fmi2SetContinuousStates(c, x, pick(15) ? NX : pick(8)));
            break;
        }
        default: {
            fmi2Real dx[NX];
            status = counted(fmi2GetDerivatives(c, dx, pick(15) ? NX : pick(8)));
            break;
        }
        }
        if (status == fmi2OK) {
            check_reals(c);
            check_arrays(c);
        }
    }
    for (k = 0; k < 2; ++k) if (saved[k] != NULL) fmi2FreeFMUstate(c, &saved[k]);
    free(blob);
    fmi2FreeInstance(c);
    calls += 1;
}

int main(int argc, char **argv) {
    long sequences, i;
    if (argc < 4) {
        printf("usage: call_fuzz SEQUENCES SEED VARIABLES [me]\n");
        return 3;
    }
    setvbuf(stdout, NULL, _IONBF, 0); /* the sanitizers end the process without flushing */
    sequences = atol(argv[1]);
    rng_state ^= (unsigned long long)atoll(argv[2]) * 0x9E3779B97F4A7C15ull;
    variables = atoi(argv[3]);
    model_exchange = argc > 4 && strcmp(argv[4], "me") == 0;
    for (i = 0; i < sequences; ++i) one_sequence();
    printf("sequences %ld calls %ld ok %ld\n", sequences, calls, oks);
    return 0;
}
