/* A transmission line split by friction nodes (wall_nodes.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/laws/wall_friction.h"
#include "drillstring/waves/wall_nodes.h"
#include "variables.h"

double wall_nodes_grid(const WallLineGeometry *g, int n_pipe) { return g->tau_p / n_pipe; }

static void set_segment(WallSegment *s, double Z, double delay, double length, double h)
{
    double p = delay / h, f;
    int m = (int)floor(p + 1e-9);
    f = p - m;
    if (f < 1e-9) f = 0.0;
    s->Z = Z, s->delay = delay, s->length = length, s->lag = m, s->frac = f;
    s->exact = f == 0.0;
}

int wall_nodes_init(WallNodes *nodes, const WallLineGeometry *g, int n_pipe, int n_collar, double h, double t0,
                    double dt_ends)
{
    int elements = n_pipe + n_collar, n = elements - 1, j, max_lag = 0;
    double Lp = g->Lp / n_pipe, tp = g->tau_p / n_pipe, Lc = n_collar ? g->Lc / n_collar : 0,
           tc = n_collar ? g->tau_c / n_collar : 0;
    memset(nodes, 0, sizeof *nodes);
    if (n < 1) return 1;
    nodes->n = n;
    nodes->h = h;
    nodes->t0 = t0;
    nodes->dt_ends = dt_ends;
    nodes->segment = (WallSegment *)calloc((size_t)n + 1, sizeof(WallSegment));
    nodes->Fs = (double *)calloc((size_t)n, sizeof(double));
    nodes->r = (double *)calloc((size_t)n, sizeof(double));
    nodes->top = (double *)calloc((size_t)n, sizeof(double));
    nodes->bottom = (double *)calloc((size_t)n, sizeof(double));
    nodes->side_a = (double *)calloc((size_t)n, sizeof(double));
    nodes->side_p = (double *)calloc((size_t)n, sizeof(double));
    nodes->side_q = (double *)calloc((size_t)n, sizeof(double));
    if (!nodes->segment || !nodes->Fs || !nodes->r || !nodes->top || !nodes->bottom || !nodes->side_a ||
        !nodes->side_p || !nodes->side_q)
        return 1;
    /* one segment per element; node j at the boundary of elements j and j + 1 holds
     * the string from the middle of element j to the middle of element j + 1, the
     * first and the last node also the half elements at the ends */
    for (j = 0; j < elements; j++) {
        int collar = j >= n_pipe;
        double top = collar ? g->Lp + (j - n_pipe) * Lc : j * Lp, len = collar ? Lc : Lp;
        set_segment(&nodes->segment[j], collar ? g->Zc : g->Zp, collar ? tc : tp, len, h);
        if (j < n) nodes->top[j] = j == 0 ? 0.0 : top + 0.5 * len;
        if (j > 0) nodes->bottom[j - 1] = j == elements - 1 ? top + len : top + 0.5 * len;
    }
    for (j = 0; j < n; j++) nodes->r[j] = j + 1 < n_pipe ? g->rp : g->rc;
    /* the pipe's inner nodes (both segments whole pipe elements, one grid step): nodes
     * 1 .. n_pipe - 2 */
    nodes->plain_first = 1;
    nodes->plain_end = n_pipe - 1 < n - 1 ? n_pipe - 1 : n - 1;
    if (nodes->plain_end < nodes->plain_first) nodes->plain_end = nodes->plain_first;
    for (j = 0; j <= n; j++)
        if (j < n_pipe && !(nodes->segment[j].exact && nodes->segment[j].lag == 1))
            nodes->plain_end = nodes->plain_first; /* a pipe element off the grid: no fast path */
    for (j = 0; j <= n; j++)
        if (nodes->segment[j].lag > max_lag) max_lag = nodes->segment[j].lag;
    /* the reads reach lag + 1 steps back; a restart takes back the steps
     * computed past the communication point (at most two) */
    nodes->depth = 8;
    while (nodes->depth < max_lag + 8) nodes->depth *= 2;
    nodes->a = (double *)calloc((size_t)n * (size_t)nodes->depth, sizeof(double));
    nodes->b = (double *)calloc((size_t)n * (size_t)nodes->depth, sizeof(double));
    nodes->w = (double *)calloc((size_t)n * (size_t)nodes->depth, sizeof(double));
    nodes->F = (double *)calloc((size_t)n * (size_t)nodes->depth, sizeof(double));
    nodes->dissipated = (double *)calloc((size_t)nodes->depth, sizeof(double));
    if (!nodes->a || !nodes->b || !nodes->w || !nodes->F || !nodes->dissipated) return 1;
    nodes->k_next = 0;
    nodes->t_ready = -HUGE_VAL;
    return 0;
}

