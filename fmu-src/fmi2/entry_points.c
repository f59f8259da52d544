/* The FMI 2.0 Co-Simulation entry points except the FMU-state ones (fmu_state.c):
 * instantiate, free, setup, initialization, terminate, reset, get/set with type,
 * causality and range checks, the step, the status calls and the functions the
 * capability flags exclude.  The model is reached only through Instance.ops. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2/internal.h"

/* A relative tolerance on the communication point: masters accumulate t += h */
#define TIME_TOLERANCE 1e-9

static fmi2Status fail(Instance *inst, FmiState new_state)
{
    inst->state = new_state;
    return fmi2Error;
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

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *inst;
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    void *env = functions ? functions->componentEnvironment : NULL;

    if (!instanceName || !*instanceName) {
        if (logger) logger(env, "?", fmi2Error, "logStatusError", "fmi2Instantiate: instanceName must be non-empty");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        if (logger)
            logger(env, instanceName, fmi2Error, "logStatusError",
                   fmuType == fmi2ModelExchange
                       ? "fmi2Instantiate: this FMU supports Co-Simulation only (fmuType = fmi2ModelExchange)"
                       : "fmi2Instantiate: this FMU supports Co-Simulation only (fmuType is no fmi2Type: neither "
                         "fmi2ModelExchange (0) nor fmi2CoSimulation (1))");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (logger)
            logger(env, instanceName, fmi2Error, "logStatusError",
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
    LOG_CALL(inst,
             "fmi2Instantiate(instanceName = \"%s\", fmuResourceLocation = \"%s\", visible = %d, "
             "loggingOn = %d): resources at \"%s\"",
             instanceName, fmuResourceLocation ? fmuResourceLocation : "(null)", (int)visible, (int)loggingOn,
             inst->resource_dir ? inst->resource_dir : "(none)");
    if (load_start_values(inst)) {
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
    free_states(inst);
    free_strings(inst);
    free(inst->resource_dir);
    free(inst->name);
    free(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, "fmi2SetupExperiment", MASK_fmi2SetupExperiment)) return fmi2Error;
    LOG_CALL(inst,
             "fmi2SetupExperiment(toleranceDefined = %d, tolerance = %.17g, startTime = %.17g, "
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
    /* Clamped, not refused: an importer sets one tolerance for a whole system and
     * asks no FMU whether it can honour it; the tightest one honoured is the best
     * answer, and the warning says what was used. */
    if (inst->tolerance > 0 && inst->tolerance < MIN_TOLERANCE) {
        instance_log(inst, fmi2Warning, LOG_STATUS_WARNING,
                     "fmi2SetupExperiment: tolerance = %g is below the smallest relative tolerance the solver "
                     "honours, %g (in double precision a tighter error test fails); it uses %g",
                     inst->tolerance, MIN_TOLERANCE, MIN_TOLERANCE);
        inst->tolerance = MIN_TOLERANCE;
        return fmi2Warning;
    }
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
    int computed = 0; /* an output or calculated parameter among vr[] */
    if (bad_state(inst, fn, MASK_GET)) return fmi2Error;
    LOG_CALL(inst, "%s(nvr = %zu)", fn, n);
    if (n > 0 && (!vr || !out)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: NULL array argument", fn);
        return fmi2Error;
    }
    for (k = 0; k < n; k++) {
        const VariableInfo *v = lookup(inst, fn, vr[k], t1, t2);
        if (!v) return fmi2Error;
        computed |= v->causality == CAUSALITY_OUTPUT || v->causality == CAUSALITY_CALCULATEDPARAMETER;
    }
    if (computed && ensure_outputs(inst, fn)) return fmi2Error;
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
                     v->causality == CAUSALITY_PARAMETER ? "parameter"
                     : v->causality == CAUSALITY_INPUT   ? "input"
                     : v->causality == CAUSALITY_OUTPUT  ? "output"
                                                         : "calculated parameter",
                     v->variability == VARIABILITY_FIXED     ? "fixed"
                     : v->variability == VARIABILITY_TUNABLE ? "tunable"
                                                             : "continuous",
                     state_name(inst->state));
    return ok;
}

/* The model's validate on the values with vr[] = in[] applied; inst->values are
 * left as they were.  Returns 1 (logged, naming the call) when a check fails. */
static int check_tuned(Instance *inst, const char *fn, const fmi2ValueReference vr[], size_t n, const double *in)
{
    double keep[VR_MAX];
    size_t k;
    int bad;
    memcpy(keep, inst->values, sizeof keep);
    for (k = 0; k < n; k++) inst->values[vr[k]] = in[k];
    inst->check_fn = fn;
    bad = inst->ops->validate(inst);
    inst->check_fn = NULL;
    memcpy(inst->values, keep, sizeof keep);
    return bad;
}

static fmi2Status set_values(Instance *inst, const char *fn, const fmi2ValueReference vr[], size_t n, VariableType t1,
                             VariableType t2, const double *in)
{
    size_t k;
    int tunes = 0;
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
        tunes |= inst->state == STATE_STEP_COMPLETE && v->causality == CAUSALITY_PARAMETER;
    }
    /* a tunable parameter set after initialization passes the model's checks of
     * fmi2ExitInitializationMode too (karnopp_band > 0), or the values stay */
    if (tunes && inst->ops && check_tuned(inst, fn, vr, n, in)) return fmi2Error;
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

#define GET_CONVERTED(fn, ctype, t1, t2, conv)                                                                         \
    Instance *inst = (Instance *)c;                                                                                    \
    size_t k;                                                                                                          \
    fmi2Status s;                                                                                                      \
    double buf[64]; /* get_values fills the m it converts */                                                           \
    for (k = 0; k < nvr; k += 64) {                                                                                    \
        size_t m = nvr - k < 64 ? nvr - k : 64, j;                                                                     \
        s = get_values(inst, fn, vr + k, m, t1, t2, buf);                                                              \
        if (s != fmi2OK) return s;                                                                                     \
        for (j = 0; j < m; j++) value[k + j] = (ctype)conv(buf[j]);                                                    \
    }                                                                                                                  \
    if (nvr == 0) return get_values(inst, fn, vr, 0, t1, t2, buf);                                                     \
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

/* The texts are the instance's own copies, valid until the variable is set again,
 * the instance is reset or freed (FMI 2.0.4 section 2.1.7) */
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    Instance *inst = (Instance *)c;
    size_t k;
    if (bad_state(inst, "fmi2GetString", MASK_GET)) return fmi2Error;
    LOG_CALL(inst, "fmi2GetString(nvr = %zu)", nvr);
    if (nvr > 0 && (!vr || !value)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2GetString: NULL array argument");
        return fmi2Error;
    }
    for (k = 0; k < nvr; k++)
        if (!lookup(inst, "fmi2GetString", vr[k], TYPE_STRING, TYPE_STRING)) return fmi2Error;
    for (k = 0; k < nvr; k++) value[k] = instance_string(inst, vr[k]);
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    return set_values((Instance *)c, "fmi2SetReal", vr, nvr, TYPE_REAL, TYPE_REAL, value);
}

#define SET_CONVERTED(fn, t1, t2)                                                                                      \
    Instance *inst = (Instance *)c;                                                                                    \
    size_t k;                                                                                                          \
    fmi2Status s;                                                                                                      \
    double buf[64] = {0};                                                                                              \
    for (k = 0; k < nvr; k += 64) {                                                                                    \
        size_t m = nvr - k < 64 ? nvr - k : 64, j;                                                                     \
        for (j = 0; j < m; j++) buf[j] = (double)value[k + j];                                                         \
        s = set_values(inst, fn, vr + k, m, t1, t2, buf);                                                              \
        if (s != fmi2OK) return s;                                                                                     \
    }                                                                                                                  \
    if (nvr == 0) return set_values(inst, fn, vr, 0, t1, t2, buf);                                                     \
    return fmi2OK;

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    SET_CONVERTED("fmi2SetInteger", TYPE_INTEGER, TYPE_ENUMERATION)
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    SET_CONVERTED("fmi2SetBoolean", TYPE_BOOLEAN, TYPE_BOOLEAN)
}

