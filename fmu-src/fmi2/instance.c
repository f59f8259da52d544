/* Instance helpers of the FMI 2.0 layer: logging and its categories, state names,
 * the call-sequence check, range checks from the variable table and building or
 * freeing the model through Instance.ops. */
#include <stdio.h>
#include <string.h>

#include "fmi2/internal.h"

const char *state_name(FmiState s)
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

unsigned int category_bit(const char *name)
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

    if (!instance_logs(inst, category)) return;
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
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s",
                 inst->check_fn ? inst->check_fn : "fmi2ExitInitializationMode", message);
    return 1;
}

int bad_state(Instance *inst, const char *fn, unsigned int mask)
{
    if (!inst) return 1;
    if (inst->state & mask) return 0;
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: illegal call in state %s", fn, state_name(inst->state));
    return 1;
}

void free_model(Instance *inst)
{
    if (inst->ops && inst->model) inst->ops->free(inst->model);
    inst->model = NULL;
    inst->ops = NULL;
}

/* ---- range checks from the variable table ------------------------------------ */

int check_range(Instance *inst, const VariableInfo *v, double x, const char *fn)
{
    /* "1" is the table's dimensionless unit: "rel_tolerance = 1 is above ..." */
    int has_unit = v->unit && *v->unit && strcmp(v->unit, "1") != 0;
    const char *sep = has_unit ? " " : "", *unit = has_unit ? v->unit : "";
    if (v->has_min && x < v->min) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = %.17g%s%s is below its minimum %.17g%s%s", fn,
                     v->name, x, sep, unit, v->min, sep, unit);
        return 1;
    }
    if (v->has_max && x > v->max) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: %s = %.17g%s%s is above its maximum %.17g%s%s", fn,
                     v->name, x, sep, unit, v->max, sep, unit);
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

int build_model(Instance *inst, const char *fn)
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
