/* formation_contact (3-DOF paper): the bit presses on an elastic formation whose
 * surface carries a sinusoidal lobe profile.  W = kf e for e > 0, else 0 (bit
 * bounce), with the penetration e = (x - z) + W0/kf - s0 sin(n phi): x - z the
 * bit's gap below the rock frame z, which moves down with the hook (the imposed
 * feed), so in the static state (bit at the rock frame, no lobes) the contact
 * carries the nominal WOB W0 = wob_setpoint.  TOB from W by friction_law. */
#include <math.h>

#include "drillstring/laws/law.h"

static void formation_read(BitRock *b, const Instance *inst)
{
    b->kf = V(inst, formation_stiffness);
    b->s0 = V(inst, rock_profile_amplitude);
    b->lobes = (int)V(inst, rock_profile_lobes);
}

static int formation_validate(Instance *inst)
{
    return instance_require(inst, V(inst, formation_stiffness) > 0,
                            "formation_stiffness = %g N/m: must be > 0 for bit_rock_law = formation_contact",
                            V(inst, formation_stiffness));
}

static double formation_penetration(const BitRock *b, DepthRecord *d, double gap, double x, double phi)
{
    (void)d, (void)x;
    return gap + b->wob0 / b->kf - b->s0 * sin(b->lobes * phi);
}

static double formation_wob(const BitRock *b, Contact mode, const BitLoad *L)
{
    return CONTACT_ENGAGEMENT(mode) == CONTACT_OFF ? 0.0 : b->kf * L->e;
}

/* landing and lift-off */
static void formation_roots(const BitRock *b, const BitLoad *L, double *g)
{
    (void)b;
    g[0] = L->e;
}

static void formation_directions(const BitRock *b, Contact mode, int *dir)
{
    (void)b;
    dir[0] = CONTACT_ENGAGEMENT(mode) == CONTACT_OFF ? 1 : -1;
}

static Contact formation_after_root(const BitRock *b, Contact mode, const int *info)
{
    (void)b;
    if (info[0]) return info[0] > 0 ? CONTACT_FULL : CONTACT_OFF;
    return mode;
}

/* the static state: the bit at the rock frame carries W0 */
static int formation_steady(const BitRock *b, double omega, double feed, int hook_holds_load, double hook_damping,
                            BitLoad *L, Contact *mode)
{
    (void)hook_holds_load, (void)hook_damping;
    L->e = b->wob0 / b->kf, L->w = omega, L->v = feed, L->wob = b->wob0;
    *mode = law_engaged(L, b->wob0) ? CONTACT_FULL : CONTACT_OFF;
    return 1;
}

const BitRockLawOps FORMATION_CONTACT_LAW = {
    .name = "formation_contact",
    .axial = 1,
    .nroots = 1,
    .read = formation_read,
    .validate = formation_validate,
    .engagement = formation_penetration,
    .wob = formation_wob,
    .roots = formation_roots,
    .root_directions = formation_directions,
    .after_root = formation_after_root,
    .steady = formation_steady,
};
