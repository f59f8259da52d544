/* Lumped drillstring (string_model = lumped): a torsional chain of up to 8 discs and,
 * for the axial bit-rock laws, one axial bit mass (docs/theory/lumped.md).
 *
 * Torsion: discs 1..N (inertias lumped_inertia_i; the chain ends at the first
 * zero), springs lumped_stiffness_i and dampers lumped_damping_i between disc i
 * and i+1, dampers lumped_ground_damping_i to ground.  Disc 1 is the drive: in
 * speed mode its speed is drive_speed (its angle is exact for held inputs), in
 * torque mode drive_torque acts on it.  The bit is disc N.  The defaults are the
 * Navarro-Lopez 4-DOF system; three discs with the first one speed-driven are the
 * torsion of the 3-DOF paper.
 *
 * Axial (bit_rock_law formation_contact or rgd): the bit mass M hangs from the
 * hook through a spring k and damper c (axial_mass, axial_stiffness,
 * axial_damping); the hook moves down at hook_speed V.  Measured from the static
 * state in which the bit carries the nominal WOB W0 = wob_setpoint,
 *
 *     M x'' = W0 + k (z - x) + c (V - x') - W,        z' = V,
 *
 * so k = c = 0 is a hook that holds a constant load (W0 reaches the bit mass
 * unchanged, the rate of penetration follows from the law).  The state carries
 * u = x - z, small where x and z grow without bound.  With imposed_wob the string
 * is axially rigid: the bit follows the hook and W = W0.
 *
 * Wall friction (laws/wall_friction.h, Aarsnes and Shor): disc i takes a static
 * wall torque Fs_i = lumped_wall_friction_i (the chain has no geometry, so the
 * levels are given, not computed from a well), the dynamic level wall_friction_ratio
 * Fs_i.  Each such disc is stuck (zero speed and acceleration, the wall takes the
 * torque applied to it), sliding in the Karnopp band (|w| < wall_karnopp_band,
 * against Fs_i) or sliding (against the dynamic level); roots like the bit's
 * locate the changes: a stuck disc breaks away when the applied torque reaches
 * Fs_i, a sliding one entering the band comes to rest (its kinetic energy, at
 * most J band^2 / 2, counts as wall work) and settles, one in the band leaving it
 * slides on the dynamic level, one in the band reaching zero speed settles.  Not
 * on disc 1 in speed mode (prescribed) nor on a bit disc whose law sticks.
 *
 * CVODE (Adams) integrates the discs that move and the axial mass; the bit end
 * (bit/bit_end.h) gives the bit's torque, its roots and what happens at them, and
 * the integration loop (solver/integrator.h) restarts the solver there. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/bit/bit_end.h"
#include "drillstring/constants.h"
#include "drillstring/models/model_common.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/integrator.h"

#define MAX_DISCS 8
#define MAX_STATES (2 * MAX_DISCS + 2)

/* the layout of the FMU state save writes (3: the wall discs' modes) */
#define LUMPED_STATE_VERSION 3L

/* a disc's wall friction mode */
typedef enum { WALL_STICK, WALL_BAND, WALL_SLIDE } WallMode;

typedef struct {
    int disc;      /* index in the chain */
    double Fs;     /* static level [N.m] */
    WallMode mode; /* WALL_BAND, WALL_SLIDE: sliding in the direction dir */
    int dir;
    double theta0; /* the disc's angle when its level last changed: work = level x angle since */
} WallDisc;

typedef struct {
    Instance *inst;
    /* chain */
    int n; /* discs */
    double J[MAX_DISCS], k[MAX_DISCS], c[MAX_DISCS], cg[MAX_DISCS];
    int torque_mode;
    int iw[MAX_DISCS], ith[MAX_DISCS]; /* state index of each disc's speed and angle, -1: prescribed */
    /* axial */
    int axial;  /* the bit mass is integrated */
    int iu, iv; /* states u = x - z and v = x' */
    double M, ka, ca;
    BitEnd bit;
    /* wall friction at the discs with a level; its roots follow the bit's */
    int nwall;
    WallDisc wall[MAX_DISCS];
    double wall_ratio, wall_band;
    double wall_work0; /* work against the wall up to the levels' last changes [J] */
    /* inputs held over the step (hook_speed: the bit end's); the top angle is an
     * exact straight line from the last change of its speed */
    HeldInputs held;
    double t_top, theta_top0;
    /* state */
    Integrator loop;
    int nstates;
    double y[MAX_STATES]; /* at the last communication point */
    double t_comm, t0, dt;
} Lumped;

/* ---- kinematics ------------------------------------------------------------------- */

static int bit(const Lumped *m) { return m->n - 1; }

