/* Generic FMI 2.0 Co-Simulation layer: instance lifecycle, call-sequence state
 * machine, get/set with type, causality and range checks, the step loop and logging.
 * It knows no physics: the model is reached only through Instance.ops. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2/instance.h"

/* The call-sequence masks, from the co-simulation state table of FMI 2.0.4
 * (section 4.2.4).  StepInProgress and StepCanceled are never entered (steps are
 * synchronous), StepFailed never (fmi2DoStep returns fmi2OK or fmi2Error, never
 * fmi2Discard) and Fatal never (instances share nothing), so they have no bits. */
#define ALL_STATES                                                                          \
    (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_STEP_FAILED | \
     STATE_TERMINATED | STATE_ERROR)
#define MASK_fmi2SetDebugLogging ALL_STATES
#define MASK_fmi2SetupExperiment STATE_INSTANTIATED
#define MASK_fmi2EnterInitializationMode STATE_INSTANTIATED
#define MASK_fmi2ExitInitializationMode STATE_INITIALIZATION
#define MASK_fmi2Terminate (STATE_STEP_COMPLETE | STATE_STEP_FAILED)
#define MASK_fmi2Reset ALL_STATES
#define MASK_GET (STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_TERMINATED | STATE_ERROR)
#define MASK_SET (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE)
#define MASK_FMU_STATE ALL_STATES
#define MASK_fmi2GetDirectionalDerivative MASK_GET
#define MASK_fmi2SetRealInputDerivatives MASK_SET
#define MASK_fmi2GetRealOutputDerivatives (STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_TERMINATED | STATE_ERROR)
#define MASK_fmi2DoStep STATE_STEP_COMPLETE
#define MASK_fmi2CancelStep 0u /* StepInProgress only */
#define MASK_STATUS (STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_TERMINATED)

#define ALL_CATEGORIES ((unsigned int)LOG_CALLS * 2u - 1u)
/* fmi2Instantiate(loggingOn = fmi2True) enables these: logCalls (a message per
 * call, so per step) only when asked for by fmi2SetDebugLogging */
#define DEFAULT_CATEGORIES (ALL_CATEGORIES & ~(unsigned int)LOG_CALLS)

/* logCalls: every entry point says what it was called with */
#define LOG_CALL(inst, ...) instance_log(inst, fmi2OK, LOG_CALLS, __VA_ARGS__)

/* A relative tolerance on the communication point: masters accumulate t += h */
#define TIME_TOLERANCE 1e-9
/* The FMU's clock stays within +-MAX_TIME s (31.7 years): there a double still
 * resolves 0.12 us, finer than any model's time step (wave_sample_time >= 1 us).
 * Beyond it grid times t0 + k dt stop advancing and the models would loop. */
#define MAX_TIME 1e9

static const char *state_name(FmiState s)
{
    switch (s) {
    case STATE_INSTANTIATED: return "Instantiated";
    case STATE_INITIALIZATION: return "InitializationMode";
    case STATE_STEP_COMPLETE: return "StepComplete";
    case STATE_STEP_FAILED: return "StepFailed";
    case STATE_TERMINATED: return "Terminated";
    case STATE_ERROR: return "Error";
    case STATE_FATAL: return "Fatal";
    }
    return "?";
}

static const char *category_name(LogCategory c)
{
    switch (c) {
    case LOG_STATUS_ERROR: return "logStatusError";
    case LOG_STATUS_WARNING: return "logStatusWarning";
    case LOG_EVENTS: return "logEvents";
    case LOG_SOLVER: return "logSolver";
    case LOG_CALLS: return "logCalls";
    }
    return "logAll";
}

static unsigned int category_bit(const char *name)
{
    LogCategory k;
    for (k = LOG_STATUS_ERROR; k <= LOG_CALLS; k <<= 1)
        if (name && strcmp(name, category_name(k)) == 0) return (unsigned int)k;
    return 0;
}

void instance_log(Instance *inst, fmi2Status status, LogCategory category, const char *fmt, ...)
{
    char message[1024];
    va_list args;
    char *p;
    int always = category == LOG_STATUS_ERROR || category == LOG_STATUS_WARNING;

    if (!inst || !inst->logger) return;
    if (!always && !(inst->logging_on && (inst->log_categories & category))) return;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    /* the message reaches the importer as a format string: keep it free of '%' */
    for (p = message; *p; p++)
        if (*p == '%') *p = '#';
    inst->logger(inst->environment, inst->name, status, category_name(category), message);
}

int instance_require(Instance *inst, int ok, const char *fmt, ...)
{
    char message[900];
    va_list args;
    if (ok) return 0;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2ExitInitializationMode: %s", message);
    return 1;
}

