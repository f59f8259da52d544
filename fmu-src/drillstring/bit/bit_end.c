/* The bit end shared by the models (bit_end.h). */
#include <math.h>
#include <string.h>

#include "drillstring/bit/bit_end.h"

static double applied(const BitEnd *b, double t, const double *y)
{
    return b->drive->applied_torque(b->model, t, y, 0.0);
}

int bit_end_init(BitEnd *b, Instance *inst, const BitDrive *drive, void *model, double t0, double dt)
{
    b->inst = inst;
    b->drive = drive;
    b->model = model;
    bit_end_read_laws(b, inst);
    b->axial = b->law->axial;
    b->has_stick = b->law->holds_torque || b->friction_law->has_stick;
    b->kroot = b->has_stick ? 2 : 0;
    b->nroots = b->kroot + b->law->nroots;
    b->mode = MODE_FREE;
    b->dir = 0;
    b->contact = b->axial ? CONTACT_OFF : CONTACT_FULL;
    b->iw = b->ith = b->iu = b->iv = -1;
    b->hook_speed = V(inst, hook_speed);
    b->t_hook = t0;
    b->z_hook0 = 0.0;
    return depth_record_init(&b->depth, t0, dt);
}

void bit_end_set_indices(BitEnd *b, int iw, int ith, int iu, int iv)
{
    b->iw = iw, b->ith = ith, b->iu = iu, b->iv = iv;
}

void bit_end_free(BitEnd *b) { depth_record_free(&b->depth); }

void bit_end_rebase_hook(BitEnd *b, double t, double v)
{
    b->z_hook0 = bit_end_hook_depth(b, t);
    b->t_hook = t;
    b->hook_speed = v;
}

BitLoad bit_end_load(BitEnd *b, double t, const double *y)
{
    BitLoad L;
    L.e = b->axial ? b->law->engagement(&b->rock, &b->depth, y[b->iu], bit_end_depth(b, t, y), y[b->ith]) : 0.0;
    L.w = b->mode == MODE_STICK ? 0.0 : y[b->iw];
    L.v = bit_end_velocity(b, y);
    /* a law that does not move the bit imposes the WOB (no call on the hot path) */
    L.wob = b->axial ? b->law->wob(&b->rock, b->contact, &L) : b->rock.wob0;
    return L;
}

int bit_end_carries_no_torque(const BitEnd *b)
{
    return !b->axial && !b->law->holds_torque && (b->rock.wob0 == 0 || b->friction_law == &NO_FRICTION_LAW);
}

double bit_end_static_torque(const BitEnd *b, const BitLoad *L)
{
    if (b->law->holds_torque) return b->law->torque(&b->rock, b->contact, L);
    return b->friction_law->static_torque(&b->friction, L->wob);
}

/* the torque opposing a bit sliding at speed >= 0 */
static double slip_torque(const BitEnd *b, const BitLoad *L, double speed)
{
    if (b->law->holds_torque) return b->law->torque(&b->rock, b->contact, L);
    return b->friction_law->slip_torque(&b->friction, L->wob, speed);
}

double bit_end_torque(BitEnd *b, double t, const double *y, const BitLoad *L)
{
    switch (b->mode) {
    case MODE_STICK: return applied(b, t, y);
    case MODE_SLIP: return b->dir * slip_torque(b, L, fabs(L->w));
    case MODE_FREE: break;
    }
    return b->friction_law->smooth_torque(&b->friction, L->wob, L->w, NULL);
}

double bit_end_steady_torque(const BitEnd *b, const BitLoad *L, double omega)
{
    if (b->has_stick) return (omega >= 0 ? 1 : -1) * slip_torque(b, L, fabs(omega));
    return b->friction_law->smooth_torque(&b->friction, L->wob, omega, NULL);
}

static void roots(BitEnd *b, double t, const double *y, double *g)
{
    BitLoad L = bit_end_load(b, t, y);
    if (b->has_stick) {
        if (b->mode == MODE_STICK) {
            double Tab = applied(b, t, y), Ts = bit_end_static_torque(b, &L);
            g[0] = Tab - Ts;
            g[1] = -Tab - Ts;
        } else {
            g[0] = b->dir * L.w - b->friction.band;
            g[1] = b->dir * L.w + b->friction.band;
        }
    }
    if (b->law->nroots) b->law->roots(&b->rock, &L, g + b->kroot);
}

int bit_end_root_functions(double t, const double *y, double *g, void *bit_end)
{
    roots((BitEnd *)bit_end, t, y, g);
    return 0;
}