static double disc_speed(const Lumped *m, const double *y, int i)
{
    return m->iw[i] < 0 ? m->held.drive_speed : y[m->iw[i]];
}

static double disc_angle(const Lumped *m, double t, const double *y, int i)
{
    return m->ith[i] < 0 ? m->theta_top0 + m->held.drive_speed * (t - m->t_top) : y[m->ith[i]];
}

/* the force the string presses the bit mass down with */
static double string_force(void *model, double t, const double *y)
{
    const Lumped *m = (const Lumped *)model;
    (void)t;
    return m->bit.rock.wob0 - m->ka * y[m->iu] + m->ca * (m->bit.hook_speed - y[m->iv]);
}

/* torque applied to the bit by everything but the rock, at bit speed w */
static double applied_torque(void *model, double t, const double *y, double w)
{
    const Lumped *m = (const Lumped *)model;
    int b = bit(m);
    double T = -m->cg[b] * w - m->held.mud_torque;
    if (b > 0)
        T += m->k[b - 1] * (disc_angle(m, t, y, b - 1) - disc_angle(m, t, y, b)) +
             m->c[b - 1] * (disc_speed(m, y, b - 1) - w);
    else if (m->torque_mode)
        T += m->held.drive_torque;
    return T;
}

static const BitDrive CHAIN_DRIVE = {applied_torque, string_force};

/* ---- equations ---------------------------------------------------------------------- */

/* the torque on each disc from everything but the wall, the discs' speeds w and
 * the bit's load L */
static void disc_torques(Lumped *m, double t, const double *y, double *w, double *tq, BitLoad *L)
{
    double th[MAX_DISCS];
    int i, b = bit(m);
    for (i = 0; i < m->n; i++) {
        th[i] = disc_angle(m, t, y, i);
        w[i] = disc_speed(m, y, i);
        tq[i] = -m->cg[i] * w[i];
    }
    for (i = 0; i + 1 < m->n; i++) {
        double s = m->k[i] * (th[i] - th[i + 1]) + m->c[i] * (w[i] - w[i + 1]);
        tq[i] -= s;
        tq[i + 1] += s;
    }
    if (m->torque_mode) tq[0] += m->held.drive_torque;
    *L = bit_end_load(&m->bit, t, y);
    tq[b] -= m->held.mud_torque + bit_end_torque(&m->bit, t, y, L);
}

/* the torque the wall takes from wall disc j (signed like the sliding; stuck: the
 * applied torque T, which it holds) */
static double wall_torque_on(const Lumped *m, const WallDisc *d, double T)
{
    switch (d->mode) {
    case WALL_STICK: return T;
    case WALL_BAND: return d->dir * d->Fs;
    case WALL_SLIDE: break;
    }
    return d->dir * m->wall_ratio * d->Fs;
}

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Lumped *m = (Lumped *)user;
    double w[MAX_DISCS], tq[MAX_DISCS];
    BitLoad L;
    int i, j, b = bit(m);
    disc_torques(m, t, y, w, tq, &L);
    for (j = 0; j < m->nwall; j++) tq[m->wall[j].disc] -= wall_torque_on(m, &m->wall[j], tq[m->wall[j].disc]);
    for (i = 0; i < m->n; i++) {
        if (m->iw[i] < 0) continue;
        ydot[m->iw[i]] = tq[i] / m->J[i];
        ydot[m->ith[i]] = w[i];
    }
    if (m->bit.mode == MODE_STICK) {
        ydot[m->iw[b]] = 0.0;
        ydot[m->ith[b]] = 0.0;
    }
    for (j = 0; j < m->nwall; j++)
        if (m->wall[j].mode == WALL_STICK) ydot[m->iw[m->wall[j].disc]] = ydot[m->ith[m->wall[j].disc]] = 0.0;
    if (m->axial) {
        ydot[m->iu] = y[m->iv] - m->bit.hook_speed;
        ydot[m->iv] = (string_force(m, t, y) - L.wob) / m->M;
    }
    return 0;
}

/* ---- wall friction at the discs ------------------------------------------------------ */

/* The roots of wall disc j, two per disc after the bit's: stuck, the applied torque
 * reaching +Fs or -Fs; in the band, the speed leaving it or reaching zero;
 * sliding, the speed entering the band (from either side, as the bit's). */