/* The call-sequence check: every entry point names itself and its allowed states. */
static int bad_state(Instance *inst, const char *fn, unsigned int mask)
{
    if (!inst) return 1;
    if (inst->state & mask) return 0;
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: illegal call in state %s", fn, state_name(inst->state));
    return 1;
}

static fmi2Status fail(Instance *inst, FmiState new_state)
{
    inst->state = new_state;
    return fmi2Error;
}

static void set_start_values(Instance *inst) { memcpy(inst->values, inst->starts, sizeof inst->values); }

/* Start values from resources/start_values.csv, if the FMU has one: lines
 * "name,value" (a header "name,value", blank lines and '#' comments allowed) for
 * parameters and inputs.  This is how one binary ships as packages with other
 * defaults (e.g. one per model for the cross-check); the package's
 * modelDescription.xml states the same start values. */
static int read_start_values(Instance *inst)
{
    char path[4096], line[512];
    FILE *f;
    int number = 0, bad = 0;
    if (!inst->resource_dir) return 0;
    if (snprintf(path, sizeof path, "%s/start_values.csv", inst->resource_dir) >= (int)sizeof path) return 0;
    f = fopen(path, "r");
    if (!f) return 0; /* no start values in this package */
    while (!bad && fgets(line, sizeof line, f)) {
        char *comma, *end, *name = line;
        double value;
        int i;
        number++;
        line[strcspn(line, "\r\n")] = 0;
        while (*name == ' ') name++;
        if (*name == 0 || *name == '#' || (number == 1 && strcmp(name, "name,value") == 0)) continue;
        comma = strchr(name, ',');
        if (comma) *comma = 0;
        for (i = 0; i < VARIABLE_COUNT && strcmp(VARIABLES[i].name, name) != 0; i++) {
        }
        value = comma ? strtod(comma + 1, &end) : 0.0;
        if (i == VARIABLE_COUNT || !comma || end == comma + 1 || *end != 0 || !isfinite(value) ||
            (VARIABLES[i].causality != CAUSALITY_PARAMETER && VARIABLES[i].causality != CAUSALITY_INPUT)) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                         "fmi2Instantiate: %s line %d: expected \"name,value\" with the name of a parameter or input "
                         "and a finite number",
                         path, number);
            bad = 1;
        } else {
            inst->starts[VARIABLES[i].vr] = value;
            LOG_CALL(inst, "fmi2Instantiate: start value %s = %.17g from %s", name, value, path);
        }
    }
    fclose(f);
    return bad;
}

static void free_model(Instance *inst)
{
    if (inst->ops && inst->model) inst->ops->free(inst->model);
    inst->model = NULL;
    inst->ops = NULL;
}

/* ---- range checks from the variable table ------------------------------------ */

static int check_range(Instance *inst, const VariableInfo *v, double x, const char *fn)
{
    if (v->has_min && x < v->min) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = %.17g %s is below its minimum %.17g", fn, v->name,
                     x, v->unit, v->min);
        return 1;
    }
    if (v->has_max && x > v->max) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = %.17g %s is above its maximum %.17g", fn, v->name,
                     x, v->unit, v->max);
        return 1;
    }
    if (v->type == TYPE_ENUMERATION && !enumeration_item(v->declared_type, (int)x)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = %d is not an item of %s", fn, v->name, (int)x,
                     v->declared_type);
        return 1;
    }
    return 0;
}

static int check_all_ranges(Instance *inst, const char *fn)
{
    int i, bad = 0;
    for (i = 0; i < VARIABLE_COUNT; i++) {
        const VariableInfo *v = &VARIABLES[i];
        if (v->causality == CAUSALITY_PARAMETER || v->causality == CAUSALITY_INPUT)
            bad |= check_range(inst, v, inst->values[v->vr], fn);
    }
    return bad;
}

/* Build the model from the current parameters (validate + create). */
static int build_model(Instance *inst, const char *fn)
{
    const ModelOps *ops;
    free_model(inst);
    if (check_all_ranges(inst, fn)) return 1;
    ops = model_ops(inst);
    if (!ops) {
        char what[128];
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s is not available in this FMU", fn,
                     model_selection(inst, what, sizeof what));
        return 1;
    }
    if (ops->validate(inst)) return 1;
    inst->time = inst->start_time;
    if (ops->create(inst, &inst->model)) {
        if (inst->model) ops->free(inst->model);
        inst->model = NULL;
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the %s model could not be set up with these parameters (too much memory needed, or see "
                     "the messages before)",
                     fn, ops->name);
        return 1;
    }
    inst->ops = ops;
    inst->inputs_changed = 0;
    return 0;
}

