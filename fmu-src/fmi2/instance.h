/* The one struct that owns an FMU instance, and the interface every model implements.
 *
 * The FMI layer (the .c files here) knows nothing about drillstrings: it stores variable
 * values in Instance.values (indexed by value reference), the text of String variables
 * in Instance.strings, enforces the call sequence
 * and hands the physics to the ModelOps of the selected model. */
#ifndef INSTANCE_H
#define INSTANCE_H

#include <stdarg.h>
#include "fmi2Functions.h"
#include "fmi2/serialize.h"
#include "variables.h"

typedef enum {
    STATE_INSTANTIATED = 1 << 0,
    STATE_INITIALIZATION = 1 << 1,
    STATE_STEP_COMPLETE = 1 << 2,
    STATE_STEP_FAILED = 1 << 3,
    STATE_TERMINATED = 1 << 4,
    STATE_ERROR = 1 << 5,
    STATE_FATAL = 1 << 6
} FmiState;

typedef enum {
    LOG_STATUS_ERROR = 1 << 0,
    LOG_STATUS_WARNING = 1 << 1,
    LOG_EVENTS = 1 << 2,
    LOG_SOLVER = 1 << 3,
    LOG_CALLS = 1 << 4
} LogCategory;

typedef struct Instance Instance;

/* The longest text a String variable takes, in characters (without the final NUL) */
#define MAX_STRING_LENGTH 4096

/* A model is a table of these functions; each returns 0 on success and logs its own
 * errors (naming the variable and value) before returning non-zero. */
typedef struct {
    const char *name;
    /* physical checks of the parameters beyond the table's min/max */
    int (*validate)(Instance *inst);
    /* allocate the model, set the initial state at inst->time, fill outputs and
     * calculated parameters */
    int (*create)(Instance *inst, void **model);
    /* advance from inst->time to t_end (> inst->time) and fill the outputs */
    int (*step)(Instance *inst, void *model, double t_end);
    /* Outputs too costly for every step (string_energy), computed when asked for:
     * return 1 and set *value if vr is one of them. May be NULL. */
    int (*lazy_output)(Instance *inst, void *model, unsigned int vr, double *value);
    /* Write the complete state at the last communication point (no pointers).
     * Afterwards the model continues exactly as one restored from these bytes
     * would, e.g. it restarts its solver there, so a replay from a saved state
     * repeats the original run bit for bit. */
    int (*save)(Instance *inst, void *model, Writer *w);
    /* Read what save wrote into a model just created from the same parameters. */
    int (*restore)(Instance *inst, void *model, Reader *r);
    /* CVODE statistics and the like, logged at terminate */
    void (*log_statistics)(Instance *inst, void *model);
    void (*free)(void *model);
} ModelOps;

/* The table of a model whose functions are prefix_validate, prefix_create, ... */
#define MODEL_OPS(prefix, label)                                                                                       \
    {                                                                                                                  \
        label, prefix##_validate, prefix##_create, prefix##_step, prefix##_lazy_output, prefix##_save,                 \
            prefix##_restore, prefix##_log_statistics, prefix##_free                                                   \
    }

struct Instance {
    char *name;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
    char *resource_dir; /* fmuResourceLocation decoded to a local path, or NULL */
    int logging_on;
    unsigned int log_categories;

    FmiState state;
    double time; /* the FMU's clock: the last communication point */
    double start_time;
    double values[VR_MAX]; /* every variable, indexed by value reference */
    double starts[VR_MAX]; /* start values: the table's, then resources/start_values.csv */
    /* String variables by value reference: the instance's malloc'ed copy of the text
     * set, NULL = the start value (string_starts[vr] if resources/start_values.csv
     * gave one, else the table's start_text) */
    char *strings[VR_MAX];
    char *string_starts[VR_MAX];
    int inputs_changed; /* an input or tunable parameter changed since the last step */
    double tolerance;   /* the importer's relative tolerance (fmi2SetupExperiment), 0 = none */

    const ModelOps *ops;
    void *model;

    struct FmuState *states; /* the live FMU states this instance handed out (fmu_state.c) */
    const char *check_fn;    /* the call instance_require names, NULL = fmi2ExitInitializationMode */
};

/* values[] accessor by variable name: V(inst, pipe_length) */
#define V(inst, name) ((inst)->values[VR_##name])

/* The text of a String variable by name: S(inst, well_trajectory), never NULL ("" when
 * empty; valid until the variable is set again or the instance is freed or reset) */
#define S(inst, name) instance_string((inst), VR_##name)
const char *instance_string(const Instance *inst, unsigned int vr);

/* The local file a String parameter names (start_values.c): an absolute or relative
 * path, a file: URI (percent-decoded) or the name of a file in the FMU's resources/
 * folder.  A relative name is looked for in resources/ first, then relative to the
 * working directory; a URI or an absolute path as given.  Returns a malloc'ed path of
 * an existing regular file (the caller frees it), or NULL when text is NULL or empty,
 * names no existing file or memory runs out: the caller's message names the variable
 * and its text. */
char *instance_find_file(const Instance *inst, const char *text);

/* printf-checked formats; mingw-w64 builds use its C99 printf (__USE_MINGW_ANSI_STDIO),
 * which GCC checks as gnu_printf (its plain "printf" there is msvcrt's, without %zu) */
#if defined(__MINGW32__)
#define PRINTF_LIKE(fmt, args) __attribute__((format(gnu_printf, fmt, args)))
#elif defined(__GNUC__)
#define PRINTF_LIKE(fmt, args) __attribute__((format(printf, fmt, args)))
#else
#define PRINTF_LIKE(fmt, args)
#endif

void instance_log(Instance *inst, fmi2Status status, LogCategory category, const char *fmt, ...) PRINTF_LIKE(4, 5);
/* whether instance_log passes a message of this category on (errors and warnings
 * always, when there is a logger): a path taken every step tests it before the
 * call, whose variadic prologue alone costs more than the test */
static inline int instance_logs(const Instance *inst, LogCategory category)
{
    return inst && inst->logger &&
           (category == LOG_STATUS_ERROR || category == LOG_STATUS_WARNING ||
            (inst->logging_on && (inst->log_categories & category)));
}

/* A parameter check at initialization: when !ok, log the formatted message
 * ("pipe_id = 0.13 m: must be smaller than pipe_od = 0.127 m") as an error of
 * fmi2ExitInitializationMode; returns 1 when the check failed. */
int instance_require(Instance *inst, int ok, const char *fmt, ...) PRINTF_LIKE(3, 4);

/* The model this instance's parameters select, or NULL (models.c: one registry per FMU) */
const ModelOps *model_ops(const Instance *inst);
/* "what the registry offers", for the message when model_ops returns NULL */
const char *model_selection(const Instance *inst, char *buffer, size_t size);

#endif
