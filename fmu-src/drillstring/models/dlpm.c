/* DLPM: distributed-lumped torsional model (Alkaragoolee & Bryant 2021), with an
 * axial transmission line alongside the torsional one for the axial bit-rock laws
 * (the distributed axial-torsional model of Aarsnes and Detournay).
 *
 * The drill pipe and, optionally, the drill collar are lossless transmission
 * lines.  In torsion, speed w and torque T in a section are carried by a
 * down-going wave a = (w + T/Z)/2 and an up-going wave b = (w - T/Z)/2 that travel
 * unchanged over the section's delay tau = L sqrt(rho/G), Z = J sqrt(G rho).  The
 * axial line is the same with the downward velocity v, the compressive force F
 * carried downward, Z = A sqrt(E rho) and tau = L sqrt(rho/E); it carries the
 * departure from the static state (gravity and the nominal WOB W0 = wob_setpoint
 * are a static load that superposes).  Per line only two waves are stored: A,
 * what leaves the top downwards, and B, what leaves the bit upwards; the
 * pipe-collar joint is memoryless, so everything arriving at either end is a fixed
 * combination of A and B at known earlier times (reflection and transmission at
 * the joint included, to all orders).
 *
 * The lumped ends are the only ODEs: the BHA in torsion (and the drive in torque
 * mode), and for the axial laws the BHA's axial mass M (axial_mass, damping
 * axial_damping to ground) below the axial line,
 *
 *     M v' = F2 + W0 - W - C v,   F2 = Z (2 a_in - v),   u' = v - V,
 *
 * u = x - z the bit depth below the rock frame z that moves down with the hook
 * (the hook moves at hook_speed V: the line's top velocity).  CVODE integrates
 * them with root functions for the Karnopp stick/slip switches and the contact
 * changes of the bit-rock law, so transitions are located, not chattered.  CVODE
 * steps freely (never more than the shortest delay, so the forcing is always
 * known) and the communication points are served from its dense output; it is
 * restarted only where the right-hand side changes discontinuously.  The bit
 * depth by (largest) bit angle is recorded as in the lumped model: rgd reads the
 * depth one blade passage back from it, every law reports depth_of_cut from it. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/laws/bit_rock.h"
#include "drillstring/bit/bit_state.h"
#include "drillstring/laws/friction.h"
#include "fmi2/instance.h"
#include "drillstring/waves/line_modes.h"
#include "fmi2/serialize.h"
#include "solver/solver.h"
#include "drillstring/models/string_section.h"
#include "drillstring/waves/wave_history.h"

#define PI 3.141592653589793
#define GRAVITY 9.80665
/* the Karnopp pair, then the law's contact roots */
#define MAX_ROOTS (2 + BIT_ROCK_MAX_ROOTS)
#ifndef MAX_ORDER
#define MAX_ORDER 5
#endif

/* torsional states first; the axial u, v follow (indices iu, iv) */
enum { W_BIT, THETA_BIT, W_TOP, THETA_TOP, MAX_STATES = 6 };

/* one transmission line: pipe and optional collar */
typedef struct {
    int has_collar;
    double Zp, Zc, Zb;          /* impedances: pipe, collar, bottom section */
    double tau_p, tau_c;        /* one-way delays [s] */
    double Rp, Tcp, Tpc, Rc;    /* joint: b_pipe = Rp a_pipe + Tcp b_collar; a_collar = Tpc a_pipe + Rc b_collar */
    double delay_min;           /* shortest delay the waves are read back over */
    WaveHistory A, B;
} Line;

typedef struct {
    Instance *inst;
    Line tor, ax;
    int axial;                  /* the axial line and the BHA mass are simulated */
    double compliance;          /* sum L/(G J) [rad/(N.m)] */
    double delay_min, dt;       /* shortest delay of both lines, wave sample spacing [s] */
    /* lumped ends and bit */
    int torque_mode;
    double Jb, Cb, Jd, Cd;
    double Mb, Cab, weight;     /* axial BHA mass [kg], damping [N.s/m], weight of string and BHA [N] */
    Friction friction;
    BitRock rock;
    int has_stick, kroot, nroots;
    /* inputs held over the current step */
    double w_drive, wob, mud, drive_torque, hook_speed;
    double t_hook, z_hook0;     /* the rock frame z(t) = z_hook0 + hook_speed (t - t_hook) */
    /* state */
    Solver *solver;
    int n, iu, iv;              /* CVODE states */
    double y[MAX_STATES];       /* at the last communication point */
    double y_solver[MAX_STATES];/* where CVODE stands */
    double theta_top;           /* speed mode: surface angle, exact for held speeds */
    BitState bit;
    /* A root CVODE found beyond the current communication point: handled (solver
     * restarted) only when the clock reaches it, so dense output up to it stays valid. */
    int root_pending;
    double t_root, y_root[MAX_STATES];
    int root_info[MAX_ROOTS];
    /* Speed mode, bit stuck, no axial line: nothing moves, so the solution is known
     * exactly without CVODE up to t_known; the break-away is found by scanning the
     * arriving wave. */
    double t_known, y_stuck[MAX_STATES];
    /* the last dense-output evaluation, reused when a communication point falls on
     * a wave sample time (CVodeGetDky is the costliest call per step) */
    double dense_t, dense_y[MAX_STATES];
    int dense_valid;
    double t_comm;
    DepthRecord depth;
    double t0;
} Dlpm;

/* ---- waves ------------------------------------------------------------------------ */

/* the down-going wave arriving at the bit at time t */
static double wave_in_bit(Line *l, double t)
{
    if (!l->has_collar) return wave_at(&l->A, t - l->tau_p);
    return l->Tpc * wave_at(&l->A, t - l->tau_p - l->tau_c) + l->Rc * wave_at(&l->B, t - 2 * l->tau_c);
}