void bit_end_root_directions(const BitEnd *b, int *dir)
{
    if (b->has_stick) dir[0] = dir[1] = b->mode == MODE_STICK ? 1 : -1;
    if (b->law->nroots) b->law->root_directions(&b->rock, b->contact, dir + b->kroot);
}

int bit_end_set_root_directions(const BitEnd *b, Integrator *loop)
{
    int dir[BIT_END_MAX_ROOTS] = {0};
    if (b->nroots == 0) return 0;
    bit_end_root_directions(b, dir);
    return integrator_set_root_directions(loop, dir);
}

static const char *mode_name(const BitEnd *b)
{
    return b->mode == MODE_STICK  ? "stick"
           : b->mode == MODE_SLIP ? (b->dir > 0 ? "slip forward" : "slip backward")
                                  : "free";
}

static const char *contact_name(Contact c)
{
    c = CONTACT_ENGAGEMENT(c);
    return c == CONTACT_OFF ? "off bottom" : c == CONTACT_PARTIAL ? "partial contact" : "in contact";
}

/* the static torque on the bit at rest at (t, y) */
static double static_torque_at_rest(BitEnd *b, double t, const double *y)
{
    BitMode mode = b->mode;
    BitLoad L;
    b->mode = MODE_STICK;
    L = bit_end_load(b, t, y);
    b->mode = mode;
    return bit_end_static_torque(b, &L);
}

/* log what changed since before at (t, y): the applied and static torque of the new mode */
static void log_changes(BitEnd *b, double t, const double *y, BitMode mode, int dir, Contact contact)
{
    if (b->mode != mode || b->dir != dir)
        instance_log(b->inst, fmi2OK, LOG_EVENTS, "t = %.9g s: bit %s -> %s (applied torque %.6g N.m, static %.6g N.m)",
                     t, mode == MODE_STICK ? "stick" : "slip", mode_name(b), applied(b, t, y),
                     static_torque_at_rest(b, t, y));
    if (CONTACT_ENGAGEMENT(b->contact) != CONTACT_ENGAGEMENT(contact))
        instance_log(b->inst, fmi2OK, LOG_EVENTS, "t = %.9g s: bit %s -> %s", t, contact_name(contact),
                     contact_name(b->contact));
}

void bit_end_settle(BitEnd *b, double t, const double *y)
{
    double Tab = applied(b, t, y), Ts = static_torque_at_rest(b, t, y);
    if (fabs(Tab) <= Ts) {
        b->mode = MODE_STICK;
    } else {
        b->mode = MODE_SLIP;
        b->dir = Tab > 0 ? 1 : -1;
    }
}

/* no re-test: the root's rounding could read as "still stuck" and loop */
static void slide_towards_applied(BitEnd *b, double t, const double *y)
{
    b->mode = MODE_SLIP;
    b->dir = applied(b, t, y) > 0 ? 1 : -1;
}

void bit_end_break_away(BitEnd *b, double t, const double *y)
{
    BitMode mode = b->mode;
    int dir = b->dir;
    slide_towards_applied(b, t, y);
    log_changes(b, t, y, mode, dir, b->contact);
}

void bit_end_handle_root(BitEnd *b, double t, double *y, const int *info)
{
    BitMode mode = b->mode;
    int dir = b->dir;
    Contact contact = b->contact;
    if (b->law->nroots) b->contact = b->law->after_root(&b->rock, b->contact, info + b->kroot);
    if (b->has_stick && (info[0] || info[1])) {
        y[b->iw] = 0.0; /* slipping: entered the band, the bit counts as at rest; stuck: it is at rest */
        if (mode == MODE_STICK) slide_towards_applied(b, t, y);
        else
            bit_end_settle(b, t, y);
    }
    log_changes(b, t, y, mode, dir, contact);
}

static Contact contact_of(const BitEnd *b, const BitLoad *L, double load)
{
    if (b->law->contact_of) return b->law->contact_of(&b->rock, L, load);
    return law_engaged(L, load) ? CONTACT_FULL : CONTACT_OFF;
}

void bit_end_start(BitEnd *b, double t, const double *y, int at_rest)
{
    if (at_rest && b->axial) {
        BitLoad L;
        L.e = b->law->engagement(&b->rock, &b->depth, y[b->iu], bit_end_depth(b, t, y), y[b->ith]);
        L.w = 0.0, L.v = 0.0, L.wob = 0.0;
        b->contact = contact_of(b, &L, b->rock.wob0);
    }
    if (b->has_stick && b->mode == MODE_FREE) bit_end_settle(b, t, y);
}

