/* FMU states of the FMI 2.0 layer: fmi2GetFMUstate, fmi2SetFMUstate,
 * fmi2FreeFMUstate and their serialization (through serialize.h).
 * An FMU state is the serialized instance: the same bytes serve get/set and
 * serialize/deserialize, so every copy is deep and holds no pointers.
 *
 * The bytes end in a checksum of everything before it.  A state is
 * trusted only after the same checks as fmi2ExitInitializationMode: a valid
 * state-machine word with a consistent has-model flag, finite times and values,
 * the range checks of every parameter and input and the model's validate.  A
 * refused state changes nothing.
 *
 * Ownership (FMI 2.0.4 section 2.1.8): every state is on its instance's list of
 * live states.  An FMUstate argument is looked up there before it is touched, so
 * a freed, foreign or uninitialised pointer is refused and never dereferenced.
 * fmi2GetFMUstate reuses *FMUstate only when it is a live state of this instance
 * (the standard's "previously returned FMUstate"), otherwise it allocates.
 * fmi2DeSerializeFMUstate always allocates: the standard gives *FMUstate no
 * meaning on entry, so the FMU cannot know that the importer gave up the state it
 * points to.  fmi2FreeInstance frees the live states still held ("frees all the
 * allocated memory ... allocated by the functions of the FMU interface"). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2/internal.h"

#define STATE_MAGIC 0x53465344L /* "DSFS" */
#define STATE_FORMAT 4L         /* 3: the String texts after the has-model flag; 4: the word-wise checksum */
#define CHECKSUM_SIZE sizeof(uint64_t)

struct FmuState {
    struct FmuState *next; /* Instance.states */
    size_t size;
    unsigned char *data;
};
typedef struct FmuState FmuState;

/* The states a state can be saved in, with the has-model flags each allows */
#define STATES_WITHOUT_MODEL (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_ERROR)
#define STATES_WITH_MODEL (STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_TERMINATED | STATE_ERROR)

/* What a state's bytes hold before the model's part */
typedef struct {
    char model[32];
    int64_t state, inputs_changed, has_model;
    double time, start_time, tolerance;
    double values[VR_MAX];
    /* String variables: their text in the state's bytes (not NUL-terminated) */
    const char *text[VR_MAX];
    size_t text_length[VR_MAX];
    Reader r; /* stands at the model's part */
} Saved;

/* FNV-1a's step on 8-byte words in four independent lanes, folded with the tail
 * bytes: a quarter of bytewise FNV-1a's dependent multiplies per byte, and the lanes
 * overlap (a DLPM state of 200 kB took 0.3 ms bytewise).  Each step is a bijection,
 * so any change of one word or byte changes the sum; it detects corruption, not
 * forgery. */
uint64_t fmu_state_checksum(const unsigned char *p, size_t n)
{
    const uint64_t prime = 1099511628211ull;
    uint64_t lane[4], h = 14695981039346656037ull, word;
    size_t i = 0, k;
    for (k = 0; k < 4; k++) lane[k] = h + k;
    for (; i + 32 <= n; i += 32)
        for (k = 0; k < 4; k++) {
            memcpy(&word, p + i + 8 * k, sizeof word);
            lane[k] = (lane[k] ^ word) * prime;
        }
    for (k = 0; k < 4; k++) h = (h ^ lane[k]) * prime;
    for (; i < n; i++) h = (h ^ p[i]) * prime;
    return h;
}

/* ---- the list of live states ---------------------------------------------------- */

static FmuState *live_state(const Instance *inst, const void *p)
{
    FmuState *s;
    if (!p) return NULL;
    for (s = inst->states; s; s = s->next)
        if ((const void *)s == p) return s;
    return NULL;
}

static FmuState *new_state(Instance *inst)
{
    FmuState *s = (FmuState *)calloc(1, sizeof *s);
    if (!s) return NULL;
    s->next = inst->states;
    inst->states = s;
    return s;
}

static void delete_state(Instance *inst, FmuState *s)
{
    FmuState **p;
    for (p = &inst->states; *p; p = &(*p)->next) {
        if (*p == s) {
            *p = s->next;
            break;
        }
    }
    free(s->data);
    free(s);
}

void free_states(Instance *inst)
{
    while (inst->states) delete_state(inst, inst->states);
}