/* ---- lifecycle ------------------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

/* FMI 2.0.4 section 2.1.5: loggingOn with no categories enables every category,
 * with categories exactly those; loggingOn = fmi2False with no categories
 * switches debug logging off, with categories switches just those off.  Errors
 * and warnings reach the logger whatever the setting (a status other than fmi2OK
 * always comes with its message). */
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Instance *inst = (Instance *)c;
    unsigned int bits = 0;
    size_t i;
    if (bad_state(inst, "fmi2SetDebugLogging", MASK_fmi2SetDebugLogging)) return fmi2Error;
    if (nCategories > 0 && !categories) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetDebugLogging: categories is NULL but nCategories = %zu",
                     nCategories);
        return fmi2Error;
    }
    /* check every name first, so a rejected call changes nothing */
    for (i = 0; i < nCategories; i++) {
        unsigned int bit = category_bit(categories[i]);
        if (!bit) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                         "fmi2SetDebugLogging: unknown log category \"%s\" (this FMU has logStatusError, "
                         "logStatusWarning, logEvents, logSolver, logCalls)",
                         categories[i] ? categories[i] : "(null)");
            return fmi2Error;
        }
        bits |= bit;
    }
    if (loggingOn) {
        inst->log_categories = nCategories > 0 ? bits : ALL_CATEGORIES;
    } else {
        inst->log_categories = nCategories > 0 ? inst->log_categories & ~bits : 0u;
    }
    inst->logging_on = inst->log_categories != 0;
    LOG_CALL(inst, "fmi2SetDebugLogging(loggingOn = %d, nCategories = %zu)", (int)loggingOn, nCategories);
    return fmi2OK;
}

