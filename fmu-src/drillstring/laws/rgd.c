/* rgd (Richard-Germay-Detournay): cutting forces proportional to the depth of cut,
 * wear-flat contact forces that do not depend on it (docs/theory/bit_rock.md).
 *
 * The depth of cut per revolution d = N (x(t) - x(t_N)), t_N the last time the bit
 * was one blade passage 2 pi/N behind its present angle (a state-dependent delay
 * read from the record of depth by angle);
 *     W = c zeta eps a d + g sigma a l,    T = c eps a^2 d / 2 + mu gamma a g sigma a l / 2,
 * g the wear-flat engagement: 0 off bottom (d <= 0), d/d_c while the flats come
 * into contact (0 < d < d_c), 1 beyond; c the cutting factor: the cutters cut only
 * while their path goes into the rock, i.e. while the cutting power
 * eps a d (a w/2 + zeta v) is positive (w bit speed, v bit axial velocity).  c = 1
 * there and fades to 0 over rgd_cut_band of faster upward motion, so the rock never
 * drives the bit (the delay-kinematic law alone lets a bit that jumps up take
 * energy from the rock).  At rest the bit holds any torque up to T. */
#include "drillstring/constants.h"
#include "drillstring/laws/law.h"

static void rgd_read(BitRock *b, const Instance *inst)
{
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

static int rgd_validate(Instance *inst)
{
    int bad = instance_require(inst, V(inst, bit_radius) > 0, "bit_radius = %g m: must be > 0 for bit_rock_law = rgd",
                               V(inst, bit_radius));
    bad |= instance_require(inst, V(inst, rgd_cutter_inclination) > 0,
                            "rgd_cutter_inclination = %g: must be > 0 for bit_rock_law = rgd",
                            V(inst, rgd_cutter_inclination));
    bad |= instance_require(inst, V(inst, karnopp_band) > 0,
                            "karnopp_band = %g rad/s: must be > 0 for bit_rock_law = rgd (it decides sticking)",
                            V(inst, karnopp_band));
    return bad;
}

static double blade_passage(const BitRock *b) { return 2 * PI / b->blades; }

static double depth_of_cut(const BitRock *b, DepthRecord *d, double gap, double x, double phi)
{
    (void)gap;
    return b->blades * (x - depth_record_at(d, phi - blade_passage(b)));
}

/* the sign of the cutting power eps a d (a w/2 + zeta v) */
static double cutting_direction(const BitRock *b, double w, double v) { return 0.5 * b->a * w + b->zeta * v; }

static double cutting_factor(const BitRock *b, Contact mode, const BitLoad *L)
{
    if (mode & CUT_NONE) return 0.0;
    if (mode & CUT_RAMP) return 1.0 + cutting_direction(b, L->w, L->v) / (b->zeta * b->cut_band);
    return 1.0;
}

/* wear-flat engagement: 0 off bottom, growing over d_contact, then full */
static double wear_flat_engagement(const BitRock *b, Contact mode, double d)
{
    int c = CONTACT_ENGAGEMENT(mode);
    return c == CONTACT_OFF ? 0.0 : c == CONTACT_PARTIAL ? d / b->d_contact : 1.0;
}

static double rgd_wob(const BitRock *b, Contact mode, const BitLoad *L)
{
    if (CONTACT_ENGAGEMENT(mode) == CONTACT_OFF) return 0.0;
    return cutting_factor(b, mode, L) * b->zeta * b->eps * b->a * L->e +
           wear_flat_engagement(b, mode, L->e) * b->sigma * b->a * b->wear;
}

static double rgd_torque(const BitRock *b, Contact mode, const BitLoad *L)
{
    double contact, c;
    if (CONTACT_ENGAGEMENT(mode) == CONTACT_OFF) return 0.0;
    c = cutting_factor(b, mode, L);
    contact = wear_flat_engagement(b, mode, L->e) * b->sigma * b->a * b->wear;
    return c * 0.5 * b->eps * b->a * b->a * L->e + 0.5 * b->mu * b->gamma * b->a * contact;
}

/* landing/lift-off (e), full wear-flat contact (e - d_c), the cutters' path leaving
 * the rock (c = a w/2 + zeta v) and idle cutters (c + zeta band) */
static void rgd_roots(const BitRock *b, const BitLoad *L, double *g)
{
    double c = cutting_direction(b, L->w, L->v);
    g[0] = L->e;
    g[1] = L->e - b->d_contact;
    g[2] = c;
    g[3] = c + b->zeta * b->cut_band;
}

static void rgd_directions(const BitRock *b, Contact mode, int *dir)
{
    int c = CONTACT_ENGAGEMENT(mode);
    (void)b;
    dir[0] = c == CONTACT_OFF ? 1 : -1;
    dir[1] = c == CONTACT_FULL ? -1 : 1;
    dir[2] = mode & (CUT_RAMP | CUT_NONE) ? 1 : -1;
    dir[3] = mode & CUT_NONE ? 1 : -1;
}

static Contact rgd_after_root(const BitRock *b, Contact mode, const int *info)
{
    int c = CONTACT_ENGAGEMENT(mode), cut = mode & (CUT_RAMP | CUT_NONE);
    (void)b;
    if (info[0]) c = info[0] > 0 ? CONTACT_PARTIAL : CONTACT_OFF;
    else if (info[1])
        c = info[1] > 0 ? CONTACT_FULL : CONTACT_PARTIAL;
    if (info[2]) cut = info[2] > 0 ? 0 : CUT_RAMP;
    else if (info[3])
        cut = info[3] > 0 ? CUT_RAMP : CUT_NONE;
    return c | cut;
}

static Contact rgd_contact_of(const BitRock *b, const BitLoad *L, double load)
{
    double dir = cutting_direction(b, L->w, L->v);
    int cut = dir >= 0 ? 0 : dir > -b->zeta * b->cut_band ? CUT_RAMP : CUT_NONE, c;
    if (!law_engaged(L, load)) c = CONTACT_OFF;
    else if (L->e < b->d_contact)
        c = CONTACT_PARTIAL;
    else
        c = CONTACT_FULL;
    return c | cut;
}

static double rgd_room(const BitRock *b, const DepthRecord *d, double phi)
{
    return depth_record_last_angle(d) + blade_passage(b) - phi;
}

/* Fed at v, the depth of cut is 2 pi v / omega.  Under a hook that holds a load,
 * the depth of cut whose WOB carries W0 + c (V - v), v = omega d / (2 pi). */
static int rgd_steady(const BitRock *b, double omega, double feed, int hook_holds_load, double hook_damping, BitLoad *L,
                      Contact *mode)
{
    double e, v = feed;
    if (!(omega > 0)) return 0;
    if (hook_holds_load) {
        double full = b->sigma * b->a * b->wear, cut = b->zeta * b->eps * b->a;
        double load = b->wob0 + hook_damping * feed, slope = cut + hook_damping * omega / (2 * PI);
        e = load >= full + slope * b->d_contact ? (load - full) / slope : load / (slope + full / b->d_contact);
        v = omega * e / (2 * PI);
    } else {
        e = 2 * PI * feed / omega;
    }
    L->e = e, L->w = omega, L->v = v;
    *mode = rgd_contact_of(b, L, b->wob0);
    L->wob = rgd_wob(b, *mode, L);
    return 1;
}

static double rgd_depth_of_cut_output(const BitRock *b, Contact mode, const BitLoad *L)
{
    (void)b;
    return CONTACT_ENGAGEMENT(mode) == CONTACT_OFF ? 0.0 : L->e;
}

const BitRockLawOps RGD_LAW = {
    .name = "rgd",
    .axial = 1,
    .nroots = 4,
    .holds_torque = 1,
    .read = rgd_read,
    .validate = rgd_validate,
    .engagement = depth_of_cut,
    .wob = rgd_wob,
    .torque = rgd_torque,
    .roots = rgd_roots,
    .root_directions = rgd_directions,
    .after_root = rgd_after_root,
    .contact_of = rgd_contact_of,
    .room = rgd_room,
    .steady = rgd_steady,
    .depth_of_cut = rgd_depth_of_cut_output,
};