/* the state p if it is a live state of this instance, else NULL (logged) */
static FmuState *owned_state(Instance *inst, const char *fn, const void *p)
{
    FmuState *s = live_state(inst, p);
    if (!s)
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: FMUstate = %p is no live state of this instance (NULL, freed already, of another "
                     "instance or never handed out; move states between instances serialized)",
                     fn, p);
    return s;
}

/* ---- writing and checking the bytes --------------------------------------------- */

/* ---- the String texts ---------------------------------------------------------- */

static long string_count(void)
{
    long n = 0;
    int i;
    for (i = 0; i < VARIABLE_COUNT; i++) n += VARIABLES[i].type == TYPE_STRING;
    return n;
}

/* their count, then each String's length and characters, in the table's order */
static void put_strings(const Instance *inst, Writer *w)
{
    int i;
    put_int(w, string_count());
    for (i = 0; i < VARIABLE_COUNT; i++) {
        const char *text;
        if (VARIABLES[i].type != TYPE_STRING) continue;
        text = instance_string(inst, (unsigned int)VARIABLES[i].vr);
        put_int(w, (int64_t)strlen(text));
        put_bytes(w, text, strlen(text));
    }
}

/* What put_strings wrote, into s->text (pointing into the bytes); logs and returns 1
 * on a count or a length the FMU would not have written */
static int get_strings(Instance *inst, const char *fn, Saved *s)
{
    Reader *r = &s->r;
    int64_t count = get_int(r), n;
    int i;
    if (r->failed || count != string_count()) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state holds %lld String texts, this FMU has %lld", fn,
                     r->failed ? -1LL : (long long)count, (long long)string_count());
        return 1;
    }
    for (i = 0; i < VARIABLE_COUNT; i++) {
        const VariableInfo *v = &VARIABLES[i];
        if (v->type != TYPE_STRING) continue;
        n = get_int(r);
        if (r->failed || n < 0 || n > MAX_STRING_LENGTH || (size_t)n > r->size - r->pos) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                         "%s: the state holds a text of %s of %lld characters: not within 0 ... %d and the %zu bytes "
                         "left",
                         fn, v->name, r->failed ? -1LL : (long long)n, MAX_STRING_LENGTH,
                         r->failed ? (size_t)0 : r->size - r->pos);
            return 1;
        }
        s->text[v->vr] = (const char *)(r->data + r->pos);
        s->text_length[v->vr] = (size_t)n;
        r->pos += (size_t)n;
        if (memchr(s->text[v->vr], 0, (size_t)n)) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state holds a text of %s with a NUL character", fn,
                         v->name);
            return 1;
        }
    }
    return 0;
}

static int same_text(const Saved *s, const Instance *inst, int vr)
{
    const char *text = instance_string(inst, (unsigned int)vr);
    return strlen(text) == s->text_length[vr] && memcmp(text, s->text[vr], s->text_length[vr]) == 0;
}

static void free_texts(char *texts[VR_MAX])
{
    int vr;
    for (vr = 0; vr < VR_MAX; vr++) {
        free(texts[vr]);
        texts[vr] = NULL;
    }
}

/* texts[vr] = a malloc'ed copy of each saved String; logs and returns 1 when out of memory */
static int copy_texts(Instance *inst, const char *fn, const Saved *s, char *texts[VR_MAX])
{
    int i;
    memset(texts, 0, VR_MAX * sizeof texts[0]);
    for (i = 0; i < VARIABLE_COUNT; i++) {
        int vr = VARIABLES[i].vr;
        if (VARIABLES[i].type != TYPE_STRING) continue;
        texts[vr] = (char *)malloc(s->text_length[vr] + 1);
        if (!texts[vr]) {
            free_texts(texts);
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: out of memory for the text of %s", fn,
                         VARIABLES[i].name);
            return 1;
        }
        memcpy(texts[vr], s->text[vr], s->text_length[vr]);
        texts[vr][s->text_length[vr]] = 0;
    }
    return 0;
}

/* exchanges the instance's String texts with texts (a model reads the saved ones) */
static void swap_texts(Instance *inst, char *texts[VR_MAX])
{
    int vr;
    for (vr = 0; vr < VR_MAX; vr++) {
        char *t = inst->strings[vr];
        inst->strings[vr] = texts[vr];
        texts[vr] = t;
    }
}