void wall_nodes_free(WallNodes *nodes)
{
    free(nodes->segment);
    free(nodes->Fs);
    free(nodes->r);
    free(nodes->top);
    free(nodes->bottom);
    free(nodes->side_a);
    free(nodes->side_p);
    free(nodes->side_q);
    free(nodes->a);
    free(nodes->b);
    free(nodes->w);
    free(nodes->F);
    free(nodes->dissipated);
    memset(nodes, 0, sizeof *nodes);
}

/* Grid indices are 64-bit on every platform (a Windows long has 32 bits: a
 * 4 ms grid would overflow it after 99 days).  Times whose index is beyond
 * +-1e15 read and advance nothing. */
static inline int index_in_range(double p) { return p > -1e15 && p < 1e15; }

/* floor(p) for a p in range, without libm's call: the ring lookups are on every
 * right-hand side */
static inline int64_t floor_to_index(double p)
{
    int64_t k = (int64_t)p; /* towards zero */
    return (double)k > p ? k - 1 : k;
}

/* two's complement: k & (depth - 1) is k modulo depth for negative k too */
static size_t slot(const WallNodes *nodes, int64_t k) { return (size_t)(k & (int64_t)(nodes->depth - 1)); }

/* the rings hold one grid time's nodes side by side: slot-major */
static size_t at(const WallNodes *nodes, int j, int64_t k) { return slot(nodes, k) * (size_t)nodes->n + (size_t)j; }

/* the steady friction on node j moving at speed with the other direction at other */
static double steady_friction(const WallNodes *nodes, int j, double speed, double other)
{
    double sign = speed > 0 ? 1.0 : speed < 0 ? -1.0 : 0.0, r = nodes->r[j], F, rw, v;
    if (nodes->axial) {
        /* the force level Fs / r, its band r band; the share of (r omega, v) along v */
        if (fabs(speed) < nodes->band * r) return 0.0;
        F = sign * nodes->ratio * nodes->Fs[j] / r, rw = r * other, v = speed;
        if (fabs(other) >= nodes->band) F *= fabs(v) / sqrt(rw * rw + v * v);
        return F;
    }
    F = fabs(speed) < nodes->band ? 0.0 : sign * nodes->ratio * nodes->Fs[j], rw = r * speed;
    /* sliding axially too: the torque's share of the friction */
    if (fabs(other) >= nodes->band * r) F *= fabs(rw) / sqrt(rw * rw + other * other);
    return F;
}

double wall_nodes_steady(WallNodes *nodes, double speed, double T_bit, double other, double *twist)
{
    int j, n = nodes->n;
    int64_t i;
    double T = T_bit;
    *twist = nodes->segment[n].delay / nodes->segment[n].Z * T;
    for (j = n - 1; j >= 0; j--) {
        const WallSegment *up = &nodes->segment[j], *down = &nodes->segment[j + 1];
        double F = steady_friction(nodes, j, speed, other);
        double a_out = 0.5 * (speed + T / down->Z), b_out;
        T += F;
        b_out = 0.5 * (speed - T / up->Z);
        for (i = 0; i < nodes->depth; i++) {
            size_t s = (size_t)i * (size_t)n + (size_t)j;
            nodes->a[s] = a_out, nodes->b[s] = b_out, nodes->w[s] = speed, nodes->F[s] = F;
        }
        *twist += up->delay / up->Z * T;
    }
    memset(nodes->dissipated, 0, sizeof(double) * (size_t)nodes->depth);
    nodes->k_next = 0;
    nodes->t_ready = -HUGE_VAL;
    return T;
}

/* A node ring at any time s whose samples are computed: linear between grid
 * times, so the ends' forcing overshoots no friction jump and reaches at most one
 * step ahead. */
static double ring_at(const WallNodes *nodes, const double *ring, int j, double s)
{
    double p = (s - nodes->t0) / nodes->h, f;
    int64_t k0;
    if (!index_in_range(p)) return NAN; /* a non-finite time reads nothing */
    k0 = floor_to_index(p);
    f = p - k0;
    if (k0 + (f > 0) >= nodes->k_next) return NAN;
    if (f == 0) return ring[at(nodes, j, k0)];
    return (1 - f) * ring[at(nodes, j, k0)] + f * ring[at(nodes, j, k0 + 1)];
}