static int chain_roots(double t, const double *y, double *g, void *user)
{
    Lumped *m = (Lumped *)user;
    double w[MAX_DISCS], tq[MAX_DISCS];
    BitLoad L;
    int j;
    bit_end_root_functions(t, y, g, &m->bit);
    if (!m->nwall) return 0;
    disc_torques(m, t, y, w, tq, &L);
    g += m->bit.nroots;
    for (j = 0; j < m->nwall; j++, g += 2) {
        const WallDisc *d = &m->wall[j];
        double v = d->dir * w[d->disc];
        switch (d->mode) {
        case WALL_STICK: g[0] = tq[d->disc] - d->Fs, g[1] = -tq[d->disc] - d->Fs; break;
        case WALL_BAND: g[0] = v - m->wall_band, g[1] = v; break;
        case WALL_SLIDE: g[0] = v - m->wall_band, g[1] = v + m->wall_band; break;
        }
    }
    return 0;
}

static int chain_root_directions(const Lumped *m, int *dir)
{
    int j;
    bit_end_root_directions(&m->bit, dir);
    dir += m->bit.nroots;
    for (j = 0; j < m->nwall; j++, dir += 2) {
        WallMode mode = m->wall[j].mode;
        dir[0] = mode == WALL_SLIDE ? -1 : 1;
        dir[1] = mode == WALL_STICK ? 1 : -1;
    }
    return m->bit.nroots + 2 * m->nwall;
}

static const char *wall_mode_name(WallMode mode)
{
    return mode == WALL_STICK ? "stuck" : mode == WALL_BAND ? "sliding in the band" : "sliding";
}

/* disc j's level changes at (t, y): the work done on the old one is banked */
static void wall_set_mode(Lumped *m, int j, double t, const double *y, WallMode mode, int dir, double T)
{
    WallDisc *d = &m->wall[j];
    double theta = disc_angle(m, t, y, d->disc);
    if (d->mode == mode && d->dir == dir) return;
    if (d->mode != WALL_STICK) m->wall_work0 += wall_torque_on(m, d, 0.0) * (theta - d->theta0);
    instance_log(m->inst, fmi2OK, LOG_EVENTS,
                 "t = %.9g s: disc %d %s -> %s%s (applied torque %.6g N.m, static wall torque %.6g N.m)", t,
                 d->disc + 1, wall_mode_name(d->mode), wall_mode_name(mode),
                 mode == WALL_STICK ? "" : (dir > 0 ? " forward" : " backward"), T, d->Fs);
    d->mode = mode;
    d->dir = mode == WALL_STICK ? 0 : dir;
    d->theta0 = theta;
}

/* a wall disc at rest at (t, y) with the applied torque T: held if T is within
 * the static level, else sliding towards it in the band */
static void wall_settle(Lumped *m, int j, double t, const double *y, double T)
{
    if (fabs(T) <= m->wall[j].Fs) wall_set_mode(m, j, t, y, WALL_STICK, 0, T);
    else
        wall_set_mode(m, j, t, y, WALL_BAND, T > 0 ? 1 : -1, T);
}

/* the wall roots in info fired at (t, y): zero the speed of a disc coming to rest
 * (its kinetic energy is the wall's), then the new modes from the torques after */
static void wall_handle_root(Lumped *m, double t, double *y, const int *info)
{
    double w[MAX_DISCS], tq[MAX_DISCS];
    BitLoad L;
    int j, rest[MAX_DISCS];
    for (j = 0; j < m->nwall; j++) {
        WallDisc *d = &m->wall[j];
        int iw = m->iw[d->disc];
        rest[j] = (info[2 * j] && d->mode == WALL_SLIDE) || (info[2 * j + 1] && d->mode != WALL_STICK);
        if (rest[j]) {
            m->wall_work0 += 0.5 * m->J[d->disc] * y[iw] * y[iw];
            y[iw] = 0.0;
        }
    }
    disc_torques(m, t, y, w, tq, &L);
    for (j = 0; j < m->nwall; j++) {
        WallDisc *d = &m->wall[j];
        double T = tq[d->disc];
        if (rest[j]) wall_settle(m, j, t, y, T);
        else if (d->mode == WALL_STICK && (info[2 * j] || info[2 * j + 1]))
            /* no re-test: the root's rounding could read as "still stuck" and loop */
            wall_set_mode(m, j, t, y, WALL_BAND, info[2 * j] ? 1 : -1, T);
        else if (d->mode == WALL_BAND && info[2 * j])
            wall_set_mode(m, j, t, y, WALL_SLIDE, d->dir, T);
    }
}

/* a restart at (t, y): stuck discs decide afresh (the torques may have jumped) */
static void wall_restart(Lumped *m, double t, const double *y)
{
    double w[MAX_DISCS], tq[MAX_DISCS];
    BitLoad L;
    int j;
    if (!m->nwall) return;
    disc_torques(m, t, y, w, tq, &L);
    for (j = 0; j < m->nwall; j++)
        if (m->wall[j].mode == WALL_STICK) wall_settle(m, j, t, y, tq[m->wall[j].disc]);
}