/* the up-going wave arriving at the top at time t */
static double wave_in_top(Line *l, double t)
{
    if (!l->has_collar) return wave_at(&l->B, t - l->tau_p);
    return l->Rp * wave_at(&l->A, t - 2 * l->tau_p) + l->Tcp * wave_at(&l->B, t - l->tau_p - l->tau_c);
}

/* ---- bit-rock ------------------------------------------------------------------------ */

static double hook_depth(const Dlpm *m, double t) { return m->z_hook0 + m->hook_speed * (t - m->t_hook); }

static double bit_depth(const Dlpm *m, double t, const double *y)
{
    return hook_depth(m, t) + (m->axial ? y[m->iu] : 0.0);
}

static double engagement(Dlpm *m, double t, const double *y)
{
    switch (m->rock.law) {
    case BitRockLaw_formation_contact: return formation_penetration(&m->rock, y[m->iu], y[THETA_BIT]);
    case BitRockLaw_rgd: return depth_record_cut(&m->depth, &m->rock, bit_depth(m, t, y), y[THETA_BIT]);
    default: return 0.0;
    }
}

/* what the law sees at (t, y) in the present modes, WOB included */
static BitLoad bit_load(Dlpm *m, double t, const double *y)
{
    BitLoad L;
    L.e = m->axial ? engagement(m, t, y) : 0.0;
    L.w = m->bit.mode == MODE_STICK ? 0.0 : y[W_BIT];
    L.v = m->axial ? y[m->iv] : m->hook_speed;
    if (m->axial) bit_rock_load(&m->rock, m->bit.contact, &L);
    else L.wob = m->wob;
    return L;
}

/* torque applied to the bit by everything but friction, at bit speed w */
static double applied_torque(Dlpm *m, double t, double w)
{
    return m->tor.Zb * (2 * wave_in_bit(&m->tor, t) - w) - m->Cb * w - m->mud;
}

static double static_torque(Dlpm *m, const BitLoad *L)
{
    return bit_rock_static_torque(&m->rock, &m->friction, m->bit.contact, L);
}

static double friction_torque(Dlpm *m, double t, double w, const BitLoad *L)
{
    switch (m->bit.mode) {
    case MODE_STICK: return applied_torque(m, t, 0.0);
    case MODE_SLIP: return m->bit.dir * bit_rock_slip_torque(&m->rock, &m->friction, m->bit.contact, L, fabs(w));
    case MODE_FREE: break;
    }
    return bit_rock_smooth_torque(&m->rock, &m->friction, L, w);
}

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Dlpm *m = (Dlpm *)user;
    BitLoad L = bit_load(m, t, y);
    if (m->bit.mode == MODE_STICK) {
        ydot[W_BIT] = 0.0;
        ydot[THETA_BIT] = 0.0;
    } else {
        ydot[W_BIT] = (applied_torque(m, t, y[W_BIT]) - friction_torque(m, t, y[W_BIT], &L)) / m->Jb;
        ydot[THETA_BIT] = y[W_BIT];
    }
    if (m->torque_mode) {
        double T1 = m->tor.Zp * (y[W_TOP] - 2 * wave_in_top(&m->tor, t));
        ydot[W_TOP] = (m->drive_torque - m->Cd * y[W_TOP] - T1) / m->Jd;
        ydot[THETA_TOP] = y[W_TOP];
    }
    if (m->axial) {
        double v = y[m->iv], F2 = m->ax.Zb * (2 * wave_in_bit(&m->ax, t) - v);
        ydot[m->iu] = v - m->hook_speed;
        ydot[m->iv] = (F2 + m->rock.wob0 - L.wob - m->Cab * v) / m->Mb;
    }
    return 0;
}

/* Karnopp switches: slipping, the bit entering the band from either side;
 * stuck, the applied torque reaching the static friction in either direction.
 * Then the contact changes of the bit-rock law. */
static int roots(double t, const double *y, double *g, void *user)
{
    Dlpm *m = (Dlpm *)user;
    BitLoad L = bit_load(m, t, y);
    if (m->has_stick) {
        if (m->bit.mode == MODE_STICK) {
            double Tab = applied_torque(m, t, 0.0), Ts = static_torque(m, &L);
            g[0] = Tab - Ts;
            g[1] = -Tab - Ts;
        } else {
            g[0] = m->bit.dir * y[W_BIT] - m->friction.band;
            g[1] = m->bit.dir * y[W_BIT] + m->friction.band;
        }
    }
    if (m->nroots > m->kroot) bit_rock_roots(&m->rock, &L, g + m->kroot);
    return 0;
}

/* Root directions and step limit of the current modes.  Stuck, the right-hand side
 * of the bit is zero and CVODE's error control would take its longest steps; but the
 * root function follows the arriving wave, so the steps must resolve the wave's
 * samples, or a crossing of the static friction inside one step goes unseen. */
static int set_mode_settings(Dlpm *m)
{
    int dir[MAX_ROOTS] = {0};
    if (m->nroots == 0) return 0;
    if (m->has_stick && m->bit.mode != MODE_FREE) {
        if (solver_set_max_step(m->solver, m->bit.mode == MODE_STICK ? m->dt : m->delay_min - 4 * m->dt)) return 1;
        dir[0] = dir[1] = m->bit.mode == MODE_STICK ? 1 : -1;
    }
    bit_rock_root_directions(&m->rock, m->bit.contact, dir + m->kroot);
    return solver_set_root_directions(m->solver, dir);
}

static int exact_stick(const Dlpm *m) { return m->bit.mode == MODE_STICK && !m->torque_mode && !m->axial; }

