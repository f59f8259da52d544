/* Dispatch of the bit-rock laws; imposed_wob lives here (it is only the setpoint). */
#include <string.h>
#include <math.h>
#include <stdio.h>

#include "bit_rock.h"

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

double bit_rock_wob(const BitRock *b, Contact mode, double e)
{
    switch (b->law) {
    case BitRockLaw_formation_contact: return formation_wob(b, mode, e);
    case BitRockLaw_rgd: return rgd_wob(b, mode, e);
    default: return b->wob0;
    }
}

double bit_rock_static_torque(const BitRock *b, const Friction *f, Contact mode, double e, double wob)
{
    if (b->law == BitRockLaw_rgd) return rgd_torque(b, mode, e);
    return friction_static_torque(f, wob);
}

double bit_rock_slip_torque(const BitRock *b, const Friction *f, Contact mode, double e, double wob, double speed)
{
    if (b->law == BitRockLaw_rgd) return rgd_torque(b, mode, e);
    return friction_slip_torque(f, wob, speed);
}

double bit_rock_smooth_torque(const BitRock *b, const Friction *f, double wob, double speed)
{
    (void)b;
    return friction_smooth_torque(f, wob, speed);
}

int bit_rock_nroots(const BitRock *b)
{
    return b->law == BitRockLaw_formation_contact ? 1 : b->law == BitRockLaw_rgd ? 2 : 0;
}

void bit_rock_roots(const BitRock *b, double e, double *g)
{
    if (b->law == BitRockLaw_formation_contact || b->law == BitRockLaw_rgd) g[0] = e;
    if (b->law == BitRockLaw_rgd) g[1] = e - b->d_contact;
}

void bit_rock_root_directions(const BitRock *b, Contact mode, int *dir)
{
    /* e rises through 0 to land, falls through 0 to lift off; rgd: e - d_c rises
     * to full contact, falls back to partial */
    if (b->law == BitRockLaw_formation_contact) dir[0] = mode == CONTACT_OFF ? 1 : -1;
    if (b->law == BitRockLaw_rgd) {
        dir[0] = mode == CONTACT_OFF ? 1 : -1;
        dir[1] = mode == CONTACT_FULL ? -1 : 1;
    }
}

Contact bit_rock_after_root(const BitRock *b, Contact mode, const int *info)
{
    if (b->law == BitRockLaw_formation_contact && info[0]) return info[0] > 0 ? CONTACT_FULL : CONTACT_OFF;
    if (b->law == BitRockLaw_rgd) {
        if (info[0]) return info[0] > 0 ? CONTACT_PARTIAL : CONTACT_OFF;
        if (info[1]) return info[1] > 0 ? CONTACT_FULL : CONTACT_PARTIAL;
    }
    return mode;
}

Contact bit_rock_contact_of(const BitRock *b, double e, double load)
{
    if (e < 0 || (e == 0 && !(load > 0))) return CONTACT_OFF;
    if (b->law == BitRockLaw_rgd && e < b->d_contact) return CONTACT_PARTIAL;
    return CONTACT_FULL;
}
