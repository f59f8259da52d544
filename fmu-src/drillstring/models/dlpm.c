/* DLPM: distributed-lumped torsional model (Alkaragoolee & Bryant 2021), with an
 * axial transmission line alongside the torsional one for the axial bit-rock laws
 * (the distributed axial-torsional model of Aarsnes and Detournay); theory in
 * docs/theory/dlpm.md.
 *
 * The drill pipe and, optionally, the drill collar are lossless transmission
 * lines (waves/transmission_line.h).  In torsion Z = J sqrt(G rho) and the delay
 * tau = L sqrt(rho/G); the axial line is the same with the downward velocity, the
 * compressive force, Z = A sqrt(E rho) and tau = L sqrt(rho/E); it carries the
 * departure from the static state (gravity and the nominal WOB W0 = wob_setpoint
 * are a static load that superposes).
 *
 * The lumped ends are the only ODEs: the BHA in torsion (and the drive in torque
 * mode), and for the axial laws the BHA's axial mass M (axial_mass, damping
 * axial_damping to ground) below the axial line,
 *
 *     M v' = F2 + W0 - W - C v,   F2 = Z (2 a_in - v),   u' = v - V,
 *
 * u = x - z the bit depth below the rock frame z that moves down with the hook
 * (the hook moves at hook_speed V: the line's top velocity).  CVODE integrates
 * them with the arriving waves as a known forcing, stepping freely but never more
 * than the shortest delay, so the forcing is always known; the bit end
 * (bit/bit_end.h) gives the bit's torque, roots and events.  Stuck in speed mode
 * without the axial line nothing moves: the state is held exactly without CVODE
 * and the break-away found on the arriving wave; off bottom with wall nodes the
 * bit's ODE is linear and solved exactly (free_exact). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/bit/bit_end.h"
#include "drillstring/constants.h"
#include "drillstring/models/model_common.h"
#include "drillstring/models/string_section.h"
#include "drillstring/waves/transmission_line.h"
#include "drillstring/well/well.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/integrator.h"

#ifndef MAX_ORDER
#define MAX_ORDER 5
#endif

/* the layout of the FMU state save writes */
#define DLPM_STATE_VERSION 5L

/* torsional states first; the axial u, v follow (indices iu, iv) */
enum { W_BIT, THETA_BIT, W_TOP, THETA_TOP, MAX_STATES = 6 };

typedef struct {
    Instance *inst;
    Line tor, ax;
    int axial;            /* the axial line and the BHA mass are simulated */
    double compliance;    /* sum L/(G J) [rad/(N.m)] */
    double delay_min, dt; /* shortest delay of both lines, wave sample spacing [s] */
    /* lumped ends and bit */
    int torque_mode;
    double Jb, Cb, Jd, Cd;
    double Mb, Cab, weight; /* axial BHA mass [kg], damping [N.s/m], weight of string and BHA [N] */
    BitEnd bit;
    int wall;        /* wall friction: the torsional line split by friction nodes (and the axial line
                        with the axial laws) */
    int soft_string; /* the hook load from the soft string (a deviated well, mud or wall friction) */
    Well well;       /* the well path and the soft-string side forces on the nodes */
    HeldInputs held; /* over the current step (hook_speed: the bit end's) */
    /* state */
    Integrator loop;
    int n, iu, iv;             /* CVODE states */
    double y[MAX_STATES];      /* at the last communication point */
    double theta_top;          /* speed mode: surface angle, exact for held speeds */
    double held_static_torque; /* held stuck: the static friction the applied torque must exceed */
    double t_comm;
} Dlpm;

/* ---- the string at the bit ---------------------------------------------------------- */

/* torque applied to the bit by everything but the rock, at bit speed w */
static double applied_torque(void *model, double t, const double *y, double w)
{
    Dlpm *m = (Dlpm *)model;
    (void)y;
    return m->tor.Zb * (2 * line_wave_in_bit(&m->tor, t) - w) - m->Cb * w - m->held.mud_torque;
}

/* the axial line's push on the bit and the static WOB */
static double axial_load(void *model, double t, const double *y)
{
    Dlpm *m = (Dlpm *)model;
    return m->ax.Zb * (2 * line_wave_in_bit(&m->ax, t) - y[m->iv]) + m->bit.rock.wob0;
}

static const BitDrive LINE_DRIVE = {applied_torque, axial_load};

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Dlpm *m = (Dlpm *)user;
    BitLoad L = bit_end_load(&m->bit, t, y);
    if (m->bit.mode == MODE_STICK) {
        ydot[W_BIT] = 0.0;
        ydot[THETA_BIT] = 0.0;
    } else {
        ydot[W_BIT] = (applied_torque(m, t, y, y[W_BIT]) - bit_end_torque(&m->bit, t, y, &L)) / m->Jb;
        ydot[THETA_BIT] = y[W_BIT];
    }
    if (m->torque_mode) {
        double T1 = m->tor.Zp * (y[W_TOP] - 2 * line_wave_in_top(&m->tor, t));
        ydot[W_TOP] = (m->held.drive_torque - m->Cd * y[W_TOP] - T1) / m->Jd;
        ydot[THETA_TOP] = y[W_TOP];
    }
    if (m->axial) {
        double v = y[m->iv], F2 = m->ax.Zb * (2 * line_wave_in_bit(&m->ax, t) - v);
        ydot[m->iu] = v - m->bit.hook_speed;
        ydot[m->iv] = (F2 + m->bit.rock.wob0 - L.wob - m->Cab * v) / m->Mb;
    }
    return 0;
}