/* how far the solution is known: CVODE's time, or the exact stick's */
static double known_time(const Dlpm *m) { return exact_stick(m) ? m->t_known : solver_time(m->solver); }

/* ---- recording the waves that leave the ends -------------------------------------- */

/* CVODE's dense output at t (valid within the last step), or the exact stick's state */
static int dense_state(Dlpm *m, double t, double *y)
{
    if (exact_stick(m)) {
        memcpy(y, m->y_stuck, sizeof m->y_stuck);
        return 0;
    }
    if (!(m->dense_valid && fabs(t - m->dense_t) <= 1e-12 * fmax(1.0, fabs(t)))) {
        if (solver_state_at(m->solver, t, m->dense_y)) return 1;
        m->dense_t = t;
        m->dense_valid = 1;
    }
    memcpy(y, m->dense_y, sizeof m->dense_y);
    return 0;
}

static int push_depth(Dlpm *m, double s, const double *y)
{
    return depth_record_push(&m->depth, y[THETA_BIT], bit_depth(m, s, y));
}

/* Record A and B at the grid times up to t_limit, where CVODE's dense output holds,
 * and the depth (same grid) up to depth_limit <= the communication point. */
static int record_from_solver(Dlpm *m, double t_limit, double depth_limit)
{
    double y[MAX_STATES];
    while (wave_next_time(&m->tor.B) <= t_limit) {
        double s = wave_next_time(&m->tor.B);
        if (dense_state(m, s, y)) return 1;
        if (wave_push_next(&m->tor.B, y[W_BIT] - wave_in_bit(&m->tor, s))) return 1;
        if (m->axial && wave_push_next(&m->ax.B, y[m->iv] - wave_in_bit(&m->ax, s))) return 1;
        if (s <= depth_limit && s == depth_record_next_time(&m->depth) && push_depth(m, s, y)) return 1;
    }
    while (m->torque_mode && wave_next_time(&m->tor.A) <= t_limit) {
        double s = wave_next_time(&m->tor.A);
        if (dense_state(m, s, y)) return 1;
        if (wave_push_next(&m->tor.A, y[W_TOP] - wave_in_top(&m->tor, s))) return 1;
    }
    return 0;
}

/* Stuck in speed mode: the bit is at rest, so it sends back -(what arrives). */
static int record_stuck(Dlpm *m, double t_limit)
{
    while (wave_next_time(&m->tor.B) <= t_limit) {
        double s = wave_next_time(&m->tor.B);
        if (wave_push_next(&m->tor.B, -wave_in_bit(&m->tor, s))) return 1;
    }
    return 0;
}

/* Held top speeds: the waves leaving the top are known up to t_limit. */
static int record_top(Dlpm *m, double t_limit)
{
    while (!m->torque_mode && wave_next_time(&m->tor.A) <= t_limit) {
        double s = wave_next_time(&m->tor.A);
        if (wave_push_next(&m->tor.A, m->w_drive - wave_in_top(&m->tor, s))) return 1;
    }
    while (m->axial && wave_next_time(&m->ax.A) <= t_limit) {
        double s = wave_next_time(&m->ax.A);
        if (wave_push_next(&m->ax.A, m->hook_speed - wave_in_top(&m->ax, s))) return 1;
    }
    return 0;
}

/* The depth record, up to t_limit <= the communication point (so a restart there
 * never has to take samples back). */
static int record_depth(Dlpm *m, double t_limit)
{
    double y[MAX_STATES];
    for (;;) {
        double s = depth_record_next_time(&m->depth);
        if (s > t_limit) return 0;
        if (dense_state(m, s, y) || push_depth(m, s, y)) return 1;
    }
}

/* Never integrate where a wave arriving from a held top is not yet known, nor (rgd)
 * so far that the depth one blade passage behind the bit lies beyond the record. */
static int set_stop_time(Dlpm *m)
{
    double stop = HUGE_VAL;
    if (!m->torque_mode)
        stop = wave_last_time(&m->tor.A) - 2 * m->dt + m->tor.tau_p + (m->tor.has_collar ? m->tor.tau_c : 0.0);
    if (m->axial)
        stop = fmin(stop, wave_last_time(&m->ax.A) - 2 * m->dt + m->ax.tau_p + (m->ax.has_collar ? m->ax.tau_c : 0.0));
    if (m->rock.law == BitRockLaw_rgd) {
        double ts = solver_time(m->solver), w = fmax(fabs(m->y_solver[W_BIT]), 1.0);
        double room = depth_record_room(&m->depth, &m->rock, m->y_solver[THETA_BIT]);
        stop = fmin(stop, ts + fmax(0.25 * room / w, 1e-6));
    }
    return stop < HUGE_VAL ? solver_set_stop_time(m->solver, stop) : 0;
}

/* ---- events ----------------------------------------------------------------------- */

/* the static torque on the bit at rest at (t, y) */
static double static_torque_at_rest(Dlpm *m, double t, const double *y)
{
    BitMode mode = m->bit.mode;
    BitLoad L;
    m->bit.mode = MODE_STICK; /* the bit at rest */
    L = bit_load(m, t, y);
    m->bit.mode = mode;
    return static_torque(m, &L);
}

/* Decide stick or slip for a bit at rest (w = 0) at time t. */
static void settle_at_rest(Dlpm *m, double t, const double *y)
{
    bit_settle(&m->bit, applied_torque(m, t, 0.0), static_torque_at_rest(m, t, y));
}

/* Stuck from t without an axial line: keep the state, leave CVODE alone until the
 * break-away.  Otherwise restart CVODE there. */