/* wall_torque, stuck_length (the number of stuck discs) and wall_work at (t, y) */
static void wall_outputs(Lumped *m, Instance *inst, double t, const double *y)
{
    double w[MAX_DISCS], tq[MAX_DISCS], torque = 0.0, work = m->wall_work0;
    BitLoad L;
    int j, stuck = 0;
    disc_torques(m, t, y, w, tq, &L);
    for (j = 0; j < m->nwall; j++) {
        const WallDisc *d = &m->wall[j];
        torque += wall_torque_on(m, d, tq[d->disc]);
        if (d->mode == WALL_STICK) stuck++;
        else
            work += wall_torque_on(m, d, 0.0) * (disc_angle(m, t, y, d->disc) - d->theta0);
    }
    V(inst, wall_torque) = torque;
    V(inst, stuck_length) = stuck;
    V(inst, wall_work) = work;
}

/* ---- the integration loop's hooks --------------------------------------------------- */

static int mode_settings(void *model)
{
    Lumped *m = (Lumped *)model;
    int dir[BIT_END_MAX_ROOTS + 2 * MAX_DISCS] = {0};
    if (!m->nwall) return bit_end_set_root_directions(&m->bit, &m->loop);
    chain_root_directions(m, dir);
    return integrator_set_root_directions(&m->loop, dir);
}

/* Record the depth on its grid up to t_limit from the dense output (valid over
 * the solver's last step: called before every step that would move it on). */
static int record_to(Lumped *m, double t_limit)
{
    for (;;) {
        double s = depth_record_next_time(&m->bit.depth);
        const double *y;
        if (s > t_limit) return 0;
        if (!(y = integrator_state_at(&m->loop, s)) ||
            depth_record_push(&m->bit.depth, disc_angle(m, s, y, bit(m)), bit_end_depth(&m->bit, s, y)))
            return 1;
    }
}

static int record(void *model, double t_known, double t_end)
{
    return record_to((Lumped *)model, fmin(t_known, t_end));
}

static int handle_root(void *model, double t, double *y, const int *info)
{
    Lumped *m = (Lumped *)model;
    bit_end_handle_root(&m->bit, t, y, info);
    if (m->nwall) wall_handle_root(m, t, y, info + m->bit.nroots);
    return integrator_restart(&m->loop, t, y);
}

static double stop_time(void *model, double ts, const double *y_solver)
{
    return bit_end_stop_time(&((Lumped *)model)->bit, ts, y_solver);
}

static const IntegratorHooks CHAIN_HOOKS = {record, handle_root, mode_settings, stop_time, NULL};

/* ---- stepping ----------------------------------------------------------------------- */

static int inputs_differ(const Lumped *m, const Instance *inst)
{
    return (!m->torque_mode && m->held.drive_speed != V(inst, drive_speed)) ||
           (m->torque_mode && m->held.drive_torque != V(inst, drive_torque)) ||
           m->held.mud_torque != V(inst, mud_torque) || m->bit.hook_speed != V(inst, hook_speed) ||
           bit_end_laws_differ(&m->bit, inst);
}

static int restart_at_comm_point(Lumped *m)
{
    bit_end_restart(&m->bit, m->t_comm, m->y);
    wall_restart(m, m->t_comm, m->y);
    return integrator_restart(&m->loop, m->t_comm, m->y);
}

/* new held inputs from t_comm on: the lines of the top angle and hook position
 * restart there */
static void take_inputs(Lumped *m, const Instance *inst)
{
    double t = m->t_comm;
    m->theta_top0 = m->theta_top0 + m->held.drive_speed * (t - m->t_top);
    m->t_top = t;
    bit_end_rebase_hook(&m->bit, t, V(inst, hook_speed));
    if (!m->torque_mode) m->held.drive_speed = V(inst, drive_speed);
    m->held.drive_torque = V(inst, drive_torque);
    m->held.mud_torque = V(inst, mud_torque);
    bit_end_read_laws(&m->bit, inst);
}

static void fill_outputs(Lumped *m, Instance *inst, double t)
{
    const double *y = m->y;
    V(inst, surface_speed) = disc_speed(m, y, 0);
    V(inst, surface_torque) = m->n > 1 ? m->k[0] * (disc_angle(m, t, y, 0) - disc_angle(m, t, y, 1)) +
                                             m->c[0] * (disc_speed(m, y, 0) - disc_speed(m, y, 1))
                                       : m->held.drive_torque;
    V(inst, twist) = disc_angle(m, t, y, 0) - y[m->ith[bit(m)]];
    V(inst, hook_load) = m->M * GRAVITY - (m->axial ? string_force(m, t, y) : m->bit.rock.wob0);
    bit_end_outputs(&m->bit, t, y);
    if (m->nwall) wall_outputs(m, inst, t, y);
}

