/*
 * launcher.c - the FMI 2.0 co-simulation entry points of gear-fmu's Python runtime on Linux.
 *
 * A host loads this library as the FMU's binaries/linux64/<modelIdentifier>.so. It brings the
 * Python interpreter into the process when the host has none, checks what PythonFMU 0.7.0's own
 * library does not, and forwards every call to that library (shipped next to it as
 * LAUNCHER_INNER_LIBRARY), which runs the PythonFMU slave, the reference runtime, unchanged.
 *
 * What it adds, each measured against PythonFMU 0.7.0 alone:
 *  - the interpreter: a host without Python (fmusim, the FMU Compliance Checker, Dymola) failed
 *    with "undefined symbol: _Py_NoneStruct"; the launcher loads the libpython of the Python that
 *    built the FMU (RTLD_GLOBAL, so numpy's extension modules resolve against it too), starts it
 *    with that Python as its program name, so its virtual environment's site-packages are found,
 *    without installing signal handlers in the host, and releases the GIL for PythonFMU;
 *  - the resource URI: file:///p, file:/p and file://localhost/p (FMI 2.0.5 section 2.1.1), with
 *    percent-escapes; PythonFMU crashed on the last two and on a missing folder;
 *  - the GUID of modelDescription.xml, which PythonFMU does not compare;
 *  - the status: PythonFMU returns OK from any call whose slave logged an error (it cannot return
 *    fmi2Error); the launcher returns the worst status the call logged, so a refused call is an
 *    Error with its reason in the log, as in the native runtime;
 *  - the log: the reason of every status above OK and the slave's notices (status OK, once per
 *    event) reach the host's logger whatever loggingOn says, as in the native runtime (PythonFMU
 *    dropped them with logging off); '%' is escaped, as the logger is printf-like;
 *  - containment: after an fmi2Fatal from PythonFMU (an exception it could not handle) the instance
 *    is refused from then on with Error, and fmi2FreeInstance does not free it, as PythonFMU
 *    would release its Python objects a second time and kill the host later;
 *  - the exit: PythonFMU 0.7.0 frees its interpreter state in a C++ static destructor and writes
 *    into it from its library destructor; the launcher calls its finalizePythonInterpreter()
 *    before either runs (an atexit handler registered after the library's static constructors).
 *
 * The life cycle (which call is allowed when) is the slave's: it refuses a call in the wrong state
 * with an error log, which this launcher turns into fmi2Error.
 *
 * The build defines (launcher_config.h, written by gear-fmu build): LAUNCHER_GUID,
 * LAUNCHER_INNER_LIBRARY, LAUNCHER_LIBPYTHON, LAUNCHER_PYTHON, LAUNCHER_SITE_SCRIPT.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <wchar.h>

#include "fmi2Functions.h"
#include "launcher_config.h"

/* ------------------------------------------------------------------ the library behind */

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2GetBooleanTYPE *get_boolean;
    fmi2GetStringTYPE *get_string;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2SetStringTYPE *set_string;
    fmi2GetFMUstateTYPE *get_fmu_state;
    fmi2SetFMUstateTYPE *set_fmu_state;
    fmi2FreeFMUstateTYPE *free_fmu_state;
    fmi2SerializedFMUstateSizeTYPE *serialized_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2DoStepTYPE *do_step;
    fmi2GetRealStatusTYPE *get_real_status;
    void (*finalize)(void);
} Inner;

/* Process-wide on purpose: the interpreter and the library behind are process-wide too. */
static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
static Inner inner;
static int inner_loaded = 0;

static void finalize_inner(void) {
    if (inner.finalize != NULL) inner.finalize();
}

/* The interpreter: the host's own if it has one, else the building Python's libpython, started
   once. Returns NULL, or why it failed. */