static int hex_digit(char ch)
{
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

/* fmuResourceLocation as a local path: file:/p, file:///p and file://localhost/p,
 * percent-decoded (RFC 8089, RFC 3986).  NULL when it is no local file URI or does
 * not decode: the only resource is optional (start_values.csv), so the caller warns. */
static char *resource_path(const char *uri)
{
    const char *p = uri;
    const char *scheme = "file:";
    char *path, *q;
    int i;
    if (!uri) return NULL;
    for (i = 0; scheme[i]; i++, p++)
        if (*p == 0 || (*p | 0x20) != scheme[i]) return NULL;
    if (p[0] == '/' && p[1] == '/') {
        p += 2;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
        else if (*p != '/') return NULL; /* file://host/...: not on this machine */
    }
    if (*p != '/') return NULL;
    path = (char *)malloc(strlen(p) + 1);
    if (!path) return NULL;
    for (q = path; *p; p++) {
        if (*p == '%') {
            int hi = hex_digit(p[1]), lo = hi < 0 ? -1 : hex_digit(p[2]);
            if (lo < 0 || (hi == 0 && lo == 0)) {
                free(path);
                return NULL;
            }
            *q++ = (char)(hi * 16 + lo);
            p += 2;
        } else {
            *q++ = *p;
        }
    }
    *q = 0;
#ifdef _WIN32
    /* file:///C:/dir -> C:/dir */
    if (path[0] == '/' && path[1] && path[2] == ':') memmove(path, path + 1, strlen(path));
#endif
    while (q > path + 1 && q[-1] == '/') *--q = 0;
    return path;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *inst;
    int i;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    void *env = functions ? functions->componentEnvironment : NULL;

    if (!instanceName || !*instanceName) {
        if (logger) logger(env, "?", fmi2Error, "logStatusError", "fmi2Instantiate: instanceName must be non-empty");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        if (logger) logger(env, instanceName, fmi2Error, "logStatusError",
                           "fmi2Instantiate: this FMU supports Co-Simulation only (fmuType = fmi2ModelExchange)");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (logger) logger(env, instanceName, fmi2Error, "logStatusError",
                           "fmi2Instantiate: the GUID does not match this binary's modelDescription.xml");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = (char *)malloc(strlen(instanceName) + 1);
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    strcpy(inst->name, instanceName);
    inst->logger = logger;
    inst->environment = env;
    inst->logging_on = loggingOn != fmi2False;
    inst->log_categories = ALL_CATEGORIES; /* no fmi2SetDebugLogging can precede this call: log it */
    inst->state = STATE_INSTANTIATED;
    inst->resource_dir = resource_path(fmuResourceLocation);
    for (i = 0; i < VARIABLE_COUNT; i++) inst->starts[VARIABLES[i].vr] = VARIABLES[i].start;
    LOG_CALL(inst, "fmi2Instantiate(instanceName = \"%s\", fmuResourceLocation = \"%s\", visible = %d, "
             "loggingOn = %d): resources at \"%s\"",
             instanceName, fmuResourceLocation ? fmuResourceLocation : "(null)", (int)visible, (int)loggingOn,
             inst->resource_dir ? inst->resource_dir : "(none)");
    if (read_start_values(inst)) {
        fmi2FreeInstance(inst);
        return NULL;
    }
    set_start_values(inst);
    inst->log_categories = loggingOn ? DEFAULT_CATEGORIES : 0u;
    if (fmuResourceLocation && !inst->resource_dir)
        instance_log(inst, fmi2Warning, LOG_STATUS_WARNING,
                     "fmi2Instantiate: fmuResourceLocation = \"%s\" is no local file URI (file:/path, "
                     "file:///path); it goes on without resources (they are optional)",
                     fmuResourceLocation);
    return inst;
}

void fmi2FreeInstance(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (!inst) return;
    LOG_CALL(inst, "fmi2FreeInstance() in state %s", state_name(inst->state));
    free_model(inst);
    free(inst->resource_dir);
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2SetupExperiment", MASK_fmi2SetupExperiment)) return fmi2Error;
    LOG_CALL(inst, "fmi2SetupExperiment(toleranceDefined = %d, tolerance = %.17g, startTime = %.17g, "
             "stopTimeDefined = %d, stopTime = %.17g)",
             (int)toleranceDefined, tolerance, startTime, (int)stopTimeDefined, stopTime);
    if (!isfinite(startTime) || fabs(startTime) > MAX_TIME) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "fmi2SetupExperiment: startTime = %g s is outside the FMU's time range of +-%g s", startTime,
                     MAX_TIME);
        return fail(inst, STATE_ERROR);
    }
    inst->tolerance = toleranceDefined && isfinite(tolerance) && tolerance > 0 ? tolerance : 0.0;
    inst->start_time = startTime;
    inst->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2EnterInitializationMode", MASK_fmi2EnterInitializationMode)) return fmi2Error;
    LOG_CALL(inst, "fmi2EnterInitializationMode()");
    inst->state = STATE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2ExitInitializationMode", MASK_fmi2ExitInitializationMode)) return fmi2Error;
    LOG_CALL(inst, "fmi2ExitInitializationMode()");
    if ((!inst->model || inst->inputs_changed) && build_model(inst, "fmi2ExitInitializationMode"))
        return fail(inst, STATE_ERROR);
    inst->state = STATE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2Terminate", MASK_fmi2Terminate)) return fmi2Error;
    LOG_CALL(inst, "fmi2Terminate() at t = %.17g s", inst->time);
    if (inst->ops && inst->ops->log_statistics) inst->ops->log_statistics(inst, inst->model);
    inst->state = STATE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2Reset", MASK_fmi2Reset)) return fmi2Error;
    LOG_CALL(inst, "fmi2Reset() in state %s", state_name(inst->state));
    free_model(inst);
    set_start_values(inst);
    inst->start_time = 0;
    inst->time = 0;
    inst->inputs_changed = 0;
    inst->tolerance = 0;
    inst->state = STATE_INSTANTIATED;
    return fmi2OK;
}

/* ---- get / set ---------------------------------------------------------------------- */

static const VariableInfo *lookup(Instance *inst, const char *fn, fmi2ValueReference vr, VariableType t1,
                                  VariableType t2)
{
    int i = variable_index(vr);
    if (i < 0) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: unknown value reference %u", fn, vr);
        return NULL;
    }
    if (VARIABLES[i].type != t1 && VARIABLES[i].type != t2) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s (value reference %u) has another type", fn,
                     VARIABLES[i].name, vr);
        return NULL;
    }
    return &VARIABLES[i];
}

/* During initialization mode an importer may read calculated parameters and
 * initial outputs: build the model on demand from the parameters set so far. */
static int ensure_outputs(Instance *inst, const char *fn)
{
    if (inst->state == STATE_INITIALIZATION && (!inst->model || inst->inputs_changed)) {
        if (build_model(inst, fn)) {
            inst->state = STATE_ERROR;
            return 1;
        }
    }
    return 0;
}