static int lumped_step(Instance *inst, void *model, double t_end)
{
    Lumped *m = (Lumped *)model;
    const double *y;
    integrator_begin_step(&m->loop, t_end - m->t_comm);
    if (inst->inputs_changed && inputs_differ(m, inst)) {
        /* what the solver computed past t_comm assumed the old inputs */
        if (record_to(m, m->t_comm)) return 1;
        take_inputs(m, inst);
        if (restart_at_comm_point(m)) return 1;
    } else if (record_to(m, fmin(integrator_known_time(&m->loop), t_end))) {
        return 1;
    }
    if (integrator_advance(&m->loop, t_end, t_end) || !(y = integrator_state_at(&m->loop, t_end))) return 1;
    memcpy(m->y, y, sizeof(double) * (size_t)m->nstates);
    m->t_comm = t_end;
    fill_outputs(m, inst, t_end);
    return 0;
}

/* ---- energy ------------------------------------------------------------------------- */

/* Kinetic and strain energy of the discs that move and of the axial mass, the
 * axial strain counted from the static state (so the audit's axial input power is
 * (F - W0) V + W0 x': the hook's dynamic load at the hook speed and the nominal
 * WOB following the bit). */
static double stored_energy(void *model)
{
    Lumped *m = (Lumped *)model;
    const double *y = m->y;
    double e = 0.0, t = m->t_comm;
    int i;
    for (i = 0; i < m->n; i++)
        if (m->iw[i] >= 0) e += 0.5 * m->J[i] * y[m->iw[i]] * y[m->iw[i]];
    for (i = 0; i + 1 < m->n; i++) {
        double d = disc_angle(m, t, y, i) - disc_angle(m, t, y, i + 1);
        e += 0.5 * m->k[i] * d * d;
    }
    if (m->axial) e += 0.5 * m->M * y[m->iv] * y[m->iv] + 0.5 * m->ka * y[m->iu] * y[m->iu];
    return e;
}

static int lumped_lazy_output(Instance *inst, void *model, unsigned int vr, double *value)
{
    (void)inst;
    return string_energy_output(vr, stored_energy, model, value);
}

/* ---- FMU state ---------------------------------------------------------------------- */

static int lumped_save(Instance *inst, void *model, Writer *w)
{
    Lumped *m = (Lumped *)model;
    int i;
    (void)inst;
    /* record what the solver holds up to the communication point and restart
     * there, as a restored copy will */
    if (record_to(m, fmin(integrator_known_time(&m->loop), m->t_comm)) || restart_at_comm_point(m)) return 1;
    model_state_put_head(w, LUMPED_STATE_VERSION, m->t_comm, m->y, MAX_STATES, &m->held);
    put_double(w, m->t_top);
    put_double(w, m->theta_top0);
    bit_end_save(&m->bit, w);
    put_int(w, m->nwall);
    for (i = 0; i < m->nwall; i++) {
        put_int(w, m->wall[i].mode);
        put_int(w, m->wall[i].dir);
        put_double(w, m->wall[i].theta0);
    }
    put_double(w, m->wall_work0);
    return w->failed;
}

static int lumped_restore(Instance *inst, void *model, Reader *r)
{
    Lumped *m = (Lumped *)model;
    int i;
    if (model_state_get_head(inst, r, "lumped", LUMPED_STATE_VERSION, &m->t_comm, m->y, MAX_STATES, &m->held)) return 1;
    m->t_top = get_double(r);
    m->theta_top0 = get_double(r);
    if (bit_end_restore(&m->bit, r)) return 1;
    if (get_int(r) != m->nwall) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "lumped: the state was saved with another number of wall friction discs than %d", m->nwall);
        return 1;
    }
    for (i = 0; i < m->nwall; i++) {
        int64_t mode = get_int(r), dir = get_int(r);
        if (mode < WALL_STICK || mode > WALL_SLIDE || dir < -1 || dir > 1) r->failed = 1;
        m->wall[i].mode = (WallMode)mode;
        m->wall[i].dir = (int)dir;
        m->wall[i].theta0 = get_double(r);
    }
    m->wall_work0 = get_double(r);
    if (r->failed) return 1;
    return restart_at_comm_point(m);
}

/* ---- set-up ------------------------------------------------------------------------- */

static int chain_length(const Instance *inst)
{
    int n = 0;
    while (n < MAX_DISCS && inst->values[VR_lumped_inertia_1 + n] > 0) n++;
    return n;
}

/* the wall levels: not on a prescribed disc, nor on a bit disc that sticks by its
 * own law (two stick-slip laws on one disc), and a Karnopp band to stick in */
