/* friction_law = none: no torque on bit from friction. */
#include "drillstring/laws/law.h"

static void none_read(Friction *f, const Instance *inst) { (void)f, (void)inst; }

static int none_validate(Instance *inst)
{
    (void)inst;
    return 0;
}

static double none_static_torque(const Friction *f, double wob)
{
    (void)f, (void)wob;
    return 0.0;
}

static double none_slip_torque(const Friction *f, double wob, double speed)
{
    (void)f, (void)wob, (void)speed;
    return 0.0;
}

static double none_smooth_torque(const Friction *f, double wob, double w, double *slope)
{
    (void)f, (void)wob, (void)w;
    if (slope) *slope = 0.0;
    return 0.0;
}

const FrictionLawOps NO_FRICTION_LAW = {
    .name = "none",
    .read = none_read,
    .validate = none_validate,
    .static_torque = none_static_torque,
    .slip_torque = none_slip_torque,
    .smooth_torque = none_smooth_torque,
};
