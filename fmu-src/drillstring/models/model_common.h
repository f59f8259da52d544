/* What the drillstring models share beyond the bit end: the head of their FMU state
 * (version, communication point, state vector, held inputs), the string_energy
 * output and the solver's relative tolerance. */
#ifndef MODEL_COMMON_H
#define MODEL_COMMON_H

#include <stddef.h>

#include "fmi2/instance.h"
#include "fmi2/serialize.h"

/* the inputs a model holds over a communication step, by their variable names */
typedef struct {
    double drive_speed, drive_torque, mud_torque;
} HeldInputs;

void model_state_put_head(Writer *w, long version, double t_comm, const double *y, size_t n, const HeldInputs *held);
/* reads the head; a state of another version is refused with a message naming the model */
int model_state_get_head(Instance *inst, Reader *r, const char *model, long version, double *t_comm, double *y,
                         size_t n, HeldInputs *held);
/* ModelOps.lazy_output for string_energy, computed by energy(model) only when asked for */
int string_energy_output(unsigned int vr, double (*energy)(void *model), void *model, double *value);
/* rel_tolerance, tightened (never loosened) by the importer's tolerance of fmi2SetupExperiment */
double model_relative_tolerance(const Instance *inst);

#endif