static int wall_discs_validate(Instance *inst, int n, int speed_mode)
{
    Friction f;
    BitRock r;
    int bad = 0, any = 0, i;
    int bit_sticks = friction_law_read(&f, inst)->has_stick || bit_rock_law_read(&r, inst)->holds_torque;
    for (i = 0; i < n; i++) {
        double Fs = inst->values[VR_lumped_wall_friction_1 + i];
        bad |= instance_require(inst, isfinite(Fs), "lumped_wall_friction_%d = %g N.m: must be finite", i + 1, Fs);
        if (!(Fs > 0)) continue;
        any = 1;
        if (i == 0 && speed_mode)
            bad |= instance_require(inst, 0,
                                    "lumped_wall_friction_1 = %g N.m: must be 0 with drive_mode = speed (disc 1's "
                                    "speed is prescribed; put the wall friction on discs 2..%d)",
                                    Fs, n - 1);
        else if (i == n - 1 && bit_sticks)
            bad |= instance_require(
                inst, 0,
                "lumped_wall_friction_%d = %g N.m: must be 0 on the bit disc (disc %d) while the bit "
                "law holds the bit at rest (friction_law karnopp_stribeck or bit_rock_law rgd); put "
                "the wall friction on the discs above",
                i + 1, Fs, n);
    }
    if (any)
        bad |= instance_require(inst, V(inst, wall_karnopp_band) > 0,
                                "wall_karnopp_band = %g rad/s: must be > 0 with lumped_wall_friction_i > 0",
                                V(inst, wall_karnopp_band));
    return bad;
}

static int lumped_validate(Instance *inst)
{
    int bad = 0, n = chain_length(inst), i;
    int speed_mode = V(inst, drive_mode) == DriveMode_speed;
    bad |= instance_require(inst, n >= (speed_mode ? 2 : 1),
                            "lumped_inertia_%d = %g kg.m2: the chain needs %s (the first zero inertia ends it)", n + 1,
                            n < MAX_DISCS ? inst->values[VR_lumped_inertia_1 + n] : 0.0,
                            speed_mode ? "a driven disc and a bit disc in speed mode" : "at least one disc");
    for (i = 0; i + 1 < n; i++)
        bad |= instance_require(inst, inst->values[VR_lumped_stiffness_1 + i] > 0,
                                "lumped_stiffness_%d = %g N.m/rad: must be > 0 between discs %d and %d of the chain",
                                i + 1, inst->values[VR_lumped_stiffness_1 + i], i + 1, i + 2);
    bad |= laws_validate(inst, "lumped", 1);
    bad |= wall_discs_validate(inst, n, speed_mode);
    bad |= model_tolerance_validate(inst);
    return bad;
}

/* eigenvalues of a symmetric matrix (cyclic Jacobi), ascending */
static void symmetric_eigenvalues(double *a, int n, double *lambda)
{
    int sweep, p, q, i, j;
    for (sweep = 0; sweep < 100; sweep++) {
        double off = 0.0;
        for (p = 0; p < n; p++)
            for (q = p + 1; q < n; q++) off += a[p * n + q] * a[p * n + q];
        if (off < 1e-30) break;
        for (p = 0; p < n; p++)
            for (q = p + 1; q < n; q++) {
                double apq = a[p * n + q], theta, t, cs, sn;
                if (fabs(apq) < 1e-300) continue;
                theta = (a[q * n + q] - a[p * n + p]) / (2 * apq);
                t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
                cs = 1 / sqrt(t * t + 1);
                sn = t * cs;
                for (i = 0; i < n; i++) {
                    double aip = a[i * n + p], aiq = a[i * n + q];
                    a[i * n + p] = cs * aip - sn * aiq;
                    a[i * n + q] = sn * aip + cs * aiq;
                }
                for (j = 0; j < n; j++) {
                    double apj = a[p * n + j], aqj = a[q * n + j];
                    a[p * n + j] = cs * apj - sn * aqj;
                    a[q * n + j] = sn * apj + cs * aqj;
                }
            }
    }
    for (i = 0; i < n; i++) lambda[i] = a[i * n + i];
    for (i = 1; i < n; i++)
        for (j = i; j > 0 && lambda[j - 1] > lambda[j]; j--) {
            double s = lambda[j];
            lambda[j] = lambda[j - 1];
            lambda[j - 1] = s;
        }
}

