/* tanh_rational (thesis eq. 4.12-4.13): TOB = k W (tanh(w) + alpha1 w / (1 + alpha2 w^2)),
 * smooth in w, no stick phase. */
#include <math.h>

#include "drillstring/laws/law.h"

static void tanh_rational_read(Friction *f, const Instance *inst)
{
    f->k = V(inst, tob_coefficient);
    f->alpha1 = V(inst, alpha1);
    f->alpha2 = V(inst, alpha2);
}

/* the law scales with k, not the radius; a bit without a size is still refused, as for every friction law */
static int tanh_rational_validate(Instance *inst)
{
    return instance_require(inst, V(inst, bit_radius) > 0, "bit_radius = %g m: must be > 0", V(inst, bit_radius));
}

static double shape(const Friction *f, double w) { return tanh(w) + f->alpha1 * w / (1.0 + f->alpha2 * w * w); }

static double no_static_torque(const Friction *f, double wob)
{
    (void)f, (void)wob;
    return 0.0;
}

static double tanh_rational_torque(const Friction *f, double wob, double w, double *slope)
{
    if (slope) {
        double c = cosh(w), d = 1.0 + f->alpha2 * w * w;
        *slope = f->k * wob * (1.0 / (c * c) + f->alpha1 * (1.0 - f->alpha2 * w * w) / (d * d));
    }
    return f->k * wob * shape(f, w);
}

static double tanh_rational_slip_torque(const Friction *f, double wob, double speed)
{
    return tanh_rational_torque(f, wob, speed, NULL);
}

const FrictionLawOps TANH_RATIONAL_LAW = {
    .name = "tanh_rational",
    .read = tanh_rational_read,
    .validate = tanh_rational_validate,
    .static_torque = no_static_torque,
    .slip_torque = tanh_rational_slip_torque,
    .smooth_torque = tanh_rational_torque,
};