static int write_state(Instance *inst, Writer *w)
{
    char guid[64] = {0}, model[32] = {0};
    uint64_t sum;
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
    put_strings(inst, w);
    if (inst->model && inst->ops->save(inst, inst->model, w)) return 1;
    if (w->failed) return 1;
    sum = fmu_state_checksum(w->data, w->size);
    put_bytes(w, &sum, sizeof sum);
    return w->failed;
}

/* A state in InitializationMode is restored without its model: parameters set
 * there are checked at fmi2ExitInitializationMode (which, like fmi2GetReal of an
 * output, builds the model again from them), so they may be out of range yet. */
static int restores_model(const Saved *s) { return s->has_model && s->state != STATE_INITIALIZATION; }

static int bad_time(double t) { return !isfinite(t) || fabs(t) > MAX_TIME; }

/* Read and check everything before the model's part.  Refuses (logged, 1) bytes
 * of another kind, format or build, a checksum that does not match, a state word
 * the FMU cannot be saved in, a has-model flag inconsistent with it and values
 * the FMU would have refused to take. */
static int read_saved(Instance *inst, const char *fn, const unsigned char *data, size_t size, Saved *s)
{
    char guid[64];
    uint64_t stored, sum;
    int i, bad = 0;
    Reader *r = &s->r;
    r->data = data, r->size = size, r->pos = 0, r->failed = 0;
    if (get_int(r) != STATE_MAGIC) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the bytes are not a Drillstring FMU state", fn);
        return 1;
    }
    if (get_int(r) != STATE_FORMAT) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state was saved in another state format (this FMU reads format %ld)", fn, STATE_FORMAT);
        return 1;
    }
    get_bytes(r, guid, sizeof guid);
    guid[sizeof guid - 1] = 0;
    if (r->failed || strcmp(guid, MODEL_GUID) != 0) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state was saved by another build of the FMU (GUID %s, this one %s)", fn,
                     r->failed ? "unreadable" : guid, MODEL_GUID);
        return 1;
    }
    /* nothing else is read before the checksum matches */
    if (size < r->pos + CHECKSUM_SIZE) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state is truncated or corrupt (%zu bytes)", fn, size);
        return 1;
    }
    memcpy(&stored, data + size - CHECKSUM_SIZE, sizeof stored);
    sum = fmu_state_checksum(data, size - CHECKSUM_SIZE);
    if (stored != sum) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state is truncated or corrupt (%zu bytes; its checksum is 0x%016llx, its bytes give "
                     "0x%016llx)",
                     fn, size, (unsigned long long)stored, (unsigned long long)sum);
        return 1;
    }
    r->size = size - CHECKSUM_SIZE;
    get_bytes(r, s->model, sizeof s->model);
    s->model[sizeof s->model - 1] = 0;
    s->state = get_int(r);
    s->time = get_double(r);
    s->start_time = get_double(r);
    s->tolerance = get_double(r);
    s->inputs_changed = get_int(r);
    get_doubles(r, s->values, VR_MAX);
    s->has_model = get_int(r);
    if (r->failed) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state is truncated or corrupt", fn);
        return 1;
    }
    if (get_strings(inst, fn, s)) return 1;
    if (!(s->state & (STATES_WITHOUT_MODEL | STATES_WITH_MODEL)) || (s->state & (s->state - 1))) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state's state-machine word is %lld, not one a state is saved in (Instantiated = %d, "
                     "InitializationMode = %d, StepComplete = %d, Terminated = %d, Error = %d)",
                     fn, (long long)s->state, STATE_INSTANTIATED, STATE_INITIALIZATION, STATE_STEP_COMPLETE,
                     STATE_TERMINATED, STATE_ERROR);
        return 1;
    }
    if (!((s->has_model == 0 && (s->state & STATES_WITHOUT_MODEL)) ||
          (s->has_model == 1 && (s->state & STATES_WITH_MODEL)))) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state's has-model flag is %lld, inconsistent with its state %s (which %s)", fn,
                     (long long)s->has_model, state_name((FmiState)s->state),
                     s->state & STATES_WITHOUT_MODEL ? (s->state & STATES_WITH_MODEL ? "takes 0 or 1" : "takes 0")
                                                     : "takes 1");
        return 1;
    }
    if (s->inputs_changed != 0 && s->inputs_changed != 1) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state's inputs-changed flag is %lld, not 0 or 1", fn,
                     (long long)s->inputs_changed);
        return 1;
    }
    if (bad_time(s->time) || bad_time(s->start_time) || s->time < s->start_time) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "%s: the state's time %.17g s and start time %.17g s must be finite, within +-%g s and "
                     "time >= start time",
                     fn, s->time, s->start_time, MAX_TIME);
        return 1;
    }
    if (!isfinite(s->tolerance) || s->tolerance < 0) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state's tolerance %.17g must be finite and >= 0", fn,
                     s->tolerance);
        return 1;
    }
    /* parameters pass their range checks at fmi2ExitInitializationMode (so in a
     * state with a model after it), inputs whenever they are set */
    for (i = 0; i < VARIABLE_COUNT; i++) {
        const VariableInfo *v = &VARIABLES[i];
        double x = s->values[v->vr];
        if (v->causality != CAUSALITY_PARAMETER && v->causality != CAUSALITY_INPUT) continue;
        if (!isfinite(x)) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state holds %s = %g, not a finite number", fn,
                         v->name, x);
            bad = 1;
        } else if (v->causality == CAUSALITY_INPUT || restores_model(s)) {
            bad |= check_range(inst, v, x, fn);
        }
    }
    return bad;
}

