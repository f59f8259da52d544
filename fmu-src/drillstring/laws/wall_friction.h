/* Friction between the string and the borehole wall (Aarsnes and Shor 2018): a
 * static level Fs = mu_s r integral(N ds) that holds an element at rest, a dynamic
 * level f Fs while it slides, and a Karnopp band: an element slower than the band
 * is held at rest while the torque on it stays within Fs, and otherwise slides
 * against Fs; faster than the band the dynamic level applies.  The friction acts
 * against the sliding velocity (r omega, v), so an axial speed v takes a share; held
 * in both directions, the vector of the two stays within Fs (the Coulomb cone).
 * Theory: docs/theory/wall_friction.md. */
#ifndef WALL_FRICTION_H
#define WALL_FRICTION_H

#include "fmi2/instance.h"

typedef struct {
    double mu_static; /* wall_friction */
    double ratio;     /* wall_friction_ratio: dynamic / static */
    double band;      /* wall_karnopp_band [rad/s] */
} WallFriction;

void wall_friction_read(WallFriction *w, const Instance *inst);
int wall_friction_validate(Instance *inst);
int wall_friction_active(const Instance *inst);

/* A massless node turning only (no axial speed): Coulomb stick and slip.  Inline:
 * the DLPM's node grid calls it for every node at every step. */
static inline double wall_node_speed_turning(double S, double Zsum, double Fs, double ratio, double band,
                                             double *friction)
{
    double a = S >= 0 ? S : -S, level, w;
    if (a <= Fs) { /* held at rest: the friction takes what arrives */
        *friction = S;
        return 0.0;
    }
    level = ratio * Fs;
    w = (a - level) / Zsum;
    if (w < band) level = Fs, w = (a - Fs) / Zsum;
    /* the level itself: the wall's power F w is never negative */
    *friction = S >= 0 ? level : -level;
    return S >= 0 ? w : -w;
}

/* A massless friction node between two lines of impedances summing to Zsum, on
 * which the arriving waves would apply the torque S at rest: its speed, the wall
 * torque it takes (*friction, signed like the speed; the reaction when stuck) and
 * whether it is stuck.  Fs: static torque level; v: axial speed; r: outer radius.
 * F_other: the other direction's friction as a torque (0 if none is known); while
 * v is inside the band it takes its share of the Coulomb cone. */
double wall_node_speed(double S, double Zsum, double Fs, double ratio, double band, double v, double r, double F_other,
                       double *friction, int *stuck);
/* the axial drag [N, up positive] of an element sliding at (r omega, v) whose
 * static torque level is Fs */
double wall_axial_drag(double Fs, double ratio, double band, double omega, double v, double r);

/* The law regularised for implicit integrators (the FE model's Newton matrices):
 * the torque [N.m] on an element of static level Fs turning at w [rad/s], signed
 * like w, and its slope d/dw,
 *
 *     F(w) = Fs tanh(w / e) [f + (1 - f) (1 - tanh((|w| - band) / e)) / 2],  e = band / 10:
 *
 * zero at rest, within 0.5 % of Fs from 0.3 to 0.7 band (the static level in the
 * band), of f Fs beyond 1.3 band (the dynamic level), odd, so F w >= 0: it never
 * drives an element.  The stick is a steep slope Fs / e through zero. */
double wall_smooth_torque(double Fs, double ratio, double band, double w, double *slope);

#endif