/* node j's value at k - lag (and linearly towards k - lag - 1) */
static inline double read_ring(const WallNodes *nodes, const double *ring, int j, const WallSegment *s, int64_t k)
{
    if (s->exact) return ring[at(nodes, j, k - s->lag)];
    return (1 - s->frac) * ring[at(nodes, j, k - s->lag)] + s->frac * ring[at(nodes, j, k - s->lag - 1)];
}

/* the latest computed grid index at or before t */
static int64_t latest(const WallNodes *nodes, double t);

/* An axial line's tension at node j and grid index k [N]: the mean of its two
 * segments' ends, where a speed wave going down compresses by Z (a - b). */
static double line_tension(const WallNodes *ax, int j, int64_t k)
{
    size_t i = at(ax, j, k);
    double w = ax->w[i];
    const WallSegment *up = ax->segment + j, *down = up + 1;
    return -0.5 * (up->Z * (w - 2 * ax->b[i]) + down->Z * (2 * ax->a[i] - w));
}

/* Node j's static level at grid index k: Fs, or with an axial line, whose tension
 * moves the side forces, Fs scaled by the side force at that line's tension one step
 * before (its own line) or at k_coupled, the axial line's latest grid index (the
 * torsional line): explicit, like the speeds' coupling. */
static double static_level(const WallNodes *nodes, int j, int64_t k, int64_t k_coupled)
{
    const WallNodes *ax = nodes->axial ? nodes : nodes->coupled;
    double dT, a, x;
    if (!ax) return nodes->Fs[j];
    dT = line_tension(ax, j, ax == nodes ? k - 1 : k_coupled);
    a = ax->side_a[j];
    x = a * a + dT * (2 * ax->side_p[j] + dT * ax->side_q[j]);
    return nodes->Fs[j] * fmin(sqrt(fmax(x, 0.0)) + 1 - a, 1e6); /* fmax: a rounding below 0, or NaN */
}

/* Node j's law at grid index k: its speed and its friction *F, from the twist (or
 * push) S the arriving waves would apply at rest.  The other direction's speed and
 * friction come from the coupled line's latest computed node at or before the grid
 * time (an explicit coupling: both lines are advanced together, so they lag by about
 * a grid step), or the held axial speed v without friction. */
static double node_law(const WallNodes *nodes, int j, double S, double Zsum, int64_t k, double *F)
{
    const WallNodes *c = nodes->coupled;
    int64_t k_coupled = c ? latest(c, nodes->t0 + k * nodes->h) : 0;
    double Fs = static_level(nodes, j, k, k_coupled);
    size_t i = c ? at(c, j, k_coupled) : 0;
    double other = c ? c->w[i] : nodes->v, r = nodes->r[j], x;
    int stuck;
    if (!nodes->axial) {
        if (other == 0 && !c) return wall_node_speed_turning(S, Zsum, Fs, nodes->ratio, nodes->band, F);
        /* the axial node's force [N] as a torque */
        return wall_node_speed(S, Zsum, Fs, nodes->ratio, nodes->band, other, r, c ? r * c->F[i] : 0.0, F, &stuck);
    }
    /* axial: the torsional law in its own units, speed v / r and force F r, so that
     * the levels, the band, the cone and the share of (r omega, v) are the torsional
     * node's */
    x = wall_node_speed(r * S, r * r * Zsum, Fs, nodes->ratio, nodes->band, other, 1.0, c ? c->F[i] : 0.0, F, &stuck);
    *F /= r;
    return r * x;
}

/* node j at grid index k, from the waves arriving at it (the general case) */
static double node_step(WallNodes *nodes, int j, int64_t k, double a_top, double b_bit, size_t now, size_t before)
{
    const WallSegment *up = nodes->segment + j, *down = up + 1;
    int n = nodes->n;
    double a_in, b_in, S, F, w;
    if (j == 0) a_in = a_top;
    else if (up->exact && up->lag == 1)
        a_in = nodes->a[before + (size_t)j - 1];
    else
        a_in = read_ring(nodes, nodes->a, j - 1, up, k);
    if (j == n - 1) b_in = b_bit;
    else if (down->exact && down->lag == 1)
        b_in = nodes->b[before + (size_t)j + 1];
    else
        b_in = read_ring(nodes, nodes->b, j + 1, down, k);
    S = 2 * up->Z * a_in + 2 * down->Z * b_in;
    w = node_law(nodes, j, S, up->Z + down->Z, k, &F);
    nodes->a[now + (size_t)j] = w - b_in;
    nodes->b[now + (size_t)j] = w - a_in;
    nodes->w[now + (size_t)j] = w;
    nodes->F[now + (size_t)j] = F;
    return F * w;
}

