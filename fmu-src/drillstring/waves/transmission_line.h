/* A lossless transmission line of pipe and optional collar (torsional or axial),
 * as the DLPM uses it: speed w and load T in a section travel as a down-going wave
 * a = (w + T/Z)/2 and an up-going wave b = (w - T/Z)/2, unchanged over the
 * section's delay.  Only two waves are stored: A, what leaves the top downwards,
 * and B, what leaves the bit upwards; the pipe-collar joint is memoryless, so
 * everything arriving at either end is a fixed combination of A and B at known
 * earlier times (reflection and transmission at the joint, to all orders). */
#ifndef TRANSMISSION_LINE_H
#define TRANSMISSION_LINE_H

#include "drillstring/waves/wall_nodes.h"
#include "drillstring/waves/wave_history.h"

typedef struct {
    int has_collar;
    double Zp, Zc, Zb;       /* impedances: pipe, collar, bottom section */
    double tau_p, tau_c;     /* one-way delays [s] */
    double Rp, Tcp, Tpc, Rc; /* joint: b_pipe = Rp a_pipe + Tcp b_collar; a_collar = Tpc a_pipe + Rc b_collar */
    double delay_min;        /* shortest delay the waves are read back over */
    WaveHistory A, B;
    WallNodes *nodes; /* wall friction: the line split by friction nodes (else NULL) */
} Line;

/* shortest delay the waves of a line with these section delays are read back over */
double line_shortest_delay(double tau_p, double tau_c);
/* impedances, delays and joint coefficients */
void line_setup(Line *l, double Zp, double Zc, double tau_p, double tau_c, int has_collar);
/* both wave histories on the grid dt from t0, constant a0 and b0 before it */
int line_init_waves(Line *l, double t0, double dt, double a0, double b0);
void line_free(Line *l);
/* Split the line into friction nodes (wall_nodes.h) on the node grid h from t0,
 * the line's waves on the grid dt <= h / 8; the line owns them.  Call before
 * line_init_waves. */
int line_add_wall_nodes(Line *l, const WallLineGeometry *g, int n_pipe, int n_collar, double h, double t0, double dt);
/* the latest time at which the wave arriving at the bit is known from the waves
 * that left the top so far (the bit's own waves known) */
double line_bit_known_until(const Line *l, double dt);
/* forget what was computed from the waves after t (a restart at t) */
void line_truncate_after(Line *l, double t);
/* the down-going wave arriving at the bit, the up-going wave arriving at the top at t */
double line_wave_in_bit(Line *l, double t);
/* a line with wall nodes: the wave arriving at the bit is linear between the lowest
 * node's grid times; the first of them after t */
double line_bit_corner_after(const Line *l, double t);
double line_wave_in_top(Line *l, double t);
/* a step of the held top speed at t from v_before to v_after: an exact jump in the wave leaving the top */
int line_jump_top(Line *l, double t, double v_before, double v_after);
/* A top held at speed v_top: the waves leaving it are known up to t_limit */
int line_record_held_top(Line *l, double t_limit, double v_top);
/* the wave leaving the bit moving at v_bit at the next grid time s */
int line_push_bit(Line *l, double s, double v_bit);
/* the n lowest natural frequencies [rad/s], top clamped, end_mass (inertia) at the bit */
void line_natural_frequencies(const Line *l, double end_mass, double *omega, int n);
/* Energy stored in the waves in flight at t, each section of impedance Z holding
 * Z * integral(a^2 + b^2); the newest samples may lie a little before t, so the
 * waves leaving the top and the bit now (a_now, b_now) close the window. */
double line_energy(Line *l, double t, double dt, double a_now, double b_now);

#endif
