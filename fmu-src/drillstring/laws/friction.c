#include <math.h>
#include <string.h>

#include "drillstring/laws/friction.h"

void friction_read(Friction *f, const Instance *inst)
{
    /* padding too: models compare and save the struct as bytes (memcmp, put_bytes) */
    memset(f, 0, sizeof *f);
    f->law = (int)V(inst, friction_law);
    f->radius = V(inst, bit_radius);
    f->mu_static = V(inst, mu_static);
    f->mu_coulomb = V(inst, mu_coulomb);
    f->decay = V(inst, stribeck_decay);
    f->band = V(inst, karnopp_band);
    f->k = V(inst, tob_coefficient);
    f->alpha1 = V(inst, alpha1);
    f->alpha2 = V(inst, alpha2);
}

int friction_validate(Instance *inst)
{
    int bad = 0;
    if (V(inst, friction_law) != FrictionLaw_none)
        bad |= instance_require(inst, V(inst, bit_radius) > 0, "bit_radius = %g m: must be > 0", V(inst, bit_radius));
    if (V(inst, friction_law) == FrictionLaw_karnopp_stribeck)
        bad |= instance_require(inst, V(inst, karnopp_band) > 0, "karnopp_band = %g rad/s: must be > 0",
                                V(inst, karnopp_band));
    return bad;
}

int friction_has_stick(const Friction *f) { return f->law == FrictionLaw_karnopp_stribeck; }

double friction_static_torque(const Friction *f, double wob)
{
    return f->law == FrictionLaw_karnopp_stribeck ? f->radius * wob * f->mu_static : 0.0;
}

/* DLPM paper eq. 10-12 in the standard form: mu_c + (mu_s - mu_c) exp(-gamma |w|) */
double friction_slip_torque(const Friction *f, double wob, double speed)
{
    if (f->law == FrictionLaw_karnopp_stribeck)
        return f->radius * wob * (f->mu_coulomb + (f->mu_static - f->mu_coulomb) * exp(-f->decay * speed));
    return friction_smooth_torque(f, wob, speed);
}

/* thesis eq. 4.12-4.13: TOB = k W (tanh(w) + alpha1 w / (1 + alpha2 w^2)) */
double friction_smooth_torque(const Friction *f, double wob, double speed)
{
    if (f->law == FrictionLaw_tanh_rational)
        return f->k * wob * (tanh(speed) + f->alpha1 * speed / (1.0 + f->alpha2 * speed * speed));
    return 0.0;
}
