/* The DLPM's transmission line (transmission_line.h). */
#include <math.h>
#include <stdlib.h>

#include "drillstring/waves/line_modes.h"
#include "drillstring/waves/transmission_line.h"

double line_shortest_delay(double tau_p, double tau_c)
{
    return tau_c > 0 ? fmin(2 * tau_c, fmin(2 * tau_p, tau_p + tau_c)) : tau_p;
}

void line_setup(Line *l, double Zp, double Zc, double tau_p, double tau_c, int has_collar)
{
    l->has_collar = has_collar;
    l->Zp = Zp;
    l->tau_p = tau_p;
    l->Zb = Zp;
    if (has_collar) {
        l->Zc = Zc;
        l->tau_c = tau_c;
        l->Zb = Zc;
        l->Rp = (Zp - Zc) / (Zp + Zc);
        l->Tcp = 2 * Zc / (Zp + Zc);
        l->Tpc = 2 * Zp / (Zp + Zc);
        l->Rc = (Zc - Zp) / (Zp + Zc);
    }
    l->delay_min = line_shortest_delay(tau_p, has_collar ? tau_c : 0.0);
}

int line_add_wall_nodes(Line *l, const WallLineGeometry *g, int n_pipe, int n_collar, double h, double t0, double dt)
{
    l->nodes = (WallNodes *)calloc(1, sizeof *l->nodes);
    if (!l->nodes || wall_nodes_init(l->nodes, g, n_pipe, n_collar, h, t0, dt)) return 1;
    /* an end sees its own wave again through the node next to it one node step later */
    l->delay_min = h;
    return 0;
}

double line_bit_known_until(const Line *l, double dt)
{
    if (l->nodes) return wall_nodes_bit_known_until(l->nodes, &l->A);
    return wave_last_time(&l->A) - 2 * dt + l->tau_p + (l->has_collar ? l->tau_c : 0.0);
}

void line_truncate_after(Line *l, double t)
{
    if (l->nodes) wall_nodes_truncate_after(l->nodes, t);
}

int line_init_waves(Line *l, double t0, double dt, double a0, double b0)
{
    double keep = 2 * (l->tau_p + l->tau_c) + 8 * dt;
    return wave_init(&l->A, t0, dt, keep, a0) || wave_init(&l->B, t0, dt, keep, b0);
}

void line_free(Line *l)
{
    wave_free(&l->A);
    wave_free(&l->B);
    if (l->nodes) wall_nodes_free(l->nodes);
    free(l->nodes);
    l->nodes = NULL;
}

double line_wave_in_bit(Line *l, double t)
{
    if (l->nodes) return wall_nodes_wave_in_bit(l->nodes, &l->A, &l->B, t);
    if (!l->has_collar) return wave_at(&l->A, t - l->tau_p);
    return l->Tpc * wave_at(&l->A, t - l->tau_p - l->tau_c) + l->Rc * wave_at(&l->B, t - 2 * l->tau_c);
}

double line_bit_corner_after(const Line *l, double t) { return wall_nodes_bit_corner_after(l->nodes, t); }

double line_wave_in_top(Line *l, double t)
{
    if (l->nodes) return wall_nodes_wave_in_top(l->nodes, &l->A, &l->B, t);
    if (!l->has_collar) return wave_at(&l->B, t - l->tau_p);
    return l->Rp * wave_at(&l->A, t - 2 * l->tau_p) + l->Tcp * wave_at(&l->B, t - l->tau_p - l->tau_c);
}

int line_jump_top(Line *l, double t, double v_before, double v_after)
{
    double b = line_wave_in_top(l, t);
    return wave_push_jump(&l->A, t, v_before - b, v_after - b);
}

int line_record_held_top(Line *l, double t_limit, double v_top)
{
    while (wave_next_time(&l->A) <= t_limit)
        if (wave_push_next(&l->A, v_top - line_wave_in_top(l, wave_next_time(&l->A)))) return 1;
    return 0;
}

int line_push_bit(Line *l, double s, double v_bit) { return wave_push_next(&l->B, v_bit - line_wave_in_bit(l, s)); }

void line_natural_frequencies(const Line *l, double end_mass, double *omega, int n)
{
    LineSection sections[2];
    sections[0].delay = l->tau_p, sections[0].impedance = l->Zp;
    sections[1].delay = l->tau_c, sections[1].impedance = l->Zc;
    line_frequencies(sections, l->has_collar ? 2 : 1, end_mass, omega, n);
}

/* the waves leaving the ends up to now */
typedef struct {
    Line *l;
    double t, a_now, b_now;
} Edges;

/* a recorded wave at s, carried on linearly from its last sample to its value now */
static double wave_until_now(WaveHistory *w, double s, double now, double t)
{
    double last = wave_last_time(w), v_last;
    if (s <= last) return wave_at(w, s);
    v_last = wave_at(w, last);
    return v_last + (now - v_last) * (s - last) / (t - last);
}

