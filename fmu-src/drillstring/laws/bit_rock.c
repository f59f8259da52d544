/* Dispatch of the bit-rock laws; imposed_wob lives here (it is only the setpoint). */
#include <string.h>
#include <math.h>
#include <stdio.h>

#include "drillstring/laws/bit_rock.h"

void bit_rock_read(BitRock *b, const Instance *inst)
{
    /* padding too: models compare and save the struct as bytes */
    memset(b, 0, sizeof *b);
    b->law = (int)V(inst, bit_rock_law);
    b->wob0 = V(inst, wob_setpoint);
    b->kf = V(inst, formation_stiffness);
    b->s0 = V(inst, rock_profile_amplitude);
    b->lobes = (int)V(inst, rock_profile_lobes);
    b->blades = (int)V(inst, rgd_blades);
    b->a = V(inst, bit_radius);
    b->eps = V(inst, rgd_intrinsic_energy);
    b->zeta = V(inst, rgd_cutter_inclination);
    b->sigma = V(inst, rgd_contact_strength);
    b->wear = V(inst, rgd_wear_flat_length);
    b->mu = V(inst, rgd_friction);
    b->gamma = V(inst, rgd_contact_distribution);
    b->d_contact = V(inst, rgd_contact_depth);
    b->cut_band = V(inst, rgd_cut_band);
}

static int fail(Instance *inst, const char *fmt, double x)
{
    char message[256];
    snprintf(message, sizeof message, fmt, x);
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2ExitInitializationMode: %s", message);
    return 1;
}

int bit_rock_validate(Instance *inst)
{
    int bad = 0, law = (int)V(inst, bit_rock_law);
    if (law != BitRockLaw_imposed_wob && !(V(inst, axial_mass) > 0))
        bad |= fail(inst, "axial_mass = %g kg: must be > 0 when the bit moves axially (bit_rock_law)",
                    V(inst, axial_mass));
    if (law == BitRockLaw_formation_contact && !(V(inst, formation_stiffness) > 0))
        bad |= fail(inst, "formation_stiffness = %g N/m: must be > 0 for bit_rock_law = formation_contact",
                    V(inst, formation_stiffness));
    if (law == BitRockLaw_rgd) {
        if (!(V(inst, bit_radius) > 0))
            bad |= fail(inst, "bit_radius = %g m: must be > 0 for bit_rock_law = rgd", V(inst, bit_radius));
        if (!(V(inst, rgd_cutter_inclination) > 0))
            bad |= fail(inst, "rgd_cutter_inclination = %g: must be > 0 for bit_rock_law = rgd",
                        V(inst, rgd_cutter_inclination));
        if (!(V(inst, karnopp_band) > 0))
            bad |= fail(inst, "karnopp_band = %g rad/s: must be > 0 for bit_rock_law = rgd (it decides sticking)",
                        V(inst, karnopp_band));
    }
    return bad;
}

int bit_rock_axial(const BitRock *b) { return b->law == BitRockLaw_formation_contact || b->law == BitRockLaw_rgd; }

int bit_rock_has_stick(const BitRock *b, const Friction *f)
{
    return b->law == BitRockLaw_rgd || friction_has_stick(f);
}

void bit_rock_load(const BitRock *b, Contact mode, BitLoad *L)
{
    switch (b->law) {
    case BitRockLaw_formation_contact: L->wob = formation_wob(b, mode, L->e); break;
    case BitRockLaw_rgd: L->wob = rgd_wob(b, mode, L->e, rgd_cutting_factor(b, mode, L->w, L->v)); break;
    default: L->wob = b->wob0; break;
    }
}

double bit_rock_static_torque(const BitRock *b, const Friction *f, Contact mode, const BitLoad *L)
{
    if (b->law == BitRockLaw_rgd) return rgd_torque(b, mode, L->e, rgd_cutting_factor(b, mode, L->w, L->v));
    return friction_static_torque(f, L->wob);
}

double bit_rock_slip_torque(const BitRock *b, const Friction *f, Contact mode, const BitLoad *L, double speed)
{
    if (b->law == BitRockLaw_rgd) return rgd_torque(b, mode, L->e, rgd_cutting_factor(b, mode, L->w, L->v));
    return friction_slip_torque(f, L->wob, speed);
}

double bit_rock_smooth_torque(const BitRock *b, const Friction *f, const BitLoad *L, double speed)
{
    (void)b;
    return friction_smooth_torque(f, L->wob, speed);
}

int bit_rock_nroots(const BitRock *b)
{
    return b->law == BitRockLaw_formation_contact ? 1 : b->law == BitRockLaw_rgd ? 4 : 0;
}

/* rgd roots: landing/lift-off (e), full wear-flat contact (e - d_c), the cutters'
 * path leaving the rock (c = a w/2 + zeta v) and idle cutters (c + zeta band) */
void bit_rock_roots(const BitRock *b, const BitLoad *L, double *g)
{
    if (b->law == BitRockLaw_formation_contact || b->law == BitRockLaw_rgd) g[0] = L->e;
    if (b->law == BitRockLaw_rgd) {
        double c = rgd_cutting_direction(b, L->w, L->v);
        g[1] = L->e - b->d_contact;
        g[2] = c;
        g[3] = c + b->zeta * b->cut_band;
    }
}

void bit_rock_root_directions(const BitRock *b, Contact mode, int *dir)
{
    int c = CONTACT_ENGAGEMENT(mode);
    if (b->law == BitRockLaw_formation_contact) dir[0] = c == CONTACT_OFF ? 1 : -1;
    if (b->law == BitRockLaw_rgd) {
        dir[0] = c == CONTACT_OFF ? 1 : -1;
        dir[1] = c == CONTACT_FULL ? -1 : 1;
        dir[2] = mode & (CUT_RAMP | CUT_NONE) ? 1 : -1;
        dir[3] = mode & CUT_NONE ? 1 : -1;
    }
}

Contact bit_rock_after_root(const BitRock *b, Contact mode, const int *info)
{
    int c = CONTACT_ENGAGEMENT(mode), cut = mode & (CUT_RAMP | CUT_NONE);
    if (b->law == BitRockLaw_formation_contact && info[0]) return info[0] > 0 ? CONTACT_FULL : CONTACT_OFF;
    if (b->law == BitRockLaw_rgd) {
        if (info[0]) c = info[0] > 0 ? CONTACT_PARTIAL : CONTACT_OFF;
        else if (info[1]) c = info[1] > 0 ? CONTACT_FULL : CONTACT_PARTIAL;
        if (info[2]) cut = info[2] > 0 ? 0 : CUT_RAMP;
        else if (info[3]) cut = info[3] > 0 ? CUT_RAMP : CUT_NONE;
    }
    return c | cut;
}

Contact bit_rock_contact_of(const BitRock *b, const BitLoad *L, double load)
{
    int cut = 0, c;
    if (b->law == BitRockLaw_rgd) {
        double dir = rgd_cutting_direction(b, L->w, L->v);
        cut = dir >= 0 ? 0 : dir > -b->zeta * b->cut_band ? CUT_RAMP : CUT_NONE;
    }
    if (L->e < 0 || (L->e == 0 && !(load > 0))) c = CONTACT_OFF;
    else if (b->law == BitRockLaw_rgd && L->e < b->d_contact) c = CONTACT_PARTIAL;
    else c = CONTACT_FULL;
    return c | cut;
}
