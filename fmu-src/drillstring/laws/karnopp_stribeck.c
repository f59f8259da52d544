/* karnopp_stribeck (DLPM paper eq. 10-12 in the standard form): a bit at rest
 * holds up to mu_s R W; sliding, T = R W [mu_c + (mu_s - mu_c) exp(-gamma |w|)].
 * Models that locate stick and slip (dlpm, lumped) use the static and sliding
 * torques with the Karnopp band of the bit end; the FE model, whose consistent
 * mass would couple every DOF at a stick constraint, uses the regularised form
 * T tanh(w / karnopp_band) (thesis section 4.4). */
#include <math.h>

#include "drillstring/laws/law.h"

static void karnopp_read(Friction *f, const Instance *inst)
{
    f->radius = V(inst, bit_radius);
    f->mu_static = V(inst, mu_static);
    f->mu_coulomb = V(inst, mu_coulomb);
    f->decay = V(inst, stribeck_decay);
}

static int karnopp_validate(Instance *inst)
{
    int bad = instance_require(inst, V(inst, bit_radius) > 0, "bit_radius = %g m: must be > 0", V(inst, bit_radius));
    bad |= instance_require(inst, V(inst, karnopp_band) > 0, "karnopp_band = %g rad/s: must be > 0",
                            V(inst, karnopp_band));
    return bad;
}

static double karnopp_static_torque(const Friction *f, double wob) { return f->radius * wob * f->mu_static; }

static double karnopp_slip_torque(const Friction *f, double wob, double speed)
{
    return f->radius * wob * (f->mu_coulomb + (f->mu_static - f->mu_coulomb) * exp(-f->decay * speed));
}

static double karnopp_regularised(const Friction *f, double wob, double w, double *slope)
{
    double e = exp(-f->decay * fabs(w)), mu = f->mu_coulomb + (f->mu_static - f->mu_coulomb) * e;
    double th = tanh(w / f->band), ch = cosh(w / f->band);
    if (slope)
        *slope = f->radius * wob *
                 (-f->decay * (f->mu_static - f->mu_coulomb) * e * (w >= 0 ? 1 : -1) * th + mu / (ch * ch * f->band));
    return f->radius * wob * mu * th;
}

const FrictionLawOps KARNOPP_STRIBECK_LAW = {
    .name = "karnopp_stribeck",
    .has_stick = 1,
    .read = karnopp_read,
    .validate = karnopp_validate,
    .static_torque = karnopp_static_torque,
    .slip_torque = karnopp_slip_torque,
    .smooth_torque = karnopp_regularised,
};