void bit_end_resume_events(BitEnd *b, double t, double *y)
{
    BitMode mode = b->mode;
    int dir = b->dir;
    if (!b->has_stick) return;
    if (fabs(y[b->iw]) >= b->friction.band) {
        b->mode = MODE_SLIP;
        b->dir = y[b->iw] > 0 ? 1 : -1;
    } else {
        y[b->iw] = 0.0;
        bit_end_settle(b, t, y);
    }
    log_changes(b, t, y, mode, dir, b->contact);
}

void bit_end_restart(BitEnd *b, double t, const double *y)
{
    if (b->axial) {
        BitLoad L = bit_end_load(b, t, y);
        Contact c = contact_of(b, &L, b->drive->axial_load(b->model, t, y));
        if (L.e != 0) b->contact = c;
    }
    if (b->mode == MODE_STICK) bit_end_settle(b, t, y);
}

double bit_end_stop_time(const BitEnd *b, double ts, const double *y)
{
    double w, room;
    if (!b->law->room) return HUGE_VAL;
    w = fmax(fabs(y[b->iw]), 1.0);
    room = b->law->room(&b->rock, &b->depth, y[b->ith]);
    return ts + fmax(0.25 * room / w, 1e-6);
}

int bit_end_steady(BitEnd *b, double omega, int hook_holds_load, double hook_damping, BitLoad *L)
{
    Contact mode;
    if (!b->axial || !b->law->steady(&b->rock, omega, b->hook_speed, hook_holds_load, hook_damping, L, &mode)) return 0;
    b->contact = mode;
    return 1;
}

int bit_end_laws_differ(const BitEnd *b, const Instance *inst)
{
    BitRock r;
    Friction f;
    friction_law_read(&f, inst);
    bit_rock_law_read(&r, inst);
    return memcmp(&f, &b->friction, sizeof f) != 0 || memcmp(&r, &b->rock, sizeof r) != 0;
}

void bit_end_read_laws(BitEnd *b, const Instance *inst)
{
    b->friction_law = friction_law_read(&b->friction, inst);
    b->law = bit_rock_law_read(&b->rock, inst);
}

void bit_end_outputs(BitEnd *b, double t, const double *y)
{
    Instance *inst = b->inst;
    BitLoad L = bit_end_load(b, t, y);
    double x = bit_end_depth(b, t, y), phi = y[b->ith];
    int off = CONTACT_ENGAGEMENT(b->contact) == CONTACT_OFF;
    V(inst, bit_speed) = L.w;
    V(inst, bit_angle) = phi;
    V(inst, tob) = bit_end_torque(b, t, y, &L);
    V(inst, rop) = L.v;
    /* a mode ends at a root: just before it the mode's force may be a rounding below 0 */
    V(inst, wob) = fmax(L.wob, 0.0);
    V(inst, stuck) = b->mode == MODE_STICK;
    V(inst, bit_depth) = x;
    V(inst, depth_of_cut) = b->law->depth_of_cut ? b->law->depth_of_cut(&b->rock, b->contact, &L)
                                                 : depth_record_advance(&b->depth, x, phi);
    V(inst, bit_bounce) = b->axial && (off || !(L.wob > 0));
}

void bit_end_log_statistics(const BitEnd *b, Integrator *loop, const char *model)
{
    integrator_log_statistics(loop, model);
    depth_record_log_statistics(b->inst, &b->depth, model);
}

void bit_end_save(const BitEnd *b, Writer *w)
{
    put_int(w, b->mode);
    put_int(w, b->dir);
    put_int(w, b->contact);
    put_double(w, b->hook_speed);
    put_double(w, b->t_hook);
    put_double(w, b->z_hook0);
    put_bytes(w, &b->friction, sizeof b->friction);
    put_bytes(w, &b->rock, sizeof b->rock);
    depth_record_save(&b->depth, w);
}

int bit_end_restore(BitEnd *b, Reader *r)
{
    b->mode = (BitMode)get_int(r);
    b->dir = (int)get_int(r);
    b->contact = (Contact)get_int(r);
    b->hook_speed = get_double(r);
    b->t_hook = get_double(r);
    b->z_hook0 = get_double(r);
    get_bytes(r, &b->friction, sizeof b->friction);
    get_bytes(r, &b->rock, sizeof b->rock);
    return depth_record_restore(&b->depth, r);
}