/* not inlined where a hot loop would run short of registers */
#if defined(__GNUC__)
#define NOT_INLINED __attribute__((noinline))
#else
#define NOT_INLINED
#endif

/* The pipe's inner nodes [lo, hi) turning only: both neighbours one step away, one
 * impedance Z2 / 2.  Their wall power added to power in node order. */
static NOT_INLINED double turning_nodes(const WallNodes *nodes, size_t now, size_t before, int lo, int hi, double Z2,
                                        double power)
{
    const double *a_before = nodes->a + before, *b_before = nodes->b + before, *Fs = nodes->Fs;
    double *a_now = nodes->a + now, *b_now = nodes->b + now, *w_now = nodes->w + now, *F_now = nodes->F + now;
    double ratio = nodes->ratio, band = nodes->band;
    int j;
    for (j = lo; j < hi; j++) {
        double a_in = a_before[j - 1], b_in = b_before[j + 1], F;
        double w = wall_node_speed_turning(Z2 * a_in + Z2 * b_in, Z2, Fs[j], ratio, band, &F);
        a_now[j] = w - b_in;
        b_now[j] = w - a_in;
        w_now[j] = w;
        F_now[j] = F;
        power += F * w;
    }
    return power;
}

static void compute_step(WallNodes *nodes, WaveHistory *A, WaveHistory *B, int64_t k)
{
    int j, n = nodes->n, lo = nodes->plain_first, hi = nodes->plain_end;
    const WallSegment *seg = nodes->segment;
    const size_t now = slot(nodes, k) * (size_t)n, before = slot(nodes, k - 1) * (size_t)n;
    double s = nodes->t0 + k * nodes->h, power = 0;
    double a_top = wave_at(A, s - seg[0].delay), b_bit = wave_at(B, s - seg[n].delay);
    for (j = 0; j < lo; j++) power += node_step(nodes, j, k, a_top, b_bit, now, before);
    if (lo < hi) {
        if (nodes->v == 0 && !nodes->coupled && !nodes->axial)
            power = turning_nodes(nodes, now, before, lo, hi, 2 * seg[lo].Z, power);
        else
            for (j = lo; j < hi; j++) power += node_step(nodes, j, k, a_top, b_bit, now, before);
    }
    for (j = hi > lo ? hi : lo; j < n; j++) power += node_step(nodes, j, k, a_top, b_bit, now, before);
    nodes->dissipated[slot(nodes, k)] = nodes->dissipated[slot(nodes, k - 1)] + power * nodes->h;
}

/* floor((t - t0) / h + 1e-9); *valid = 0 (and -1) for a non-finite or absurd time,
 * which advances nothing (the step fails on its outputs) */
static int64_t grid_index_of(const WallNodes *nodes, double t, int *valid)
{
    double x = floor((t - nodes->t0) / nodes->h + 1e-9);
    *valid = index_in_range(x);
    return *valid ? (int64_t)x : -1;
}

static int64_t grid_index(const WallNodes *nodes, double t)
{
    int valid;
    return grid_index_of(nodes, t, &valid);
}

static int advance_to(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t)
{
    int valid, n = nodes->n;
    int64_t target = grid_index_of(nodes, t, &valid);
    while (nodes->k_next <= target) {
        double s = nodes->t0 + nodes->k_next * nodes->h, margin = 2 * nodes->dt_ends - 1e-9 * nodes->h;
        if (wave_last_time(A) < s - nodes->segment[0].delay + margin ||
            wave_last_time(B) < s - nodes->segment[n].delay + margin)
            return 1;
        compute_step(nodes, A, B, nodes->k_next);
        nodes->k_next++;
    }
    /* the grid index only grows with t: nothing to compute up to t from now on */
    if (valid && t > nodes->t_ready) nodes->t_ready = t;
    return 0;
}

