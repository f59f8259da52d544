/* A history keyed by a non-decreasing quantity (the bit's angle), for
 * state-dependent delays: "the bit's axial position when it was one blade passage
 * behind where it is now".  Samples are (time, key, value); the key never
 * decreases (the caller records the largest angle reached so far), a key that
 * stands still (a stuck bit) keeps its first and its latest sample, so a query at
 * that key returns the latest value. */
#ifndef DELAY_BUFFER_H
#define DELAY_BUFFER_H

#include <stddef.h>

#include "fmi2/serialize.h"

typedef struct {
    double *t, *key, *value;
    size_t begin, end; /* live samples are [begin, end) */
    size_t capacity;
    size_t cursor; /* where the last query was answered: queries move slowly */
    double span;   /* how far behind the last key queries may reach */
} DelayBuffer;

/* Empty buffer that keeps keys down to (last key - span). */
int delay_init(DelayBuffer *b, double span);
void delay_free(DelayBuffer *b);
/* append a sample; key must not be smaller than the last key */
int delay_push(DelayBuffer *b, double t, double key, double value);
size_t delay_count(const DelayBuffer *b);
double delay_last_key(const DelayBuffer *b);
double delay_last_time(const DelayBuffer *b);
/* the latest value recorded at key (cubic between distinct keys, linear next to a
 * key that stood still, clamped to the first/last value outside the record) */
double delay_at(DelayBuffer *b, double key);
/* pointer-free copy */
void delay_save(const DelayBuffer *b, Writer *out);
int delay_restore(DelayBuffer *b, Reader *in);

#endif