/* ---- the integration loop's hooks ----------------------------------------------------- */

/* Root directions and step limit of the present modes.  Stuck, the right-hand side
 * of the bit is zero and CVODE's error control would take its longest steps; but the
 * root function follows the arriving wave, so the steps must resolve the wave's
 * samples, or a crossing of the static friction inside one step goes unseen. */
static int mode_settings(void *model)
{
    Dlpm *m = (Dlpm *)model;
    if (m->bit.has_stick &&
        integrator_set_max_step(&m->loop, m->bit.mode == MODE_STICK ? m->dt : m->delay_min - 4 * m->dt))
        return 1;
    return bit_end_set_root_directions(&m->bit, &m->loop);
}

static int exact_stick(const Dlpm *m) { return m->bit.mode == MODE_STICK && !m->torque_mode && !m->axial; }

/* Stuck from t without an axial line: hold the state, leave CVODE alone until the
 * break-away.  Otherwise restart CVODE there. */
static void hold_stuck(Dlpm *m, double t, const double *y)
{
    BitLoad L = bit_end_load(&m->bit, t, y);
    m->held_static_torque = bit_end_static_torque(&m->bit, &L);
    integrator_hold(&m->loop, t, y);
}

/* Off bottom in speed mode without the axial line, the bit carries no torque, so
 * Jb w' = Zb (2 a - w) - Cb w - mud is linear; with wall nodes the arriving wave a
 * is linear between the lowest node's grid times, and the bit is integrated exactly
 * without CVODE.  It has no stick phase (its static limit is 0): no roots either. */
static int free_exact(const Dlpm *m)
{
    return m->bit.mode != MODE_STICK && !m->torque_mode && !m->axial && m->wall && bit_end_carries_no_torque(&m->bit);
}

/* from (t, y) in the present mode: held stuck, integrated exactly, or CVODE */
static int enter_mode(Dlpm *m, double t, const double *y)
{
    if (exact_stick(m)) {
        hold_stuck(m, t, y);
        return 0;
    }
    if (free_exact(m)) {
        integrator_hold(&m->loop, t, y);
        return 0;
    }
    return integrator_restart(&m->loop, t, y);
}

static int push_depth(Dlpm *m, double s, const double *y)
{
    return depth_record_push(&m->bit.depth, y[THETA_BIT], bit_end_depth(&m->bit, s, y));
}

/* The depth record, up to t_limit <= the communication point (so a restart there
 * never has to take samples back). */
static int record_depth(Dlpm *m, double t_limit)
{
    for (;;) {
        double s = depth_record_next_time(&m->bit.depth);
        const double *y;
        if (s > t_limit) return 0;
        if (!(y = integrator_state_at(&m->loop, s)) || push_depth(m, s, y)) return 1;
    }
}

/* The waves leaving the ends at the grid times up to t_known, where the dense
 * output holds, and the depth (same grid) up to the communication point t_end. */
static int record(void *model, double t_known, double t_end)
{
    Dlpm *m = (Dlpm *)model;
    const double *y;
    while (wave_next_time(&m->tor.B) <= t_known) {
        double s = wave_next_time(&m->tor.B);
        if (!(y = integrator_state_at(&m->loop, s))) return 1;
        if (line_push_bit(&m->tor, s, y[W_BIT]) || (m->axial && line_push_bit(&m->ax, s, y[m->iv]))) return 1;
        if (s <= t_end && s == depth_record_next_time(&m->bit.depth) && push_depth(m, s, y)) return 1;
    }
    while (m->torque_mode && wave_next_time(&m->tor.A) <= t_known) {
        double s = wave_next_time(&m->tor.A);
        if (!(y = integrator_state_at(&m->loop, s))) return 1;
        if (wave_push_next(&m->tor.A, y[W_TOP] - line_wave_in_top(&m->tor, s))) return 1;
    }
    return record_depth(m, fmin(t_known, t_end));
}

/* Held top speeds: the waves leaving the top are known up to t_limit. */
static int record_top(Dlpm *m, double t_limit)
{
    return (!m->torque_mode && line_record_held_top(&m->tor, t_limit, m->held.drive_speed)) ||
           (m->axial && line_record_held_top(&m->ax, t_limit, m->bit.hook_speed));
}

static int handle_root(void *model, double t, double *y, const int *info)
{
    Dlpm *m = (Dlpm *)model;
    bit_end_handle_root(&m->bit, t, y, info);
    return enter_mode(m, t, y);
}

/* Never integrate where a wave arriving from a held top is not yet known, nor
 * where the bit-rock law would read past its record. */
static double stop_time(void *model, double ts, const double *y_solver)
{
    Dlpm *m = (Dlpm *)model;
    double stop = HUGE_VAL;
    if (!m->torque_mode) stop = line_bit_known_until(&m->tor, m->dt);
    if (m->axial) stop = fmin(stop, line_bit_known_until(&m->ax, m->dt));
    return fmin(stop, bit_end_stop_time(&m->bit, ts, y_solver));
}