/* Most calls (every right-hand side, every wave sample) find the nodes computed:
 * they only compare with t_ready. */
static inline int advance(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t)
{
    return t <= nodes->t_ready ? 0 : advance_to(nodes, A, B, t);
}

int wall_nodes_advance(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t) { return advance(nodes, A, B, t); }

double wall_nodes_wave_in_bit(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t)
{
    double s = t - nodes->segment[nodes->n].delay;
    advance(nodes, A, B, s + nodes->h);
    return ring_at(nodes, nodes->a, nodes->n - 1, s);
}

double wall_nodes_bit_corner_after(const WallNodes *nodes, double t)
{
    /* the grid index ring_at reads the lowest node at, one on */
    double delay = nodes->segment[nodes->n].delay, p = (t - delay - nodes->t0) / nodes->h, corner;
    if (!index_in_range(p)) return HUGE_VAL;
    corner = nodes->t0 + (double)(floor_to_index(p) + 1) * nodes->h + delay;
    return corner > t ? corner : corner + nodes->h;
}

double wall_nodes_wave_in_top(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t)
{
    double s = t - nodes->segment[0].delay;
    advance(nodes, A, B, s + nodes->h);
    return ring_at(nodes, nodes->b, 0, s);
}

double wall_nodes_bit_known_until(const WallNodes *nodes, const WaveHistory *A)
{
    /* the bit at t reads the lowest node one step past t - delay, which reads A at
     * delay earlier, cubic: two samples of A past that */
    return wave_last_time(A) + nodes->segment[0].delay + nodes->segment[nodes->n].delay - nodes->h - 3 * nodes->dt_ends;
}

void wall_nodes_truncate_after(WallNodes *nodes, double t)
{
    int64_t keep = grid_index(nodes, t) + 1;
    if (nodes->k_next > keep) {
        nodes->k_next = keep;
        nodes->t_ready = -HUGE_VAL;
    }
}

static int64_t latest(const WallNodes *nodes, double t)
{
    int64_t k = grid_index(nodes, t);
    return k < nodes->k_next ? k : nodes->k_next - 1;
}

int wall_nodes_output(const WallNodes *nodes, unsigned int vr, double t, double *value)
{
    double torque, stuck;
    if (vr == VR_wall_work) {
        *value = wall_nodes_dissipated(nodes, t);
        return 1;
    }
    if (vr >= VR_string_speed_1 && vr <= VR_string_speed_20) {
        /* the node nearest to md = k/20 of the string */
        double md = nodes->bottom[nodes->n - 1] * (vr - VR_string_speed_1 + 1) / 20.0, best = HUGE_VAL;
        int j, nearest = 0;
        for (j = 0; j < nodes->n; j++) {
            double d = fabs(0.5 * (nodes->top[j] + nodes->bottom[j]) - md);
            if (d < best) best = d, nearest = j;
        }
        *value = wall_nodes_speed(nodes, nearest, t);
        return 1;
    }
    if (vr != VR_wall_torque && vr != VR_stuck_length) return 0;
    wall_nodes_totals(nodes, t, &torque, &stuck);
    *value = vr == VR_wall_torque ? torque : stuck;
    return 1;
}

void wall_nodes_totals(const WallNodes *nodes, double t, double *torque, double *stuck_length)
{
    size_t i = at(nodes, 0, latest(nodes, t));
    const double *F = nodes->F + i, *w = nodes->w + i;
    double sum = 0, stuck = 0;
    int j;
    for (j = 0; j < nodes->n; j++) {
        sum += F[j];
        if (w[j] == 0.0) stuck += nodes->bottom[j] - nodes->top[j];
    }
    *torque = sum;
    *stuck_length = stuck;
}

double wall_nodes_dissipated(const WallNodes *nodes, double t)
{
    return nodes->dissipated[slot(nodes, latest(nodes, t))];
}

double wall_nodes_min_power(const WallNodes *nodes, double t)
{
    size_t i = at(nodes, 0, latest(nodes, t));
    double least = HUGE_VAL;
    int j;
    for (j = 0; j < nodes->n; j++) least = fmin(least, nodes->F[i + (size_t)j] * nodes->w[i + (size_t)j]);
    return least;
}

double wall_nodes_speed(const WallNodes *nodes, int j, double t) { return nodes->w[at(nodes, j, latest(nodes, t))]; }

