/* The soft-string model of torque and drag (Johancsik, Friesen and Dawson 1984):
 * the string lies along the well path, its buoyed weight and its tension in the
 * curves press it against the wall with the side force N per unit length,
 *
 *     N ds = sqrt((T dphi sin(inc))^2 + (T dinc + w ds sin(inc))^2),
 *     dT = w ds cos(inc) - mu N ds v / |vs|,
 *
 * integrated from the bit up (T = -WOB + the BHA's buoyed weight at the bit); v is
 * the string's axial speed (down positive) and vs = (r omega, v) the sliding
 * velocity at the contact.  Theory: docs/theory/wall_friction.md. */
#ifndef SOFT_STRING_H
#define SOFT_STRING_H

#include "drillstring/well/trajectory.h"

/* pipe over collar, from the top */
typedef struct {
    double pipe_length, pipe_od, pipe_id;
    double collar_length, collar_od, collar_id;
    double steel_density, mud_density; /* [kg/m3] */
    double bottom_mass;                /* BHA point mass at the bit [kg], acting axially */
} StringGeometry;

/* the string's state the drag sees: friction coefficient, axial and rotation speed */
typedef struct {
    double wob;   /* [N] */
    double mu;    /* sliding friction coefficient */
    double v;     /* axial speed, down positive [m/s] */
    double omega; /* rotation speed [rad/s] */
} DragCase;

/* per element of the caller's partition of the string */
typedef struct {
    int n;
    double *top;           /* md of each element's top; top[n] = the bit */
    double *normal_force;  /* integral of N over the element [N] */
    double *normal_moment; /* integral of N r_o over the element [N.m]: the wall torque per unit friction */
    double *weight_axial;  /* integral of w cos(inc) over the element [N] */
    double *radius;        /* the element's effective outer radius: normal_moment / normal_force [m] */
    double *tension_top;   /* tension at the element's top [N] */
    /* The side force under a change dT of the element's tension [N]: normal_force
     * (sqrt(side_a^2 + 2 side_p dT + side_q dT^2) + 1 - side_a), from the resultants
     * V of the curved sub-elements' side forces and U of their change per newton,
     * relative to normal_force (side_a = |V| / normal_force < 1 where the element is
     * partly straight, or they cancel about a neutral point: that part is kept as it
     * is). */
    double *side_a, *side_p, *side_q;
    double bit_tension; /* tension just above the bit [N] */
    double hook_load;   /* tension at md 0 [N] */
    /* the path's geometry per sub-element, from the bit up (soft_string_prepare) */
    int subs;
    int *sub_end;                  /* per element: index past its last sub-element */
    double *turn, *build, *weight; /* dazi sin(inc), dinc, w ds sin(inc) */
    double *axial, *radius_sub;    /* w ds cos(inc), r_o */
    double bit_cos;                /* cos(inclination) at the bit */
} SoftString;

double string_length(const StringGeometry *g);
/* buoyed weight per unit length at md [N/m] and the outer radius there [m] */
double buoyed_weight_per_length(const StringGeometry *g, double md);
double outer_radius(const StringGeometry *g, double md);
/* n elements with the given tops (n + 1 values, increasing, top[n] the bit's md) */
int soft_string_init(SoftString *s, const double *top, int n);
void soft_string_free(SoftString *s);
/* the path's geometry over sub-elements of at most max_ds [m], once */
int soft_string_prepare(SoftString *s, const Trajectory *t, const StringGeometry *g, double max_ds);
/* the profile for one drag case (cheap: the geometry is prepared) */
void soft_string_compute(SoftString *s, const StringGeometry *g, const DragCase *c);

#endif