/* First time in (ta, tb] at which the applied torque on the stuck bit exceeds the
 * static friction, or +inf.  The torque follows the interpolated wave history, so
 * sampling at half the wave's sample spacing resolves every crossing it can make. */
static double find_break_away(Dlpm *m, const double *y, double ta, double tb)
{
    double Ts = m->held_static_torque, h = 0.5 * m->dt, s0 = ta, s1;
    if (fabs(applied_torque(m, ta, y, 0.0)) > Ts) return ta;
    for (; s0 < tb; s0 = s1) {
        s1 = fmin(tb, s0 + h);
        if (fabs(applied_torque(m, s1, y, 0.0)) > Ts) {
            double lo = s0, hi = s1;
            int i;
            for (i = 0; i < 100 && hi - lo > 4e-16 * fabs(hi) + 1e-300; i++) {
                double mid = 0.5 * (lo + hi);
                if (fabs(applied_torque(m, mid, y, 0.0)) > Ts) hi = mid;
                else
                    lo = mid;
            }
            return hi;
        }
    }
    return INFINITY;
}

/* Stuck in speed mode: the bit at rest sends back -(what arrives) until it breaks away. */
static int advance_stuck(Dlpm *m, double t_to, double t_end)
{
    const double *y = m->loop.y_held;
    double t_break = find_break_away(m, y, m->loop.t_held, t_to), t_next = fmin(t_break, t_to);
    while (wave_next_time(&m->tor.B) <= t_next) {
        double s = wave_next_time(&m->tor.B);
        if (wave_push_next(&m->tor.B, -line_wave_in_bit(&m->tor, s))) return 1;
    }
    integrator_hold_until(&m->loop, t_next);
    if (record_depth(m, fmin(t_next, t_end))) return 1;
    if (t_break > t_to) return 0;
    bit_end_break_away(&m->bit, t_break, y);
    return enter_mode(m, t_break, y);
}

/* The free bit over dt under an arriving wave linear from a0 to a1, exactly.  With
 * the lag Jb / (Zb + Cb) it follows w' = (g - w) / lag, g = (2 Zb a - mud)/(Zb + Cb)
 * the speed the forcing would settle it at, linear from g0 to g1; written as the
 * response to the start (w0 - g0), the level g0 and the ramp g1 - g0, so that every
 * term is as large as what it adds (no large particular solutions cancelling). */
static void free_bit_step(const Dlpm *m, double *y, double dt, double a0, double a1)
{
    double impedance = m->tor.Zb + m->Cb, lag = m->Jb / impedance, x = dt / lag;
    double g0 = (2 * m->tor.Zb * a0 - m->held.mud_torque) / impedance;
    double ramp = 2 * m->tor.Zb * (a1 - a0) / impedance, start = y[W_BIT] - g0;
    double decayed = -expm1(-x); /* 1 - exp(-x) */
    /* the ramp's response at dt, and its integral over dt divided by dt: their
     * series where the closed forms cancel (and x * x could underflow) */
    double ramp_speed = x < 1e-3 ? x * (0.5 - x * (1.0 / 6 - x / 24)) : 1 - decayed / x;
    double ramp_angle = x < 1e-3 ? x * (1.0 / 6 - x * (1.0 / 24 - x / 120)) : 0.5 - (x - decayed) / (x * x);
    y[THETA_BIT] += g0 * dt + start * lag * decayed + ramp * dt * ramp_angle;
    y[W_BIT] = g0 + start * (1 - decayed) + ramp * ramp_speed;
}

/* The free bit from the hold's end to t_to: piece by piece between the arriving
 * wave's corners, sending its wave up and recording its depth at their grid times. */
static int advance_free(Dlpm *m, double t_to, double t_end)
{
    double *y = m->loop.y_held, t = m->loop.t_held, a0 = line_wave_in_bit(&m->tor, t);
    double corner = line_bit_corner_after(&m->tor, t);
    while (t < t_to) {
        double s = wave_next_time(&m->tor.B), d = depth_record_next_time(&m->bit.depth), t1, a1;
        if (corner <= t) corner = line_bit_corner_after(&m->tor, t);
        t1 = fmin(fmin(t_to, s), corner);
        if (d > t) t1 = fmin(t1, d);
        a1 = line_wave_in_bit(&m->tor, t1);
        if (!isfinite(a1)) {
            instance_log(m->inst, fmi2Error, LOG_STATUS_ERROR,
                         "dlpm: the wave arriving at the bit is not known at t = %.9g s", t1);
            return 1;
        }
        free_bit_step(m, y, t1 - t, a0, a1);
        t = t1, a0 = a1;
        if (t == s && wave_push_next(&m->tor.B, y[W_BIT] - a1)) return 1;
        if (t <= t_end && t == d && push_depth(m, t, y)) return 1;
    }
    integrator_hold_until(&m->loop, t);
    return record_depth(m, fmin(t, t_end));
}

