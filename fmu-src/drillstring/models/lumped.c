/* Lumped drillstring (model = lumped): a torsional chain of up to 8 discs and,
 * for the axial bit-rock laws, one axial bit mass.
 *
 * Torsion: discs 1..N (inertias lumped_inertia_i; the chain ends at the first
 * zero), springs lumped_stiffness_i and dampers lumped_damping_i between disc i
 * and i+1, dampers lumped_ground_damping_i to ground.  Disc 1 is the drive: in
 * speed mode its speed is drive_speed (its angle is exact for held inputs), in
 * torque mode drive_torque acts on it.  The bit is disc N.  The defaults are the
 * Navarro-Lopez 4-DOF system (physics.md); three discs with the first one
 * speed-driven are the torsion of the 3-DOF paper.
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
 * CVODE (Adams) integrates the discs that move and the axial mass; root functions
 * locate the Karnopp stick/slip switches and the contact changes of the bit-rock
 * law, and the solver restarts there.  The depth of the bit by (largest) bit angle
 * is recorded on the wave_sample_time grid: rgd reads the depth one blade passage
 * back from it (a state-dependent delay), every law reports the advance over the
 * last revolution from it as depth_of_cut. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/laws/bit_rock.h"
#include "drillstring/bit/bit_state.h"
#include "drillstring/laws/friction.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/solver.h"

#define PI 3.141592653589793
#define GRAVITY 9.80665
#define MAX_DISCS 8
#define MAX_STATES (2 * MAX_DISCS + 2)
/* the Karnopp pair, then the law's contact roots */
#define MAX_ROOTS (2 + BIT_ROCK_MAX_ROOTS)

typedef struct {
    Instance *inst;
    /* chain */
    int n;                                  /* discs */
    double J[MAX_DISCS], k[MAX_DISCS], c[MAX_DISCS], cg[MAX_DISCS];
    int torque_mode;
    int iw[MAX_DISCS], ith[MAX_DISCS];      /* state index of each disc's speed and angle, -1: prescribed */
    /* axial */
    int axial;                              /* the bit mass is integrated */
    int iu, iv;                             /* states u = x - z and v = x' */
    double M, ka, ca;
    Friction friction;
    BitRock rock;
    int has_stick, nroots, kroot;           /* kroot: first contact root */
    /* inputs held over the step; the top angle and the hook position are exact
     * straight lines from the last change of their speed */
    double w_drive, drive_torque, mud, hook_speed;
    double t_top, theta_top0, t_hook, z_hook0;
    /* state */
    Solver *solver;
    int nstates;
    double y[MAX_STATES];                   /* at the last communication point */
    double y_solver[MAX_STATES];            /* where CVODE stands */
    BitState bit;
    int root_pending;
    double t_root, y_root[MAX_STATES];
    int root_info[MAX_ROOTS];
    double t_comm;
    DepthRecord depth;
    double t0, dt;
    /* the last dense-output evaluation (the history grid and the communication
     * points often coincide) */
    int dense_valid;
    double dense_t, dense_y[MAX_STATES];
} Lumped;

/* ---- kinematics ------------------------------------------------------------------- */

static int bit(const Lumped *m) { return m->n - 1; }

static double hook_depth(const Lumped *m, double t) { return m->z_hook0 + m->hook_speed * (t - m->t_hook); }

static double disc_speed(const Lumped *m, const double *y, int i)
{
    return m->iw[i] < 0 ? m->w_drive : y[m->iw[i]];
}

static double disc_angle(const Lumped *m, double t, const double *y, int i)
{
    return m->ith[i] < 0 ? m->theta_top0 + m->w_drive * (t - m->t_top) : y[m->ith[i]];
}

static double bit_depth(const Lumped *m, double t, const double *y)
{
    return hook_depth(m, t) + (m->axial ? y[m->iu] : 0.0);
}

static double bit_velocity(const Lumped *m, const double *y) { return m->axial ? y[m->iv] : m->hook_speed; }

/* ---- bit-rock ----------------------------------------------------------------------- */

