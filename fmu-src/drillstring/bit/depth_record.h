/* The depth of the bit by the largest bit angle it has reached, sampled on the
 * grid t0 + k dt: rgd reads the depth one blade passage back from it (a
 * state-dependent delay), every law reports the advance over the last revolution
 * (depth_of_cut) from it.  The samples before t0 of a steady start are seeded. */
#ifndef DEPTH_RECORD_H
#define DEPTH_RECORD_H

#include "drillstring/waves/delay_buffer.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"

typedef struct {
    DelayBuffer surface;
    double t0, dt;
    int64_t k;            /* grid index of the next sample */
    double key_max;       /* the largest bit angle recorded */
    int64_t late_queries; /* reads past the record (diagnostics) */
} DepthRecord;

/* enough history for one revolution back, plus margin for the interpolation */
int depth_record_init(DepthRecord *d, double t0, double dt);
void depth_record_free(DepthRecord *d);
/* The surface a start at t0 has cut: flat at depth x0 (omega <= 0), or the helix of
 * steady drilling at bit speed omega > 0 and rate of penetration v through x0. */
int depth_record_seed(DepthRecord *d, double omega, double x0, double v);
double depth_record_next_time(const DepthRecord *d);
/* the sample at depth_record_next_time(d) of a bit at angle phi and depth x */
int depth_record_push(DepthRecord *d, double phi, double x);
/* the depth where the bit was at angle phi (counts reads past the record) */
double depth_record_at(DepthRecord *d, double phi);
/* the largest angle recorded */
double depth_record_last_angle(const DepthRecord *d);
/* the depth advanced over the last revolution by a bit at angle phi and depth x */
double depth_record_advance(DepthRecord *d, double x, double phi);
/* logSolver: the late reads, if any */
void depth_record_log_statistics(Instance *inst, const DepthRecord *d, const char *model);
void depth_record_save(const DepthRecord *d, Writer *w);
int depth_record_restore(DepthRecord *d, Reader *r);

#endif