static int advance_held(void *model, double t_to, double t_end)
{
    Dlpm *m = (Dlpm *)model;
    return m->bit.mode == MODE_STICK ? advance_stuck(m, t_to, t_end) : advance_free(m, t_to, t_end);
}

static const IntegratorHooks LINE_HOOKS = {record, handle_root, mode_settings, stop_time, advance_held};

/* ---- stepping --------------------------------------------------------------------- */

/* the side forces of the soft string in its drag case give the nodes' levels */
static void set_wall_levels(Dlpm *m)
{
    WallNodes *nodes = m->tor.nodes, *ax = m->ax.nodes;
    int j;
    for (j = 0; j < nodes->n; j++) {
        nodes->Fs[j] = well_static_torque(&m->well, j);
        nodes->r[j] = m->well.profile.radius[j];
        if (ax) {
            ax->Fs[j] = nodes->Fs[j], ax->r[j] = nodes->r[j];
            ax->side_a[j] = m->well.profile.side_a[j];
            ax->side_p[j] = m->well.profile.side_p[j], ax->side_q[j] = m->well.profile.side_q[j];
        }
    }
}

/* The side forces of the static string.  An axial line carries the drag and the
 * waves as its departure from the static tension, and its nodes move their side
 * forces with it: their profile is the one without drag. */
static void update_wall(Dlpm *m, const Instance *inst)
{
    double v = V(inst, hook_speed);
    well_update(&m->well, V(inst, wob_setpoint), m->ax.nodes ? 0.0 : v, V(inst, drive_speed));
    set_wall_levels(m);
    m->tor.nodes->v = v; /* the string's axial speed, saved with the nodes */
}

static void take_inputs(Dlpm *m, const Instance *inst)
{
    m->held.mud_torque = V(inst, mud_torque);
    m->held.drive_torque = V(inst, drive_torque);
    bit_end_read_laws(&m->bit, inst);
    if (m->wall) update_wall(m, inst);
    else if (m->soft_string)
        well_update(&m->well, V(inst, wob_setpoint), V(inst, hook_speed), V(inst, drive_speed));
}

/* inputs that enter the ODEs directly force a restart at the communication point */
static int rhs_inputs_changed(const Dlpm *m, const Instance *inst)
{
    return m->held.mud_torque != V(inst, mud_torque) ||
           (m->torque_mode && m->held.drive_torque != V(inst, drive_torque)) || bit_end_laws_differ(&m->bit, inst) ||
           ((m->axial || m->wall) && V(inst, hook_speed) != m->bit.hook_speed) ||
           (m->wall && V(inst, wob_setpoint) != m->well.drag.wob);
}

static int restart_at_comm_point(Dlpm *m)
{
    double t = m->t_comm;
    wave_truncate_after(&m->tor.B, t);
    if (m->torque_mode) wave_truncate_after(&m->tor.A, t);
    if (m->axial) wave_truncate_after(&m->ax.B, t);
    line_truncate_after(&m->tor, t);
    line_truncate_after(&m->ax, t);
    bit_end_restart(&m->bit, t, m->y);
    return enter_mode(m, t, m->y);
}

static double top_speed(const Dlpm *m) { return m->torque_mode ? m->y[W_TOP] : m->held.drive_speed; }

static void fill_outputs(Dlpm *m, Instance *inst, double t)
{
    const double *y = m->y;
    double w_top = top_speed(m), theta_top = m->torque_mode ? y[THETA_TOP] : m->theta_top;
    V(inst, surface_speed) = w_top;
    V(inst, surface_torque) = m->tor.Zp * (w_top - 2 * line_wave_in_top(&m->tor, t));
    V(inst, twist) = theta_top - y[THETA_BIT];
    if (m->soft_string) {
        double drag = 0.0;
        if (m->wall) {
            wall_nodes_advance(m->tor.nodes, &m->tor.A, &m->tor.B, t);
            /* the axial line's nodes carry the drag themselves */
            if (m->ax.nodes) wall_nodes_advance(m->ax.nodes, &m->ax.A, &m->ax.B, t);
            else
                drag = wall_nodes_axial_drag(m->tor.nodes, t);
        }
        V(inst, hook_load) = well_hook_load(&m->well, drag) -
                             (m->axial ? m->ax.Zp * (m->bit.hook_speed - 2 * line_wave_in_top(&m->ax, t)) : 0.0);
    } else {
        V(inst, hook_load) = m->weight - m->bit.rock.wob0 -
                             (m->axial ? m->ax.Zp * (m->bit.hook_speed - 2 * line_wave_in_top(&m->ax, t)) : 0.0);
    }
    bit_end_outputs(&m->bit, t, y);
}