static fmi2Status get_values(Instance *inst, const char *fn, const fmi2ValueReference vr[], size_t n, VariableType t1,
                             VariableType t2, double *out)
{
    size_t k;
    if (bad_state(inst, fn, MASK_GET)) return fmi2Error;
    LOG_CALL(inst, "%s(nvr = %zu)", fn, n);
    if (n > 0 && (!vr || !out)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: NULL array argument", fn);
        return fmi2Error;
    }
    for (k = 0; k < n; k++)
        if (!lookup(inst, fn, vr[k], t1, t2)) return fmi2Error;
    for (k = 0; k < n; k++) {
        Causality causality = VARIABLES[variable_index(vr[k])].causality;
        if ((causality == CAUSALITY_OUTPUT || causality == CAUSALITY_CALCULATEDPARAMETER) && ensure_outputs(inst, fn))
            return fmi2Error;
    }
    for (k = 0; k < n; k++) {
        if (!(inst->model && inst->ops->lazy_output && inst->ops->lazy_output(inst, inst->model, vr[k], &out[k])))
            out[k] = inst->values[vr[k]];
    }
    return fmi2OK;
}

static int settable(Instance *inst, const char *fn, const VariableInfo *v)
{
    int ok;
    if (inst->state == STATE_STEP_COMPLETE)
        ok = v->causality == CAUSALITY_INPUT ||
             (v->causality == CAUSALITY_PARAMETER && v->variability == VARIABILITY_TUNABLE);
    else
        ok = v->causality == CAUSALITY_INPUT || v->causality == CAUSALITY_PARAMETER;
    if (!ok)
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s (%s, %s) cannot be set in state %s", fn, v->name,
                     v->causality == CAUSALITY_PARAMETER ? "parameter" :
                     v->causality == CAUSALITY_INPUT ? "input" :
                     v->causality == CAUSALITY_OUTPUT ? "output" : "calculated parameter",
                     v->variability == VARIABILITY_FIXED ? "fixed" :
                     v->variability == VARIABILITY_TUNABLE ? "tunable" : "continuous",
                     state_name(inst->state));
    return ok;
}

static fmi2Status set_values(Instance *inst, const char *fn, const fmi2ValueReference vr[], size_t n, VariableType t1,
                             VariableType t2, const double *in)
{
    size_t k;
    if (bad_state(inst, fn, MASK_SET)) return fmi2Error;
    LOG_CALL(inst, "%s(nvr = %zu)", fn, n);
    if (n > 0 && (!vr || !in)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: NULL array argument", fn);
        return fmi2Error;
    }
    /* check everything first, so a rejected call changes nothing */
    for (k = 0; k < n; k++) {
        const VariableInfo *v = lookup(inst, fn, vr[k], t1, t2);
        if (!v || !settable(inst, fn, v)) return fmi2Error;
        if (!isfinite(in[k])) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = %g is not a finite number", fn, v->name, in[k]);
            return fmi2Error;
        }
        /* inputs are checked at once, parameters again at initialization */
        if ((v->causality == CAUSALITY_INPUT || inst->state == STATE_STEP_COMPLETE) && check_range(inst, v, in[k], fn))
            return fmi2Error;
    }
    for (k = 0; k < n; k++) {
        if (inst->values[vr[k]] != in[k]) inst->inputs_changed = 1;
        inst->values[vr[k]] = in[k];
        LOG_CALL(inst, "%s: %s = %.17g", fn, VARIABLES[variable_index(vr[k])].name, in[k]);
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    return get_values((Instance *)c, "fmi2GetReal", vr, nvr, TYPE_REAL, TYPE_REAL, value);
}

#define GET_CONVERTED(fn, ctype, t1, t2, conv)                                              \
    Instance *inst = (Instance *)c;                                                         \
    size_t k;                                                                               \
    fmi2Status s;                                                                           \
    double buf[64] = {0};                                                                   \
    for (k = 0; k < nvr; k += 64) {                                                         \
        size_t m = nvr - k < 64 ? nvr - k : 64, j;                                          \
        s = get_values(inst, fn, vr + k, m, t1, t2, buf);                                   \
        if (s != fmi2OK) return s;                                                          \
        for (j = 0; j < m; j++) value[k + j] = (ctype)conv(buf[j]);                         \
    }                                                                                       \
    if (nvr == 0) return get_values(inst, fn, vr, 0, t1, t2, buf);                          \
    return fmi2OK;

#define AS_INT(x) ((int)(x))
#define AS_BOOL(x) ((x) != 0 ? fmi2True : fmi2False)

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    GET_CONVERTED("fmi2GetInteger", fmi2Integer, TYPE_INTEGER, TYPE_ENUMERATION, AS_INT)
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    GET_CONVERTED("fmi2GetBoolean", fmi2Boolean, TYPE_BOOLEAN, TYPE_BOOLEAN, AS_BOOL)
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    Instance *inst = (Instance *)c;
    (void)value;
    if (bad_state(inst, "fmi2GetString", MASK_GET)) return fmi2Error;
    LOG_CALL(inst, "fmi2GetString(nvr = %zu)", nvr);
    if (nvr == 0) return fmi2OK;
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2GetString: unknown value reference %u (no String variables)",
                 vr ? vr[0] : 0u);
    return fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    return set_values((Instance *)c, "fmi2SetReal", vr, nvr, TYPE_REAL, TYPE_REAL, value);
}

