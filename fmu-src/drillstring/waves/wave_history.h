/* The recorded history of one travelling wave, sampled on a uniform time grid with
 * exact jumps (two samples at one time).  A transmission-line model reads the wave
 * that left one end of a section at t - tau to know what arrives at the other end at
 * t: delays are exact, the only approximation is the interpolation between samples. */
#ifndef WAVE_HISTORY_H
#define WAVE_HISTORY_H

#include <stddef.h>
#include <stdint.h>

#include "fmi2/serialize.h"

typedef struct {
    double *t, *v;     /* sample times (non-decreasing) and values */
    size_t begin, end; /* live samples are [begin, end) */
    size_t capacity;
    size_t cursor;  /* where the last query was answered: queries move slowly */
    double t0, dt;  /* grid: t0 + k*dt */
    int64_t next_k; /* the next grid index to record (64 bits: a Windows long overflows in days) */
    double keep;    /* how far back queries may reach [s] */
} WaveHistory;

/* Longest history: keep / dt samples at most (about 130 MB per million samples for the
 * two waves of a line model); a model validates its parameters against it. */
#define WAVE_MAX_SAMPLES 4e6

/* Fill with the constant v for grid times from t_start - keep up to t_start.
 * Fails (returns 1) when keep / dt exceeds WAVE_MAX_SAMPLES or is not a number. */
int wave_init(WaveHistory *w, double t_start, double dt, double keep, double v);
void wave_free(WaveHistory *w);

/* time of the next grid sample to record */
double wave_next_time(const WaveHistory *w);
/* record the next grid sample */
int wave_push_next(WaveHistory *w, double v);
/* record a jump at t (between grid samples): left and right limits */
int wave_push_jump(WaveHistory *w, double t, double left, double right);
/* forget every sample after t (a restart at t) */
void wave_truncate_after(WaveHistory *w, double t);
/* last recorded time */
double wave_last_time(const WaveHistory *w);
/* pointer-free copy of the whole history */
void wave_save(const WaveHistory *w, Writer *out);
int wave_restore(WaveHistory *w, Reader *in);
/* the wave at time s (cubic between smooth samples, linear next to jumps) */
double wave_at(WaveHistory *w, double s);
/* The first jump at a time in (after, until]: 1 and its time in *tj, or 0.  *from
 * carries the search on (WAVE_SEARCH_START the first time): calls move forward. */
#define WAVE_SEARCH_START ((size_t)-1)
int wave_next_jump(const WaveHistory *w, double after, double until, size_t *from, double *tj);

#endif