static const char *ensure_python(char *why, size_t size) {
    typedef int is_initialized_t(void);
    typedef wchar_t *decode_t(const char *, size_t *);
    typedef void set_program_name_t(const wchar_t *);
    typedef void initialize_t(int);
    typedef int run_t(const char *);
    typedef void *save_thread_t(void);
    void *library = RTLD_DEFAULT;
    is_initialized_t *is_initialized;
    decode_t *decode;
    set_program_name_t *set_program_name;
    initialize_t *initialize;
    run_t *run;
    save_thread_t *save_thread;

    *(void **)(&is_initialized) = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_initialized == NULL) { /* no Python in this process: bring the one that built the FMU */
        library = dlopen(LAUNCHER_LIBPYTHON, RTLD_NOW | RTLD_GLOBAL);
        if (library == NULL) {
            snprintf(why, size, "this FMU's Python runtime needs %s, the Python that built it (%s); install that "
                     "Python, or rebuild the FMU with --runtime native, which needs none", LAUNCHER_LIBPYTHON, dlerror());
            return why;
        }
        *(void **)(&is_initialized) = dlsym(library, "Py_IsInitialized");
        if (is_initialized == NULL) {
            snprintf(why, size, "%s is not a Python library (no Py_IsInitialized)", LAUNCHER_LIBPYTHON);
            return why;
        }
    }
    if (is_initialized()) return NULL; /* a Python host (fmpy, libcosimpy): its interpreter runs the slave */
    *(void **)(&decode) = dlsym(library, "Py_DecodeLocale");
    *(void **)(&set_program_name) = dlsym(library, "Py_SetProgramName"); /* gone in 3.13: then sys.path below */
    *(void **)(&initialize) = dlsym(library, "Py_InitializeEx");
    *(void **)(&run) = dlsym(library, "PyRun_SimpleString");
    *(void **)(&save_thread) = dlsym(library, "PyEval_SaveThread");
    if (decode == NULL || initialize == NULL || run == NULL || save_thread == NULL) {
        snprintf(why, size, "the Python library in this process lacks the embedding API (Py_InitializeEx)");
        return why;
    }
    if (set_program_name != NULL) {
        wchar_t *program = decode(LAUNCHER_PYTHON, NULL); /* kept for the interpreter's lifetime */
        if (program != NULL) set_program_name(program);
    }
    initialize(0); /* 0: the host keeps its signal handlers */
    if (run(LAUNCHER_SITE_SCRIPT) != 0) {
        snprintf(why, size, "the Python started, but adding the site-packages of %s failed", LAUNCHER_PYTHON);
        return why;
    }
    save_thread(); /* PythonFMU takes the GIL with PyGILState_Ensure in every call, from any thread */
    return NULL;
}

#define RESOLVE(field, symbol)                                              \
    do {                                                                    \
        *(void **)(&inner.field) = dlsym(handle, symbol);                   \
        if (inner.field == NULL) {                                          \
            snprintf(why, size, "%s lacks %s", LAUNCHER_INNER_LIBRARY, symbol); \
            return why;                                                     \
        }                                                                   \
    } while (0)

/* The library behind, next to this one; loaded once and never unloaded (its unload path is the
   faulty one). Returns NULL, or why it failed. Called with load_lock held. */