static int enter_mode(Dlpm *m, double t, const double *y)
{
    if (exact_stick(m)) {
        m->t_known = t;
        memcpy(m->y_stuck, y, sizeof m->y_stuck);
        return 0;
    }
    m->dense_valid = 0;
    memcpy(m->y_solver, y, sizeof m->y_solver);
    if (solver_reinit(m->solver, t, y)) return 1;
    return set_mode_settings(m);
}

/* First time in (ta, tb] at which the applied torque on the stuck bit exceeds the
 * static friction, or +inf (exact stick: imposed WOB).  The torque follows the
 * interpolated wave history, so sampling at half the wave's sample spacing resolves
 * every crossing it can make. */
static double find_break_away(Dlpm *m, double ta, double tb)
{
    double Ts = friction_static_torque(&m->friction, m->wob), h = 0.5 * m->dt, s0 = ta, s1;
    if (fabs(applied_torque(m, ta, 0.0)) > Ts) return ta;
    for (; s0 < tb; s0 = s1) {
        s1 = fmin(tb, s0 + h);
        if (fabs(applied_torque(m, s1, 0.0)) > Ts) {
            double lo = s0, hi = s1;
            int i;
            for (i = 0; i < 100 && hi - lo > 4e-16 * fabs(hi) + 1e-300; i++) {
                double mid = 0.5 * (lo + hi);
                if (fabs(applied_torque(m, mid, 0.0)) > Ts)
                    hi = mid;
                else
                    lo = mid;
            }
            return hi;
        }
    }
    return INFINITY;
}

static int handle_root(Dlpm *m, double t, double *y, const int *info)
{
    BitState before = m->bit;
    if (m->nroots > m->kroot) m->bit.contact = bit_rock_after_root(&m->rock, m->bit.contact, info + m->kroot);
    if (m->has_stick && (info[0] || info[1])) {
        y[W_BIT] = 0.0; /* slipping: entered the band, the bit counts as at rest; stuck: it is at rest */
        if (before.mode == MODE_STICK)
            bit_break_away(&m->bit, applied_torque(m, t, 0.0));
        else
            settle_at_rest(m, t, y);
    }
    bit_log_changes(m->inst, t, &before, &m->bit, applied_torque(m, t, 0.0), static_torque_at_rest(m, t, y));
    return enter_mode(m, t, y);
}

/* ---- stepping --------------------------------------------------------------------- */

static void read_inputs(Dlpm *m, const Instance *inst)
{
    m->wob = V(inst, wob_setpoint);
    m->mud = V(inst, mud_torque);
    m->drive_torque = V(inst, drive_torque);
    friction_read(&m->friction, inst);
    bit_rock_read(&m->rock, inst);
}

/* inputs that enter the ODEs directly force a restart at the communication point */
static int rhs_inputs_changed(Dlpm *m, const Instance *inst)
{
    Friction f;
    BitRock r;
    friction_read(&f, inst);
    bit_rock_read(&r, inst);
    return m->wob != V(inst, wob_setpoint) || m->mud != V(inst, mud_torque) ||
           (m->torque_mode && m->drive_torque != V(inst, drive_torque)) || memcmp(&f, &m->friction, sizeof f) != 0 ||
           memcmp(&r, &m->rock, sizeof r) != 0;
}

static int restart_at_comm_point(Dlpm *m)
{
    double t = m->t_comm;
    m->root_pending = 0;
    wave_truncate_after(&m->tor.B, t);
    if (m->torque_mode) wave_truncate_after(&m->tor.A, t);
    if (m->axial) {
        BitLoad L;
        Contact c;
        wave_truncate_after(&m->ax.B, t);
        L = bit_load(m, t, m->y);
        c = bit_rock_contact_of(&m->rock, &L, m->ax.Zb * (2 * wave_in_bit(&m->ax, t) - m->y[m->iv]) + m->rock.wob0);
        if (L.e != 0) m->bit.contact = c;
    }
    if (m->bit.mode == MODE_STICK) settle_at_rest(m, t, m->y);
    return enter_mode(m, t, m->y);
}

static void fill_outputs(Dlpm *m, Instance *inst, double t)
{
    const double *y = m->y;
    double w_top = m->torque_mode ? y[W_TOP] : m->w_drive;
    double theta_top = m->torque_mode ? y[THETA_TOP] : m->theta_top;
    BitLoad L = bit_load(m, t, y);
    double depth = bit_depth(m, t, y);
    V(inst, bit_speed) = y[W_BIT];
    V(inst, bit_angle) = y[THETA_BIT];
    V(inst, surface_speed) = w_top;
    V(inst, surface_torque) = m->tor.Zp * (w_top - 2 * wave_in_top(&m->tor, t));
    V(inst, twist) = theta_top - y[THETA_BIT];
    V(inst, tob) = friction_torque(m, t, y[W_BIT], &L);
    V(inst, rop) = m->axial ? y[m->iv] : m->hook_speed;
    V(inst, hook_load) = m->weight - m->rock.wob0 -
                         (m->axial ? m->ax.Zp * (m->hook_speed - 2 * wave_in_top(&m->ax, t)) : 0.0);
    bit_outputs(inst, &m->bit, &m->depth, &m->rock, m->axial, &L, depth, y[THETA_BIT]);
}