static double engagement(Lumped *m, double t, const double *y)
{
    double phi = disc_angle(m, t, y, bit(m));
    switch (m->rock.law) {
    case BitRockLaw_formation_contact: return formation_penetration(&m->rock, y[m->iu], phi);
    case BitRockLaw_rgd: return depth_record_cut(&m->depth, &m->rock, bit_depth(m, t, y), phi);
    default: return 0.0;
    }
}

/* what the law sees at (t, y) in the present modes, WOB included */
static BitLoad bit_load(Lumped *m, double t, const double *y)
{
    BitLoad L;
    L.e = m->axial ? engagement(m, t, y) : 0.0;
    L.w = m->bit.mode == MODE_STICK ? 0.0 : disc_speed(m, y, bit(m));
    L.v = bit_velocity(m, y);
    bit_rock_load(&m->rock, m->bit.contact, &L);
    return L;
}

/* the force the string presses the bit mass down with */
static double string_force(const Lumped *m, const double *y)
{
    return m->rock.wob0 - m->ka * y[m->iu] + m->ca * (m->hook_speed - y[m->iv]);
}

/* torque applied to the bit by everything but the rock, at bit speed w */
static double applied_torque(const Lumped *m, double t, const double *y, double w)
{
    int b = bit(m);
    double T = -m->cg[b] * w - m->mud;
    if (b > 0)
        T += m->k[b - 1] * (disc_angle(m, t, y, b - 1) - disc_angle(m, t, y, b)) +
             m->c[b - 1] * (disc_speed(m, y, b - 1) - w);
    else if (m->torque_mode)
        T += m->drive_torque;
    return T;
}

static double static_torque(Lumped *m, const BitLoad *L)
{
    return bit_rock_static_torque(&m->rock, &m->friction, m->bit.contact, L);
}

/* torque on bit in the present mode */
static double bit_torque(Lumped *m, double t, const double *y, const BitLoad *L)
{
    switch (m->bit.mode) {
    case MODE_STICK: return applied_torque(m, t, y, 0.0);
    case MODE_SLIP: return m->bit.dir * bit_rock_slip_torque(&m->rock, &m->friction, m->bit.contact, L, fabs(L->w));
    case MODE_FREE: break;
    }
    return bit_rock_smooth_torque(&m->rock, &m->friction, L, L->w);
}

/* ---- equations ---------------------------------------------------------------------- */

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Lumped *m = (Lumped *)user;
    double th[MAX_DISCS], w[MAX_DISCS], tq[MAX_DISCS];
    BitLoad L;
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
    if (m->torque_mode) tq[0] += m->drive_torque;
    L = bit_load(m, t, y);
    tq[b] -= m->mud + bit_torque(m, t, y, &L);
    for (i = 0; i < m->n; i++) {
        if (m->iw[i] < 0) continue;
        ydot[m->iw[i]] = tq[i] / m->J[i];
        ydot[m->ith[i]] = w[i];
    }
    if (m->bit.mode == MODE_STICK) {
        ydot[m->iw[b]] = 0.0;
        ydot[m->ith[b]] = 0.0;
    }
    if (m->axial) {
        ydot[m->iu] = y[m->iv] - m->hook_speed;
        ydot[m->iv] = (string_force(m, y) - L.wob) / m->M;
    }
    return 0;
}

/* Karnopp switches (as in the DLPM) and the contact changes of the law */
static int roots(double t, const double *y, double *g, void *user)
{
    Lumped *m = (Lumped *)user;
    BitLoad L = bit_load(m, t, y);
    if (m->has_stick) {
        if (m->bit.mode == MODE_STICK) {
            double Tab = applied_torque(m, t, y, 0.0), Ts = static_torque(m, &L);
            g[0] = Tab - Ts;
            g[1] = -Tab - Ts;
        } else {
            g[0] = m->bit.dir * L.w - m->friction.band;
            g[1] = m->bit.dir * L.w + m->friction.band;
        }
    }
    if (m->nroots > m->kroot) bit_rock_roots(&m->rock, &L, g + m->kroot);
    return 0;
}