static int dlpm_step(Instance *inst, void *model, double t_end)
{
    Dlpm *m = (Dlpm *)model;
    double t = m->t_comm, w_new = V(inst, drive_speed), v_new = V(inst, hook_speed);
    double chunk = m->delay_min - 4 * m->dt;
    const double *y;
    integrator_begin_step(&m->loop, t_end - m->t_comm);

    if (inst->inputs_changed && rhs_inputs_changed(m, inst)) {
        int was_free = m->loop.holding && m->bit.mode != MODE_STICK;
        /* what the solver computed past t_comm assumed the old inputs */
        if (record_depth(m, t)) return 1;
        take_inputs(m, inst);
        /* off the exact free path (a WOB now): the bit may have turned round meanwhile */
        if (was_free && !free_exact(m)) bit_end_resume_events(&m->bit, t, m->y);
        if (restart_at_comm_point(m)) return 1;
    } else if (record_depth(m, fmin(integrator_known_time(&m->loop), t_end))) {
        return 1;
    }
    if (!m->torque_mode && w_new != m->held.drive_speed) {
        if (line_jump_top(&m->tor, t, m->held.drive_speed, w_new)) return 1;
        m->held.drive_speed = w_new;
    }
    if (v_new != m->bit.hook_speed) {
        /* the rock frame and the top of the axial line move on at the new speed */
        if (m->axial && line_jump_top(&m->ax, t, m->bit.hook_speed, v_new)) return 1;
        bit_end_rebase_hook(&m->bit, t, v_new);
    }
    while (t < t_end) {
        double t_next = fmin(t_end, t + chunk);
        if (record_top(m, t_next) || integrator_advance(&m->loop, t_next, t_end)) return 1;
        t = t_next;
    }
    if (!(y = integrator_state_at(&m->loop, t_end))) return 1;
    memcpy(m->y, y, sizeof(double) * (size_t)m->n);
    if (!m->torque_mode) m->theta_top += m->held.drive_speed * (t_end - m->t_comm);
    m->t_comm = t_end;
    fill_outputs(m, inst, t_end);
    return 0;
}

/* ---- FMU state ---------------------------------------------------------------------- */

static int dlpm_save(Instance *inst, void *model, Writer *w)
{
    Dlpm *m = (Dlpm *)model;
    (void)inst;
    /* restart here, as a restored copy will: both then continue identically */
    if (record_depth(m, fmin(integrator_known_time(&m->loop), m->t_comm)) || restart_at_comm_point(m)) return 1;
    model_state_put_head(w, DLPM_STATE_VERSION, m->t_comm, m->y, MAX_STATES, &m->held);
    bit_end_save(&m->bit, w);
    put_double(w, m->theta_top);
    wave_save(&m->tor.A, w);
    wave_save(&m->tor.B, w);
    if (m->axial) {
        wave_save(&m->ax.A, w);
        wave_save(&m->ax.B, w);
    }
    if (m->wall) wall_nodes_save(m->tor.nodes, w);
    if (m->ax.nodes) wall_nodes_save(m->ax.nodes, w);
    if (m->soft_string) well_save(&m->well, w);
    return w->failed;
}

static int dlpm_restore(Instance *inst, void *model, Reader *r)
{
    Dlpm *m = (Dlpm *)model;
    if (model_state_get_head(inst, r, "dlpm", DLPM_STATE_VERSION, &m->t_comm, m->y, MAX_STATES, &m->held) ||
        bit_end_restore(&m->bit, r))
        return 1;
    m->theta_top = get_double(r);
    if (wave_restore(&m->tor.A, r) || wave_restore(&m->tor.B, r) || r->failed) return 1;
    if (m->axial && (wave_restore(&m->ax.A, r) || wave_restore(&m->ax.B, r) || r->failed)) return 1;
    if (m->wall && wall_nodes_restore(m->tor.nodes, r)) return 1;
    if (m->ax.nodes && wall_nodes_restore(m->ax.nodes, r)) return 1;
    if (m->soft_string && well_restore(&m->well, r)) return 1;
    if (m->wall) set_wall_levels(m);
    return restart_at_comm_point(m);
}

/* ---- energy ----------------------------------------------------------------------- */

/* Torsion as before; the axial line's kinetic and strain energy counted from the
 * static state, so the audit's axial input power is F1 V + W0 rop (F1 the dynamic
 * force at the hook, W0 the nominal WOB following the bit). */
static double stored_energy(void *model)
{
    Dlpm *m = (Dlpm *)model;
    double t = m->t_comm, e;
    e = line_energy(&m->tor, t, m->dt, top_speed(m) - line_wave_in_top(&m->tor, t),
                    m->y[W_BIT] - line_wave_in_bit(&m->tor, t));
    e += 0.5 * m->Jb * m->y[W_BIT] * m->y[W_BIT];
    if (m->torque_mode) e += 0.5 * m->Jd * m->y[W_TOP] * m->y[W_TOP];
    if (m->axial)
        e += line_energy(&m->ax, t, m->dt, m->bit.hook_speed - line_wave_in_top(&m->ax, t),
                         m->y[m->iv] - line_wave_in_bit(&m->ax, t)) +
             0.5 * m->Mb * m->y[m->iv] * m->y[m->iv];
    return e;
}