static double edge_A(const Edges *e, double s) { return wave_until_now(&e->l->A, s, e->a_now, e->t); }

static double edge_B(const Edges *e, double s) { return wave_until_now(&e->l->B, s, e->b_now, e->t); }

static double pipe_up(const Edges *e, double s)
{
    const Line *l = e->l;
    if (!l->has_collar) return edge_B(e, s);
    return l->Rp * edge_A(e, s - l->tau_p) + l->Tcp * edge_B(e, s - l->tau_c);
}

static double collar_down(const Edges *e, double s)
{
    const Line *l = e->l;
    return l->Tpc * edge_A(e, s - l->tau_p) + l->Rc * edge_B(e, s - l->tau_c);
}

/* A wave history in an integrand and the delay it enters with: its jumps are the
 * integrand's jumps, that delay later. */
typedef struct {
    WaveHistory *w;
    double delay;
    size_t from;
} Jumps;

/* the first jump of the integrand in (after, until], or HUGE_VAL */
static double next_jump(Jumps *jumps, int n, double after, double until)
{
    double next = HUGE_VAL, tj;
    int k;
    for (k = 0; k < n; k++)
        if (wave_next_jump(jumps[k].w, after - jumps[k].delay, until - jumps[k].delay, &jumps[k].from, &tj))
            next = fmin(next, tj + jumps[k].delay);
    return next;
}

static double trapezoid_of_squares(const Edges *e, double a, double b, int n, double fa, double fb,
                                   double (*f)(const Edges *, double))
{
    double h = (b - a) / n, sum = 0.5 * (fa * fa + fb * fb);
    int i;
    for (i = 1; i < n; i++) sum += pow(f(e, a + i * h), 2);
    return sum * h;
}

/* The integral of f^2 over [t0, t1], by the trapezoid rule on about dt between
 * the integrand's jumps.  A jump is a piece boundary where each side takes its own
 * limit: a step of the top speed at t0 has put no wave into the line yet, and one
 * earlier fills the line exactly from where it has travelled to. */
static double integral_of_squares(const Edges *e, double dt, double t0, double t1, double (*f)(const Edges *, double),
                                  Jumps *jumps, int njumps)
{
    double snap = 1e-9 * dt, a = t0, total = 0.0, p;
    int a_jump = 0, n;
    p = next_jump(jumps, njumps, t0 - snap, t1 + snap);
    if (p <= t0 + snap) {
        a_jump = 1;
        p = next_jump(jumps, njumps, t0 + snap, t1 + snap);
    }
    if (!a_jump && p == HUGE_VAL) {
        /* smooth over the whole window */
        n = (int)ceil((t1 - t0) / dt);
        if (n < 2) n = 2;
        return trapezoid_of_squares(e, t0, t1, n, f(e, t0), f(e, t1), f);
    }
    for (;;) {
        int b_jump = p != HUGE_VAL;
        double b = p >= t1 - snap ? t1 : p;
        n = (int)ceil((b - a) / dt);
        if (n < 1) n = 1;
        /* one-sided limits, snap inside the piece */
        total += trapezoid_of_squares(e, a, b, n, f(e, a_jump ? a + snap : a), f(e, b_jump ? b - snap : b), f);
        if (b >= t1) return total;
        a = b;
        a_jump = 1;
        p = next_jump(jumps, njumps, b + snap, t1 + snap);
    }
}

/* rho J (a^2 + b^2) per metre, one metre of line = 1/c seconds of wave */
double line_energy(Line *l, double t, double dt, double a_now, double b_now)
{
    Edges e;
    double energy;
    /* the histories each integrand reads, and the delays they enter with */
    Jumps a[1] = {{&l->A, 0.0, WAVE_SEARCH_START}}, b[1] = {{&l->B, 0.0, WAVE_SEARCH_START}};
    Jumps up[2] = {{&l->A, l->tau_p, WAVE_SEARCH_START}, {&l->B, l->tau_c, WAVE_SEARCH_START}};
    Jumps down[2] = {{&l->A, l->tau_p, WAVE_SEARCH_START}, {&l->B, l->tau_c, WAVE_SEARCH_START}};
    Jumps b2[1] = {{&l->B, 0.0, WAVE_SEARCH_START}};
    if (l->nodes) return wall_nodes_energy(l->nodes, &l->A, &l->B, t);
    e.l = l, e.t = t, e.a_now = a_now, e.b_now = b_now;
    energy = l->Zp * (integral_of_squares(&e, dt, t - l->tau_p, t, edge_A, a, 1) +
                      (l->has_collar ? integral_of_squares(&e, dt, t - l->tau_p, t, pipe_up, up, 2)
                                     : integral_of_squares(&e, dt, t - l->tau_p, t, pipe_up, b, 1)));
    if (l->has_collar)
        energy += l->Zc * (integral_of_squares(&e, dt, t - l->tau_c, t, collar_down, down, 2) +
                           integral_of_squares(&e, dt, t - l->tau_c, t, edge_B, b2, 1));
    return energy;
}
