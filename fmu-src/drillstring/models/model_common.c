/* What the drillstring models share (model_common.h). */
#include <math.h>

#include "drillstring/models/model_common.h"

void model_state_put_head(Writer *w, long version, double t_comm, const double *y, size_t n, const HeldInputs *held)
{
    put_int(w, version);
    put_double(w, t_comm);
    put_doubles(w, y, n);
    put_double(w, held->drive_speed);
    put_double(w, held->drive_torque);
    put_double(w, held->mud_torque);
}

int model_state_get_head(Instance *inst, Reader *r, const char *model, long version, double *t_comm, double *y,
                         size_t n, HeldInputs *held)
{
    int64_t saved = get_int(r);
    if (saved != version) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "%s: the state was saved in state version %lld, not %ld", model,
                     (long long)saved, version);
        return 1;
    }
    *t_comm = get_double(r);
    get_doubles(r, y, n);
    held->drive_speed = get_double(r);
    held->drive_torque = get_double(r);
    held->mud_torque = get_double(r);
    return r->failed;
}

int string_energy_output(unsigned int vr, double (*energy)(void *model), void *model, double *value)
{
    if (vr != VR_string_energy) return 0;
    *value = energy(model);
    return 1;
}

double model_relative_tolerance(const Instance *inst, double model_default)
{
    double rtol = V(inst, rel_tolerance) > 0 ? V(inst, rel_tolerance) : model_default;
    return inst->tolerance > 0 ? fmin(inst->tolerance, rtol) : rtol;
}

int model_tolerance_validate(Instance *inst)
{
    double rtol = V(inst, rel_tolerance);
    return instance_require(inst, rtol == 0 || rtol >= MODEL_MIN_TOLERANCE,
                            "rel_tolerance = %g: must be 0 (the model's default) or at least %g (tighter, CVODE's "
                            "error test cannot pass in double precision)",
                            rtol, MODEL_MIN_TOLERANCE);
}

SolverMethod model_solver_method(const Instance *inst, SolverMethod automatic, SolverMethod bdf)
{
    switch ((int)V(inst, solver)) {
    case IntegrationMethod_adams: return SOLVER_ADAMS;
    case IntegrationMethod_bdf: return bdf;
    default: return automatic;
    }
}
