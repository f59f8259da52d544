/* The bit's depth by angle (depth_record.h). */
#include <math.h>

#include "drillstring/bit/depth_record.h"
#include "drillstring/constants.h"

int depth_record_init(DepthRecord *d, double t0, double dt)
{
    d->t0 = t0;
    d->dt = dt;
    d->k = 1;
    d->key_max = 0.0;
    d->late_queries = 0;
    return delay_init(&d->surface, 2 * PI + 1.0);
}

void depth_record_free(DepthRecord *d) { delay_free(&d->surface); }

int depth_record_seed(DepthRecord *d, double omega, double x0, double v)
{
    double dphi = omega * d->dt;
    long j, count;
    if (!(omega > 0)) return delay_push(&d->surface, d->t0, 0.0, x0);
    count = (long)ceil((d->surface.span + 1.0) / dphi) + 4;
    for (j = -count; j <= 0; j++)
        if (delay_push(&d->surface, d->t0 + (double)j * d->dt, (double)j * dphi, x0 + v * (double)j * d->dt)) return 1;
    return 0;
}

double depth_record_next_time(const DepthRecord *d) { return d->t0 + (double)d->k * d->dt; }

int depth_record_push(DepthRecord *d, double phi, double x)
{
    if (phi > d->key_max) d->key_max = phi;
    if (delay_push(&d->surface, depth_record_next_time(d), d->key_max, x)) return 1;
    d->k++;
    return 0;
}

double depth_record_at(DepthRecord *d, double phi)
{
    if (phi > delay_last_key(&d->surface)) d->late_queries++;
    return delay_at(&d->surface, phi);
}

double depth_record_last_angle(const DepthRecord *d) { return delay_last_key(&d->surface); }

double depth_record_advance(DepthRecord *d, double x, double phi) { return x - delay_at(&d->surface, phi - 2 * PI); }

void depth_record_log_statistics(Instance *inst, const DepthRecord *d, const char *model)
{
    if (d->late_queries)
        instance_log(inst, fmi2OK, LOG_SOLVER, "%s: %lld depth-of-cut queries reached past the recorded history", model,
                     (long long)d->late_queries);
}

void depth_record_save(const DepthRecord *d, Writer *w)
{
    put_int(w, d->k);
    put_double(w, d->key_max);
    delay_save(&d->surface, w);
}

int depth_record_restore(DepthRecord *d, Reader *r)
{
    d->k = get_int(r);
    d->key_max = get_double(r);
    return delay_restore(&d->surface, r) || r->failed;
}
