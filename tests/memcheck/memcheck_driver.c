/* Memory-check driver for `make check-memory`: runs every model of the Drillstring
 * FMU through the FMI 2.0 calls an importer makes -- instantiate, stick-slip steps
 * with changing inputs, FMU state get/set/serialize/deserialize (replays compared
 * bit for bit, also in a second instance), terminate, reset, free in every state --
 * and through the error paths (bad parameters, a CVODE failure, illegal calls,
 * corrupt state bytes, bad log categories, resource URIs).
 *
 * Built twice: against the shipped binary through dlopen (run under valgrind), and
 * linked with the FMU's sources compiled with AddressSanitizer/UBSan (-DDIRECT_LINK).
 * Exit status 0 only if every call returned what it should; the tools add their own
 * verdict on memory errors and leaks.
 *
 * Usage: memcheck_driver [path/to/Drillstring.so] [steps_scale]
 *        memcheck_driver --soak STEPS [path/to/Drillstring.so]
 * The soak (`make soak`) steps one instance STEPS times at 1 ms with changing
 * inputs and checks that the resident memory stays flat after the first 10 %.
 */
#include <math.h>
#include <stdarg.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifndef DIRECT_LINK
#include <dlfcn.h>
#else
#include "fmi2/instance.h" /* instance_find_file: not exported, so tested in the linked build */
#endif

#include "fmi2Functions.h"
#include "variables.h"

typedef struct {
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetDebugLoggingTYPE *SetDebugLogging;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2GetStringTYPE *GetString;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2DoStepTYPE *DoStep;
    fmi2GetRealStatusTYPE *GetRealStatus;
    fmi2GetStatusTYPE *GetStatus;
    fmi2CancelStepTYPE *CancelStep;
} Fmi;

typedef struct {
    long messages, errors, warnings;
    char last_error[1024];
} Env;

static long failures = 0;

#define CHECK(cond, ...)                                                                                               \
    do {                                                                                                               \
        if (!(cond)) {                                                                                                 \
            failures++;                                                                                                \
            fprintf(stderr, "memcheck_driver:%d: check failed: %s: ", __LINE__, #cond);                                \
            fprintf(stderr, __VA_ARGS__);                                                                              \
            fprintf(stderr, "\n");                                                                                     \
        }                                                                                                              \
    } while (0)

/* An importer's logger: formats the message as FMI Library does. */
static void logger(fmi2ComponentEnvironment environment, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    Env *env = (Env *)environment;
    char text[1024];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    (void)name;
    (void)category;
    env->messages++;
    if (status == fmi2Error) {
        env->errors++;
        memcpy(env->last_error, text, sizeof text);
    }
    if (status == fmi2Warning) env->warnings++;
}

static void *load(Fmi *f, const char *path)
{
#ifdef DIRECT_LINK
    (void)path;
#define BIND(name) f->name = fmi2##name
#else
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "memcheck_driver: %s\n", dlerror());
        exit(2);
    }