static int set_root_directions(Lumped *m)
{
    int dir[MAX_ROOTS] = {0};
    if (m->nroots == 0) return 0;
    if (m->has_stick) dir[0] = dir[1] = m->bit.mode == MODE_STICK ? 1 : -1;
    bit_rock_root_directions(&m->rock, m->bit.contact, dir + m->kroot);
    return solver_set_root_directions(m->solver, dir);
}

/* ---- history of depth by angle ------------------------------------------------------ */

/* CVODE's dense output, remembering the last evaluation until the solver moves */
static int state_at(Lumped *m, double t, double *y)
{
    if (!(m->dense_valid && m->dense_t == t)) {
        if (solver_state_at(m->solver, t, m->dense_y)) return 1;
        m->dense_valid = 1;
        m->dense_t = t;
    }
    memcpy(y, m->dense_y, sizeof m->dense_y);
    return 0;
}

/* Record the grid times up to t_limit from CVODE's dense output (valid over the
 * solver's last step: called before every step that would move it on). */
static int record_to(Lumped *m, double t_limit)
{
    double y[MAX_STATES];
    for (;;) {
        double s = depth_record_next_time(&m->depth);
        if (s > t_limit) return 0;
        if (state_at(m, s, y) || depth_record_push(&m->depth, disc_angle(m, s, y, bit(m)), bit_depth(m, s, y)))
            return 1;
    }
}

/* rgd: never let the solver run so far that the depth one blade passage behind the
 * bit lies beyond the record (the record trails the solver by about one step) */
static int limit_step_for_delay(Lumped *m)
{
    double ts = solver_time(m->solver), phi, w, room;
    if (m->rock.law != BitRockLaw_rgd) return 0;
    phi = disc_angle(m, ts, m->y_solver, bit(m));
    w = fmax(fabs(disc_speed(m, m->y_solver, bit(m))), 1.0);
    room = depth_record_room(&m->depth, &m->rock, phi);
    return solver_set_stop_time(m->solver, ts + fmax(0.25 * room / w, 1e-6));
}

/* ---- events ------------------------------------------------------------------------- */

/* the static torque on the bit at rest at (t, y) */
static double static_torque_at_rest(Lumped *m, double t, const double *y)
{
    BitMode mode = m->bit.mode;
    BitLoad L;
    m->bit.mode = MODE_STICK; /* the bit at rest */
    L = bit_load(m, t, y);
    m->bit.mode = mode;
    return static_torque(m, &L);
}

static void settle_at_rest(Lumped *m, double t, const double *y)
{
    bit_settle(&m->bit, applied_torque(m, t, y, 0.0), static_torque_at_rest(m, t, y));
}

static int handle_root(Lumped *m, double t, double *y, const int *info)
{
    BitState before = m->bit;
    if (m->nroots > m->kroot) m->bit.contact = bit_rock_after_root(&m->rock, m->bit.contact, info + m->kroot);
    if (m->has_stick && (info[0] || info[1])) {
        y[m->iw[bit(m)]] = 0.0;
        if (before.mode == MODE_STICK)
            bit_break_away(&m->bit, applied_torque(m, t, y, 0.0));
        else
            settle_at_rest(m, t, y);
    }
    bit_log_changes(m->inst, t, &before, &m->bit, applied_torque(m, t, y, 0.0), static_torque_at_rest(m, t, y));
    memcpy(m->y_solver, y, sizeof m->y_solver);
    m->dense_valid = 0;
    if (solver_reinit(m->solver, t, y)) return 1;
    return set_root_directions(m);
}

/* ---- stepping ----------------------------------------------------------------------- */

static void read_tunables(Lumped *m, const Instance *inst)
{
    friction_read(&m->friction, inst);
    bit_rock_read(&m->rock, inst);
}

static int inputs_differ(Lumped *m, const Instance *inst)
{
    Friction f;
    BitRock r;
    friction_read(&f, inst);
    bit_rock_read(&r, inst);
    return (!m->torque_mode && m->w_drive != V(inst, drive_speed)) ||
           (m->torque_mode && m->drive_torque != V(inst, drive_torque)) || m->mud != V(inst, mud_torque) ||
           m->hook_speed != V(inst, hook_speed) || memcmp(&f, &m->friction, sizeof f) != 0 ||
           memcmp(&r, &m->rock, sizeof r) != 0;
}

