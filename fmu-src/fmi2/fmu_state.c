/* FMU states of the FMI 2.0 layer: fmi2GetFMUstate, fmi2SetFMUstate,
 * fmi2FreeFMUstate and their serialization (through serialize.h).
 * An FMU state is the serialized instance: the same bytes serve get/set and
 * serialize/deserialize, so every copy is deep and holds no pointers. */
#include <stdlib.h>
#include <string.h>

#include "fmi2/internal.h"

#define STATE_MAGIC 0x53465344L /* "DSFS" */
#define STATE_FORMAT 1L

typedef struct {
    size_t size;
    unsigned char *data;
} FmuState;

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