#define BIND(name)                                                                                                     \
    do {                                                                                                               \
        *(void **)(&f->name) = dlsym(lib, "fmi2" #name);                                                               \
        if (!f->name) {                                                                                                \
            fprintf(stderr, "memcheck_driver: %s exports no fmi2" #name "\n", path);                                   \
            exit(2);                                                                                                   \
        }                                                                                                              \
    } while (0)
#endif
    BIND(Instantiate);
    BIND(FreeInstance);
    BIND(SetDebugLogging);
    BIND(SetupExperiment);
    BIND(EnterInitializationMode);
    BIND(ExitInitializationMode);
    BIND(Terminate);
    BIND(Reset);
    BIND(GetReal);
    BIND(GetInteger);
    BIND(GetBoolean);
    BIND(SetBoolean);
    BIND(SetReal);
    BIND(SetInteger);
    BIND(GetString);
    BIND(SetString);
    BIND(GetFMUstate);
    BIND(SetFMUstate);
    BIND(FreeFMUstate);
    BIND(SerializedFMUstateSize);
    BIND(SerializeFMUstate);
    BIND(DeSerializeFMUstate);
    BIND(DoStep);
    BIND(GetRealStatus);
    BIND(GetStatus);
    BIND(CancelStep);
#ifdef DIRECT_LINK
    return NULL;
#else
    return lib;
#endif
}

static Fmi fmi;
static fmi2CallbackFunctions callbacks;

static fmi2Component make(Env *env, const char *name, fmi2Boolean logging)
{
    fmi2Component c;
    memset(env, 0, sizeof *env);
    callbacks.logger = logger;
    callbacks.allocateMemory = calloc;
    callbacks.freeMemory = free;
    callbacks.stepFinished = NULL;
    callbacks.componentEnvironment = env;
    c = fmi.Instantiate(name, fmi2CoSimulation, MODEL_GUID, "file:///tmp/memcheck%20resources/", &callbacks, fmi2False,
                        logging);
    CHECK(c != NULL, "fmi2Instantiate returned NULL");
    /* every category, logCalls included: exercises the message formatting on every call */
    if (c && logging) CHECK(fmi.SetDebugLogging(c, fmi2True, 0, NULL) == fmi2OK, "SetDebugLogging");
    return c;
}

/* set one variable by value reference, through the setter of its type */
static fmi2Status set(fmi2Component c, int vr, double value)
{
    int i = variable_index((unsigned int)vr);
    fmi2ValueReference ref = (fmi2ValueReference)vr;
    if (i >= 0 && (VARIABLES[i].type == TYPE_INTEGER || VARIABLES[i].type == TYPE_ENUMERATION)) {
        fmi2Integer k = (fmi2Integer)value;
        return fmi.SetInteger(c, &ref, 1, &k);
    }
    if (i >= 0 && VARIABLES[i].type == TYPE_BOOLEAN) {
        fmi2Boolean b = value != 0.0;
        return fmi.SetBoolean(c, &ref, 1, &b);
    }
    return fmi.SetReal(c, &ref, 1, &value);
}

static double get(fmi2Component c, int vr)
{
    fmi2ValueReference ref = (fmi2ValueReference)vr;
    fmi2Real x = NAN;
    CHECK(fmi.GetReal(c, &ref, 1, &x) == fmi2OK, "GetReal(%d)", vr);
    return x;
}

typedef struct {
    int vr;
    double value;
} Setting;

#define MAX_SETTINGS 5 /* a case's settings, the last {0, 0} */
typedef struct {
    const char *label;
    Setting settings[MAX_SETTINGS];
    int expect_stick_slip;
} Case;

/* One stick-slip case per model (a new model adds its row), run first: its bit must
 * stick and slip within the 13 s of a case. */
static const struct {
    int model;
    Case k;
} STICK_SLIP[] = {
    {ModelKind_dlpm, {"stick-slip: string B at 60 rpm", {{0, 0}}, 1}},
    {ModelKind_fe, {"stick-slip: the FE defaults at 60 rpm", {{0, 0}}, 1}},
    {ModelKind_lumped,
     {"stick-slip: Navarro-Lopez chain at 10 kN.m",
      {{VR_drive_mode, DriveMode_torque}, {VR_drive_torque, 10000.0}, {0, 0}},
      1}},
};

/* Further cases applied to every model; a model ignores what it does not use. */
static const Case CASES[] = {
    {"torque mode with collar",
     {{VR_drive_mode, DriveMode_torque}, {VR_collar_length, 200.0}, {VR_drive_torque, 11000.0}, {0, 0}},
     0},
    {"steady start", {{VR_initial_state, InitialState_steady}, {0, 0}}, 0},
    {"tanh-rational bit", {{VR_friction_law, FrictionLaw_tanh_rational}, {0, 0}}, 0},
    /* the axial laws (refused by fe): their contact roots come after the Karnopp pair */
    {"rgd bit, 30 m/h", {{VR_bit_rock_law, BitRockLaw_rgd}, {VR_hook_speed, 30.0 / 3600.0}, {0, 0}}, 0},
    {"formation contact, 30 m/h",
     {{VR_bit_rock_law, BitRockLaw_formation_contact}, {VR_hook_speed, 30.0 / 3600.0}, {0, 0}},
     0},
    /* the survey of WELL_TRAJECTORY with wall friction, tripping in */
    {"wall friction, running in", {{VR_wall_friction, 0.3}, {VR_hook_speed, 0.2}, {VR_wall_segments, 40}, {0, 0}}, 0},
    {"wall friction, rotating off bottom", {{VR_wall_friction, 0.3}, {VR_wob_setpoint, 0.0}, {0, 0}}, 0},
    /* the axial line's friction nodes (dlpm) */
    {"wall friction, formation contact, running in",
     {{VR_bit_rock_law, BitRockLaw_formation_contact}, {VR_wall_friction, 0.3}, {VR_hook_speed, 0.2}, {0, 0}},
     0},
    /* fe: the survey's inclined hole, an imbalanced collar whirling against the wall with friction */
    {"wall contact, imbalance, friction",
     {{VR_hole_diameter, 0.3}, {VR_collar_eccentricity, 0.01}, {VR_wall_friction, 0.3}, {VR_fe_coupling, 0}, {0, 0}},
     0},
    {"wall friction at discs 2 and 3",
     {{VR_lumped_wall_friction_2, 2000.0}, {VR_lumped_wall_friction_3, 2000.0}, {0, 0}},
     0},
    /* the other CVODE method of each model: BDF with CVODE's dense Newton matrix (dlpm,
     * lumped), Adams on modes whose bit keeps turning (fe) */
    {"solver bdf", {{VR_solver, IntegrationMethod_bdf}, {0, 0}}, 0},
    {"solver adams, 12 modes, steady tanh-rational bit",
     {{VR_solver, IntegrationMethod_adams},
      {VR_fe_modes, 12},
      {VR_friction_law, FrictionLaw_tanh_rational},
      {VR_initial_state, InitialState_steady},
      {0, 0}},
     0},
};

/* A String parameter every instance sets (the same in all: a state carries it, and an
 * initialized instance takes only a state of its own fixed parameters): a deviated
 * survey the models read, written by write_survey() before the first instance */
#define WELL_TRAJECTORY "file:///tmp/memcheck%20resources/well%207.csv"
#define SURVEY_DIR "/tmp/memcheck resources"
#define SURVEY_FILE SURVEY_DIR "/well 7.csv"

static void write_survey(void)
{
    FILE *f;
    if (mkdir(SURVEY_DIR, 0700) != 0 && errno != EEXIST) return;
    /* written whole, then renamed: other runs may read it at the same time */
    f = fopen(SURVEY_FILE ".tmp", "w");
    if (!f) return;
    fputs("md [m],inclination [deg],azimuth [deg]\n0,0,0\n300,0,0\n800,40,30\n3000,60,80\n", f);
    fclose(f);
    rename(SURVEY_FILE ".tmp", SURVEY_FILE);
}

static void set_text(fmi2Component c, int vr, const char *text)
{
    fmi2ValueReference ref = (fmi2ValueReference)vr;
    CHECK(fmi.SetString(c, &ref, 1, &text) == fmi2OK, "SetString(%d)", vr);
    CHECK(fmi.SetString(c, &ref, 1, &text) == fmi2OK, "SetString(%d) again", vr); /* frees the first copy */
}

static void check_text(fmi2Component c, int vr, const char *text)
{
    fmi2ValueReference ref = (fmi2ValueReference)vr;
    fmi2String value = NULL;
    CHECK(fmi.GetString(c, &ref, 1, &value) == fmi2OK && value && strcmp(value, text) == 0, "GetString(%d) = %s", vr,
          value ? value : "(null)");
}

static int initialize(fmi2Component c, int model, const Case *k, Env *env)
{
    int i;
    CHECK(fmi.SetupExperiment(c, fmi2True, 1e-6, 0.0, fmi2False, 0.0) == fmi2OK, "SetupExperiment");
    CHECK(set(c, VR_string_model, model) == fmi2OK, "set model");
    set_text(c, VR_well_trajectory, WELL_TRAJECTORY);
    for (i = 0; k && i < MAX_SETTINGS && k->settings[i].vr; i++)
        CHECK(set(c, k->settings[i].vr, k->settings[i].value) == fmi2OK, "set %d", k->settings[i].vr);
    CHECK(fmi.EnterInitializationMode(c) == fmi2OK, "EnterInitializationMode");
    if (fmi.ExitInitializationMode(c) != fmi2OK) {
        CHECK(strstr(env->last_error, "not available") != NULL, "ExitInitializationMode: %s", env->last_error);
        return 1;
    }
    check_text(c, VR_well_trajectory, WELL_TRAJECTORY);
    return 0;
}

/* Steps from t0 to t1 with controller-like inputs; returns the number of stick/slip
 * changes and records bit_speed after every step into trace (if given). */
static int run(fmi2Component c, double t0, double t1, double h, double *trace)
{
    fmi2ValueReference outs[4] = {VR_bit_speed, VR_surface_torque, VR_tob, VR_twist};
    fmi2ValueReference stuck_vr = VR_stuck, in[2] = {VR_drive_speed, VR_wob_setpoint};
    fmi2Real y[4], u[2];
    fmi2Boolean stuck = fmi2False, was = fmi2False;
    long n = lround((t1 - t0) / h), k;
    int changes = 0;
    for (k = 0; k < n; k++) {
        double t = t0 + k * h;
        u[0] = 6.0 + 0.5 * sin(0.7 * t);
        u[1] = 97347.0 * (1 + 0.05 * sin(1.3 * t));
        if (fmi.SetReal(c, in, 2, u) != fmi2OK || fmi.DoStep(c, t, h, fmi2True) != fmi2OK) {
            CHECK(0, "step at t = %g failed", t);
            return changes;
        }
        CHECK(fmi.GetReal(c, outs, 4, y) == fmi2OK, "GetReal outputs");
        CHECK(fmi.GetBoolean(c, &stuck_vr, 1, &stuck) == fmi2OK, "GetBoolean stuck");
        if (k > 0 && stuck != was) changes++;
        was = stuck;
        if (trace) trace[k] = y[0];
        if (k % 250 == 0) get(c, VR_string_energy);
    }
    return changes;
}

static unsigned char *serialize(fmi2Component c, fmi2FMUstate s, size_t *size)
{
    unsigned char *bytes;
    CHECK(fmi.SerializedFMUstateSize(c, s, size) == fmi2OK, "SerializedFMUstateSize");
    bytes = (unsigned char *)malloc(*size);
    CHECK(fmi.SerializeFMUstate(c, s, (fmi2Byte *)bytes, *size) == fmi2OK, "SerializeFMUstate");
    return bytes;
}

static void stick_slip_case(int model, const char *model_name, const Case *k, double scale)
{
    Env env, env2;
    fmi2Component a = make(&env, "memcheck a", fmi2True), b;
    fmi2FMUstate state = NULL, copy = NULL;
    double t_save = 10.0 * scale, span = 3.0 * scale, h = 1e-3;
    long n = lround(span / h);
    double *first = (double *)calloc((size_t)n, sizeof(double));
    double *again = (double *)calloc((size_t)n, sizeof(double));
    double *other = (double *)calloc((size_t)n, sizeof(double));
    unsigned char *bytes;
    size_t size = 0;
    int changes;
    if (!a) return;
    if (initialize(a, model, k, &env)) {
        /* the FE bit does not move axially: it refuses the axial laws, naming them */
        int refused = model == ModelKind_fe && k->settings[0].vr == VR_bit_rock_law &&
                      strstr(env.last_error, "bit_rock_law = ") && strstr(env.last_error, "string_model = fe");
        CHECK(refused, "%s/%s: initialization failed: %s", model_name, k->label, env.last_error);
        fmi.FreeInstance(a);
        free(first), free(again), free(other);
        return;
    }
    CHECK(get(a, VR_torsional_frequency_1) > 0, "torsional_frequency_1");
    changes = run(a, 0.0, t_save, h, NULL);
    CHECK(fmi.GetFMUstate(a, &state) == fmi2OK, "GetFMUstate");
    CHECK(fmi.GetFMUstate(a, &state) == fmi2OK, "GetFMUstate into an existing state");
    bytes = serialize(a, state, &size);
    changes += run(a, t_save, t_save + span, h, first);
    CHECK(fmi.SetFMUstate(a, state) == fmi2OK, "SetFMUstate");
    run(a, t_save, t_save + span, h, again);
    CHECK(memcmp(first, again, (size_t)n * sizeof(double)) == 0, "%s/%s: replay differs", model_name, k->label);

    /* the serialized bytes in a second instance of the same configuration */
    b = make(&env2, "memcheck b", fmi2False);
    if (b) {
        initialize(b, model, k, &env2);
        CHECK(fmi.DeSerializeFMUstate(b, (const fmi2Byte *)bytes, size, &copy) == fmi2OK, "DeSerializeFMUstate");
        CHECK(fmi.SetFMUstate(b, copy) == fmi2OK, "SetFMUstate in b");
        check_text(b, VR_well_trajectory, WELL_TRAJECTORY);
        CHECK(fmi.FreeFMUstate(b, &copy) == fmi2OK && copy == NULL, "FreeFMUstate in b");
        run(b, t_save, t_save + span, h, other);
        CHECK(memcmp(first, other, (size_t)n * sizeof(double)) == 0, "%s/%s: replay in b differs", model_name,
              k->label);
        CHECK(fmi.Terminate(b) == fmi2OK, "Terminate b");
        fmi.FreeInstance(b); /* Terminated */
    }
    CHECK(fmi.FreeFMUstate(a, &state) == fmi2OK, "FreeFMUstate");

    /* terminate, reset, a short second life, free in StepComplete */
    CHECK(fmi.Terminate(a) == fmi2OK, "Terminate");
    CHECK(fmi.Reset(a) == fmi2OK, "Reset");
    initialize(a, model, k, &env);
    run(a, 0.0, 0.5 * scale, h, NULL);
    printf("  model %s, %s: %d stick/slip changes in %g s, state of %zu bytes, replays identical\n", model_name,
           k->label, changes, t_save + span, size);
    if (k->expect_stick_slip) CHECK(changes >= 2, "%s/%s: no stick-slip (%d changes)", model_name, k->label, changes);
    CHECK(env.errors == 0, "%s/%s: %ld errors, last: %s", model_name, k->label, env.errors, env.last_error);
    fmi.FreeInstance(a);
    free(bytes);
    free(first), free(again), free(other);
}

/* resources/start_values.csv: read at instantiation (file I/O on every path) */
static void start_values_from_resources(int model)
{
    char dir[] = "/tmp/memcheck_resources_XXXXXX", file[128], uri[160];
    const char *texts[2] = {"name,value\npipe_length,1500\n", "name,value\nbit_speed,1\n"};
    Env env;
    int i;
    FILE *f;
    fmi2Component c;
    if (!mkdtemp(dir)) return;
    snprintf(file, sizeof file, "%s/start_values.csv", dir);
    snprintf(uri, sizeof uri, "file://%s", dir);
    for (i = 0; i < 2; i++) {
        f = fopen(file, "w");
        if (!f) break;
        fputs(texts[i], f);
        fclose(f);
        memset(&env, 0, sizeof env);
        callbacks.componentEnvironment = &env;
        c = fmi.Instantiate("memcheck starts", fmi2CoSimulation, MODEL_GUID, uri, &callbacks, fmi2False, fmi2True);
        if (i == 1) {
            CHECK(c == NULL && env.errors == 1, "bad start_values.csv accepted");
            continue;
        }
        CHECK(c != NULL, "start_values.csv refused: %s", env.last_error);
        if (!c) continue;
        initialize(c, model, NULL, &env);
        CHECK(get(c, VR_pipe_length) == 1500.0, "pipe_length from resources");
        fmi.FreeInstance(c);
    }
    remove(file);
    rmdir(dir);
}

/* The error paths, each ending in fmi2FreeInstance in the state it left. */
static void error_paths(int model)
{
    Env env;
    fmi2Component c;
    fmi2FMUstate state = NULL, bad = NULL;
    unsigned char *bytes;
    size_t size = 0;
    fmi2String unknown[1] = {"logEverything"};
    fmi2Status st;
    static const char *states[] = {"Instantiated", "InitializationMode", "StepComplete", "Terminated"};
    int i;

    /* free in every state reached by ordinary calls */
    for (i = 0; i < 4; i++) {
        c = make(&env, "memcheck free", fmi2True);
        if (!c) continue;
        if (i >= 1) {
            fmi.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            set(c, VR_string_model, model);
            fmi.EnterInitializationMode(c);
            get(c, VR_torsional_frequency_1); /* builds the model in InitializationMode */
        }
        if (i >= 2) {
            fmi.ExitInitializationMode(c);
            run(c, 0.0, 0.01, 1e-3, NULL);
        }
        if (i >= 3) fmi.Terminate(c);
        CHECK(fmi.CancelStep(c) == fmi2Error && strstr(env.last_error, states[i]), "CancelStep in %s", states[i]);
        fmi.FreeInstance(c);
    }

    /* String errors: NULL, too long, another type, a fixed one after initialization */
    c = make(&env, "memcheck strings", fmi2True);
    if (c) {
        fmi2ValueReference ref = VR_well_trajectory, real = VR_pipe_length;
        fmi2String null_text = NULL, value = NULL, text;
        char *long_text = (char *)malloc(5000);
        fmi2FMUstate saved = NULL;
        if (long_text) {
            memset(long_text, 'x', 4999);
            long_text[4999] = 0;
            text = long_text;
            CHECK(fmi.SetString(c, &ref, 1, &text) == fmi2Error && strstr(env.last_error, "limit of 4096"),
                  "a text of 4999 characters accepted");
            free(long_text);
        }
        CHECK(fmi.SetString(c, &ref, 1, &null_text) == fmi2Error, "NULL text accepted");
        CHECK(fmi.GetFMUstate(c, &saved) == fmi2OK, "GetFMUstate in Instantiated");
        initialize(c, model, NULL, &env);
        CHECK(fmi.GetString(c, &real, 1, &value) == fmi2Error && strstr(env.last_error, "has another type"),
              "GetString of a Real");
        CHECK(fmi.SetString(c, &ref, 1, &null_text) == fmi2Error && strstr(env.last_error, "well_trajectory"),
              "SetString after initialization");
        /* the state of another well_trajectory: refused while initialized, adopted after a reset */
        CHECK(fmi.SetFMUstate(c, saved) == fmi2Error, "a state of other fixed parameters accepted");
        CHECK(fmi.Reset(c) == fmi2OK, "Reset");
        CHECK(fmi.SetFMUstate(c, saved) == fmi2OK, "SetFMUstate into Instantiated");
        fmi.FreeInstance(c); /* the state saved is still held: freed with the instance */
    }

    /* bad parameter: Error after ExitInitializationMode, then free */
    c = make(&env, "memcheck bad parameter", fmi2True);
    if (c) {
        set(c, VR_string_model, model);
        set(c, VR_bha_inertia, -1.0); /* below the table's minimum: every model refuses it */
        fmi.EnterInitializationMode(c);
        CHECK(fmi.ExitInitializationMode(c) == fmi2Error, "bha_inertia = -1 accepted");
        CHECK(fmi.DoStep(c, 0.0, 1e-3, fmi2True) == fmi2Error, "DoStep in Error");
        CHECK(fmi.GetFMUstate(c, &state) == fmi2OK, "GetFMUstate in Error");
        CHECK(fmi.FreeFMUstate(c, &state) == fmi2OK, "FreeFMUstate in Error");
        fmi.FreeInstance(c);
    }

    /* a CVODE failure (the friction torque overflows), reset, run again */
    c = make(&env, "memcheck cvode failure", fmi2True);
    if (c) {
        double t = 0;
        set(c, VR_string_model, model);
        set(c, VR_friction_law, FrictionLaw_tanh_rational);
        set(c, VR_wob_setpoint, 1e308);
        fmi.EnterInitializationMode(c);
        fmi.ExitInitializationMode(c);
        for (st = fmi2OK; st == fmi2OK && t < 2.0; t += 1e-3) st = fmi.DoStep(c, t, 1e-3, fmi2True);
        CHECK(st == fmi2Error, "no CVODE failure");
        CHECK(fmi.Reset(c) == fmi2OK, "Reset after failure");
        initialize(c, model, NULL, &env);
        run(c, 0.0, 0.2, 1e-3, NULL);
        fmi.FreeInstance(c);
    }

    /* corrupt and truncated state bytes, unknown log category, illegal calls */
    c = make(&env, "memcheck bad state", fmi2True);
    if (c) {
        initialize(c, model, NULL, &env);
        run(c, 0.0, 0.05, 1e-3, NULL);
        fmi.GetFMUstate(c, &state);
        bytes = serialize(c, state, &size);
        CHECK(fmi.DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size / 2, &bad) == fmi2Error,
              "truncated state accepted");
        CHECK(fmi.SetFMUstate(c, bad) == fmi2Error, "SetFMUstate(NULL) accepted");
        bytes[size - 20] ^= 4; /* one bit in the model's part: the checksum refuses it */
        CHECK(fmi.DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, &bad) == fmi2Error, "flipped bit accepted");
        bytes[size - 20] ^= 4;
        /* *FMUstate on entry is never read: a garbage value, then a live state still held */
        bad = (fmi2FMUstate)(size_t)0xdeadbeef0;
        CHECK(fmi.DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, &bad) == fmi2OK && bad != state,
              "DeSerializeFMUstate into a garbage pointer");
        CHECK(fmi.FreeFMUstate(c, &bad) == fmi2OK, "FreeFMUstate of a deserialized state");
        bad = state;
        CHECK(fmi.DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, &bad) == fmi2OK && bad != state,
              "DeSerializeFMUstate into a held state");
        CHECK(fmi.SetFMUstate(c, state) == fmi2OK, "the held state after DeSerializeFMUstate");
        CHECK(fmi.FreeFMUstate(c, &state) == fmi2OK, "FreeFMUstate of the held state");
        bad = NULL; /* the deserialized copy stays live: fmi2FreeInstance frees it */
        CHECK(fmi.GetFMUstate(c, &state) == fmi2OK, "GetFMUstate");
        memset(bytes, 0x5a, 16);
        CHECK(fmi.DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, &bad) == fmi2Error, "corrupt bytes");
        CHECK(fmi.SetDebugLogging(c, fmi2True, 1, unknown) == fmi2Error, "unknown category");
        CHECK(fmi.EnterInitializationMode(c) == fmi2Error, "EnterInitializationMode in StepComplete");
        CHECK(fmi.DoStep(c, 0.05, 1e-3, fmi2True) == fmi2OK, "DoStep after rejected calls");
        fmi.FreeFMUstate(c, &state);
        free(bytes);
        fmi.FreeInstance(c);
    }

    /* instantiation refused: nothing to free */
    memset(&env, 0, sizeof env);
    callbacks.componentEnvironment = &env;
    CHECK(fmi.Instantiate("x", fmi2CoSimulation, "{not-the-guid}", NULL, &callbacks, fmi2False, fmi2True) == NULL,
          "wrong GUID accepted");
    CHECK(fmi.Instantiate("x", fmi2ModelExchange, MODEL_GUID, NULL, &callbacks, fmi2False, fmi2True) == NULL,
          "ModelExchange accepted");
    c = fmi.Instantiate("x", fmi2CoSimulation, MODEL_GUID, "http://example.org/x%20y", &callbacks, fmi2False,
                        fmi2False);
    CHECK(c != NULL && env.warnings == 1, "non-file URI");
    fmi.FreeInstance(c);
    fmi.FreeInstance(NULL);
    start_values_from_resources(model);
}