static int restart_at_comm_point(Lumped *m)
{
    double t = m->t_comm;
    m->root_pending = 0;
    if (m->axial) {
        BitLoad L = bit_load(m, t, m->y);
        Contact c = bit_rock_contact_of(&m->rock, &L, string_force(m, m->y));
        if (L.e != 0) m->bit.contact = c;
    }
    if (m->bit.mode == MODE_STICK) settle_at_rest(m, t, m->y);
    memcpy(m->y_solver, m->y, sizeof m->y_solver);
    m->dense_valid = 0;
    if (solver_reinit(m->solver, t, m->y)) return 1;
    return set_root_directions(m);
}

/* new held inputs from t_comm on: the lines of the top angle and hook position
 * restart there */
static void take_inputs(Lumped *m, const Instance *inst)
{
    double t = m->t_comm;
    m->theta_top0 = m->theta_top0 + m->w_drive * (t - m->t_top);
    m->t_top = t;
    m->z_hook0 = hook_depth(m, t);
    m->t_hook = t;
    if (!m->torque_mode) m->w_drive = V(inst, drive_speed);
    m->drive_torque = V(inst, drive_torque);
    m->mud = V(inst, mud_torque);
    m->hook_speed = V(inst, hook_speed);
    read_tunables(m, inst);
}

static void fill_outputs(Lumped *m, Instance *inst, double t)
{
    const double *y = m->y;
    int b = bit(m);
    BitLoad L = bit_load(m, t, y);
    double depth = bit_depth(m, t, y), phi = disc_angle(m, t, y, b);
    V(inst, bit_speed) = m->bit.mode == MODE_STICK ? 0.0 : disc_speed(m, y, b);
    V(inst, bit_angle) = phi;
    V(inst, surface_speed) = disc_speed(m, y, 0);
    V(inst, surface_torque) = m->n > 1 ? m->k[0] * (disc_angle(m, t, y, 0) - disc_angle(m, t, y, 1)) +
                                             m->c[0] * (disc_speed(m, y, 0) - disc_speed(m, y, 1))
                                       : m->drive_torque;
    V(inst, twist) = disc_angle(m, t, y, 0) - phi;
    V(inst, tob) = bit_torque(m, t, y, &L);
    V(inst, rop) = bit_velocity(m, y);
    V(inst, hook_load) = m->M * GRAVITY - (m->axial ? string_force(m, y) : m->rock.wob0);
    bit_outputs(inst, &m->bit, &m->depth, &m->rock, m->axial, &L, depth, phi);
}

static int lumped_step(Instance *inst, void *model, double t_end)
{
    Lumped *m = (Lumped *)model;
    double y[MAX_STATES];
    if (inst->inputs_changed && inputs_differ(m, inst)) {
        /* what the solver computed past t_comm assumed the old inputs */
        if (record_to(m, m->t_comm)) return 1;
        take_inputs(m, inst);
        if (restart_at_comm_point(m)) return 1;
    } else if (record_to(m, fmin(solver_time(m->solver), t_end))) {
        return 1;
    }
    for (;;) {
        double t_reached;
        int root;
        if (m->root_pending) {
            if (m->t_root > t_end) break;
            m->root_pending = 0;
            if (record_to(m, m->t_root) || handle_root(m, m->t_root, m->y_root, m->root_info)) return 1;
        }
        if (solver_time(m->solver) >= t_end) break;
        if (limit_step_for_delay(m)) return 1;
        if (solver_step(m->solver, t_end, &t_reached, y, &root)) {
            instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "lumped: the integration failed at t = %.9g s",
                         solver_time(m->solver));
            return 1;
        }
        memcpy(m->y_solver, y, sizeof y);
        m->dense_valid = 0;
        if (record_to(m, fmin(t_reached, t_end))) return 1;
        if (root) {
            m->root_pending = 1;
            m->t_root = t_reached;
            memcpy(m->y_root, y, sizeof y);
            if (solver_root_info(m->solver, m->root_info)) return 1;
        }
    }
    if (state_at(m, t_end, m->y)) return 1;
    m->t_comm = t_end;
    fill_outputs(m, inst, t_end);
    return 0;
}