/* chain with disc 1 clamped, bit free: K v = w^2 J v over discs 2..N */
static void compute_frequencies(Lumped *m, Instance *inst)
{
    double a[(MAX_DISCS - 1) * (MAX_DISCS - 1)], lambda[MAX_DISCS];
    int n = m->n - 1, i;
    for (i = 0; i < 5; i++) inst->values[VR_torsional_frequency_1 + i] = 0.0;
    for (i = 0; i < 5; i++) inst->values[VR_axial_frequency_1 + i] = 0.0;
    if (m->ka > 0 && m->M > 0) V(inst, axial_frequency_1) = sqrt(m->ka / m->M);
    if (n < 1) return;
    memset(a, 0, sizeof a);
    for (i = 0; i < n; i++) {
        int d = i + 1; /* disc index in the chain */
        double kd = m->k[d - 1] + (d + 1 < m->n ? m->k[d] : 0.0);
        a[i * n + i] = kd / m->J[d];
        if (i + 1 < n) {
            double off = -m->k[d] / sqrt(m->J[d] * m->J[d + 1]);
            a[i * n + i + 1] = off;
            a[(i + 1) * n + i] = off;
        }
    }
    symmetric_eigenvalues(a, n, lambda);
    for (i = 0; i < n && i < 5; i++) inst->values[VR_torsional_frequency_1 + i] = sqrt(fmax(lambda[i], 0.0));
}

static void lumped_free(void *model)
{
    Lumped *m = (Lumped *)model;
    if (!m) return;
    integrator_free(&m->loop);
    bit_end_free(&m->bit);
    free(m);
}

/* the wall's dynamic torque on disc i sliding steadily at omega (0 at rest), its mode set */
static double steady_wall_torque(Lumped *m, int i, double omega)
{
    int j;
    for (j = 0; j < m->nwall; j++) {
        WallDisc *d = &m->wall[j];
        if (d->disc != i || omega == 0.0) continue;
        d->mode = WALL_SLIDE;
        d->dir = omega > 0 ? 1 : -1;
        return d->dir * m->wall_ratio * d->Fs;
    }
    return 0.0;
}

/* the wall discs at t0: levels from the parameters, stuck or sliding as the
 * first state has them (a steady start sets the sliding ones) */
static void wall_start(Lumped *m, double t, const double *y)
{
    double w[MAX_DISCS], tq[MAX_DISCS];
    BitLoad L;
    int j;
    if (!m->nwall) return;
    disc_torques(m, t, y, w, tq, &L);
    for (j = 0; j < m->nwall; j++) {
        WallDisc *d = &m->wall[j];
        d->theta0 = disc_angle(m, t, y, d->disc);
        if (d->mode == WALL_SLIDE) continue;
        d->mode = fabs(tq[d->disc]) <= d->Fs ? WALL_STICK : WALL_BAND;
        d->dir = d->mode == WALL_STICK ? 0 : tq[d->disc] > 0 ? 1 : -1;
    }
}

/* initial_state = steady: everything turns at omega, the springs carry the
 * steady torques, the bit drills at the steady rate (rgd) or sits at the rock
 * frame (formation_contact); the recorded surface is the steady helix. */
static int steady_start(Lumped *m, double omega)
{
    int i, b = bit(m);
    double u = 0.0, torque, angle = 0.0;
    BitLoad L;
    L.e = 0.0, L.w = omega, L.v = m->bit.hook_speed, L.wob = m->bit.rock.wob0;
    m->bit.dir = omega >= 0 ? 1 : -1;
    if (bit_end_steady(&m->bit, omega, !(m->ka > 0), m->ca, &L) && m->ka > 0)
        u = (m->bit.rock.wob0 + m->ca * (m->bit.hook_speed - L.v) - L.wob) / m->ka;
    if (m->bit.has_stick && fabs(omega) < m->bit.friction.band) {
        omega = 0.0;
        m->bit.mode = MODE_STICK;
        torque = 0.0;
    } else {
        m->bit.mode = m->bit.has_stick ? MODE_SLIP : MODE_FREE;
        torque = bit_end_steady_torque(&m->bit, &L, omega);
    }
    /* spring i carries the bit torque, the mud torque, the ground damping and the
     * wall's dynamic levels below it */
    torque += m->held.mud_torque + m->cg[b] * omega + steady_wall_torque(m, b, omega);
    for (i = b - 1; i >= 0; i--) {
        angle += torque / m->k[i];
        if (m->ith[i] >= 0) m->y[m->ith[i]] = angle;
        else
            m->theta_top0 = angle;
        torque += m->cg[i] * omega + steady_wall_torque(m, i, omega);
    }
    for (i = 0; i < m->n; i++)
        if (m->iw[i] >= 0) m->y[m->iw[i]] = omega;
    if (!m->torque_mode) m->held.drive_speed = omega;
    if (m->axial) {
        m->y[m->iu] = u;
        m->y[m->iv] = L.v;
    }
    /* the surface cut so far: the steady helix depth(phi) = x0 + v phi / omega */
    return depth_record_seed(&m->bit.depth, omega, bit_end_hook_depth(&m->bit, m->t0) + u, L.v);
}