#ifdef DIRECT_LINK
static void check_found(const Instance *inst, const char *text, const char *expected)
{
    char *found = instance_find_file(inst, text);
    CHECK(expected ? found && strcmp(found, expected) == 0 : found == NULL, "instance_find_file(\"%s\") = %s",
          text ? text : "(null)", found ? found : "NULL");
    free(found);
}

static void touch(const char *path)
{
    FILE *f = fopen(path, "w");
    CHECK(f != NULL, "cannot write %s", path);
    if (f) fclose(f);
}

/* instance_find_file: a path (absolute, relative), a file: URI, a name in resources/ */
static void find_files(void)
{
    char dir[] = "/tmp/memcheck_find_XXXXXX", res[128], in_res[160], spaced[160], uri[200], abs_file[160], cwd[4096];
    Instance inst;
    memset(&inst, 0, sizeof inst);
    if (!mkdtemp(dir) || !getcwd(cwd, sizeof cwd)) return;
    snprintf(res, sizeof res, "%s/resources", dir);
    snprintf(in_res, sizeof in_res, "%s/survey.csv", res);
    snprintf(spaced, sizeof spaced, "%s/well 7.csv", dir);
    snprintf(uri, sizeof uri, "file://%s/well%%207.csv", dir);
    snprintf(abs_file, sizeof abs_file, "%s/relative.csv", dir);
    CHECK(mkdir(res, 0700) == 0, "mkdir %s", res);
    touch(in_res), touch(spaced), touch(abs_file);
    inst.resource_dir = res;
    check_found(&inst, spaced, spaced);
    check_found(&inst, uri, spaced);
    check_found(&inst, "survey.csv", in_res);
    check_found(&inst, "no_such.csv", NULL);
    check_found(&inst, res, NULL); /* a folder is no file */
    check_found(&inst, "", NULL);
    check_found(&inst, NULL, NULL);
    check_found(&inst, "file://elsewhere/well.csv", NULL);
    if (chdir(dir) == 0) {
        check_found(&inst, "relative.csv", "relative.csv");
        inst.resource_dir = NULL;
        check_found(&inst, "survey.csv", NULL);
        check_found(&inst, "resources/survey.csv", "resources/survey.csv");
        CHECK(chdir(cwd) == 0, "chdir back");
    }
    remove(in_res), remove(spaced), remove(abs_file), rmdir(res), rmdir(dir);
    printf("instance_find_file: paths, file: URIs and resources names resolved\n");
}
#endif