/* ---- energy ------------------------------------------------------------------------- */

/* Kinetic and strain energy of the discs that move and of the axial mass, the
 * axial strain counted from the static state (so the audit's axial input power is
 * (F - W0) V + W0 x': the hook's dynamic load at the hook speed and the nominal
 * WOB following the bit). */
static double stored_energy(Lumped *m)
{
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
    if (vr != VR_string_energy) return 0;
    *value = stored_energy((Lumped *)model);
    return 1;
}

/* ---- FMU state ---------------------------------------------------------------------- */

#define LUMPED_STATE_VERSION 1L

static int lumped_save(Instance *inst, void *model, Writer *w)
{
    Lumped *m = (Lumped *)model;
    (void)inst;
    /* record what the solver holds up to the communication point and restart
     * there, as a restored copy will */
    if (record_to(m, fmin(solver_time(m->solver), m->t_comm)) || restart_at_comm_point(m)) return 1;
    put_int(w, LUMPED_STATE_VERSION);
    put_double(w, m->t_comm);
    put_doubles(w, m->y, MAX_STATES);
    bit_state_save(&m->bit, w);
    put_double(w, m->w_drive);
    put_double(w, m->drive_torque);
    put_double(w, m->mud);
    put_double(w, m->hook_speed);
    put_double(w, m->t_top);
    put_double(w, m->theta_top0);
    put_double(w, m->t_hook);
    put_double(w, m->z_hook0);
    put_bytes(w, &m->friction, sizeof m->friction);
    put_bytes(w, &m->rock, sizeof m->rock);
    depth_record_save(&m->depth, w);
    return w->failed;
}

static int lumped_restore(Instance *inst, void *model, Reader *r)
{
    Lumped *m = (Lumped *)model;
    if (get_int(r) != LUMPED_STATE_VERSION) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "lumped: the state was saved in another state version");
        return 1;
    }
    m->t_comm = get_double(r);
    get_doubles(r, m->y, MAX_STATES);
    bit_state_restore(&m->bit, r);
    m->w_drive = get_double(r);
    m->drive_torque = get_double(r);
    m->mud = get_double(r);
    m->hook_speed = get_double(r);
    m->t_top = get_double(r);
    m->theta_top0 = get_double(r);
    m->t_hook = get_double(r);
    m->z_hook0 = get_double(r);
    get_bytes(r, &m->friction, sizeof m->friction);
    get_bytes(r, &m->rock, sizeof m->rock);
    if (depth_record_restore(&m->depth, r)) return 1;
    return restart_at_comm_point(m);
}

/* ---- set-up ------------------------------------------------------------------------- */

static int chain_length(const Instance *inst)
{
    int n = 0;
    while (n < MAX_DISCS && inst->values[VR_lumped_inertia_1 + n] > 0) n++;
    return n;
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
                       "lumped_stiffness_%d = %g N.m/rad: must be > 0 between discs %d and %d of the chain", i + 1,
                       inst->values[VR_lumped_stiffness_1 + i], i + 1, i + 2);
    bad |= friction_validate(inst); /* and bit_rock_validate: bit_radius for rgd */
    bad |= bit_rock_validate(inst);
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
    solver_free(m->solver);
    depth_record_free(&m->depth);
    free(m);
}

/* torque the bit takes while drilling steadily at omega */
static double steady_bit_torque(Lumped *m, double omega, const BitLoad *L)
{
    if (bit_rock_has_stick(&m->rock, &m->friction))
        return (omega >= 0 ? 1 : -1) * bit_rock_slip_torque(&m->rock, &m->friction, m->bit.contact, L, fabs(omega));
    return bit_rock_smooth_torque(&m->rock, &m->friction, L, omega);
}

