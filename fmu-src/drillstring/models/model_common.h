/* What the drillstring models share beyond the bit end: the head of their FMU state
 * (version, communication point, state vector, held inputs), the string_energy
 * output and the solver's method and relative tolerance. */
#ifndef MODEL_COMMON_H
#define MODEL_COMMON_H

#include <stddef.h>

#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/solver.h"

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
/* Each model's relative tolerance when rel_tolerance = 0 (its start value), from a
 * convergence study of its stick-slip case (tests/support/importer_grids.py): two
 * importers' grids (t_n = n h and t += h) and a run with an FMU state save every
 * step must agree within 1e-3 of the bit speed's range over 60 s and 0.002 in the
 * stick-slip indices (tests/test_importer_independence.py).  Largest deviation at
 * 1e-6 / 1e-8 / 1e-10: dlpm 1.2e-3 / 1.6e-5 / 5.3e-7 (1e-10: the more
 * sensitive torque case moved 12 % at 1e-6, at no cost), lumped 7.9e-3 / 1.1e-4 /
 * 3.3e-6, fe 2.4e-4 / 1.3e-6 (1e-6 passes; the FE model is the costly one). */
#define DLPM_REL_TOLERANCE 1e-10
/* The DLPM with an axial bit_rock_law (formation_contact, rgd): its bit bounce is
 * chaotic (runs 1e-12 apart in drive speed diverge by a factor e every 0.9-1.3 s), so
 * no tolerance keeps two importers' traces together past about 20 s; the grids move
 * it no more than that 1e-12 does, at 1e-8 as at 1e-10.  At 1e-8 the first 5 s stay
 * within 1e-6 of the 1e-10 run's bit-speed range (1.2e-5 of the WOB's) and the
 * statistics of 8 perturbed 140 s runs (stuck fraction, peak ratio, severity, WOB,
 * ROP, bounce) agree with 1e-10's within their standard error, for 0.59 / 0.42 of
 * the instructions; at 1e-6 the RGD case is 33 % off within 5 s. */
#define DLPM_AXIAL_REL_TOLERANCE 1e-8
#define LUMPED_REL_TOLERANCE 1e-8
#define FE_REL_TOLERANCE 1e-6
#define MODEL_MIN_TOLERANCE 1e-12
/* rel_tolerance (0: model_default), tightened (never loosened) by the importer's
 * tolerance of fmi2SetupExperiment */
double model_relative_tolerance(const Instance *inst, double model_default);
/* rel_tolerance is 0 or at least MODEL_MIN_TOLERANCE (logs and returns 1 if not) */
int model_tolerance_validate(Instance *inst);
/* CVODE's method by the `solver` parameter: auto takes the model's choice for its
 * configuration (automatic), adams SOLVER_ADAMS, bdf the model's BDF variant */
SolverMethod model_solver_method(const Instance *inst, SolverMethod automatic, SolverMethod bdf);

#endif
