/* The soft-string model (soft_string.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/constants.h"
#include "drillstring/well/soft_string.h"

double string_length(const StringGeometry *g) { return g->pipe_length + g->collar_length; }

static int in_collar(const StringGeometry *g, double md) { return g->collar_length > 0 && md > g->pipe_length; }

double buoyed_weight_per_length(const StringGeometry *g, double md)
{
    double od = in_collar(g, md) ? g->collar_od : g->pipe_od, id = in_collar(g, md) ? g->collar_id : g->pipe_id;
    return PI / 4.0 * (od * od - id * id) * (g->steel_density - g->mud_density) * GRAVITY;
}

double outer_radius(const StringGeometry *g, double md) { return 0.5 * (in_collar(g, md) ? g->collar_od : g->pipe_od); }

int soft_string_init(SoftString *s, const double *top, int n)
{
    memset(s, 0, sizeof *s);
    s->n = n;
    s->top = (double *)malloc(sizeof(double) * (size_t)(n + 1));
    s->normal_force = (double *)calloc((size_t)n, sizeof(double));
    s->normal_moment = (double *)calloc((size_t)n, sizeof(double));
    s->weight_axial = (double *)calloc((size_t)n, sizeof(double));
    s->radius = (double *)calloc((size_t)n, sizeof(double));
    s->tension_top = (double *)calloc((size_t)n, sizeof(double));
    s->side_a = (double *)calloc((size_t)n, sizeof(double));
    s->side_p = (double *)calloc((size_t)n, sizeof(double));
    s->side_q = (double *)calloc((size_t)n, sizeof(double));
    if (!s->top || !s->normal_force || !s->normal_moment || !s->weight_axial || !s->radius || !s->tension_top ||
        !s->side_a || !s->side_p || !s->side_q)
        return 1;
    memcpy(s->top, top, sizeof(double) * (size_t)(n + 1));
    return 0;
}

void soft_string_free(SoftString *s)
{
    free(s->top);
    free(s->normal_force);
    free(s->normal_moment);
    free(s->weight_axial);
    free(s->radius);
    free(s->tension_top);
    free(s->side_a);
    free(s->side_p);
    free(s->side_q);
    free(s->sub_end);
    free(s->turn);
    free(s->build);
    free(s->weight);
    free(s->axial);
    free(s->radius_sub);
    memset(s, 0, sizeof *s);
}

static double wrap_angle(double a)
{
    while (a > PI) a -= 2 * PI;
    while (a < -PI) a += 2 * PI;
    return a;
}

static int parts_of(double len, double max_ds)
{
    int parts = (int)ceil(len / max_ds);
    return parts < 1 ? 1 : parts;
}

/* An element [a, b] in sub-elements of at most max_ds, split at the pipe-collar
 * joint J when it lies inside (so no sub-element mixes the two sections): the
 * number of sub-elements, and the k-th one from the top (its top and length). */
static int sub_count(double a, double b, double J, double max_ds)
{
    if (J > a && J < b) return parts_of(J - a, max_ds) + parts_of(b - J, max_ds);
    return parts_of(b - a, max_ds);
}

static void sub_element(double a, double b, double J, double max_ds, int k, double *top, double *ds)
{
    if (J > a && J < b) {
        int upper = parts_of(J - a, max_ds);
        if (k < upper) {
            *ds = (J - a) / upper, *top = a + k * *ds;
        } else {
            *ds = (b - J) / parts_of(b - J, max_ds), *top = J + (k - upper) * *ds;
        }
        return;
    }
    *ds = (b - a) / parts_of(b - a, max_ds), *top = a + k * *ds;
}