/* initial_state = steady: everything turns at omega, the springs carry the
 * steady torques, the bit drills at the steady rate (rgd) or sits at the rock
 * frame (formation_contact); the recorded surface is the steady helix. */
static int steady_start(Lumped *m, Instance *inst, double omega)
{
    int i, b = bit(m);
    double e = 0.0, wob = m->rock.wob0, v_bit = m->hook_speed, u = 0.0, torque, angle = 0.0;
    double span = m->depth.surface.span, dphi;
    BitLoad L;
    m->bit.dir = omega >= 0 ? 1 : -1;
    if (m->rock.law == BitRockLaw_formation_contact) {
        e = m->rock.wob0 / m->rock.kf;
        L.e = e, L.w = omega, L.v = v_bit;
        m->bit.contact = bit_rock_contact_of(&m->rock, &L, m->rock.wob0);
    } else if (m->rock.law == BitRockLaw_rgd && omega > 0) {
        const BitRock *r = &m->rock;
        double full = r->sigma * r->a * r->wear, cut = r->zeta * r->eps * r->a;
        if (m->ka > 0) {
            e = rgd_steady_depth(omega, m->hook_speed);
        } else {
            /* the hook holds a load: the depth of cut whose WOB carries W0 + c (V - v) */
            double load = r->wob0 + m->ca * m->hook_speed, slope = cut + m->ca * omega / (2 * PI);
            e = load >= full + slope * r->d_contact ? (load - full) / slope : load / (slope + full / r->d_contact);
            v_bit = omega * e / (2 * PI);
        }
        L.e = e, L.w = omega, L.v = v_bit;
        m->bit.contact = bit_rock_contact_of(r, &L, r->wob0);
        wob = rgd_wob(r, m->bit.contact, e, rgd_cutting_factor(r, m->bit.contact, omega, v_bit));
        if (m->ka > 0) u = (r->wob0 + m->ca * (m->hook_speed - v_bit) - wob) / m->ka;
    }
    if (bit_rock_has_stick(&m->rock, &m->friction) && fabs(omega) < m->friction.band) {
        omega = 0.0;
        m->bit.mode = MODE_STICK;
        torque = 0.0;
    } else {
        m->bit.mode = bit_rock_has_stick(&m->rock, &m->friction) ? MODE_SLIP : MODE_FREE;
        L.e = e, L.w = omega, L.v = v_bit, L.wob = wob;
        torque = steady_bit_torque(m, omega, &L);
    }
    /* spring i carries the bit torque, the mud torque and the ground damping below it */
    torque += m->mud + m->cg[b] * omega;
    for (i = b - 1; i >= 0; i--) {
        angle += torque / m->k[i];
        if (m->ith[i] >= 0) m->y[m->ith[i]] = angle;
        else m->theta_top0 = angle;
        torque += m->cg[i] * omega;
    }
    for (i = 0; i < m->n; i++)
        if (m->iw[i] >= 0) m->y[m->iw[i]] = omega;
    if (!m->torque_mode) m->w_drive = omega;
    if (m->axial) {
        m->y[m->iu] = u;
        m->y[m->iv] = v_bit;
    }
    /* the surface cut so far: the steady helix depth(phi) = x0 + v phi / omega */
    if (omega > 0) {
        double x0 = hook_depth(m, m->t0) + u;
        long j, count = (long)ceil((span + 1.0) / (omega * m->dt)) + 4;
        dphi = omega * m->dt;
        for (j = -count; j <= 0; j++) {
            double phi = (double)j * dphi;
            if (depth_record_seed(&m->depth, m->t0 + (double)j * m->dt, phi, x0 + v_bit * (double)j * m->dt)) return 1;
        }
    } else {
        if (depth_record_seed(&m->depth, m->t0, 0.0, hook_depth(m, m->t0) + u)) return 1;
    }
    (void)inst;
    return 0;
}