static int dlpm_step(Instance *inst, void *model, double t_end)
{
    Dlpm *m = (Dlpm *)model;
    double t = m->t_comm, y[MAX_STATES];
    double w_new = V(inst, drive_speed), v_new = V(inst, hook_speed);
    double chunk = m->delay_min - 4 * m->dt;

    if (inst->inputs_changed && (rhs_inputs_changed(m, inst) || (m->axial && v_new != m->hook_speed))) {
        /* what the solver computed past t_comm assumed the old inputs */
        if (record_depth(m, t)) return 1;
        read_inputs(m, inst);
        if (restart_at_comm_point(m)) return 1;
    } else if (record_depth(m, fmin(known_time(m), t_end))) {
        return 1;
    }
    if (!m->torque_mode && w_new != m->w_drive) {
        /* a step in the held top speed: an exact jump in the wave leaving the top */
        double b = wave_in_top(&m->tor, t);
        if (wave_push_jump(&m->tor.A, t, m->w_drive - b, w_new - b)) return 1;
        m->w_drive = w_new;
    }
    if (v_new != m->hook_speed) {
        /* the rock frame and the top of the axial line move on at the new speed */
        m->z_hook0 = hook_depth(m, t);
        m->t_hook = t;
        if (m->axial) {
            double b = wave_in_top(&m->ax, t);
            if (wave_push_jump(&m->ax.A, t, m->hook_speed - b, v_new - b)) return 1;
        }
        m->hook_speed = v_new;
    }
    while (t < t_end) {
        double t_next = fmin(t_end, t + chunk);
        if (record_top(m, t_next)) return 1;
        for (;;) {
            double t_reached;
            int root;
            if (m->root_pending) {
                if (m->t_root > t_next) break;
                m->root_pending = 0;
                if (record_depth(m, m->t_root) || handle_root(m, m->t_root, m->y_root, m->root_info)) return 1;
            }
            if (exact_stick(m)) {
                double t_break, t_to;
                if (m->t_known >= t_next) break;
                t_break = find_break_away(m, m->t_known, t_next);
                t_to = fmin(t_break, t_next);
                if (record_stuck(m, t_to)) return 1;
                m->t_known = t_to;
                if (record_depth(m, fmin(t_to, t_end))) return 1;
                if (t_break <= t_next) {
                    BitState before = m->bit;
                    bit_break_away(&m->bit, applied_torque(m, t_break, 0.0));
                    bit_log_changes(m->inst, t_break, &before, &m->bit, applied_torque(m, t_break, 0.0),
                                    static_torque_at_rest(m, t_break, m->y_stuck));
                    if (enter_mode(m, t_break, m->y_stuck)) return 1;
                }
                continue;
            }
            if (solver_time(m->solver) >= t_next) break;
            if (set_stop_time(m)) return 1;
            m->dense_valid = 0;
            if (solver_step(m->solver, t_next, &t_reached, y, &root)) {
                instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "dlpm: the integration failed at t = %.9g s",
                             solver_time(m->solver));
                return 1;
            }
            memcpy(m->y_solver, y, sizeof y);
            if (record_from_solver(m, t_reached, t_end) || record_depth(m, fmin(t_reached, t_end))) return 1;
            if (root) {
                m->root_pending = 1;
                m->t_root = t_reached;
                memcpy(m->y_root, y, sizeof y);
                if (solver_root_info(m->solver, m->root_info)) return 1;
            }
        }
        t = t_next;
    }
    if (dense_state(m, t_end, m->y)) return 1;
    if (!m->torque_mode) m->theta_top += m->w_drive * (t_end - m->t_comm);
    m->t_comm = t_end;
    fill_outputs(m, inst, t_end);
    return 0;
}

/* ---- energy ----------------------------------------------------------------------- */

/* wave values over a window ending at the communication point: the newest samples
 * may lie a little before t, so the exact end values close the window */
static double integral_of_squares(Dlpm *m, Line *l, double t0, double t1, double (*f)(Dlpm *, Line *, double))
{
    int n = (int)ceil((t1 - t0) / m->dt), i;
    double h, sum;
    if (n < 2) n = 2;
    h = (t1 - t0) / n;
    sum = 0.5 * (pow(f(m, l, t0), 2) + pow(f(m, l, t1), 2));
    for (i = 1; i < n; i++) sum += pow(f(m, l, t0 + i * h), 2);
    return sum * h;
}

static double top_speed(Dlpm *m, Line *l)
{
    if (l == &m->ax) return m->hook_speed;
    return m->torque_mode ? m->y[W_TOP] : m->w_drive;
}

static double bit_speed_of(Dlpm *m, Line *l) { return l == &m->ax ? m->y[m->iv] : m->y[W_BIT]; }

/* a recorded wave at s, carried on linearly from its last sample to its value now
 * (the communication point) */
static double wave_until_now(const Dlpm *m, WaveHistory *w, double s, double now)
{
    double last = wave_last_time(w), v_last;
    if (s <= last) return wave_at(w, s);
    v_last = wave_at(w, last);
    return v_last + (now - v_last) * (s - last) / (m->t_comm - last);
}

static double edge_A(Dlpm *m, Line *l, double s)
{
    return wave_until_now(m, &l->A, s, top_speed(m, l) - wave_in_top(l, m->t_comm));
}

static double edge_B(Dlpm *m, Line *l, double s)
{
    return wave_until_now(m, &l->B, s, bit_speed_of(m, l) - wave_in_bit(l, m->t_comm));
}

static double pipe_up(Dlpm *m, Line *l, double s)
{
    if (!l->has_collar) return edge_B(m, l, s);
    return l->Rp * edge_A(m, l, s - l->tau_p) + l->Tcp * edge_B(m, l, s - l->tau_c);
}

static double collar_down(Dlpm *m, Line *l, double s)
{
    return l->Tpc * edge_A(m, l, s - l->tau_p) + l->Rc * edge_B(m, l, s - l->tau_c);
}

/* A section of impedance Z stores Z * integral(a^2 + b^2) over the waves in flight
 * (rho J (a^2 + b^2) per metre, one metre of line = 1/c seconds of wave). */