static int dlpm_lazy_output(Instance *inst, void *model, unsigned int vr, double *value)
{
    Dlpm *m = (Dlpm *)model;
    (void)inst;
    if (m->wall && (vr == VR_wall_drag || vr == VR_wall_power_min)) {
        double drag, stuck;
        if (vr == VR_wall_power_min) {
            *value = wall_nodes_min_power(m->tor.nodes, m->t_comm);
            if (m->ax.nodes) *value = fmin(*value, wall_nodes_min_power(m->ax.nodes, m->t_comm));
        } else if (m->ax.nodes) {
            wall_nodes_totals(m->ax.nodes, m->t_comm, &drag, &stuck);
            *value = drag;
        } else {
            *value = -wall_nodes_axial_drag(m->tor.nodes, m->t_comm);
        }
        return 1;
    }
    if (m->wall && wall_nodes_output(m->tor.nodes, vr, m->t_comm, value)) {
        /* the axial line's friction works too */
        if (vr == VR_wall_work && m->ax.nodes) *value += wall_nodes_dissipated(m->ax.nodes, m->t_comm);
        return 1;
    }
    return string_energy_output(vr, stored_energy, model, value);
}

/* ---- set-up ----------------------------------------------------------------------- */

/* The wall_segments elements: n_collar of the collar (at least one; none without a
 * collar), the rest of the pipe. */
static void wall_split(const Instance *inst, int *n_pipe, int *n_collar)
{
    int n = (int)V(inst, wall_segments);
    *n_collar = 0;
    if (V(inst, collar_length) > 0) {
        /* no collar element shorter than a pipe element; clamped as a double, since
         * hostile lengths (inf/inf, overflow) make the share non-finite */
        double share = floor(n * V(inst, collar_length) / (V(inst, pipe_length) + V(inst, collar_length)));
        *n_collar = share >= 1 ? (share < n ? (int)share : n) : 1;
    }
    *n_pipe = n - *n_collar < 1 ? 1 : n - *n_collar;
}

static int dlpm_validate(Instance *inst)
{
    int bad = 0, axial = V(inst, bit_rock_law) != BitRockLaw_imposed_wob;
    double rho = V(inst, density), G = V(inst, shear_modulus), E = V(inst, youngs_modulus), delay_min;
    bad |= string_validate(inst);
    bad |= instance_require(inst, V(inst, bha_inertia) > 0, "bha_inertia = %g kg.m2: must be > 0",
                            V(inst, bha_inertia));
    bad |= laws_validate(inst, "dlpm", 1);
    bad |= well_validate(inst);
    if (!bad && wall_friction_active(inst) && V(inst, collar_length) > 0) {
        /* a wave must take at least one node step over every collar element */
        int n_pipe, n_collar;
        wall_split(inst, &n_pipe, &n_collar);
        bad |= instance_require(inst, V(inst, collar_length) / n_collar >= V(inst, pipe_length) / n_pipe,
                                "wall_segments = %d, pipe_length = %g m, collar_length = %g m: the collar's element "
                                "(%g m) is shorter than a pipe element (%g m); raise wall_segments to at least %.0f",
                                (int)V(inst, wall_segments), V(inst, pipe_length), V(inst, collar_length),
                                V(inst, collar_length) / n_collar, V(inst, pipe_length) / n_pipe,
                                /* a double: a tiny collar needs more than an int holds */
                                ceil((V(inst, pipe_length) + V(inst, collar_length)) / V(inst, collar_length)));
    }
    bad |= model_tolerance_validate(inst);
    if (bad) return 1;
    {
        double ts = sqrt(rho / G), ta = sqrt(rho / E);
        delay_min = line_shortest_delay(V(inst, pipe_length) * ts, V(inst, collar_length) * ts);
        if (axial)
            delay_min = fmin(delay_min, line_shortest_delay(V(inst, pipe_length) * ta, V(inst, collar_length) * ta));
    }
    bad |= instance_require(inst, V(inst, wave_sample_time) <= delay_min / 8,
                            "wave_sample_time = %g s: must be at most 1/8 of the shortest wave delay (%g s)",
                            V(inst, wave_sample_time), delay_min / 8);
    {
        /* the wave histories keep a round trip of the slower (torsional) line, as line_init_waves */
        double trip = 2 * (V(inst, pipe_length) + V(inst, collar_length)) * sqrt(rho / G);
        double samples = (trip + 8 * V(inst, wave_sample_time)) / V(inst, wave_sample_time);
        bad |= instance_require(inst, samples <= WAVE_MAX_SAMPLES,
                                "pipe_length = %g m, collar_length = %g m, density = %g kg/m3, shear_modulus = %g Pa: "
                                "the torsional round trip of %g s is %.3g wave samples of wave_sample_time = %g s, "
                                "above the FMU's limit of %g (a shorter string or a longer wave_sample_time)",
                                V(inst, pipe_length), V(inst, collar_length), rho, G, trip, samples,
                                V(inst, wave_sample_time), WAVE_MAX_SAMPLES);
    }
    return bad;
}

static void dlpm_free(void *model)
{
    Dlpm *m = (Dlpm *)model;
    if (!m) return;
    integrator_free(&m->loop);
    line_free(&m->tor);
    line_free(&m->ax);
    well_free(&m->well);
    bit_end_free(&m->bit);
    free(m);
}

static void dlpm_log_statistics(Instance *inst, void *model)
{
    (void)inst;
    bit_end_log_statistics(&((Dlpm *)model)->bit, &((Dlpm *)model)->loop, "dlpm");
}