static int lumped_create(Instance *inst, void **model)
{
    Lumped *m = (Lumped *)calloc(1, sizeof *m);
    double atol[MAX_STATES], t0 = inst->time, rtol;
    SolverConfig config = {0}; /* fields added later stay zero (their defaults) */
    int i, s = 0;
    if (!m) return 1;
    *model = m;
    m->inst = inst;
    m->n = chain_length(inst);
    for (i = 0; i < m->n; i++) {
        m->J[i] = inst->values[VR_lumped_inertia_1 + i];
        m->cg[i] = inst->values[VR_lumped_ground_damping_1 + i];
        if (i + 1 < m->n) {
            m->k[i] = inst->values[VR_lumped_stiffness_1 + i];
            m->c[i] = inst->values[VR_lumped_damping_1 + i];
        }
    }
    m->torque_mode = V(inst, drive_mode) == DriveMode_torque;
    read_tunables(m, inst);
    m->axial = bit_rock_axial(&m->rock);
    m->M = V(inst, axial_mass);
    m->ka = V(inst, axial_stiffness);
    m->ca = V(inst, axial_damping);
    m->drive_torque = V(inst, drive_torque);
    m->mud = V(inst, mud_torque);
    m->hook_speed = V(inst, hook_speed);
    m->w_drive = m->torque_mode ? 0.0 : V(inst, drive_speed);
    m->t_top = m->t_hook = m->t_comm = m->t0 = t0;
    m->dt = V(inst, wave_sample_time);
    m->has_stick = bit_rock_has_stick(&m->rock, &m->friction);
    m->kroot = m->has_stick ? 2 : 0;
    m->nroots = m->kroot + bit_rock_nroots(&m->rock);
    m->bit.contact = m->axial ? CONTACT_OFF : CONTACT_FULL;
    m->bit.mode = MODE_FREE;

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

    if (depth_record_init(&m->depth, t0, m->dt)) return 1;
    if (V(inst, initial_state) == InitialState_steady) {
        if (steady_start(m, inst, V(inst, drive_speed))) return 1;
    } else {
        if (depth_record_seed(&m->depth, t0, 0.0, 0.0)) return 1;
        if (m->axial) {
            BitLoad L0;
            L0.e = engagement(m, t0, m->y), L0.w = 0.0, L0.v = 0.0;
            m->bit.contact = bit_rock_contact_of(&m->rock, &L0, m->rock.wob0);
        }
    }
    if (m->has_stick && m->bit.mode == MODE_FREE) settle_at_rest(m, t0, m->y);
    memcpy(m->y_solver, m->y, sizeof m->y_solver);

    rtol = inst->tolerance > 0 ? fmin(inst->tolerance, V(inst, rel_tolerance)) : V(inst, rel_tolerance);
    for (i = 0; i < MAX_STATES; i++) atol[i] = 1e-3 * rtol;
    if (m->axial) atol[m->iu] = atol[m->iv] = 1e-4 * rtol; /* m, m/s: 0.1 nm at rtol 1e-6 */
    config.n = m->nstates;
    config.nroots = m->nroots;
    config.method = SOLVER_ADAMS;
    config.upper_bandwidth = config.lower_bandwidth = 0;
    config.rtol = rtol;
    config.atol = atol;
    config.max_step = 0.0;
    config.max_order = 5; /* as the DLPM: cheaper steps, a larger stability region */
    /* long steps (torsion only) serve many communication points and samples each */
    config.cache_dense = 1;
    config.rhs = rhs;
    config.roots = roots;
    config.user = m;
    m->solver = solver_create(inst, &config, t0, m->y);
    if (!m->solver || set_root_directions(m)) return 1;
    compute_frequencies(m, inst);
    fill_outputs(m, inst, t0);
    return 0;
}

static void lumped_log_statistics(Instance *inst, void *model)
{
    Lumped *m = (Lumped *)model;
    solver_log_statistics(m->solver, "lumped");
    depth_record_log_statistics(inst, &m->depth, "lumped");
}

const ModelOps LUMPED_MODEL = {
    .name = "lumped",
    .validate = lumped_validate,
    .create = lumped_create,
    .step = lumped_step,
    .lazy_output = lumped_lazy_output,
    .save = lumped_save,
    .restore = lumped_restore,
    .log_statistics = lumped_log_statistics,
    .free = lumped_free,
};