static double line_energy(Dlpm *m, Line *l)
{
    double t = m->t_comm, e;
    e = l->Zp * (integral_of_squares(m, l, t - l->tau_p, t, edge_A) + integral_of_squares(m, l, t - l->tau_p, t, pipe_up));
    if (l->has_collar)
        e += l->Zc * (integral_of_squares(m, l, t - l->tau_c, t, collar_down) +
                      integral_of_squares(m, l, t - l->tau_c, t, edge_B));
    return e;
}

/* Torsion as before; the axial line's kinetic and strain energy counted from the
 * static state, so the audit's axial input power is F1 V + W0 rop (F1 the dynamic
 * force at the hook, W0 the nominal WOB following the bit). */
static double stored_energy(Dlpm *m)
{
    double e = line_energy(m, &m->tor);
    e += 0.5 * m->Jb * m->y[W_BIT] * m->y[W_BIT];
    if (m->torque_mode) e += 0.5 * m->Jd * m->y[W_TOP] * m->y[W_TOP];
    if (m->axial) e += line_energy(m, &m->ax) + 0.5 * m->Mb * m->y[m->iv] * m->y[m->iv];
    return e;
}

static int dlpm_lazy_output(Instance *inst, void *model, unsigned int vr, double *value)
{
    (void)inst;
    if (vr != VR_string_energy) return 0;
    *value = stored_energy((Dlpm *)model);
    return 1;
}

/* ---- FMU state ---------------------------------------------------------------------- */

#define DLPM_STATE_VERSION 2L

static int dlpm_save(Instance *inst, void *model, Writer *w)
{
    Dlpm *m = (Dlpm *)model;
    (void)inst;
    /* restart here, as a restored copy will: both then continue identically */
    if (record_depth(m, fmin(known_time(m), m->t_comm)) || restart_at_comm_point(m)) return 1;
    put_int(w, DLPM_STATE_VERSION);
    put_double(w, m->t_comm);
    put_doubles(w, m->y, MAX_STATES);
    put_double(w, m->theta_top);
    bit_state_save(&m->bit, w);
    put_double(w, m->w_drive);
    put_double(w, m->wob);
    put_double(w, m->mud);
    put_double(w, m->drive_torque);
    put_double(w, m->hook_speed);
    put_double(w, m->t_hook);
    put_double(w, m->z_hook0);
    put_bytes(w, &m->friction, sizeof m->friction);
    put_bytes(w, &m->rock, sizeof m->rock);
    wave_save(&m->tor.A, w);
    wave_save(&m->tor.B, w);
    if (m->axial) {
        wave_save(&m->ax.A, w);
        wave_save(&m->ax.B, w);
    }
    depth_record_save(&m->depth, w);
    return w->failed;
}

static int dlpm_restore(Instance *inst, void *model, Reader *r)
{
    Dlpm *m = (Dlpm *)model;
    (void)inst;
    if (get_int(r) != DLPM_STATE_VERSION) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "dlpm: the state was saved in another DLPM state version");
        return 1;
    }
    m->t_comm = get_double(r);
    get_doubles(r, m->y, MAX_STATES);
    m->theta_top = get_double(r);
    bit_state_restore(&m->bit, r);
    m->w_drive = get_double(r);
    m->wob = get_double(r);
    m->mud = get_double(r);
    m->drive_torque = get_double(r);
    m->hook_speed = get_double(r);
    m->t_hook = get_double(r);
    m->z_hook0 = get_double(r);
    get_bytes(r, &m->friction, sizeof m->friction);
    get_bytes(r, &m->rock, sizeof m->rock);
    if (wave_restore(&m->tor.A, r) || wave_restore(&m->tor.B, r) || r->failed) return 1;
    if (m->axial && (wave_restore(&m->ax.A, r) || wave_restore(&m->ax.B, r) || r->failed)) return 1;
    if (depth_record_restore(&m->depth, r)) return 1;
    return restart_at_comm_point(m);
}

/* ---- set-up ----------------------------------------------------------------------- */


static double area(double od, double id) { return PI / 4.0 * (od * od - id * id); }

/* shortest delay the waves of a line are read back over */
static double shortest_delay(double tp, double tc) { return tc > 0 ? fmin(2 * tc, fmin(2 * tp, tp + tc)) : tp; }

static int dlpm_validate(Instance *inst)
{
    int bad = 0, axial = V(inst, bit_rock_law) != BitRockLaw_imposed_wob;
    double rho = V(inst, density), G = V(inst, shear_modulus), E = V(inst, youngs_modulus), delay_min;
    bad |= string_validate(inst);
    bad |= instance_require(inst, V(inst, bha_inertia) > 0, "bha_inertia = %g kg.m2: must be > 0", V(inst, bha_inertia));
    bad |= friction_validate(inst);
    bad |= bit_rock_validate(inst);
    if (bad) return 1;
    {
        double ts = sqrt(rho / G), ta = sqrt(rho / E);
        delay_min = shortest_delay(V(inst, pipe_length) * ts, V(inst, collar_length) * ts);
        if (axial) delay_min = fmin(delay_min, shortest_delay(V(inst, pipe_length) * ta, V(inst, collar_length) * ta));
    }
    return instance_require(inst, V(inst, wave_sample_time) <= delay_min / 8,
                   "wave_sample_time = %g s: must be at most 1/8 of the shortest wave delay (%g s)",
                   V(inst, wave_sample_time), delay_min / 8);
}

static void dlpm_free(void *model)
{
    Dlpm *m = (Dlpm *)model;
    if (!m) return;
    solver_free(m->solver);
    wave_free(&m->tor.A);
    wave_free(&m->tor.B);
    wave_free(&m->ax.A);
    wave_free(&m->ax.B);
    depth_record_free(&m->depth);
    free(m);
}