/* resident set size [kB] (Linux) */
static long rss_kb(void)
{
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) return -1;
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = -1;
    fclose(f);
    return resident < 0 ? -1 : resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static int soak(long steps)
{
    Env env;
    fmi2Component c = make(&env, "soak", fmi2False);
    fmi2ValueReference in[2] = {VR_drive_speed, VR_wob_setpoint}, out[2] = {VR_bit_speed, VR_surface_torque};
    fmi2Real u[2], y[2];
    long k, rss_start = 0, rss_max = 0, changes = 0;
    fmi2Boolean stuck = fmi2False, was = fmi2False;
    fmi2ValueReference stuck_vr = VR_stuck;
    double h = 1e-3;
    if (!c || initialize(c, ModelKind_dlpm, NULL, &env)) return 1;
    for (k = 0; k < steps; k++) {
        double t = k * h;
        /* a slow drive-speed program and WOB changes every 7 s: stick-slip and restarts */
        u[0] = 6.0 + 0.5 * sin(2e-3 * t);
        u[1] = 97347.0 * (1 + 0.05 * ((k / 7000) % 2));
        if (fmi.SetReal(c, in, 2, u) != fmi2OK || fmi.DoStep(c, t, h, fmi2True) != fmi2OK) {
            CHECK(0, "soak: step %ld at t = %.17g failed: %s", k, t, env.last_error);
            break;
        }
        fmi.GetReal(c, out, 2, y);
        fmi.GetBoolean(c, &stuck_vr, 1, &stuck);
        changes += stuck != was;
        was = stuck;
        if (k == steps / 10) rss_start = rss_kb();
        if (k > steps / 10 && k % 10000 == 0) {
            long r = rss_kb();
            if (r > rss_max) rss_max = r;
        }
        if ((k + 1) % (steps / 10 > 0 ? steps / 10 : 1) == 0)
            printf("soak: %ld steps, t = %.0f s, rss %ld kB, %ld stick/slip changes, bit speed %.4f rad/s\n", k + 1,
                   (k + 1) * h, rss_kb(), changes, y[0]);
    }
    fmi.FreeInstance(c);
    printf("soak: rss after 10%% of the steps %ld kB, largest after that %ld kB\n", rss_start, rss_max);
    /* flat: a leak of one pointer per step would add 80 MB over 10 million steps */
    CHECK(rss_max <= rss_start + 2048, "memory grew from %ld kB to %ld kB", rss_start, rss_max);
    CHECK(changes > 10, "soak: no stick-slip (%ld changes)", changes);
    return failures ? 1 : 0;
}