static void compute_frequencies(Dlpm *m, Instance *inst)
{
    double omega[5] = {0, 0, 0, 0, 0};
    int i;
    line_natural_frequencies(&m->tor, m->Jb, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_torsional_frequency_1 + i] = omega[i];
    memset(omega, 0, sizeof omega);
    /* the axial laws carry the BHA's axial mass at the bottom; imposed_wob none */
    line_natural_frequencies(&m->ax, m->axial ? m->Mb : 0.0, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_axial_frequency_1 + i] = omega[i];
}

/* initial_state = steady: the whole string turns at omega, pre-twisted to the
 * steady torque; the axial line moves down at the feed carrying the extra load the
 * bit needs.  Sets the waves' constant histories a0, b0 of both lines. */
static void steady_start(Dlpm *m, double omega, double *a0, double *b0, double *ax_a0, double *ax_b0)
{
    double torque;
    BitLoad L;
    L.e = 0.0, L.w = omega, L.v = m->bit.hook_speed, L.wob = m->bit.rock.wob0;
    m->bit.dir = omega >= 0 ? 1 : -1;
    bit_end_steady(&m->bit, omega, 0, 0.0, &L);
    if (m->bit.has_stick && fabs(omega) < m->bit.friction.band) {
        omega = 0;
        torque = m->held.mud_torque;
    } else {
        m->bit.mode = m->bit.has_stick ? MODE_SLIP : MODE_FREE;
        torque = bit_end_steady_torque(&m->bit, &L, omega) + m->Cb * omega + m->held.mud_torque;
    }
    *b0 = 0.5 * (omega - torque / m->tor.Zb);
    m->y[W_BIT] = omega;
    m->y[W_TOP] = omega;
    if (m->wall) {
        /* the torque grows up the string by the wall's dynamic friction */
        double twist, top_torque = wall_nodes_steady(m->tor.nodes, omega, torque, m->tor.nodes->v, &twist);
        *a0 = 0.5 * (omega + top_torque / m->tor.Zp);
        m->y[THETA_TOP] = twist;
    } else {
        *a0 = 0.5 * (omega + torque / m->tor.Zp);
        m->y[THETA_TOP] = torque * m->compliance;
    }
    m->theta_top = m->y[THETA_TOP];
    m->held.drive_speed = m->torque_mode ? 0 : omega;
    if (m->axial) {
        double F = L.wob - m->bit.rock.wob0 + m->Cab * L.v;
        m->y[m->iv] = L.v;
        *ax_a0 = 0.5 * (L.v + F / m->ax.Zp);
        if (m->ax.nodes) {
            /* the push grows up the string by the wall's drag */
            double stretch, top_force = wall_nodes_steady(m->ax.nodes, L.v, F, omega, &stretch);
            *ax_a0 = 0.5 * (L.v + top_force / m->ax.Zp);
        }
        *ax_b0 = 0.5 * (L.v - F / m->ax.Zb);
    }
}

/* Wall friction: the pipe and collar split into wall_segments elements with a
 * friction node at each boundary between them, on a grid of the pipe elements' delay.
 * With an axial bit-rock law the axial line gets nodes at the same places, on its
 * own grid (the axial pipe element's delay), coupled to the torsional ones. */
static int add_wall_nodes(Dlpm *m, Instance *inst)
{
    WallLineGeometry g, ga;
    int n_collar, n_pipe, j, axial = V(inst, bit_rock_law) != BitRockLaw_imposed_wob;
    double L = V(inst, pipe_length) + V(inst, collar_length), *tops, h, h_axial = HUGE_VAL;
    WallNodes *nodes;
    wall_split(inst, &n_pipe, &n_collar);
    g.Zp = m->tor.Zp, g.Zc = m->tor.Zc, g.tau_p = m->tor.tau_p, g.tau_c = m->tor.tau_c;
    g.Lp = V(inst, pipe_length), g.Lc = V(inst, collar_length);
    g.rp = 0.5 * V(inst, pipe_od), g.rc = 0.5 * V(inst, collar_od);
    h = wall_nodes_grid(&g, n_pipe);
    if (axial) {
        ga = g;
        ga.Zp = m->ax.Zp, ga.Zc = m->ax.Zc, ga.tau_p = m->ax.tau_p, ga.tau_c = m->ax.tau_c;
        h_axial = wall_nodes_grid(&ga, n_pipe);
    }
    /* the ends' waves finely enough that the solver may step half a node step */
    m->dt = fmin(V(inst, wave_sample_time), fmin(h, h_axial) / 8);
    if (line_add_wall_nodes(&m->tor, &g, n_pipe, n_collar, h, inst->time, m->dt)) return 1;
    nodes = m->tor.nodes;
    nodes->ratio = V(inst, wall_friction_ratio);
    nodes->band = V(inst, wall_karnopp_band);
    if (axial) {
        if (line_add_wall_nodes(&m->ax, &ga, n_pipe, n_collar, h_axial, inst->time, m->dt)) return 1;
        m->ax.nodes->axial = 1;
        m->ax.nodes->ratio = nodes->ratio, m->ax.nodes->band = nodes->band;
        m->ax.nodes->coupled = nodes, nodes->coupled = m->ax.nodes;
    }
    tops = (double *)malloc(sizeof(double) * (size_t)(nodes->n + 1));
    if (!tops) return 1;
    for (j = 0; j < nodes->n; j++) tops[j] = nodes->top[j];
    tops[nodes->n] = L;
    j = well_init(&m->well, inst, tops, nodes->n, m->Mb);
    free(tops);
    if (j) return 1;
    update_wall(m, inst);
    return 0;
}