#define SET_CONVERTED(fn, t1, t2)                                                           \
    Instance *inst = (Instance *)c;                                                         \
    size_t k;                                                                               \
    fmi2Status s;                                                                           \
    double buf[64] = {0};                                                                   \
    for (k = 0; k < nvr; k += 64) {                                                         \
        size_t m = nvr - k < 64 ? nvr - k : 64, j;                                          \
        for (j = 0; j < m; j++) buf[j] = (double)value[k + j];                              \
        s = set_values(inst, fn, vr + k, m, t1, t2, buf);                                   \
        if (s != fmi2OK) return s;                                                          \
    }                                                                                       \
    if (nvr == 0) return set_values(inst, fn, vr, 0, t1, t2, buf);                          \
    return fmi2OK;

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    SET_CONVERTED("fmi2SetInteger", TYPE_INTEGER, TYPE_ENUMERATION)
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    SET_CONVERTED("fmi2SetBoolean", TYPE_BOOLEAN, TYPE_BOOLEAN)
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Instance *inst = (Instance *)c;
    (void)value;
    if (bad_state(inst, "fmi2SetString", MASK_SET)) return fmi2Error;
    LOG_CALL(inst, "fmi2SetString(nvr = %zu)", nvr);
    if (nvr == 0) return fmi2OK;
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetString: unknown value reference %u (no String variables)",
                 vr ? vr[0] : 0u);
    return fmi2Error;
}

/* ---- FMU state ------------------------------------------------------------------------
 * An FMU state is the serialized instance: the same bytes serve get/set and
 * serialize/deserialize, so every copy is deep and holds no pointers. */

#define STATE_MAGIC 0x53465344L  /* "DSFS" */
#define STATE_FORMAT 1L

typedef struct {
    size_t size;
    unsigned char *data;
} FmuState;

/* A function the capability flags exclude: still checked against its state mask,
 * so the message names the state when the call would be illegal anyway. */
static fmi2Status unsupported(fmi2Component c, const char *fn, unsigned int mask)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, fn, mask)) return fmi2Error;
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: not supported by this FMU (see its capability flags)", fn);
    return fmi2Error;
}

static int write_state(Instance *inst, Writer *w)
{
    char guid[64] = {0}, model[32] = {0};
    strncpy(guid, MODEL_GUID, sizeof guid - 1);
    if (inst->ops) strncpy(model, inst->ops->name, sizeof model - 1);
    put_int(w, STATE_MAGIC);
    put_int(w, STATE_FORMAT);
    put_bytes(w, guid, sizeof guid);
    put_bytes(w, model, sizeof model);
    put_int(w, inst->state);
    put_double(w, inst->time);
    put_double(w, inst->start_time);
    put_double(w, inst->tolerance);
    put_int(w, inst->inputs_changed);
    put_doubles(w, inst->values, VR_MAX);
    put_int(w, inst->model != NULL);
    if (inst->model && inst->ops->save(inst, inst->model, w)) return 1;
    return w->failed;
}

