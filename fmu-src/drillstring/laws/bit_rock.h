/* Bit-rock interaction laws (bit_rock_law): how the weight and torque on bit follow
 * from the bit's axial and angular motion.
 *
 *   imposed_wob        W = wob_setpoint; the string is axially rigid.
 *   formation_contact  (3-DOF paper) W = kf e for e > 0, else 0 (bit bounce), with
 *                      the penetration e = (x - z) + W0/kf - s0 sin(n phi): x the bit
 *                      depth, z the depth of the rock frame (it moves down with the
 *                      hook: the paper's imposed feed), W0 = wob_setpoint the nominal
 *                      WOB, s0 and n the lobe profile.  TOB from W by friction_law.
 *   rgd                (Richard-Germay-Detournay) depth of cut per revolution
 *                      d = N (x(t) - x(t_N)), t_N the last time the bit was one blade
 *                      passage 2 pi/N behind its present angle (a state-dependent
 *                      delay read from the history of depth by angle);
 *                      W = c zeta eps a d + g sigma a l,
 *                      T = c eps a^2 d / 2 + mu gamma a g sigma a l / 2,
 *                      g the wear-flat engagement: 0 off bottom (d <= 0), d/d_c while
 *                      the flats come into contact (0 < d < d_c), 1 beyond; c the
 *                      cutting factor: the cutters cut only while their path goes into
 *                      the rock, i.e. while the cutting power eps a d (a w/2 + zeta v)
 *                      is positive (w bit speed, v bit axial velocity).  c = 1 there and
 *                      fades to 0 over rgd_cut_band of faster upward motion, so the
 *                      rock never drives the bit (the delay-kinematic law alone lets a
 *                      bit that jumps up take energy from the rock).  At rest the bit
 *                      holds any torque up to T (Karnopp stick with the band).
 *
 * The engagement and the cutting direction decide the contact mode; the mode
 * changes only at roots, so each mode's forces are smooth in the state. */
#ifndef BIT_ROCK_H
#define BIT_ROCK_H

#include "drillstring/waves/delay_buffer.h"
#include "fmi2/instance.h"
#include "drillstring/laws/friction.h"

/* contact mode: the engagement (two low bits) and, for rgd, the cutting state */
enum { CONTACT_OFF = 0, CONTACT_PARTIAL = 1, CONTACT_FULL = 2, CUT_RAMP = 4, CUT_NONE = 8 };
typedef int Contact;
#define CONTACT_ENGAGEMENT(c) ((c) & 3)

typedef struct {
    int law;             /* BitRockLaw */
    double wob0;         /* wob_setpoint: imposed or nominal WOB [N] */
    double kf, s0;       /* formation_contact: stiffness [N/m], lobe amplitude [m] */
    int lobes;
    int blades;          /* rgd */
    double a, eps, zeta, sigma, wear, mu, gamma, d_contact, cut_band;
} BitRock;

/* the bit's state as the law sees it */
typedef struct {
    double e;            /* engagement: penetration (formation_contact) or depth of cut (rgd) [m] */
    double w, v;         /* bit speed (0 when stuck) [rad/s], bit axial velocity (down) [m/s] */
    double wob;          /* the law's WOB [N] (bit_rock_load) */
} BitLoad;

void bit_rock_read(BitRock *b, const Instance *inst);
/* checks of the law's parameters beyond the table's limits (logs, returns non-zero) */
int bit_rock_validate(Instance *inst);
/* 1 if the law moves the bit axially (formation_contact, rgd) */
int bit_rock_axial(const BitRock *b);
/* 1 if the bit can stick (the law holds a torque at rest) */
int bit_rock_has_stick(const BitRock *b, const Friction *f);

/* engagement: formation_contact penetration [m] (gap = bit depth - rock frame depth) */
double formation_penetration(const BitRock *b, double gap, double phi);
/* engagement: rgd depth of cut per revolution [m] from the depth-by-angle history */
double rgd_depth_of_cut(const BitRock *b, DelayBuffer *surface, double depth, double phi);

/* fill L->wob for a contact mode */
void bit_rock_load(const BitRock *b, Contact mode, BitLoad *L);
/* largest torque [N.m] the bit holds at rest */
double bit_rock_static_torque(const BitRock *b, const Friction *f, Contact mode, const BitLoad *L);
/* torque [N.m] opposing a bit sliding at speed >= 0 */
double bit_rock_slip_torque(const BitRock *b, const Friction *f, Contact mode, const BitLoad *L, double speed);
/* torque of a law without a stick phase at signed speed */
double bit_rock_smooth_torque(const BitRock *b, const Friction *f, const BitLoad *L, double speed);

/* contact root functions: how many, their values, directions for a mode, the mode
 * after the roots in info fired, and the mode a given state implies */
int bit_rock_nroots(const BitRock *b);
/* the most any law has (rgd) */
#define BIT_ROCK_MAX_ROOTS 4
void bit_rock_roots(const BitRock *b, const BitLoad *L, double *g);
void bit_rock_root_directions(const BitRock *b, Contact mode, int *dir);
Contact bit_rock_after_root(const BitRock *b, Contact mode, const int *info);
/* e == 0 counts as contact when the bit is pressed down (load > 0) */
Contact bit_rock_contact_of(const BitRock *b, const BitLoad *L, double load);

/* formation_contact */
double formation_wob(const BitRock *b, Contact mode, double e);
/* rgd: forces for a mode at depth of cut d with cutting factor c */
double rgd_cutting_factor(const BitRock *b, Contact mode, double w, double v);
double rgd_cutting_direction(const BitRock *b, double w, double v);
double rgd_wob(const BitRock *b, Contact mode, double d, double c);
double rgd_torque(const BitRock *b, Contact mode, double d, double c);
/* rgd steady drilling at speed omega > 0 and rate of penetration v: depth of cut */
double rgd_steady_depth(double omega, double v);

#endif