static void compute_frequencies(Dlpm *m, Instance *inst)
{
    LineSection torsion[2], axial[2];
    double omega[5] = {0, 0, 0, 0, 0};
    int i, ns = m->tor.has_collar ? 2 : 1;
    torsion[0].delay = m->tor.tau_p, torsion[0].impedance = m->tor.Zp;
    torsion[1].delay = m->tor.tau_c, torsion[1].impedance = m->tor.Zc;
    line_frequencies(torsion, ns, m->Jb, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_torsional_frequency_1 + i] = omega[i];
    axial[0].delay = m->ax.tau_p, axial[0].impedance = m->ax.Zp;
    axial[1].delay = m->ax.tau_c, axial[1].impedance = m->ax.Zc;
    memset(omega, 0, sizeof omega);
    /* the axial laws carry the BHA's axial mass at the bottom; imposed_wob none */
    line_frequencies(axial, ns, m->axial ? m->Mb : 0.0, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_axial_frequency_1 + i] = omega[i];
}

/* impedances, delays and joint coefficients of a line of moduli-density "mod" */
static void setup_line(Line *l, double Zp, double Zc, double tau_p, double tau_c, int has_collar)
{
    l->has_collar = has_collar;
    l->Zp = Zp;
    l->tau_p = tau_p;
    l->Zb = Zp;
    if (has_collar) {
        l->Zc = Zc;
        l->tau_c = tau_c;
        l->Zb = Zc;
        l->Rp = (Zp - Zc) / (Zp + Zc);
        l->Tcp = 2 * Zc / (Zp + Zc);
        l->Tpc = 2 * Zp / (Zp + Zc);
        l->Rc = (Zc - Zp) / (Zp + Zc);
    }
    l->delay_min = shortest_delay(tau_p, has_collar ? tau_c : 0.0);
}

/* the law in steady drilling at engagement e, speed omega and the feed; sets the contact mode */
static BitLoad steady_load(Dlpm *m, double e, double omega)
{
    BitLoad L;
    L.e = e, L.w = omega, L.v = m->hook_speed;
    m->bit.contact = bit_rock_contact_of(&m->rock, &L, m->rock.wob0);
    if (m->axial) bit_rock_load(&m->rock, m->bit.contact, &L);
    else L.wob = m->wob;
    return L;
}