static const char *load_inner(char *why, size_t size) {
    Dl_info self;
    char path[4096];
    char *slash;
    void *handle;
    if (inner_loaded) return NULL;
    if (ensure_python(why, size) != NULL) return why;
    if (dladdr((void *)&inner, &self) == 0 || self.dli_fname == NULL) {
        snprintf(why, size, "the launcher cannot find its own file");
        return why;
    }
    if (strlen(self.dli_fname) + strlen(LAUNCHER_INNER_LIBRARY) + 2 > sizeof path) {
        snprintf(why, size, "the FMU's binaries folder path is too long (%s)", self.dli_fname);
        return why;
    }
    /* this library stays too: the host may unload it while PythonFMU's threads and the exit handler
       below still point into it (RTLD_NODELETE on the handle the host already holds) */
    handle = dlopen(self.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    if (handle == NULL) {
        snprintf(why, size, "the launcher cannot pin itself: %s", dlerror());
        return why;
    }
    strcpy(path, self.dli_fname);
    slash = strrchr(path, '/');
    strcpy(slash != NULL ? slash + 1 : path, LAUNCHER_INNER_LIBRARY);
    handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) {
        snprintf(why, size, "PythonFMU's library could not be loaded: %s", dlerror());
        return why;
    }
    RESOLVE(instantiate, "fmi2Instantiate");
    RESOLVE(free_instance, "fmi2FreeInstance");
    RESOLVE(set_debug_logging, "fmi2SetDebugLogging");
    RESOLVE(setup_experiment, "fmi2SetupExperiment");
    RESOLVE(enter_initialization_mode, "fmi2EnterInitializationMode");
    RESOLVE(exit_initialization_mode, "fmi2ExitInitializationMode");
    RESOLVE(terminate, "fmi2Terminate");
    RESOLVE(reset, "fmi2Reset");
    RESOLVE(get_real, "fmi2GetReal");
    RESOLVE(get_integer, "fmi2GetInteger");
    RESOLVE(get_boolean, "fmi2GetBoolean");
    RESOLVE(get_string, "fmi2GetString");
    RESOLVE(set_real, "fmi2SetReal");
    RESOLVE(set_integer, "fmi2SetInteger");
    RESOLVE(set_boolean, "fmi2SetBoolean");
    RESOLVE(set_string, "fmi2SetString");
    RESOLVE(get_fmu_state, "fmi2GetFMUstate");
    RESOLVE(set_fmu_state, "fmi2SetFMUstate");
    RESOLVE(free_fmu_state, "fmi2FreeFMUstate");
    RESOLVE(serialized_size, "fmi2SerializedFMUstateSize");
    RESOLVE(serialize, "fmi2SerializeFMUstate");
    RESOLVE(deserialize, "fmi2DeSerializeFMUstate");
    RESOLVE(do_step, "fmi2DoStep");
    RESOLVE(get_real_status, "fmi2GetRealStatus");
    *(void **)(&inner.finalize) = dlsym(handle, "finalizePythonInterpreter");
    atexit(finalize_inner); /* after the library's static constructors: runs before its destructors */
    inner_loaded = 1;
    return NULL;
}

/* ------------------------------------------------------------------ an instance */

typedef struct {
    fmi2Component component; /* PythonFMU's */
    fmi2CallbackFunctions host;
    fmi2CallbackFunctions ours; /* PythonFMU keeps a pointer to these: they live with the instance */
    char *name;
    int broken; /* PythonFMU returned fmi2Fatal: refuse everything, never free its objects */
    fmi2Status worst; /* the worst status logged during the current call */
} Instance;

static void send(const fmi2CallbackFunctions *host, const char *name, fmi2Status status, const char *message) {
    static const char *const categories[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                             "logStatusFatal", "logAll"};
    char escaped[4096];
    size_t i = 0, j = 0;
    if (host == NULL || host->logger == NULL) return;
    while (message != NULL && message[i] != '\0' && j + 2 < sizeof escaped) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i++];
    }
    escaped[j] = '\0';
    host->logger(host->componentEnvironment, name, status,
                 categories[(unsigned)status <= 5u ? (unsigned)status : 0u], escaped);
}

/* PythonFMU's messages, on their way to the host. */
static void relay(fmi2ComponentEnvironment environment, fmi2String name, fmi2Status status, fmi2String category,
                  fmi2String message, ...) {
    Instance *inst = (Instance *)environment;
    (void)category;
    if (inst == NULL) return;
    if (status > inst->worst && status <= fmi2Fatal) inst->worst = status;
    /* the slave's notices (status OK, once per event) pass whatever loggingOn says, as the native runtime's */
    send(&inst->host, name != NULL ? name : inst->name, status, message); /* PythonFMU formats its own text */
}

static fmi2Status refuse(const Instance *inst, const char *message) {
    send(&inst->host, inst->name, fmi2Error, message);
    return fmi2Error;
}

/* What the call returns: PythonFMU's status, or the worst one its slave logged when that is worse. */
static fmi2Status outcome(Instance *inst, fmi2Status status) {
    if (inst->worst > status) status = inst->worst;
    if (status == fmi2Fatal) {
        inst->broken = 1;
        return refuse(inst, "the Python slave failed (see the message before); every later call is refused, "
                            "free the instance");
    }
    if (status == fmi2Pending) return fmi2Error; /* never asynchronous */
    return status;
}

