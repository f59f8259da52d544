/* What the files of the generic FMI 2.0 layer share and models do not see: the
 * call-sequence masks, the log categories and the helpers of instance.c and
 * start_values.c.  Models include instance.h only. */
#ifndef FMI2_INTERNAL_H
#define FMI2_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "fmi2/instance.h"

/* The call-sequence masks, from the co-simulation state table of FMI 2.0.4
 * (section 4.2.4).  StepInProgress and StepCanceled are never entered (steps are
 * synchronous), StepFailed never (fmi2DoStep returns fmi2OK or fmi2Error, never
 * fmi2Discard) and Fatal never (instances share nothing), so they have no bits. */
#define ALL_STATES                                                                                                     \
    (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP_COMPLETE | STATE_STEP_FAILED | STATE_TERMINATED |          \
     STATE_ERROR)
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

/* The FMU's clock stays within +-MAX_TIME s (31.7 years): there a double still
 * resolves 0.12 us, finer than any model's time step (wave_sample_time >= 1 us).
 * Beyond it grid times t0 + k dt stop advancing and the models would loop. */
#define MAX_TIME 1e9

/* The tightest relative tolerance of fmi2SetupExperiment the FMU uses: CVODE's
 * error test needs a tolerance well above the double's 2.2e-16 (at 1e-16 the first
 * step fails with CV_TOO_MUCH_ACC); tighter requests are clamped to it. */
#define MIN_TOLERANCE 1e-12

#define ALL_CATEGORIES ((unsigned int)LOG_CALLS * 2u - 1u)
/* fmi2Instantiate(loggingOn = fmi2True) enables these: logCalls (a message per
 * call, so per step) only when asked for by fmi2SetDebugLogging */
#define DEFAULT_CATEGORIES (ALL_CATEGORIES & ~(unsigned int)LOG_CALLS)

/* logCalls: every entry point says what it was called with */
#define LOG_CALL(inst, ...)                                                                                            \
    (instance_logs(inst, LOG_CALLS) ? instance_log(inst, fmi2OK, LOG_CALLS, __VA_ARGS__) : (void)0)

/* ---- instance.c ------------------------------------------------------------------- */

const char *state_name(FmiState s);
/* The LogCategory of a category name as a bit, 0 for a name this FMU does not know */
unsigned int category_bit(const char *name);
/* The call-sequence check: every entry point names itself and its allowed states.
 * Returns 1 (having logged why, unless inst is NULL) when the call is illegal. */
int bad_state(Instance *inst, const char *fn, unsigned int mask);
/* x for variable v against the table's min, max and enumeration items; logs and
 * returns 1 when outside */
int check_range(Instance *inst, const VariableInfo *v, double x, const char *fn);
/* Build the model from the current parameters (range checks, validate, create);
 * logs and returns 1 on failure. */
int build_model(Instance *inst, const char *fn);
void free_model(Instance *inst);

/* ---- fmu_state.c ------------------------------------------------------------------ */

/* fmi2FreeInstance: free the FMU states of this instance the importer still holds */
void free_states(Instance *inst);
/* the checksum that ends a state's bytes, over the n bytes before it (the fuzzer
 * reseals the states it edits with it) */
uint64_t fmu_state_checksum(const unsigned char *p, size_t n);

/* ---- start_values.c --------------------------------------------------------------- */

/* fmuResourceLocation as a malloc'ed local path, or NULL */
char *resource_path(const char *uri);
/* Instance.starts from the variable table, then resources/start_values.csv;
 * logs and returns 1 when the file has a bad line. */
int load_start_values(Instance *inst);
/* Instance.values = Instance.starts, every String back to its start value */
void set_start_values(Instance *inst);
/* fmi2FreeInstance: the String texts and start texts */
void free_strings(Instance *inst);

#endif