/* Check a state's header; on success the reader stands after it. */
static int read_header(Instance *inst, const char *fn, Reader *r, char model[32])
{
    char guid[64];
    if (get_int(r) != STATE_MAGIC) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the bytes are not a Drillstring FMU state", fn);
        return 1;
    }
    if (get_int(r) != STATE_FORMAT) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state was saved in another state format", fn);
        return 1;
    }
    get_bytes(r, guid, sizeof guid);
    get_bytes(r, model, 32);
    guid[sizeof guid - 1] = 0;
    model[31] = 0;
    if (r->failed || strcmp(guid, MODEL_GUID) != 0) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state was saved by another build of the FMU (GUID %s, this one %s)", fn,
                     r->failed ? "unreadable" : guid, MODEL_GUID);
        return 1;
    }
    return 0;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *inst = (Instance *)c;
    Writer w = {NULL, 0, 0, 0};
    FmuState *s;
    if (bad_state(inst, "fmi2GetFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2GetFMUstate()");
    if (!state) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2GetFMUstate: FMUstate pointer is NULL");
        return fmi2Error;
    }
    if (write_state(inst, &w)) {
        free(w.data);
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2GetFMUstate: could not save the state");
        return fmi2Error;
    }
    s = (FmuState *)*state;
    if (!s) {
        s = (FmuState *)calloc(1, sizeof *s);
        if (!s) {
            free(w.data);
            return fmi2Error;
        }
    }
    free(s->data);
    s->data = w.data;
    s->size = w.size;
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Instance *inst = (Instance *)c;
    const FmuState *s = (const FmuState *)state;
    Reader r;
    char model[32];
    double values[VR_MAX];
    FmiState saved_state;
    double time, start_time, tolerance;
    long inputs_changed, has_model;
    int i;
    const ModelOps *ops;
    void *m = NULL;

    if (bad_state(inst, "fmi2SetFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2SetFMUstate()");
    if (!s || !s->data) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: FMUstate is NULL");
        return fmi2Error;
    }
    r.data = s->data, r.size = s->size, r.pos = 0, r.failed = 0;
    if (read_header(inst, "fmi2SetFMUstate", &r, model)) return fmi2Error;
    saved_state = (FmiState)get_int(&r);
    time = get_double(&r);
    start_time = get_double(&r);
    tolerance = get_double(&r);
    inputs_changed = get_int(&r);
    get_doubles(&r, values, VR_MAX);
    has_model = get_int(&r);
    if (r.failed) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: the state is truncated or corrupt");
        return fmi2Error;
    }
    /* a state belongs to one configuration: every fixed parameter must agree */
    if (inst->state != STATE_INSTANTIATED) {
        for (i = 0; i < VARIABLE_COUNT; i++) {
            const VariableInfo *v = &VARIABLES[i];
            if (v->causality == CAUSALITY_PARAMETER && v->variability == VARIABILITY_FIXED &&
                values[v->vr] != inst->values[v->vr]) {
                instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                             "fmi2SetFMUstate: the state was saved with %s = %.17g %s, this instance has %.17g",
                             v->name, values[v->vr], v->unit, inst->values[v->vr]);
                return fmi2Error;
            }
        }
    }
    ops = NULL;
    if (has_model) {
        double keep[VR_MAX], keep_time = inst->time;
        memcpy(keep, inst->values, sizeof keep);
        memcpy(inst->values, values, sizeof values);
        ops = model_ops(inst);
        if (!ops || strcmp(ops->name, model) != 0) {
            memcpy(inst->values, keep, sizeof keep);
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: the state holds model %s", model);
            return fmi2Error;
        }
        /* build the model from the saved parameters at the saved start, then load its state */
        inst->time = start_time;
        if (ops->create(inst, &m) || ops->restore(inst, m, &r) || r.failed) {
            if (m) ops->free(m);
            memcpy(inst->values, keep, sizeof keep);
            inst->time = keep_time;
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: could not restore the %s state", model);
            return fmi2Error;
        }
    }
    free_model(inst);
    memcpy(inst->values, values, sizeof values);
    inst->ops = ops;
    inst->model = m;
    inst->state = saved_state;
    inst->time = time;
    inst->start_time = start_time;
    inst->tolerance = tolerance;
    inst->inputs_changed = (int)inputs_changed;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *inst = (Instance *)c;
    FmuState *s;
    if (bad_state(inst, "fmi2FreeFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2FreeFMUstate()");
    if (!state || !*state) return fmi2OK;
    s = (FmuState *)*state;
    free(s->data);
    free(s);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2SerializedFMUstateSize", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2SerializedFMUstateSize()");
    if (!state || !size) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SerializedFMUstateSize: NULL argument");
        return fmi2Error;
    }
    *size = ((FmuState *)state)->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    Instance *inst = (Instance *)c;
    const FmuState *s = (const FmuState *)state;
    if (bad_state(inst, "fmi2SerializeFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2SerializeFMUstate()");
    if (!s || !bytes || size < s->size) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SerializeFMUstate: buffer of %zu bytes for a state of %zu",
                     size, s ? s->size : 0);
        return fmi2Error;
    }
    memcpy(bytes, s->data, s->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    Instance *inst = (Instance *)c;
    Reader r;
    char model[32];
    FmuState *s;
    if (bad_state(inst, "fmi2DeSerializeFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2DeSerializeFMUstate()");
    if (!bytes || !state) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2DeSerializeFMUstate: NULL argument");
        return fmi2Error;
    }
    r.data = (const unsigned char *)bytes, r.size = size, r.pos = 0, r.failed = 0;
    if (read_header(inst, "fmi2DeSerializeFMUstate", &r, model)) return fmi2Error;
    s = (FmuState *)calloc(1, sizeof *s);
    if (!s) return fmi2Error;
    s->data = (unsigned char *)malloc(size);
    if (!s->data) {
        free(s);
        return fmi2Error;
    }
    memcpy(s->data, bytes, size);
    s->size = size;
    if (*state) fmi2FreeFMUstate(c, state);
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[])
{
    (void)u, (void)nu, (void)z, (void)nz, (void)dv, (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative", MASK_fmi2GetDirectionalDerivative);
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives", MASK_fmi2SetRealInputDerivatives);
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives", MASK_fmi2GetRealOutputDerivatives);
}

/* ---- stepping ----------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *inst = (Instance *)c;
    double t_end;
    if (bad_state(inst, "fmi2DoStep", MASK_fmi2DoStep)) return fmi2Error;
    LOG_CALL(inst, "fmi2DoStep(currentCommunicationPoint = %.17g, communicationStepSize = %.17g, "
             "noSetFMUStatePriorToCurrentPoint = %d)",
             currentCommunicationPoint, communicationStepSize, (int)noSetFMUStatePriorToCurrentPoint);
    if (!(communicationStepSize > 0) || !isfinite(communicationStepSize)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2DoStep: communicationStepSize = %.17g must be > 0",
                     communicationStepSize);
        return fmi2Error;
    }
    if (!isfinite(currentCommunicationPoint) ||
        fabs(currentCommunicationPoint - inst->time) > TIME_TOLERANCE * fmax(1.0, fabs(inst->time))) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "fmi2DoStep: expected currentCommunicationPoint = %.17g but was %.17g", inst->time,
                     currentCommunicationPoint);
        return fmi2Error;
    }
    t_end = currentCommunicationPoint + communicationStepSize;
    if (fabs(t_end) > MAX_TIME) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "fmi2DoStep: t + h = %.17g s is outside the FMU's time range of +-%g s", t_end, MAX_TIME);
        return fmi2Error;
    }
    if (!(t_end > inst->time)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "fmi2DoStep: communicationStepSize = %.17g is too small to advance from t = %.17g",
                     communicationStepSize, inst->time);
        return fmi2Error;
    }
    if (inst->ops->step(inst, inst->model, t_end)) return fail(inst, STATE_ERROR);
    inst->time = t_end;
    inst->inputs_changed = 0;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2CancelStep", MASK_fmi2CancelStep)) return fmi2Error; /* never StepInProgress */
    return fmi2Error;
}