int main(int argc, char **argv)
{
    int soaking = argc > 1 && strcmp(argv[1], "--soak") == 0;
    const char *path = soaking ? (argc > 3 ? argv[3] : "Drillstring.so") : argc > 1 ? argv[1] : "Drillstring.so";
    double scale = !soaking && argc > 2 ? atof(argv[2]) : 1.0;
    void *lib = load(&fmi, path);
    if (soaking) {
        int rc = soak(atol(argv[2]));
#ifndef DIRECT_LINK
        dlclose(lib);
#endif
        return rc;
    }
    int value, models = 0;
    size_t i;
    write_survey();
#ifdef DIRECT_LINK
    find_files();
#endif
    for (value = 0; value < 64; value++) {
        const char *name = enumeration_item("ModelKind", value);
        Env env;
        fmi2Component probe;
        int absent;
        if (!name) continue;
        probe = make(&env, "probe", fmi2False);
        absent = probe ? initialize(probe, value, NULL, &env) : 1;
        if (probe) fmi.FreeInstance(probe);
        if (absent) {
            printf("model %s (%d): not in this FMU, skipped\n", name, value);
            continue;
        }
        models++;
        printf("model %s (%d):\n", name, value);
        for (i = 0; i < sizeof STICK_SLIP / sizeof STICK_SLIP[0] && STICK_SLIP[i].model != value; i++) {
        }
        if (i < sizeof STICK_SLIP / sizeof STICK_SLIP[0]) stick_slip_case(value, name, &STICK_SLIP[i].k, scale);
        else
            CHECK(0, "model %s has no stick-slip case: add one to STICK_SLIP", name);
        for (i = 0; i < sizeof CASES / sizeof CASES[0]; i++) stick_slip_case(value, name, &CASES[i], scale);
        error_paths(value);
    }
#ifndef DIRECT_LINK
    dlclose(lib);
#else
    (void)lib;
#endif
    printf("memcheck_driver: %d models run, %ld failed checks\n", models, failures);
    return failures ? 1 : 0;
}