static int lumped_create(Instance *inst, void **model)
{
    Lumped *m = (Lumped *)calloc(1, sizeof *m);
    double atol[MAX_STATES], t0 = inst->time, rtol;
    SolverConfig config = {0}; /* fields added later stay zero (their defaults) */
    int i, s = 0, steady = V(inst, initial_state) == InitialState_steady;
    if (!m) return 1;
    *model = m;
    m->inst = inst;
    m->n = chain_length(inst);
    m->wall_ratio = V(inst, wall_friction_ratio);
    m->wall_band = V(inst, wall_karnopp_band);
    for (i = 0; i < m->n; i++) {
        double Fs = inst->values[VR_lumped_wall_friction_1 + i];
        if (Fs > 0) {
            m->wall[m->nwall].disc = i;
            m->wall[m->nwall].Fs = Fs;
            m->wall[m->nwall].mode = WALL_STICK;
            m->nwall++;
        }
        m->J[i] = inst->values[VR_lumped_inertia_1 + i];
        m->cg[i] = inst->values[VR_lumped_ground_damping_1 + i];
        if (i + 1 < m->n) {
            m->k[i] = inst->values[VR_lumped_stiffness_1 + i];
            m->c[i] = inst->values[VR_lumped_damping_1 + i];
        }
    }
    m->torque_mode = V(inst, drive_mode) == DriveMode_torque;
    m->M = V(inst, axial_mass);
    m->ka = V(inst, axial_stiffness);
    m->ca = V(inst, axial_damping);
    m->held.drive_torque = V(inst, drive_torque);
    m->held.mud_torque = V(inst, mud_torque);
    m->held.drive_speed = m->torque_mode ? 0.0 : V(inst, drive_speed);
    m->t_top = m->t_comm = m->t0 = t0;
    m->dt = V(inst, wave_sample_time);
    if (bit_end_init(&m->bit, inst, &CHAIN_DRIVE, m, t0, m->dt)) return 1;
    m->axial = m->bit.axial;

    /* state layout: speeds, then angles of the discs that move, then u, v */
    for (i = 0; i < m->n; i++) m->iw[i] = m->ith[i] = -1;
    for (i = m->torque_mode ? 0 : 1; i < m->n; i++) m->iw[i] = s++;
    for (i = m->torque_mode ? 0 : 1; i < m->n; i++) m->ith[i] = s++;
    m->iu = m->iv = -1;
    if (m->axial) {
        m->iu = s++;
        m->iv = s++;
    }
    m->nstates = s;
    bit_end_set_indices(&m->bit, m->iw[bit(m)], m->ith[bit(m)], m->iu, m->iv);

    /* a steady start slower than the wall's band is a start at rest */
    if (m->nwall && fabs(V(inst, drive_speed)) < m->wall_band) steady = 0;
    if (steady ? steady_start(m, V(inst, drive_speed)) : depth_record_seed(&m->bit.depth, 0.0, 0.0, 0.0)) return 1;
    bit_end_start(&m->bit, t0, m->y, !steady);
    wall_start(m, t0, m->y);

    rtol = model_relative_tolerance(inst, LUMPED_REL_TOLERANCE);
    for (i = 0; i < MAX_STATES; i++) atol[i] = 1e-3 * rtol;
    if (m->axial) atol[m->iu] = atol[m->iv] = 1e-4 * rtol; /* m, m/s: 0.1 nm at rtol 1e-6 */
    config.n = m->nstates;
    config.nroots = m->bit.nroots + 2 * m->nwall;
    config.method = model_solver_method(inst, SOLVER_ADAMS, SOLVER_BDF_DENSE);
    config.rtol = rtol;
    config.atol = atol;
    config.max_order = 5; /* as the DLPM: cheaper steps, a larger stability region */
    /* long steps (torsion only) serve many communication points and samples each */
    config.cache_dense = 1;
    config.rhs = rhs;
    config.roots = m->nwall ? chain_roots : bit_end_root_functions;
    config.user = m;
    config.roots_user = m->nwall ? (void *)m : (void *)&m->bit;
    if (integrator_init(&m->loop, inst, "lumped", &config, t0, m->y, &CHAIN_HOOKS, m, 0.0)) return 1;
    compute_frequencies(m, inst);
    fill_outputs(m, inst, t0);
    return 0;
}

static void lumped_log_statistics(Instance *inst, void *model)
{
    (void)inst;
    bit_end_log_statistics(&((Lumped *)model)->bit, &((Lumped *)model)->loop, "lumped");
}

const ModelOps LUMPED_MODEL = MODEL_OPS(lumped, "lumped");
