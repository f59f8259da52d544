/* The bit's mode, contact and depth record, as the DLPM and the lumped model keep them. */
#include <math.h>

#include "drillstring/bit/bit_state.h"

#define PI 3.141592653589793

const char *bit_mode_name(const BitState *b)
{
    return b->mode == MODE_STICK ? "stick" : b->mode == MODE_SLIP ? (b->dir > 0 ? "slip forward" : "slip backward")
                                                                   : "free";
}

const char *bit_contact_name(Contact c)
{
    c = CONTACT_ENGAGEMENT(c);
    return c == CONTACT_OFF ? "off bottom" : c == CONTACT_PARTIAL ? "partial contact" : "in contact";
}

void bit_settle(BitState *b, double Tab, double Ts)
{
    if (fabs(Tab) <= Ts) {
        b->mode = MODE_STICK;
    } else {
        b->mode = MODE_SLIP;
        b->dir = Tab > 0 ? 1 : -1;
    }
}

void bit_break_away(BitState *b, double Tab)
{
    b->mode = MODE_SLIP;
    b->dir = Tab > 0 ? 1 : -1;
}

void bit_log_changes(Instance *inst, double t, const BitState *before, const BitState *b, double Tab, double Ts)
{
    if (b->mode != before->mode || b->dir != before->dir)
        instance_log(inst, fmi2OK, LOG_EVENTS, "t = %.9g s: bit %s -> %s (applied torque %.6g N.m, static %.6g N.m)",
                     t, before->mode == MODE_STICK ? "stick" : "slip", bit_mode_name(b), Tab, Ts);
    if (CONTACT_ENGAGEMENT(b->contact) != CONTACT_ENGAGEMENT(before->contact))
        instance_log(inst, fmi2OK, LOG_EVENTS, "t = %.9g s: bit %s -> %s", t, bit_contact_name(before->contact),
                     bit_contact_name(b->contact));
}

void bit_outputs(Instance *inst, const BitState *b, DepthRecord *d, const BitRock *rock, int axial, const BitLoad *L,
                 double x, double phi)
{
    int off = CONTACT_ENGAGEMENT(b->contact) == CONTACT_OFF;
    /* a mode ends at a root: just before it the mode's force may be a rounding below 0 */
    V(inst, wob) = fmax(L->wob, 0.0);
    V(inst, stuck) = b->mode == MODE_STICK;
    V(inst, bit_depth) = x;
    V(inst, depth_of_cut) = rock->law == BitRockLaw_rgd ? (off ? 0.0 : L->e) : depth_record_advance(d, x, phi);
    V(inst, bit_bounce) = axial && (off || !(L->wob > 0));
}

void bit_state_save(const BitState *b, Writer *w)
{
    put_int(w, b->mode);
    put_int(w, b->dir);
    put_int(w, b->contact);
}

void bit_state_restore(BitState *b, Reader *r)
{
    b->mode = (BitMode)get_int(r);
    b->dir = (int)get_int(r);
    b->contact = (Contact)get_int(r);
}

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

int depth_record_seed(DepthRecord *d, double t, double angle, double depth)
{
    return delay_push(&d->surface, t, angle, depth);
}

double depth_record_next_time(const DepthRecord *d) { return d->t0 + (double)d->k * d->dt; }

int depth_record_push(DepthRecord *d, double phi, double x)
{
    if (phi > d->key_max) d->key_max = phi;
    if (delay_push(&d->surface, depth_record_next_time(d), d->key_max, x)) return 1;
    d->k++;
    return 0;
}

double depth_record_cut(DepthRecord *d, const BitRock *rock, double x, double phi)
{
    if (phi - 2 * PI / rock->blades > delay_last_key(&d->surface)) d->late_queries++;
    return rgd_depth_of_cut(rock, &d->surface, x, phi);
}

double depth_record_advance(DepthRecord *d, double x, double phi) { return x - delay_at(&d->surface, phi - 2 * PI); }

double depth_record_room(const DepthRecord *d, const BitRock *rock, double phi)
{
    return delay_last_key(&d->surface) + 2 * PI / rock->blades - phi;
}

void depth_record_log_statistics(Instance *inst, const DepthRecord *d, const char *model)
{
    if (d->late_queries)
        instance_log(inst, fmi2OK, LOG_SOLVER, "%s: %ld depth-of-cut queries reached past the recorded history", model,
                     d->late_queries);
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