static int dlpm_create(Instance *inst, void **model)
{
    Dlpm *m = (Dlpm *)calloc(1, sizeof *m);
    double t0 = inst->time, mass, a0 = 0, b0 = 0, ax_a0 = 0, ax_b0 = 0, omega = 0, atol[MAX_STATES];
    SolverConfig config = {0}; /* fields added later stay zero (their defaults) */
    int i, steady = V(inst, initial_state) == InitialState_steady;
    if (!m) return 1;
    *model = m;
    m->inst = inst;
    string_lines(inst, &m->tor, &m->ax, &m->compliance, &mass);
    m->dt = V(inst, wave_sample_time);
    m->Mb = V(inst, axial_mass);
    m->wall = wall_friction_active(inst);
    if (m->wall && add_wall_nodes(m, inst)) return 1;
    m->soft_string = m->wall || !well_is_plain(inst);
    if (m->soft_string && !m->wall && well_init_uniform(&m->well, inst, m->Mb)) return 1;
    m->torque_mode = V(inst, drive_mode) == DriveMode_torque;
    m->Jb = V(inst, bha_inertia);
    m->Cb = V(inst, bha_damping);
    m->Jd = V(inst, drive_inertia);
    m->Cd = V(inst, drive_damping);
    m->Cab = V(inst, axial_damping);
    m->weight = GRAVITY * (mass + m->Mb);
    m->held.mud_torque = V(inst, mud_torque);
    m->held.drive_torque = V(inst, drive_torque);
    m->t_comm = t0;
    if (bit_end_init(&m->bit, inst, &LINE_DRIVE, m, t0, m->dt)) return 1;
    m->axial = m->bit.axial;
    m->delay_min = m->axial ? fmin(m->tor.delay_min, m->ax.delay_min) : m->tor.delay_min;
    m->n = m->torque_mode ? 4 : 2;
    m->iu = m->iv = -1;
    if (m->axial) {
        m->iu = m->n++;
        m->iv = m->n++;
    }
    bit_end_set_indices(&m->bit, W_BIT, THETA_BIT, m->iu, m->iv);

    /* initial state: rest, or steady rotation at the start value of drive_speed; at
     * rest the top starts at rest too, a non-zero drive_speed is a step at t0 */
    if (steady) {
        omega = V(inst, drive_speed);
        steady_start(m, omega, &a0, &b0, &ax_a0, &ax_b0);
        omega = m->y[W_BIT]; /* 0 when the string starts stuck */
    }
    if (line_init_waves(&m->tor, t0, m->dt, a0, b0)) return 1;
    if (m->axial) {
        if (line_init_waves(&m->ax, t0, m->dt, ax_a0, ax_b0)) return 1;
        m->y[m->iu] = 0.0;
        if (m->y[m->iv] != m->bit.hook_speed && line_jump_top(&m->ax, t0, m->y[m->iv], m->bit.hook_speed)) return 1;
    }
    /* the surface cut so far: flat at rest, the steady helix when drilling */
    if (depth_record_seed(&m->bit.depth, omega, bit_end_depth(&m->bit, t0, m->y), m->bit.hook_speed)) return 1;
    bit_end_start(&m->bit, t0, m->y, !steady);

    config.rtol = model_relative_tolerance(inst, m->axial ? DLPM_AXIAL_REL_TOLERANCE : DLPM_REL_TOLERANCE);
    for (i = 0; i < MAX_STATES; i++) atol[i] = 1e-3 * config.rtol;
    if (m->axial) atol[m->iu] = atol[m->iv] = 1e-6 * config.rtol;
    config.n = m->n;
    config.nroots = m->bit.nroots;
    config.method = model_solver_method(inst, SOLVER_ADAMS, SOLVER_BDF_DENSE);
    config.atol = atol;
    config.max_step = m->delay_min - 4 * m->dt;
    config.max_order = MAX_ORDER;
    /* long steps (torsion only) serve many communication points and samples each */
    config.cache_dense = 1;
    config.rhs = rhs;
    config.roots = bit_end_root_functions;
    config.user = m;
    config.roots_user = &m->bit;
    /* a communication point on a wave sample time reuses that sample's dense output */
    if (integrator_init(&m->loop, inst, "dlpm", &config, t0, m->y, &LINE_HOOKS, m, 1e-12)) return 1;
    if ((exact_stick(m) || free_exact(m)) && enter_mode(m, t0, m->y)) return 1;

    compute_frequencies(m, inst);
    if (!m->torque_mode && V(inst, drive_speed) != m->held.drive_speed) {
        if (line_jump_top(&m->tor, t0, m->held.drive_speed, V(inst, drive_speed))) return 1;
        m->held.drive_speed = V(inst, drive_speed);
    }
    fill_outputs(m, inst, t0);
    return 0;
}

const ModelOps DLPM_MODEL = MODEL_OPS(dlpm, "dlpm");
