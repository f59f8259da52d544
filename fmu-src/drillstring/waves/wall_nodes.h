/* A transmission line split into elements by massless friction nodes (wall
 * friction, laws/wall_friction.h): between the nodes the line stays exact, the
 * waves travel unchanged over each segment's delay.  Node j, between a segment of
 * impedance Zu above and Zl below, receives a (down-going) from above and b (up-
 * going) from below; at rest they would twist it with S = 2 Zu a + 2 Zl b, and
 * its speed w follows from (Zu + Zl) w = S - F with the wall torque F; it sends
 * w - b down and w - a up.
 *
 * The nodes are computed on a grid whose step h is the delay of a pipe element
 * (the method of characteristics: a pipe wave goes from node to node in one step,
 * exactly; a grid of half that step would split into two solutions that never
 * meet), all nodes of one grid time together, from the waves leaving the top (A)
 * and the bit (B, on their finer grid) and each other's earlier values (ring
 * buffers).  The collar's segments, at least as long, are read linearly between
 * grid times.
 *
 * An axial line (the axial bit-rock laws) has its own nodes at the same places,
 * on its own grid (one axial pipe element's delay): the same equations with speed
 * in m/s and force in N.  The two lines are coupled explicitly: a node slides
 * against (r w, v) with the other line's node speed taken at that line's latest
 * computed grid time at or before its own, and while that speed is inside its band
 * tests sticking in the Coulomb cone with that line's friction at the same time. */
#ifndef WALL_NODES_H
#define WALL_NODES_H

#include <stdint.h>

#include "drillstring/waves/wave_history.h"
#include "fmi2/serialize.h"

typedef struct {
    double Z, delay; /* impedance, delay [s] */
    double length;   /* [m] */
    int lag;         /* delay = (lag + frac) h, lag >= 1: read linearly between k - lag and k - lag - 1 */
    double frac;
    int exact; /* frac = 0 (the pipe's segments): the sample at k - lag alone */
} WallSegment;

typedef struct WallNodes {
    int n;                /* nodes; segments 0..n: segment j ends at node j, segment n at the bit */
    WallSegment *segment; /* n + 1 */
    double *Fs, *r;       /* per node: static torque level [N.m], outer radius [m] */
    double *top, *bottom; /* per node: md of the element it holds [m] (a joint holds none) */
    /* An axial line's tension changes its side forces: node j's levels are Fs[j]
     * (sqrt(a^2 + 2 p dT + q dT^2) + 1 - a), dT its line force at the last grid time
     * (soft_string.h's side_a, side_p, side_q); the torsional line takes them from
     * it.  An axial line's only, set with its levels. */
    double *side_a, *side_p, *side_q;
    double ratio, band; /* dynamic / static, Karnopp band [rad/s] */
    double v;           /* the string's axial speed over the step (down positive) [m/s] */
    int axial;          /* an axial line: speeds [m/s], forces [N]; Fs, r and band the torsional ones */
    /* the other line's nodes at the same places (the axial laws), or NULL: then v is the axial speed */
    const struct WallNodes *coupled;
    double h, t0;               /* node grid: a pipe half element's delay */
    double dt_ends;             /* the grid of A and B (at most h / 8) */
    int64_t k_next;             /* next grid index to compute */
    double t_ready;             /* advancing to any t <= t_ready computes nothing (-inf: unknown) */
    int depth;                  /* ring length, a power of two */
    double *a, *b, *w, *F;      /* rings [n * depth]: waves sent down and up, speed, wall torque */
    double *dissipated;         /* ring [depth]: wall work done since t0 [J] */
    int plain_first, plain_end; /* the pipe's inner nodes [first, end): one impedance, one step apart */
} WallNodes;

/* Geometry of the elements: n_pipe of the pipe and n_collar of the collar
 * (n_collar = 0 without a collar; its elements no shorter than the pipe's), a
 * node at every boundary between two elements holding the string from one
 * element's middle to the next one's (the first and last node also the half
 * elements at the ends).  The node grid's step is the delay of a pipe element. */
typedef struct {
    double Zp, Zc, tau_p, tau_c, Lp, Lc, rp, rc;
} WallLineGeometry;

double wall_nodes_grid(const WallLineGeometry *g, int n_pipe);
int wall_nodes_init(WallNodes *nodes, const WallLineGeometry *g, int n_pipe, int n_collar, double h, double t0,
                    double dt_ends);
void wall_nodes_free(WallNodes *nodes);
/* the waves every node sent before t0 and the load above each node, for a string
 * moving steadily at speed (rad/s, or m/s on an axial line) with the load T_bit at
 * the bottom, the other direction's speed other (m/s, or rad/s on an axial line)
 * taking its share of the friction (speed = 0 and T_bit = 0: at rest).  Returns the
 * load at the top; *twist the string's twist (or stretch). */
double wall_nodes_steady(WallNodes *nodes, double speed, double T_bit, double other, double *twist);

/* what arrives at the bit from the lowest node at t (NaN if not yet computable) */
double wall_nodes_wave_in_bit(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t);
double wall_nodes_wave_in_top(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t);
/* the first time after t at which what arrives at the bit turns: it is linear between
 * the lowest node's grid times */
double wall_nodes_bit_corner_after(const WallNodes *nodes, double t);
/* the latest time at which the bit's arriving wave is known, given the waves
 * that left the top up to A's last sample */
double wall_nodes_bit_known_until(const WallNodes *nodes, const WaveHistory *A);
/* forget the nodes after t (a restart at t) */
void wall_nodes_truncate_after(WallNodes *nodes, double t);
/* compute the nodes up to t (returns 1 if A or B do not reach far enough) */
int wall_nodes_advance(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t);
/* at the latest grid time <= t (computed): the total wall torque, the string
 * length held at rest, the work done against the wall since t0 */
void wall_nodes_totals(const WallNodes *nodes, double t, double *torque, double *stuck_length);
/* wall_torque, stuck_length or wall_work at t (the nodes computed up to t):
 * returns 1 and sets *value if vr is one of them */
int wall_nodes_output(const WallNodes *nodes, unsigned int vr, double t, double *value);
double wall_nodes_dissipated(const WallNodes *nodes, double t);
/* the smallest power F w any node takes at the latest grid time <= t (never negative) */
double wall_nodes_min_power(const WallNodes *nodes, double t);
/* the axial drag of all nodes at t [N, down positive], the string moving at v */
double wall_nodes_axial_drag(const WallNodes *nodes, double t);
/* energy in the segments' waves at t (A's and B's newest samples closing the window) */
double wall_nodes_energy(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t);
/* node j's speed at the latest grid time <= t */
double wall_nodes_speed(const WallNodes *nodes, int j, double t);

void wall_nodes_save(const WallNodes *nodes, Writer *w);
int wall_nodes_restore(WallNodes *nodes, Reader *r);

#endif