#define BEGIN(c)                                                                                        \
    Instance *inst = (Instance *)(c);                                                                    \
    if (inst == NULL) return fmi2Error;                                                                  \
    if (inst->broken) return refuse(inst, "this instance failed before (fmi2Fatal); free it");          \
    inst->worst = fmi2OK

#define FORWARD(c, call) \
    BEGIN(c);            \
    return outcome(inst, inner.call)

/* ------------------------------------------------------------------ the resource folder */

static int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The absolute path of a file URI (file:///p, file:/p, file://localhost/p) or of a plain absolute
   path, percent-decoded, without a trailing '/'. Returns NULL, or why the location is refused. */
static const char *resource_path(const char *location, char *path, size_t size, char *why, size_t why_size) {
    const char *p = location;
    size_t j = 0;
    if (location == NULL || location[0] == '\0') {
        snprintf(why, why_size, "fmi2Instantiate: fmuResourceLocation is empty; give the file URI of the FMU's "
                 "resources folder");
        return why;
    }
    if (strncmp(p, "file:", 5) == 0) {
        p += 5;
        if (strncmp(p, "//", 2) == 0) {
            p += 2;
            if (strncmp(p, "localhost/", 10) == 0) p += 9;
            else if (*p != '/') {
                snprintf(why, why_size, "fmi2Instantiate: fmuResourceLocation %s names a remote host; only a local "
                         "file URI (file:///path, file:/path or file://localhost/path) can be read", location);
                return why;
            }
        }
    }
    if (*p != '/') {
        snprintf(why, why_size, "fmi2Instantiate: fmuResourceLocation %s is not an absolute file URI "
                 "(file:///path, file:/path or file://localhost/path)", location);
        return why;
    }
    for (; *p != '\0'; ++p) {
        char c = *p;
        if (c == '%') {
            int hi = hex_value(p[1]), lo = hi < 0 ? -1 : hex_value(p[2]);
            if (lo < 0) {
                snprintf(why, why_size, "fmi2Instantiate: fmuResourceLocation %s has a broken %%-escape", location);
                return why;
            }
            c = (char)(hi * 16 + lo);
            p += 2;
        }
        if (c == '\0' || j + 1 >= size) {
            snprintf(why, why_size, "fmi2Instantiate: fmuResourceLocation %s is too long or holds a NUL", location);
            return why;
        }
        path[j++] = c;
    }
    while (j > 1 && path[j - 1] == '/') --j;
    path[j] = '\0';
    return NULL;
}

static int is_file(const char *folder, const char *name) {
    char path[4200];
    struct stat info;
    snprintf(path, sizeof path, "%s/%s", folder, name);
    return stat(path, &info) == 0 && S_ISREG(info.st_mode);
}

/* ------------------------------------------------------------------ version, logging, life */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    char why[4600], path[4096], uri[4200];
    const char *problem = NULL, *name = instanceName != NULL ? instanceName : "?";
    Instance *inst;
    size_t i, j = 0;
    if (functions == NULL) return NULL;
    if (instanceName == NULL || instanceName[0] == '\0') {
        problem = "fmi2Instantiate: the instance name must be a non-empty string";
    } else if (fmuType != fmi2CoSimulation) {
        problem = "fmi2Instantiate: this FMU supports co-simulation only (fmuType must be fmi2CoSimulation)";
    } else if (fmuGUID == NULL || strcmp(fmuGUID, LAUNCHER_GUID) != 0) {
        problem = "fmi2Instantiate: the GUID does not match this FMU's modelDescription.xml (" LAUNCHER_GUID ")";
    } else if ((problem = resource_path(fmuResourceLocation, path, sizeof path, why, sizeof why)) == NULL) {
        if (!is_file(path, "slavemodule.txt")) {
            snprintf(why, sizeof why, "fmi2Instantiate: %s is not this FMU's resources folder (no slavemodule.txt "
                     "in it); pass the file URI of the extracted FMU's resources folder", path);
            problem = why;
        } else if (strstr(path, "%20") != NULL) { /* PythonFMU would read it as a space */
            snprintf(why, sizeof why, "fmi2Instantiate: the resources path %s holds \"%%20\", which PythonFMU "
                     "misreads; extract the FMU elsewhere", path);
            problem = why;
        }
    }
    if (problem == NULL) {
        pthread_mutex_lock(&load_lock);
        problem = load_inner(why, sizeof why);
        pthread_mutex_unlock(&load_lock);
    }
    if (problem != NULL) {
        send(functions, name, fmi2Error, problem); /* why there is no instance, whatever loggingOn says */
        return NULL;
    }
    /* PythonFMU removes "file://" and turns "%20" into spaces: give it exactly that form */
    strcpy(uri, "file://");
    j = strlen(uri);
    for (i = 0; path[i] != '\0' && j + 4 < sizeof uri; ++i) {
        if (path[i] == ' ') {
            memcpy(uri + j, "%20", 3);
            j += 3;
        } else {
            uri[j++] = path[i];
        }
    }
    uri[j] = '\0';
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (inst == NULL) return NULL;
    inst->name = (char *)malloc(strlen(instanceName) + 1);
    if (inst->name == NULL) {
        free(inst);
        return NULL;
    }
    strcpy(inst->name, instanceName);
    inst->host = *functions;
    inst->ours = *functions;
    inst->ours.logger = relay;
    inst->ours.componentEnvironment = inst;
    (void)loggingOn; /* PythonFMU always logs: a refusal's reason and the notices always reach the host */
    inst->component = inner.instantiate(instanceName, fmuType, fmuGUID, uri, &inst->ours, visible, fmi2True);
    if (inst->component == NULL || inst->worst == fmi2Fatal) {
        if (inst->component == NULL) send(functions, name, fmi2Error, "fmi2Instantiate: the Python slave could not be "
                                          "created (see the message before)");
        /* a PythonFMU instance that failed is not freed: its objects were released already */
        free(inst->name);
        free(inst);
        return NULL;
    }
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (inst == NULL) return;
    if (!inst->broken) inner.free_instance(inst->component);
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories, const fmi2String categories[]) {
    BEGIN(c);
    if (nCategories > 0 && categories == NULL) return refuse(inst, "fmi2SetDebugLogging: a NULL array with n > 0");
    (void)loggingOn;
    return outcome(inst, inner.set_debug_logging(inst->component, fmi2True, nCategories, categories));
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    FORWARD(c, setup_experiment(inst->component, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { FORWARD(c, enter_initialization_mode(inst->component)); }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) { FORWARD(c, exit_initialization_mode(inst->component)); }

fmi2Status fmi2Terminate(fmi2Component c) { FORWARD(c, terminate(inst->component)); }

fmi2Status fmi2Reset(fmi2Component c) { FORWARD(c, reset(inst->component)); }

/* ------------------------------------------------------------------ variables */

/* One get or set of the variables, its arrays checked: fmi2<Name> forwarding to inner.<field>. */
#define ACCESS(Name, field, Type)                                                                  \
    fmi2Status fmi2##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, Type value[]) { \
        BEGIN(c);                                                                                  \
        if (nvr > 0 && (vr == NULL || value == NULL)) {                                            \
            return refuse(inst, "variable access: a NULL array was passed with n > 0");            \
        }                                                                                          \
        return outcome(inst, inner.field(inst->component, vr, nvr, value));                        \
    }

ACCESS(GetReal, get_real, fmi2Real)
ACCESS(GetInteger, get_integer, fmi2Integer)
ACCESS(GetBoolean, get_boolean, fmi2Boolean)
ACCESS(GetString, get_string, fmi2String)
ACCESS(SetReal, set_real, const fmi2Real)
ACCESS(SetInteger, set_integer, const fmi2Integer)
ACCESS(SetBoolean, set_boolean, const fmi2Boolean)
ACCESS(SetString, set_string, const fmi2String)

/* ------------------------------------------------------------------ FMU states */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    BEGIN(c);
    if (state == NULL) return refuse(inst, "fmi2GetFMUstate: the state pointer is NULL");
    if (*state != NULL) { /* an update of a state the host holds: PythonFMU would overwrite (leak) it */
        fmi2Status freed = inner.free_fmu_state(inst->component, state);
        if (freed > fmi2Warning) return outcome(inst, freed);
        *state = NULL;
    }
    return outcome(inst, inner.get_fmu_state(inst->component, state));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    BEGIN(c);
    if (state == NULL) return refuse(inst, "fmi2SetFMUstate: the state is NULL");
    return outcome(inst, inner.set_fmu_state(inst->component, state));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    BEGIN(c);
    fmi2Status status;
    if (state == NULL || *state == NULL) return fmi2OK; /* nothing to free */
    status = outcome(inst, inner.free_fmu_state(inst->component, state));
    if (status <= fmi2Warning) *state = NULL;
    return status;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    BEGIN(c);
    if (state == NULL || size == NULL) return refuse(inst, "fmi2SerializedFMUstateSize: a NULL state or size");
    return outcome(inst, inner.serialized_size(inst->component, state, size));
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte serializedState[], size_t size) {
    size_t needed = 0;
    BEGIN(c);
    if (state == NULL || (size > 0 && serializedState == NULL)) {
        return refuse(inst, "fmi2SerializeFMUstate: a NULL state or buffer");
    }
    if (outcome(inst, inner.serialized_size(inst->component, state, &needed)) > fmi2Warning) return fmi2Error;
    if (size < needed) { /* PythonFMU would write past the host's buffer */
        char message[160];
        snprintf(message, sizeof message, "fmi2SerializeFMUstate: the buffer holds %lu bytes, the state needs %lu "
                 "(fmi2SerializedFMUstateSize)", (unsigned long)size, (unsigned long)needed);
        return refuse(inst, message);
    }
    return outcome(inst, inner.serialize(inst->component, state, serializedState, needed));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *state) {
    BEGIN(c);
    if (state == NULL || (size > 0 && serializedState == NULL)) {
        return refuse(inst, "fmi2DeSerializeFMUstate: a NULL buffer or state pointer");
    }
    if (*state != NULL) { /* an update: free the one held first */
        fmi2Status freed = inner.free_fmu_state(inst->component, state);
        if (freed > fmi2Warning) return outcome(inst, freed);
        *state = NULL;
    }
    return outcome(inst, inner.deserialize(inst->component, serializedState, size, state));
}