/* The model checks of fmi2ExitInitializationMode on a saved state with a model:
 * its model is the one its parameters select and passes validate.  Leaves
 * inst->values as it found them; sets *ops. */
static int check_saved_model(Instance *inst, const char *fn, const Saved *s, char *texts[VR_MAX], const ModelOps **ops)
{
    double keep[VR_MAX];
    int bad;
    memcpy(keep, inst->values, sizeof keep);
    memcpy(inst->values, s->values, sizeof keep);
    swap_texts(inst, texts);
    *ops = model_ops(inst);
    if (!*ops || strcmp((*ops)->name, s->model) != 0) {
        memcpy(inst->values, keep, sizeof keep);
        swap_texts(inst, texts);
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state holds model \"%s\", its parameters select %s",
                     fn, s->model, *ops ? (*ops)->name : "none");
        return 1;
    }
    inst->check_fn = fn;
    bad = (*ops)->validate(inst);
    inst->check_fn = NULL;
    memcpy(inst->values, keep, sizeof keep);
    swap_texts(inst, texts);
    return bad;
}

/* ---- the entry points ------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *inst = (Instance *)c;
    Writer w = {NULL, 0, 0, 0};
    FmuState *s;
    fmi2Status status = fmi2OK;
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
    /* a previously returned state is reused; any other pointer is left alone */
    s = live_state(inst, *state);
    if (!s) {
        if (*state) {
            instance_log(inst, fmi2Warning, LOG_STATUS_WARNING,
                         "fmi2GetFMUstate: *FMUstate = %p is neither NULL nor a live state of this instance; it is "
                         "left alone and a new state is returned",
                         *state);
            status = fmi2Warning;
        }
        s = new_state(inst);
        if (!s) {
            free(w.data);
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    free(s->data);
    s->data = w.data;
    s->size = w.size;
    *state = s;
    return status;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Instance *inst = (Instance *)c;
    const char *fn = "fmi2SetFMUstate";
    const FmuState *s;
    Saved saved;
    int i;
    const ModelOps *ops = NULL;
    void *m = NULL;
    char *texts[VR_MAX];

    if (bad_state(inst, fn, MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2SetFMUstate()");
    s = owned_state(inst, fn, state);
    if (!s) return fmi2Error;
    if (read_saved(inst, fn, s->data, s->size, &saved)) return fmi2Error;
    /* a state belongs to one configuration: every fixed parameter must agree */
    if (inst->state != STATE_INSTANTIATED) {
        for (i = 0; i < VARIABLE_COUNT; i++) {
            const VariableInfo *v = &VARIABLES[i];
            if (v->causality != CAUSALITY_PARAMETER || v->variability != VARIABILITY_FIXED) continue;
            if (v->type == TYPE_STRING && !same_text(&saved, inst, v->vr)) {
                instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                             "fmi2SetFMUstate: the state was saved with %s = \"%.*s\", this instance has \"%s\"",
                             v->name, (int)(saved.text_length[v->vr] < 200 ? saved.text_length[v->vr] : 200),
                             saved.text[v->vr], instance_string(inst, (unsigned int)v->vr));
                return fmi2Error;
            }
            if (v->type != TYPE_STRING && saved.values[v->vr] != inst->values[v->vr]) {
                instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                             "fmi2SetFMUstate: the state was saved with %s = %.17g %s, this instance has %.17g",
                             v->name, saved.values[v->vr], v->unit, inst->values[v->vr]);
                return fmi2Error;
            }
        }
    }
    if (!restores_model(&saved) && !saved.has_model && saved.r.pos != saved.r.size) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: the state is truncated or corrupt");
        return fmi2Error;
    }
    if (copy_texts(inst, fn, &saved, texts)) return fmi2Error;
    if (restores_model(&saved)) {
        double keep[VR_MAX], keep_time = inst->time;
        if (check_saved_model(inst, fn, &saved, texts, &ops)) {
            free_texts(texts);
            return fmi2Error;
        }
        memcpy(keep, inst->values, sizeof keep);
        memcpy(inst->values, saved.values, sizeof keep);
        swap_texts(inst, texts);
        /* build the model from the saved parameters at the saved start, then load its state */
        inst->time = saved.start_time;
        inst->check_fn = fn;
        if (ops->create(inst, &m) || ops->restore(inst, m, &saved.r) || saved.r.failed || saved.r.pos != saved.r.size) {
            inst->check_fn = NULL;
            if (m) ops->free(m);
            memcpy(inst->values, keep, sizeof keep);
            swap_texts(inst, texts);
            free_texts(texts);
            inst->time = keep_time;
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SetFMUstate: could not restore the %s state",
                         saved.model);
            return fmi2Error;
        }
        inst->check_fn = NULL;
    } else {
        swap_texts(inst, texts);
    }
    free_model(inst);
    free_texts(texts); /* the texts the instance had */
    memcpy(inst->values, saved.values, sizeof saved.values);
    inst->ops = ops;
    inst->model = m;
    inst->state = (FmiState)saved.state;
    inst->time = saved.time;
    inst->start_time = saved.start_time;
    inst->tolerance = saved.tolerance;
    inst->inputs_changed = (int)saved.inputs_changed;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *inst = (Instance *)c;
    FmuState *s;
    if (bad_state(inst, "fmi2FreeFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2FreeFMUstate()");
    if (!state || !*state) return fmi2OK;
    s = owned_state(inst, "fmi2FreeFMUstate", *state);
    if (!s) return fmi2Error;
    delete_state(inst, s);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    Instance *inst = (Instance *)c;
    const FmuState *s;
    if (bad_state(inst, "fmi2SerializedFMUstateSize", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2SerializedFMUstateSize()");
    if (!size) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SerializedFMUstateSize: size is NULL");
        return fmi2Error;
    }
    s = owned_state(inst, "fmi2SerializedFMUstateSize", state);
    if (!s) return fmi2Error;
    *size = s->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    Instance *inst = (Instance *)c;
    const FmuState *s;
    if (bad_state(inst, "fmi2SerializeFMUstate", MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2SerializeFMUstate()");
    s = owned_state(inst, "fmi2SerializeFMUstate", state);
    if (!s) return fmi2Error;
    if (!bytes || size < s->size) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2SerializeFMUstate: buffer of %zu bytes for a state of %zu",
                     bytes ? size : 0, s->size);
        return fmi2Error;
    }
    memcpy(bytes, s->data, s->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    Instance *inst = (Instance *)c;
    const char *fn = "fmi2DeSerializeFMUstate";
    Saved saved;
    FmuState *s;
    unsigned char *data;
    if (bad_state(inst, fn, MASK_FMU_STATE)) return fmi2Error;
    LOG_CALL(inst, "fmi2DeSerializeFMUstate(size = %zu)", size);
    if (!bytes || !state) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2DeSerializeFMUstate: NULL argument");
        return fmi2Error;
    }
    if (read_saved(inst, fn, (const unsigned char *)bytes, size, &saved)) return fmi2Error;
    if (restores_model(&saved)) {
        const ModelOps *ops;
        char *texts[VR_MAX];
        int bad;
        if (copy_texts(inst, fn, &saved, texts)) return fmi2Error;
        bad = check_saved_model(inst, fn, &saved, texts, &ops);
        free_texts(texts);
        if (bad) return fmi2Error;
    }
    /* *state is output only: whatever it held is neither read nor freed */
    data = (unsigned char *)malloc(size);
    s = data ? new_state(inst) : NULL;
    if (!s) {
        free(data);
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2DeSerializeFMUstate: out of memory for %zu bytes", size);
        return fmi2Error;
    }
    memcpy(data, bytes, size);
    s->data = data;
    s->size = size;
    *state = s;
    return fmi2OK;
}