static const char *status_kind_name(fmi2StatusKind s)
{
    switch (s) {
    case fmi2DoStepStatus: return "fmi2DoStepStatus";
    case fmi2PendingStatus: return "fmi2PendingStatus";
    case fmi2LastSuccessfulTime: return "fmi2LastSuccessfulTime";
    case fmi2Terminated: return "fmi2Terminated";
    }
    return "an unknown fmi2StatusKind";
}

/* FMI 2.0.4 section 2.1.3: fmi2Discard when the slave cannot return the status asked
 * for.  Steps are synchronous, so only the last successful time and the terminate
 * flag exist. */
static int status_call(Instance *inst, const char *fn, fmi2StatusKind s, const void *value, fmi2StatusKind available)
{
    if (bad_state(inst, fn, MASK_STATUS)) return 1;
    LOG_CALL(inst, "%s(%s)", fn, status_kind_name(s));
    if (!value) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: value is NULL", fn);
        return 1;
    }
    if (s != available) {
        instance_log(inst, fmi2Discard, LOG_STATUS_WARNING, "%s: %s is not available (steps are synchronous)", fn,
                     status_kind_name(s));
        return 2;
    }
    return 0;
}

static fmi2Status status_result(int r) { return r == 0 ? fmi2OK : r == 2 ? fmi2Discard : fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    /* fmi2DoStepStatus exists only after fmi2DoStep returned fmi2Pending, which it never does */
    return status_result(status_call((Instance *)c, "fmi2GetStatus", s, value, (fmi2StatusKind)-1));
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    Instance *inst = (Instance *)c;
    int r = status_call(inst, "fmi2GetRealStatus", s, value, fmi2LastSuccessfulTime);
    if (r == 0) *value = inst->time;
    return status_result(r);
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    return status_result(status_call((Instance *)c, "fmi2GetIntegerStatus", s, value, (fmi2StatusKind)-1));
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    Instance *inst = (Instance *)c;
    int r = status_call(inst, "fmi2GetBooleanStatus", s, value, fmi2Terminated);
    if (r == 0) *value = fmi2False; /* the FMU never asks the master to stop */
    return status_result(r);
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    return status_result(status_call((Instance *)c, "fmi2GetStringStatus", s, value, (fmi2StatusKind)-1));
}