/* ------------------------------------------------------------------ what the slave does not offer */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    BEGIN(c);
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return refuse(inst, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative is false)");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    BEGIN(c);
    (void)vr, (void)nvr, (void)order, (void)value;
    return refuse(inst, "fmi2SetRealInputDerivatives: not provided (canInterpolateInputs is false); the native "
                        "runtime takes input derivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    BEGIN(c);
    (void)vr, (void)nvr, (void)order, (void)value;
    return refuse(inst, "fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder is 0)");
}

/* ------------------------------------------------------------------ co-simulation */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    FORWARD(c, do_step(inst->component, currentCommunicationPoint, communicationStepSize,
                       noSetFMUStatePriorToCurrentPoint));
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN(c);
    return refuse(inst, "fmi2CancelStep: doStep never runs asynchronously here");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    BEGIN(c);
    (void)s, (void)value;
    return refuse(inst, "fmi2GetStatus: no asynchronous step to ask about (fmi2DoStep never returns Pending)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN(c);
    if (value == NULL) return refuse(inst, "fmi2GetRealStatus: the value pointer is NULL");
    return outcome(inst, inner.get_real_status(inst->component, s, value));
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    BEGIN(c);
    (void)s, (void)value;
    return refuse(inst, "fmi2GetIntegerStatus: no Integer status is defined for co-simulation");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN(c);
    if (value == NULL) return refuse(inst, "fmi2GetBooleanStatus: the value pointer is NULL");
    if (s != fmi2Terminated) return refuse(inst, "fmi2GetBooleanStatus: only fmi2Terminated is defined");
    *value = fmi2False; /* the slave never asks to end the simulation; a refused step is the host's to retry */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    BEGIN(c);
    (void)s, (void)value;
    return refuse(inst, "fmi2GetStringStatus: no asynchronous step to ask about");
}

/* PythonFMU 0.7.0's export, forwarded: the slave's exit guard calls it from Python's atexit. */
__attribute__((visibility("default"))) void finalizePythonInterpreter(void) { finalize_inner(); }