static int dlpm_create(Instance *inst, void **model)
{
    Dlpm *m = (Dlpm *)calloc(1, sizeof *m);
    double rho = V(inst, density), G = V(inst, shear_modulus), E = V(inst, youngs_modulus), t0 = inst->time;
    double Jp, Jc = 0, Ap, Ac = 0, keep, a0 = 0, b0 = 0, torque = 0, omega = V(inst, drive_speed);
    double e0 = 0, ax_a0 = 0, ax_b0 = 0, v0 = 0;
    BitLoad L0;
    double atol[MAX_STATES];
    SolverConfig config = {0}; /* fields added later stay zero (their defaults) */
    int i, has_collar = V(inst, collar_length) > 0;
    if (!m) return 1;
    *model = m;
    m->inst = inst;
    Jp = section_polar_moment(V(inst, pipe_od), V(inst, pipe_id));
    Ap = area(V(inst, pipe_od), V(inst, pipe_id));
    m->compliance = V(inst, pipe_length) / (G * Jp);
    if (has_collar) {
        Jc = section_polar_moment(V(inst, collar_od), V(inst, collar_id));
        Ac = area(V(inst, collar_od), V(inst, collar_id));
        m->compliance += V(inst, collar_length) / (G * Jc);
    }
    setup_line(&m->tor, Jp * sqrt(G * rho), Jc * sqrt(G * rho), V(inst, pipe_length) * sqrt(rho / G),
               V(inst, collar_length) * sqrt(rho / G), has_collar);
    setup_line(&m->ax, Ap * sqrt(E * rho), Ac * sqrt(E * rho), V(inst, pipe_length) * sqrt(rho / E),
               V(inst, collar_length) * sqrt(rho / E), has_collar);
    m->dt = V(inst, wave_sample_time);
    m->torque_mode = V(inst, drive_mode) == DriveMode_torque;
    m->Jb = V(inst, bha_inertia);
    m->Cb = V(inst, bha_damping);
    m->Jd = V(inst, drive_inertia);
    m->Cd = V(inst, drive_damping);
    m->Mb = V(inst, axial_mass);
    m->Cab = V(inst, axial_damping);
    m->weight = GRAVITY * (rho * (Ap * V(inst, pipe_length) + Ac * V(inst, collar_length)) + m->Mb);
    read_inputs(m, inst);
    m->axial = bit_rock_axial(&m->rock);
    m->delay_min = m->axial ? fmin(m->tor.delay_min, m->ax.delay_min) : m->tor.delay_min;
    m->has_stick = bit_rock_has_stick(&m->rock, &m->friction);
    m->kroot = m->has_stick ? 2 : 0;
    m->nroots = m->kroot + bit_rock_nroots(&m->rock);
    m->n = m->torque_mode ? 4 : 2;
    m->iu = m->iv = -1;
    if (m->axial) {
        m->iu = m->n++;
        m->iv = m->n++;
    }
    m->t_comm = m->t_hook = m->t0 = t0;
    m->hook_speed = V(inst, hook_speed);
    m->bit.mode = MODE_FREE;
    m->bit.contact = m->axial ? CONTACT_OFF : CONTACT_FULL;

    /* initial state: rest, or steady rotation at the start value of drive_speed */
    if (V(inst, initial_state) == InitialState_steady) {
        m->bit.dir = omega >= 0 ? 1 : -1;
        if (m->rock.law == BitRockLaw_formation_contact) e0 = m->rock.wob0 / m->rock.kf;
        if (m->rock.law == BitRockLaw_rgd && omega > 0) e0 = rgd_steady_depth(omega, m->hook_speed);
        L0 = steady_load(m, e0, omega);
        if (m->axial) v0 = m->hook_speed;
        if (m->has_stick && fabs(omega) < m->friction.band) {
            omega = 0;
            torque = m->mud;
        } else {
            m->bit.mode = m->has_stick ? MODE_SLIP : MODE_FREE;
            torque = m->bit.mode == MODE_SLIP ? m->bit.dir * bit_rock_slip_torque(&m->rock, &m->friction, m->bit.contact, &L0,
                                                                          fabs(omega))
                                          : bit_rock_smooth_torque(&m->rock, &m->friction, &L0, omega);
            torque += m->Cb * omega + m->mud;
        }
        a0 = 0.5 * (omega + torque / m->tor.Zp);
        b0 = 0.5 * (omega - torque / m->tor.Zb);
        m->y[W_BIT] = omega;
        m->y[W_TOP] = omega;
        m->y[THETA_TOP] = torque * m->compliance;
        m->theta_top = m->y[THETA_TOP];
        m->w_drive = m->torque_mode ? 0 : omega;
        if (m->axial) {
            /* the line moves down at the feed carrying the extra load the bit needs */
            double F = L0.wob - m->rock.wob0 + m->Cab * v0;
            ax_a0 = 0.5 * (v0 + F / m->ax.Zp);
            ax_b0 = 0.5 * (v0 - F / m->ax.Zb);
        }
    } else {
        omega = 0;
        m->w_drive = 0; /* the top starts at rest; a non-zero drive_speed is a step at t0 */
    }
    keep = 2 * (m->tor.tau_p + m->tor.tau_c) + 8 * m->dt;
    if (wave_init(&m->tor.A, t0, m->dt, keep, a0) || wave_init(&m->tor.B, t0, m->dt, keep, b0)) return 1;
    if (m->axial) {
        double hook_start = v0;
        keep = 2 * (m->ax.tau_p + m->ax.tau_c) + 8 * m->dt;
        if (wave_init(&m->ax.A, t0, m->dt, keep, ax_a0) || wave_init(&m->ax.B, t0, m->dt, keep, ax_b0)) return 1;
        m->y[m->iu] = 0.0;
        m->y[m->iv] = v0;
        if (hook_start != m->hook_speed) {
            double b = wave_in_top(&m->ax, t0);
            if (wave_push_jump(&m->ax.A, t0, hook_start - b, m->hook_speed - b)) return 1;
        }
    }
    /* the surface cut so far: flat at rest, the steady helix when drilling */
    if (depth_record_init(&m->depth, t0, m->dt)) return 1;
    if (omega > 0) {
        long j, count = (long)ceil((2 * PI + 2.0) / (omega * m->dt)) + 4;
        for (j = -count; j <= 0; j++)
            if (depth_record_seed(&m->depth, t0 + (double)j * m->dt, (double)j * omega * m->dt,
                                  bit_depth(m, t0, m->y) + m->hook_speed * (double)j * m->dt))
                return 1;
    } else if (depth_record_seed(&m->depth, t0, 0.0, bit_depth(m, t0, m->y))) {
        return 1;
    }
    if (m->axial && V(inst, initial_state) != InitialState_steady) {
        L0.e = engagement(m, t0, m->y), L0.w = 0.0, L0.v = 0.0;
        m->bit.contact = bit_rock_contact_of(&m->rock, &L0, m->rock.wob0);
    }
    if (m->has_stick && m->bit.mode == MODE_FREE) settle_at_rest(m, t0, m->y);
    memcpy(m->y_solver, m->y, sizeof m->y_solver);
    m->t_known = t0;
    memcpy(m->y_stuck, m->y, sizeof m->y);

    /* the importer's tolerance (fmi2SetupExperiment) can tighten ours, never loosen it */
    config.rtol = inst->tolerance > 0 ? fmin(inst->tolerance, V(inst, rel_tolerance)) : V(inst, rel_tolerance);
    for (i = 0; i < MAX_STATES; i++) atol[i] = 1e-3 * config.rtol;
    if (m->axial) atol[m->iu] = atol[m->iv] = 1e-6 * config.rtol;
    config.n = m->n;
    config.nroots = m->nroots;
    config.method = SOLVER_ADAMS;
    config.upper_bandwidth = config.lower_bandwidth = 0;
    config.atol = atol;
    config.max_step = m->delay_min - 4 * m->dt;
    config.max_order = MAX_ORDER;
    /* long steps (torsion only) serve many communication points and samples each */
    config.cache_dense = 1;
    config.rhs = rhs;
    config.roots = roots;
    config.user = m;
    m->solver = solver_create(inst, &config, t0, m->y);
    if (!m->solver || set_mode_settings(m)) return 1;

    compute_frequencies(m, inst);
    if (!m->torque_mode && V(inst, drive_speed) != m->w_drive) {
        double b = wave_in_top(&m->tor, t0);
        if (wave_push_jump(&m->tor.A, t0, m->w_drive - b, V(inst, drive_speed) - b)) return 1;
        m->w_drive = V(inst, drive_speed);
    }
    fill_outputs(m, inst, t0);
    return 0;
}

static void dlpm_log_statistics(Instance *inst, void *model)
{
    Dlpm *m = (Dlpm *)model;
    solver_log_statistics(m->solver, "dlpm");
    depth_record_log_statistics(inst, &m->depth, "dlpm");
}

const ModelOps DLPM_MODEL = {
    .name = "dlpm",
    .validate = dlpm_validate,
    .create = dlpm_create,
    .step = dlpm_step,
    .lazy_output = dlpm_lazy_output,
    .save = dlpm_save,
    .restore = dlpm_restore,
    .log_statistics = dlpm_log_statistics,
    .free = dlpm_free,
};