int soft_string_prepare(SoftString *s, const Trajectory *t, const StringGeometry *g, double max_ds)
{
    double tangent[3], inc_low, azi_low;
    int e, total = 0, i = 0;
    double joint = g->collar_length > 0 ? g->pipe_length : -1.0;
    for (e = 0; e < s->n; e++) total += sub_count(s->top[e], s->top[e + 1], joint, max_ds);
    s->subs = total;
    s->sub_end = (int *)calloc((size_t)s->n, sizeof(int));
    s->turn = (double *)calloc((size_t)total, sizeof(double));
    s->build = (double *)calloc((size_t)total, sizeof(double));
    s->weight = (double *)calloc((size_t)total, sizeof(double));
    s->axial = (double *)calloc((size_t)total, sizeof(double));
    s->radius_sub = (double *)calloc((size_t)total, sizeof(double));
    if (!s->sub_end || !s->turn || !s->build || !s->weight || !s->axial || !s->radius_sub) return 1;
    trajectory_tangent(t, s->top[s->n], tangent);
    inc_low = tangent_inclination(tangent);
    azi_low = tangent_azimuth(tangent);
    s->bit_cos = cos(inc_low);
    for (e = s->n - 1; e >= 0; e--) {
        double a = s->top[e], b = s->top[e + 1];
        int parts = sub_count(a, b, joint, max_ds), k;
        s->radius[e] = outer_radius(g, 0.5 * (a + b));
        for (k = parts - 1; k >= 0; k--, i++) {
            double up, ds, mid, inc_up, azi_up, inc, w;
            sub_element(a, b, joint, max_ds, k, &up, &ds);
            mid = up + 0.5 * ds;
            w = buoyed_weight_per_length(g, mid);
            trajectory_tangent(t, up, tangent);
            inc_up = tangent_inclination(tangent);
            azi_up = tangent_azimuth(tangent);
            inc = 0.5 * (inc_up + inc_low);
            /* the azimuth of a vertical tangent is arbitrary: no turn there */
            s->turn[i] = (sin(inc_up) < 1e-12 || sin(inc_low) < 1e-12) ? 0.0 : wrap_angle(azi_low - azi_up) * sin(inc);
            /* tension pulls toward the centre of curvature (the high side of a build),
             * the weight toward the low side: the normal force is their difference */
            s->build[i] = inc_up - inc_low;
            s->weight[i] = w * ds * sin(inc);
            s->axial[i] = w * ds * cos(inc);
            s->radius_sub[i] = outer_radius(g, mid);
            inc_low = inc_up;
            azi_low = azi_up;
        }
        s->sub_end[e] = i;
    }
    return 0;
}

void soft_string_compute(SoftString *s, const StringGeometry *g, const DragCase *c)
{
    double T = -c->wob + g->bottom_mass * GRAVITY * (1 - g->mud_density / g->steel_density) * s->bit_cos;
    int e, i = 0;
    s->bit_tension = T;
    for (e = s->n - 1; e >= 0; e--) {
        double N_sum = 0, M_sum = 0, W_sum = 0, r_mid = s->radius[e], Vx = 0, Vy = 0, Ux = 0, Uy = 0;
        for (; i < s->sub_end[e]; i++) {
            double N = sqrt(pow(T * s->turn[i], 2) + pow(T * s->build[i] + s->weight[i], 2));
            /* the side force's vector and its change per newton of tension, over the
             * curved sub-elements: a straight one's side force is the weight's alone,
             * and where a curve ends inside an element the two must not cancel */
            if (s->turn[i] != 0 || s->build[i] != 0) {
                Vx += T * s->turn[i], Vy += T * s->build[i] + s->weight[i];
                Ux += s->turn[i], Uy += s->build[i];
            }
            double vs = sqrt(pow(s->radius_sub[i] * c->omega, 2) + c->v * c->v);
            T += s->axial[i] - (vs > 0 ? c->mu * N * c->v / vs : 0.0);
            N_sum += N;
            M_sum += N * s->radius_sub[i];
            W_sum += s->axial[i];
        }
        s->normal_force[e] = N_sum;
        s->normal_moment[e] = M_sum;
        /* an element across the pipe-collar joint turns on both radii */
        s->radius[e] = N_sum > 0 ? M_sum / N_sum : r_mid;
        s->weight_axial[e] = W_sum;
        s->tension_top[e] = T;
        /* no side force (a straight vertical element): none from a tension either */
        s->side_a[e] = 1.0, s->side_p[e] = s->side_q[e] = 0.0;
        if (N_sum > 0) {
            s->side_a[e] = sqrt(Vx * Vx + Vy * Vy) / N_sum;
            s->side_p[e] = (Vx * Ux + Vy * Uy) / (N_sum * N_sum);
            s->side_q[e] = (Ux * Ux + Uy * Uy) / (N_sum * N_sum);
        }
    }
    s->hook_load = T;
}
