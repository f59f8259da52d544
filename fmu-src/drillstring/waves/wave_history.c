#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/waves/wave_history.h"

static double grid_time(const WaveHistory *w, int64_t k) { return w->t0 + (double)k * w->dt; }

static int reserve(WaveHistory *w, size_t extra)
{
    size_t live = w->end - w->begin;
    if (w->end + extra <= w->capacity) return 0;
    /* compact before growing: the front holds samples nobody can query any more */
    if (w->begin > 0 && live + extra <= w->capacity) {
        memmove(w->t, w->t + w->begin, live * sizeof(double));
        memmove(w->v, w->v + w->begin, live * sizeof(double));
    } else {
        size_t cap = 2 * (live + extra) + 16;
        double *t = (double *)malloc(cap * sizeof(double));
        double *v = (double *)malloc(cap * sizeof(double));
        if (!t || !v) {
            free(t);
            free(v);
            return 1;
        }
        if (live) {
            memcpy(t, w->t + w->begin, live * sizeof(double));
            memcpy(v, w->v + w->begin, live * sizeof(double));
        }
        free(w->t);
        free(w->v);
        w->t = t;
        w->v = v;
        w->capacity = cap;
    }
    w->cursor = w->cursor >= w->begin ? w->cursor - w->begin : 0;
    w->begin = 0;
    w->end = live;
    return 0;
}

static int push(WaveHistory *w, double t, double v)
{
    /* drop what lies more than `keep` behind (with a stencil's margin) */
    while (w->end - w->begin > 8 && w->t[w->begin + 4] < t - w->keep) w->begin++;
    if (w->cursor < w->begin) w->cursor = w->begin;
    if (reserve(w, 1)) return 1;
    w->t[w->end] = t;
    w->v[w->end] = v;
    w->end++;
    return 0;
}

int wave_init(WaveHistory *w, double t_start, double dt, double keep, double v)
{
    int64_t k, first;
    memset(w, 0, sizeof *w);
    /* before the cast: a huge keep / dt would not fit the index (undefined behaviour) */
    if (!(dt > 0) || !(keep >= 0) || !(keep / dt <= WAVE_MAX_SAMPLES)) return 1;
    first = -(int64_t)ceil(keep / dt) - 4;
    w->t0 = t_start;
    w->dt = dt;
    w->keep = keep + 4 * dt;
    if (reserve(w, (size_t)(-first + 1) * 2)) return 1;
    for (k = first; k <= 0; k++)
        if (push(w, grid_time(w, k), v)) return 1;
    w->next_k = 1;
    w->cursor = w->begin;
    return 0;
}

void wave_free(WaveHistory *w)
{
    free(w->t);
    free(w->v);
    memset(w, 0, sizeof *w);
}

double wave_next_time(const WaveHistory *w) { return grid_time(w, w->next_k); }

double wave_last_time(const WaveHistory *w) { return w->t[w->end - 1]; }

int wave_push_next(WaveHistory *w, double v)
{
    if (push(w, grid_time(w, w->next_k), v)) return 1;
    w->next_k++;
    return 0;
}

int wave_push_jump(WaveHistory *w, double t, double left, double right)
{
    double snap = 1e-6 * w->dt; /* masters accumulate t += h: absorb their rounding */
    if (fabs(t - wave_last_time(w)) <= snap) {
        /* the jump sits on the last sample: that sample is its left limit */
        w->v[w->end - 1] = left;
        return push(w, wave_last_time(w), right);
    }
    if (fabs(t - wave_next_time(w)) <= snap) {
        if (wave_push_next(w, left)) return 1;
        return push(w, wave_last_time(w), right);
    }
    if (push(w, t, left)) return 1;
    return push(w, t, right);
}

void wave_truncate_after(WaveHistory *w, double t)
{
    while (w->end - w->begin > 1 && w->t[w->end - 1] > t) w->end--;
    if (w->cursor >= w->end) w->cursor = w->end - 1;
    w->next_k = (int64_t)floor((wave_last_time(w) - w->t0) / w->dt + 1e-6) + 1;
}

double wave_at(WaveHistory *w, double s)
{
    size_t i = w->cursor;
    const double *t = w->t, *v = w->v;
    double x0, x1, x2, x3;

    if (s <= t[w->begin]) return v[w->begin];
    if (s >= t[w->end - 1]) return v[w->end - 1];
    if (i < w->begin) i = w->begin;
    while (i + 1 < w->end && t[i + 1] <= s) i++;
    while (i > w->begin && t[i] > s) i--;
    w->cursor = i;
    /* t[i] <= s < t[i+1] */
    if (i > w->begin && i + 2 < w->end && t[i - 1] < t[i] && t[i + 1] < t[i + 2]) {
        double l0, l1, l2, l3;
        x0 = t[i - 1], x1 = t[i], x2 = t[i + 1], x3 = t[i + 2];
        l0 = (s - x1) * (s - x2) * (s - x3) / ((x0 - x1) * (x0 - x2) * (x0 - x3));
        l1 = (s - x0) * (s - x2) * (s - x3) / ((x1 - x0) * (x1 - x2) * (x1 - x3));
        l2 = (s - x0) * (s - x1) * (s - x3) / ((x2 - x0) * (x2 - x1) * (x2 - x3));
        l3 = (s - x0) * (s - x1) * (s - x2) / ((x3 - x0) * (x3 - x1) * (x3 - x2));
        return l0 * v[i - 1] + l1 * v[i] + l2 * v[i + 1] + l3 * v[i + 2];
    }
    /* next to a jump or an end: linear, so nothing rings across the discontinuity */
    x1 = t[i], x2 = t[i + 1];
    return v[i] + (v[i + 1] - v[i]) * (s - x1) / (x2 - x1);
}

int wave_next_jump(const WaveHistory *w, double after, double until, size_t *from, double *tj)
{
    size_t i = *from;
    if (i == WAVE_SEARCH_START || i < w->begin) {
        /* first sample at or after `after`, by bisection */
        size_t lo = w->begin, hi = w->end - 1;
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (w->t[mid] < after) lo = mid + 1;
            else
                hi = mid;
        }
        i = lo > w->begin ? lo - 1 : lo;
    }
    for (; i + 1 < w->end && w->t[i] <= until; i++)
        if (w->t[i + 1] == w->t[i] && w->t[i] > after) {
            *from = i;
            *tj = w->t[i];
            return 1;
        }
    *from = i;
    return 0;
}

void wave_save(const WaveHistory *w, Writer *out)
{
    size_t n = w->end - w->begin;
    put_double(out, w->t0);
    put_double(out, w->dt);
    put_double(out, w->keep);
    put_int(out, w->next_k);
    put_int(out, (int64_t)n);
    put_bytes(out, w->t + w->begin, n * sizeof(double));
    put_bytes(out, w->v + w->begin, n * sizeof(double));
}

int wave_restore(WaveHistory *w, Reader *in)
{
    int64_t n;
    wave_free(w);
    w->t0 = get_double(in);
    w->dt = get_double(in);
    w->keep = get_double(in);
    w->next_k = get_int(in);
    n = get_int(in);
    if (in->failed || n < 1 || (size_t)n > (in->size - in->pos) / (2 * sizeof(double))) {
        in->failed = 1;
        return 1;
    }
    if (reserve(w, (size_t)n)) return 1;
    get_bytes(in, w->t, (size_t)n * sizeof(double));
    get_bytes(in, w->v, (size_t)n * sizeof(double));
    w->begin = 0;
    w->end = (size_t)n;
    w->cursor = 0;
    return in->failed;
}
