#include <stdlib.h>
#include <string.h>

#include "drillstring/waves/delay_buffer.h"

static int reserve(DelayBuffer *b, size_t extra)
{
    size_t live = b->end - b->begin;
    if (b->end + extra <= b->capacity) return 0;
    if (b->begin > 0 && live + extra <= b->capacity) {
        /* compact: the front holds samples nobody can query any more */
        memmove(b->t, b->t + b->begin, live * sizeof(double));
        memmove(b->key, b->key + b->begin, live * sizeof(double));
        memmove(b->value, b->value + b->begin, live * sizeof(double));
    } else {
        size_t cap = 2 * (live + extra) + 16;
        double *t = (double *)malloc(cap * sizeof(double));
        double *k = (double *)malloc(cap * sizeof(double));
        double *v = (double *)malloc(cap * sizeof(double));
        if (!t || !k || !v) {
            free(t);
            free(k);
            free(v);
            return 1;
        }
        if (live) {
            memcpy(t, b->t + b->begin, live * sizeof(double));
            memcpy(k, b->key + b->begin, live * sizeof(double));
            memcpy(v, b->value + b->begin, live * sizeof(double));
        }
        free(b->t);
        free(b->key);
        free(b->value);
        b->t = t;
        b->key = k;
        b->value = v;
        b->capacity = cap;
    }
    b->cursor = b->cursor >= b->begin ? b->cursor - b->begin : 0;
    b->begin = 0;
    b->end = live;
    return 0;
}

int delay_init(DelayBuffer *b, double span)
{
    memset(b, 0, sizeof *b);
    b->span = span;
    return reserve(b, 64);
}

void delay_free(DelayBuffer *b)
{
    free(b->t);
    free(b->key);
    free(b->value);
    memset(b, 0, sizeof *b);
}

size_t delay_count(const DelayBuffer *b) { return b->end - b->begin; }

double delay_last_key(const DelayBuffer *b) { return b->key[b->end - 1]; }

double delay_last_time(const DelayBuffer *b) { return b->t[b->end - 1]; }

int delay_push(DelayBuffer *b, double t, double key, double value)
{
    size_t n = b->end - b->begin;
    if (n > 0 && key < b->key[b->end - 1]) key = b->key[b->end - 1];
    /* a key standing still: keep its first sample, overwrite the latest */
    if (n >= 2 && key == b->key[b->end - 1] && key == b->key[b->end - 2]) {
        b->t[b->end - 1] = t;
        b->value[b->end - 1] = value;
        return 0;
    }
    /* drop what lies more than span behind (with a stencil's margin) */
    while (b->end - b->begin > 8 && b->key[b->begin + 4] < key - b->span) b->begin++;
    if (b->cursor < b->begin) b->cursor = b->begin;
    if (reserve(b, 1)) return 1;
    b->t[b->end] = t;
    b->key[b->end] = key;
    b->value[b->end] = value;
    b->end++;
    return 0;
}

double delay_at(DelayBuffer *b, double s)
{
    size_t i = b->cursor;
    const double *k = b->key, *v = b->value;
    if (b->end == b->begin) return 0.0;
    if (s < k[b->begin]) return v[b->begin];
    if (s >= k[b->end - 1]) return v[b->end - 1];
    if (i < b->begin) i = b->begin;
    if (i >= b->end) i = b->end - 1;
    /* i: the last sample with k[i] <= s, so k[i] < k[i+1] */
    while (i + 1 < b->end && k[i + 1] <= s) i++;
    while (i > b->begin && k[i] > s) i--;
    b->cursor = i;
    if (i > b->begin && i + 2 < b->end && k[i - 1] < k[i] && k[i + 1] < k[i + 2]) {
        double x0 = k[i - 1], x1 = k[i], x2 = k[i + 1], x3 = k[i + 2];
        double l0 = (s - x1) * (s - x2) * (s - x3) / ((x0 - x1) * (x0 - x2) * (x0 - x3));
        double l1 = (s - x0) * (s - x2) * (s - x3) / ((x1 - x0) * (x1 - x2) * (x1 - x3));
        double l2 = (s - x0) * (s - x1) * (s - x3) / ((x2 - x0) * (x2 - x1) * (x2 - x3));
        double l3 = (s - x0) * (s - x1) * (s - x2) / ((x3 - x0) * (x3 - x1) * (x3 - x2));
        return l0 * v[i - 1] + l1 * v[i] + l2 * v[i + 1] + l3 * v[i + 2];
    }
    return v[i] + (v[i + 1] - v[i]) * (s - k[i]) / (k[i + 1] - k[i]);
}

void delay_save(const DelayBuffer *b, Writer *out)
{
    size_t n = b->end - b->begin;
    put_double(out, b->span);
    put_int(out, (int64_t)n);
    put_bytes(out, b->t + b->begin, n * sizeof(double));
    put_bytes(out, b->key + b->begin, n * sizeof(double));
    put_bytes(out, b->value + b->begin, n * sizeof(double));
}

int delay_restore(DelayBuffer *b, Reader *in)
{
    int64_t n;
    double span = get_double(in);
    n = get_int(in);
    if (in->failed || n < 0 || (size_t)n > (in->size - in->pos) / (3 * sizeof(double))) {
        in->failed = 1;
        return 1;
    }
    delay_free(b);
    if (delay_init(b, span) || reserve(b, (size_t)n)) return 1;
    get_bytes(in, b->t, (size_t)n * sizeof(double));
    get_bytes(in, b->key, (size_t)n * sizeof(double));
    get_bytes(in, b->value, (size_t)n * sizeof(double));
    b->begin = 0;
    b->end = (size_t)n;
    b->cursor = 0;
    return in->failed;
}