double wall_nodes_axial_drag(const WallNodes *nodes, double t)
{
    int64_t k = latest(nodes, t);
    double sum = 0;
    int j;
    if (nodes->v == 0 || nodes->coupled) return 0.0; /* coupled: the axial line carries the drag */
    for (j = 0; j < nodes->n; j++)
        sum += wall_axial_drag(nodes->Fs[j], nodes->ratio, nodes->band, nodes->w[at(nodes, j, k)], nodes->v,
                               nodes->r[j]);
    return sum;
}

/* a wave sent from a node, held at its latest value beyond what is computed */
static double sent_at(const WallNodes *nodes, const double *ring, int j, double s)
{
    double v = ring_at(nodes, ring, j, s);
    return isnan(v) ? ring[at(nodes, j, nodes->k_next - 1)] : v;
}

/* integral of w(s)^2 over [t0, t1], trapezoids of about dt between the history's
 * jumps, each piece with its own one-sided limits (a speed step at t1 has put no
 * wave into the line yet) */
static double history_squares(WaveHistory *w, double t0, double t1, double dt)
{
    double snap = 1e-9 * dt, a = t0, total = 0.0, tj;
    size_t from = WAVE_SEARCH_START;
    int a_jump = wave_next_jump(w, t0 - snap, t0 + snap, &from, &tj);
    while (a < t1) {
        int b_jump = wave_next_jump(w, a + snap, t1 + snap, &from, &tj);
        double b = b_jump ? fmin(tj, t1) : t1, h, sum, fa, fb;
        int n = (int)ceil((b - a) / dt), i;
        if (n < 1) n = 1;
        h = (b - a) / n;
        fa = wave_at(w, a_jump ? a + snap : a);
        fb = wave_at(w, b_jump ? b - snap : b);
        sum = 0.5 * (fa * fa + fb * fb);
        for (i = 1; i < n; i++) sum += pow(wave_at(w, a + i * h), 2);
        total += sum * h;
        a = b, a_jump = 1;
    }
    return total;
}

double wall_nodes_energy(WallNodes *nodes, WaveHistory *A, WaveHistory *B, double t)
{
    int l, n = nodes->n;
    double energy = 0;
    for (l = 0; l <= n; l++) {
        const WallSegment *seg = &nodes->segment[l];
        int m = (int)ceil(seg->delay / nodes->h), i;
        double dh, sum = 0;
        if (m < 2) m = 2;
        dh = seg->delay / m;
        /* the waves a node sent, on the node grid; those of the ends piecewise between their jumps */
        for (i = 0; i <= m; i++) {
            double s = t - seg->delay + i * dh, weight = (i == 0 || i == m) ? 0.5 : 1.0;
            double a = l == 0 ? 0.0 : sent_at(nodes, nodes->a, l - 1, s);
            double b = l == n ? 0.0 : sent_at(nodes, nodes->b, l, s);
            sum += weight * (a * a + b * b);
        }
        energy += seg->Z * sum * dh;
        if (l == 0) energy += seg->Z * history_squares(A, t - seg->delay, t, nodes->dt_ends);
        if (l == n) energy += seg->Z * history_squares(B, t - seg->delay, t, nodes->dt_ends);
    }
    return energy;
}

void wall_nodes_save(const WallNodes *nodes, Writer *w)
{
    size_t cells = (size_t)nodes->n * (size_t)nodes->depth;
    put_int(w, nodes->n);
    put_int(w, nodes->depth);
    put_int(w, nodes->k_next);
    put_double(w, nodes->v);
    put_doubles(w, nodes->a, cells);
    put_doubles(w, nodes->b, cells);
    put_doubles(w, nodes->w, cells);
    put_doubles(w, nodes->F, cells);
    put_doubles(w, nodes->dissipated, (size_t)nodes->depth);
}

int wall_nodes_restore(WallNodes *nodes, Reader *r)
{
    size_t cells = (size_t)nodes->n * (size_t)nodes->depth;
    if (get_int(r) != nodes->n || get_int(r) != nodes->depth) return 1;
    nodes->k_next = get_int(r);
    nodes->t_ready = -HUGE_VAL;
    nodes->v = get_double(r);
    get_doubles(r, nodes->a, cells);
    get_doubles(r, nodes->b, cells);
    get_doubles(r, nodes->w, cells);
    get_doubles(r, nodes->F, cells);
    get_doubles(r, nodes->dissipated, (size_t)nodes->depth);
    return r->failed;
}