/* The length of text up to MAX_STRING_LENGTH + 1: never reads past its end or the limit */
static size_t bounded_length(const char *text)
{
    size_t n = 0;
    while (n <= MAX_STRING_LENGTH && text[n]) n++;
    return n;
}

/* Copies the texts (the importer's may go away after the call); a call refused for any
 * variable, or for lack of memory, changes nothing. */
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Instance *inst = (Instance *)c;
    const char *fn = "fmi2SetString";
    char **copies;
    size_t k;
    if (bad_state(inst, fn, MASK_SET)) return fmi2Error;
    LOG_CALL(inst, "fmi2SetString(nvr = %zu)", nvr);
    if (nvr > 0 && (!vr || !value)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: NULL array argument", fn);
        return fmi2Error;
    }
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = lookup(inst, fn, vr[k], TYPE_STRING, TYPE_STRING);
        size_t n;
        if (!v || !settable(inst, fn, v)) return fmi2Error;
        if (!value[k]) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = NULL: expected a text (\"\" for none)", fn,
                         v->name);
            return fmi2Error;
        }
        n = bounded_length(value[k]);
        if (n > MAX_STRING_LENGTH) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                         "%s: %s is longer than the limit of %d characters (\"%.40s...\")", fn, v->name,
                         MAX_STRING_LENGTH, value[k]);
            return fmi2Error;
        }
    }
    /* every copy is made before the first is stored */
    copies = nvr > 0 ? (char **)calloc(nvr, sizeof *copies) : NULL;
    for (k = 0; k < nvr && copies; k++) {
        size_t n = strlen(value[k]);
        copies[k] = (char *)malloc(n + 1);
        if (!copies[k]) {
            while (k > 0) free(copies[--k]);
            free(copies);
            copies = NULL;
            break;
        }
        memcpy(copies[k], value[k], n + 1);
    }
    if (nvr > 0 && !copies) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: out of memory for %zu texts", fn, nvr);
        return fmi2Error;
    }
    for (k = 0; k < nvr; k++) {
        if (strcmp(instance_string(inst, vr[k]), copies[k]) != 0) inst->inputs_changed = 1;
        free(inst->strings[vr[k]]);
        inst->strings[vr[k]] = copies[k];
        LOG_CALL(inst, "%s: %s = \"%s\"", fn, VARIABLES[variable_index(vr[k])].name, copies[k]);
    }
    free(copies);
    return fmi2OK;
}

/* A function the capability flags exclude: still checked against its state mask,
 * so the message names the state when the call would be illegal anyway. */
static fmi2Status unsupported(fmi2Component c, const char *fn, unsigned int mask)
{
    Instance *inst = (Instance *)c;
    if (bad_state(inst, fn, mask)) return fmi2Error;
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: not supported by this FMU (see its capability flags)", fn);
    return fmi2Error;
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
    LOG_CALL(inst,
             "fmi2DoStep(currentCommunicationPoint = %.17g, communicationStepSize = %.17g, "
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
