/* DLPM: distributed-lumped torsional model (Alkaragoolee & Bryant 2021).
 *
 * The drill pipe and, optionally, the drill collar are lossless torsional
 * transmission lines.  Speed w and torque T in a section are carried by a
 * down-going wave a = (w + T/Z)/2 and an up-going wave b = (w - T/Z)/2 that travel
 * unchanged over the section's delay tau = L sqrt(rho/G).  Only two waves are stored:
 * A, what leaves the top downwards, and B, what leaves the bit upwards; the
 * pipe-collar joint is memoryless, so everything arriving at either end is a fixed
 * combination of A and B at known earlier times (reflection and transmission at the
 * joint included, to all orders).
 *
 * The lumped ends are the only ODEs: the BHA (and the drive in torque mode), with
 * the incoming wave as a known forcing.  CVODE integrates them with root functions
 * for the Karnopp stick/slip switches, so transitions are located, not chattered.
 * CVODE steps freely (never more than the shortest delay, so the forcing is always
 * known) and the communication points are served from its dense output; it is
 * restarted only where the right-hand side changes discontinuously. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../bitlaws/friction.h"
#include "../instance.h"
#include "../line_modes.h"
#include "../serialize.h"
#include "../solver.h"
#include "../wave_history.h"

#define PI 3.141592653589793

enum { W_BIT, THETA_BIT, W_TOP, THETA_TOP, MAX_STATES };
#ifndef MAX_ORDER
#define MAX_ORDER 5
#endif
typedef enum { MODE_FREE, MODE_STICK, MODE_SLIP } BitMode;

typedef struct {
    Instance *inst;
    /* line */
    int has_collar;
    double Zp, Zc, Zb;          /* impedances: pipe, collar, bottom section [N.m.s/rad] */
    double tau_p, tau_c;        /* one-way delays [s] */
    double Rp, Tcp, Tpc, Rc;    /* joint: b_pipe = Rp a_pipe + Tcp b_collar; a_collar = Tpc a_pipe + Rc b_collar */
    double compliance;          /* sum L/(G J) [rad/(N.m)] */
    double delay_min, dt;       /* shortest delay used, wave sample spacing [s] */
    WaveHistory A, B;
    /* lumped ends and friction */
    int torque_mode;
    double Jb, Cb, Jd, Cd;
    Friction friction;
    /* inputs held over the current step */
    double w_drive, wob, mud, drive_torque;
    /* state */
    Solver *solver;
    int n;                      /* CVODE states: 2 (speed mode) or 4 */
    double y[MAX_STATES];       /* at the last communication point */
    double theta_top;           /* speed mode: surface angle, exact for held speeds */
    BitMode mode;
    int dir;                    /* MODE_SLIP: +1/-1, the sliding direction */
    /* A root CVODE found beyond the current communication point: handled (solver
     * restarted) only when the clock reaches it, so dense output up to it stays valid. */
    int root_pending;
    double t_root, y_root[MAX_STATES];
    /* Speed mode, bit stuck: nothing moves, so the solution is known exactly without
     * CVODE up to t_known; the break-away is found by scanning the arriving wave. */
    double t_known, y_stuck[MAX_STATES];
    /* the last dense-output evaluation, reused when a communication point falls on
     * a wave sample time (CVodeGetDky is the costliest call per step) */
    double dense_t, dense_y[MAX_STATES];
    int dense_valid;
    double t_comm;
} Dlpm;

/* ---- waves ------------------------------------------------------------------------ */

/* the down-going wave arriving at the bit at time t */
static double wave_in_bit(Dlpm *m, double t)
{
    if (!m->has_collar) return wave_at(&m->A, t - m->tau_p);
    return m->Tpc * wave_at(&m->A, t - m->tau_p - m->tau_c) + m->Rc * wave_at(&m->B, t - 2 * m->tau_c);
}

/* the up-going wave arriving at the top at time t */
static double wave_in_top(Dlpm *m, double t)
{
    if (!m->has_collar) return wave_at(&m->B, t - m->tau_p);
    return m->Rp * wave_at(&m->A, t - 2 * m->tau_p) + m->Tcp * wave_at(&m->B, t - m->tau_p - m->tau_c);
}

/* torque applied to the bit by everything but friction, at bit speed w */
static double applied_torque(Dlpm *m, double t, double w)
{
    return m->Zb * (2 * wave_in_bit(m, t) - w) - m->Cb * w - m->mud;
}

static double friction_torque(Dlpm *m, double t, double w)
{
    switch (m->mode) {
    case MODE_STICK: return applied_torque(m, t, 0.0);
    case MODE_SLIP: return m->dir * friction_slip_torque(&m->friction, m->wob, fabs(w));
    case MODE_FREE: break;
    }
    return friction_smooth_torque(&m->friction, m->wob, w);
}

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Dlpm *m = (Dlpm *)user;
    if (m->mode == MODE_STICK) {
        ydot[W_BIT] = 0.0;
        ydot[THETA_BIT] = 0.0;
    } else {
        ydot[W_BIT] = (applied_torque(m, t, y[W_BIT]) - friction_torque(m, t, y[W_BIT])) / m->Jb;
        ydot[THETA_BIT] = y[W_BIT];
    }
    if (m->torque_mode) {
        double T1 = m->Zp * (y[W_TOP] - 2 * wave_in_top(m, t));
        ydot[W_TOP] = (m->drive_torque - m->Cd * y[W_TOP] - T1) / m->Jd;
        ydot[THETA_TOP] = y[W_TOP];
    }
    return 0;
}

/* Karnopp switches: slipping, the bit entering the band from either side;
 * stuck, the applied torque reaching the static friction in either direction. */
static int roots(double t, const double *y, double *g, void *user)
{
    Dlpm *m = (Dlpm *)user;
    if (m->mode == MODE_STICK) {
        double Tab = applied_torque(m, t, 0.0), Ts = friction_static_torque(&m->friction, m->wob);
        g[0] = Tab - Ts;
        g[1] = -Tab - Ts;
    } else {
        g[0] = m->dir * y[W_BIT] - m->friction.band;
        g[1] = m->dir * y[W_BIT] + m->friction.band;
    }
    return 0;
}

/* Root directions and step limit of the current bit mode.  Stuck, the right-hand
 * side of the bit is zero and CVODE's error control would take its longest steps;
 * but the root function follows the arriving wave, so the steps must resolve the
 * wave's samples, or a crossing of the static friction inside one step goes unseen. */
static int set_mode_settings(Dlpm *m)
{
    int up[2] = {1, 1}, down[2] = {-1, -1};
    if (m->mode == MODE_FREE) return 0;
    if (solver_set_max_step(m->solver, m->mode == MODE_STICK ? m->dt : m->delay_min - 4 * m->dt)) return 1;
    return solver_set_root_directions(m->solver, m->mode == MODE_STICK ? up : down);
}

static int exact_stick(const Dlpm *m) { return m->mode == MODE_STICK && !m->torque_mode; }

/* ---- recording the waves that leave the ends -------------------------------------- */

/* CVODE's dense output at t; valid within the last step */
static int dense_state(Dlpm *m, double t, double *y)
{
    if (!(m->dense_valid && fabs(t - m->dense_t) <= 1e-12 * fmax(1.0, fabs(t)))) {
        if (solver_state_at(m->solver, t, m->dense_y)) return 1;
        m->dense_t = t;
        m->dense_valid = 1;
    }
    memcpy(y, m->dense_y, sizeof m->dense_y);
    return 0;
}

/* Record A and B at the grid times up to t_limit, where CVODE's dense output holds. */
static int record_from_solver(Dlpm *m, double t_limit)
{
    double y[MAX_STATES];
    while (wave_next_time(&m->B) <= t_limit) {
        double s = wave_next_time(&m->B);
        if (dense_state(m, s, y)) return 1;
        if (wave_push_next(&m->B, y[W_BIT] - wave_in_bit(m, s))) return 1;
    }
    while (m->torque_mode && wave_next_time(&m->A) <= t_limit) {
        double s = wave_next_time(&m->A);
        if (dense_state(m, s, y)) return 1;
        if (wave_push_next(&m->A, y[W_TOP] - wave_in_top(m, s))) return 1;
    }
    return 0;
}

/* Stuck in speed mode: the bit is at rest, so it sends back -(what arrives). */
static int record_stuck(Dlpm *m, double t_limit)
{
    while (wave_next_time(&m->B) <= t_limit) {
        double s = wave_next_time(&m->B);
        if (wave_push_next(&m->B, -wave_in_bit(m, s))) return 1;
    }
    return 0;
}

/* Speed mode: the top speed is the held input, so A is known up to t_limit. */
static int record_top(Dlpm *m, double t_limit)
{
    while (wave_next_time(&m->A) <= t_limit) {
        double s = wave_next_time(&m->A);
        if (wave_push_next(&m->A, m->w_drive - wave_in_top(m, s))) return 1;
    }
    return 0;
}

/* ---- events ----------------------------------------------------------------------- */

static const char *mode_name(Dlpm *m)
{
    return m->mode == MODE_STICK ? "stick" : m->mode == MODE_SLIP ? (m->dir > 0 ? "slip forward" : "slip backward")
                                                                   : "free";
}

/* Decide stick or slip for a bit at rest (w = 0) at time t. */
static void settle_at_rest(Dlpm *m, double t)
{
    double Tab = applied_torque(m, t, 0.0), Ts = friction_static_torque(&m->friction, m->wob);
    if (fabs(Tab) <= Ts) {
        m->mode = MODE_STICK;
    } else {
        m->mode = MODE_SLIP;
        m->dir = Tab > 0 ? 1 : -1;
    }
}

/* Stuck from t: keep the state, leave CVODE alone until the break-away. */
static int enter_mode(Dlpm *m, double t, const double *y)
{
    if (exact_stick(m)) {
        m->t_known = t;
        memcpy(m->y_stuck, y, sizeof m->y_stuck);
        return 0;
    }
    m->dense_valid = 0;
    if (solver_reinit(m->solver, t, y)) return 1;
    return set_mode_settings(m);
}

static void log_transition(Dlpm *m, double t, BitMode before)
{
    instance_log(m->inst, fmi2OK, LOG_EVENTS, "t = %.9g s: bit %s -> %s (applied torque %.6g N.m, static %.6g N.m)", t,
                 before == MODE_STICK ? "stick" : "slip", mode_name(m), applied_torque(m, t, 0.0),
                 friction_static_torque(&m->friction, m->wob));
}

/* First time in (ta, tb] at which the applied torque on the stuck bit exceeds the
 * static friction, or +inf.  The torque follows the interpolated wave history, so
 * sampling at half the wave's sample spacing resolves every crossing it can make. */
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

static int handle_root(Dlpm *m, double t, double *y)
{
    BitMode before = m->mode;
    int dir_before = m->dir;
    y[W_BIT] = 0.0; /* slipping: entered the band, the bit counts as at rest; stuck: it is at rest */
    if (before == MODE_STICK) {
        /* the applied torque reached the static friction: break away (a re-test
         * here could read the root's rounding as "still stuck" and loop) */
        m->mode = MODE_SLIP;
        m->dir = applied_torque(m, t, 0.0) > 0 ? 1 : -1;
    } else {
        settle_at_rest(m, t);
    }
    if (m->mode != before || m->dir != dir_before) log_transition(m, t, before);
    return enter_mode(m, t, y);
}

/* ---- stepping --------------------------------------------------------------------- */

static void read_inputs(Dlpm *m, const Instance *inst)
{
    m->wob = V(inst, wob_setpoint);
    m->mud = V(inst, mud_torque);
    m->drive_torque = V(inst, drive_torque);
    friction_read(&m->friction, inst);
}

/* inputs that enter the ODEs directly force a restart at the communication point */
static int rhs_inputs_changed(Dlpm *m, const Instance *inst)
{
    Friction f;
    friction_read(&f, inst);
    return m->wob != V(inst, wob_setpoint) || m->mud != V(inst, mud_torque) ||
           (m->torque_mode && m->drive_torque != V(inst, drive_torque)) || memcmp(&f, &m->friction, sizeof f) != 0;
}

static int restart_at_comm_point(Dlpm *m)
{
    double t = m->t_comm;
    m->root_pending = 0;
    wave_truncate_after(&m->B, t);
    if (m->torque_mode) wave_truncate_after(&m->A, t);
    if (m->mode == MODE_STICK) settle_at_rest(m, t);
    return enter_mode(m, t, m->y);
}

static void fill_outputs(Dlpm *m, Instance *inst, double t)
{
    const double *y = m->y;
    double w_top = m->torque_mode ? y[W_TOP] : m->w_drive;
    double theta_top = m->torque_mode ? y[THETA_TOP] : m->theta_top;
    V(inst, bit_speed) = y[W_BIT];
    V(inst, bit_angle) = y[THETA_BIT];
    V(inst, surface_speed) = w_top;
    V(inst, surface_torque) = m->Zp * (w_top - 2 * wave_in_top(m, t));
    V(inst, twist) = theta_top - y[THETA_BIT];
    V(inst, wob) = m->wob;
    V(inst, tob) = friction_torque(m, t, y[W_BIT]);
    V(inst, stuck) = m->mode == MODE_STICK;
}

static int dlpm_step(Instance *inst, void *model, double t_end)
{
    Dlpm *m = (Dlpm *)model;
    double t = m->t_comm, y[MAX_STATES];
    double w_new = V(inst, drive_speed);
    double chunk = m->delay_min - 4 * m->dt;
    double top_to_bit = m->tau_p + (m->has_collar ? m->tau_c : 0.0);

    if (inst->inputs_changed && rhs_inputs_changed(m, inst)) {
        read_inputs(m, inst);
        if (restart_at_comm_point(m)) return 1;
    }
    if (!m->torque_mode && w_new != m->w_drive) {
        /* a step in the held top speed: an exact jump in the wave leaving the top */
        double b = wave_in_top(m, t);
        if (wave_push_jump(&m->A, t, m->w_drive - b, w_new - b)) return 1;
        m->w_drive = w_new;
    }
    while (t < t_end) {
        double t_next = fmin(t_end, t + chunk);
        if (!m->torque_mode) {
            if (record_top(m, t_next)) return 1;
            /* never integrate where the wave arriving from the top is not yet known */
            if (solver_set_stop_time(m->solver, wave_last_time(&m->A) - 2 * m->dt + top_to_bit)) return 1;
        }
        for (;;) {
            double t_reached;
            int root;
            if (m->root_pending) {
                if (m->t_root > t_next) break;
                m->root_pending = 0;
                if (handle_root(m, m->t_root, m->y_root)) return 1;
            }
            if (exact_stick(m)) {
                double t_break, t_to;
                if (m->t_known >= t_next) break;
                t_break = find_break_away(m, m->t_known, t_next);
                t_to = fmin(t_break, t_next);
                if (record_stuck(m, t_to)) return 1;
                m->t_known = t_to;
                if (t_break <= t_next) {
                    m->mode = MODE_SLIP;
                    m->dir = applied_torque(m, t_break, 0.0) > 0 ? 1 : -1;
                    log_transition(m, t_break, MODE_STICK);
                    if (enter_mode(m, t_break, m->y_stuck)) return 1;
                }
                continue;
            }
            if (solver_time(m->solver) >= t_next) break;
            m->dense_valid = 0;
            if (solver_step(m->solver, t_next, &t_reached, y, &root)) {
                instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "dlpm: the integration failed at t = %.9g s",
                             solver_time(m->solver));
                return 1;
            }
            if (record_from_solver(m, t_reached)) return 1;
            if (root) {
                m->root_pending = 1;
                m->t_root = t_reached;
                memcpy(m->y_root, y, sizeof y);
            }
        }
        t = t_next;
    }
    if (exact_stick(m))
        memcpy(m->y, m->y_stuck, sizeof m->y);
    else if (dense_state(m, t_end, m->y))
        return 1;
    if (!m->torque_mode) m->theta_top += m->w_drive * (t_end - m->t_comm);
    m->t_comm = t_end;
    fill_outputs(m, inst, t_end);
    return 0;
}

/* ---- energy ----------------------------------------------------------------------- */

/* wave values over a window ending at the communication point: the newest samples
 * may lie a little before t, so the exact end values close the window */
static double integral_of_squares(Dlpm *m, double t0, double t1, double (*f)(Dlpm *, double))
{
    int n = (int)ceil((t1 - t0) / m->dt), i;
    double h, sum;
    if (n < 2) n = 2;
    h = (t1 - t0) / n;
    sum = 0.5 * (pow(f(m, t0), 2) + pow(f(m, t1), 2));
    for (i = 1; i < n; i++) sum += pow(f(m, t0 + i * h), 2);
    return sum * h;
}

static double edge_A(Dlpm *m, double s)
{
    double last = wave_last_time(&m->A);
    if (s <= last) return wave_at(&m->A, s);
    {
        double w_top = m->torque_mode ? m->y[W_TOP] : m->w_drive;
        double at_t = w_top - wave_in_top(m, m->t_comm);
        double v_last = wave_at(&m->A, last);
        return v_last + (at_t - v_last) * (s - last) / (m->t_comm - last);
    }
}

static double edge_B(Dlpm *m, double s)
{
    double last = wave_last_time(&m->B);
    if (s <= last) return wave_at(&m->B, s);
    {
        double at_t = m->y[W_BIT] - wave_in_bit(m, m->t_comm);
        double v_last = wave_at(&m->B, last);
        return v_last + (at_t - v_last) * (s - last) / (m->t_comm - last);
    }
}

static double pipe_up(Dlpm *m, double s)
{
    if (!m->has_collar) return edge_B(m, s);
    return m->Rp * edge_A(m, s - m->tau_p) + m->Tcp * edge_B(m, s - m->tau_c);
}

static double collar_down(Dlpm *m, double s)
{
    return m->Tpc * edge_A(m, s - m->tau_p) + m->Rc * edge_B(m, s - m->tau_c);
}

/* A section of impedance Z stores Z * integral(a^2 + b^2) over the waves in flight
 * (rho J (a^2 + b^2) per metre, one metre of line = 1/c seconds of wave). */
static double stored_energy(Dlpm *m)
{
    double t = m->t_comm, e;
    e = m->Zp * (integral_of_squares(m, t - m->tau_p, t, edge_A) + integral_of_squares(m, t - m->tau_p, t, pipe_up));
    if (m->has_collar)
        e += m->Zc *
             (integral_of_squares(m, t - m->tau_c, t, collar_down) + integral_of_squares(m, t - m->tau_c, t, edge_B));
    e += 0.5 * m->Jb * m->y[W_BIT] * m->y[W_BIT];
    if (m->torque_mode) e += 0.5 * m->Jd * m->y[W_TOP] * m->y[W_TOP];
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

#define DLPM_STATE_VERSION 1L

static int dlpm_save(Instance *inst, void *model, Writer *w)
{
    Dlpm *m = (Dlpm *)model;
    (void)inst;
    /* restart here, as a restored copy will: both then continue identically */
    if (restart_at_comm_point(m)) return 1;
    put_int(w, DLPM_STATE_VERSION);
    put_double(w, m->t_comm);
    put_doubles(w, m->y, MAX_STATES);
    put_double(w, m->theta_top);
    put_int(w, m->mode);
    put_int(w, m->dir);
    put_double(w, m->w_drive);
    put_double(w, m->wob);
    put_double(w, m->mud);
    put_double(w, m->drive_torque);
    put_bytes(w, &m->friction, sizeof m->friction);
    wave_save(&m->A, w);
    wave_save(&m->B, w);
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
    m->mode = (BitMode)get_int(r);
    m->dir = (int)get_int(r);
    m->w_drive = get_double(r);
    m->wob = get_double(r);
    m->mud = get_double(r);
    m->drive_torque = get_double(r);
    get_bytes(r, &m->friction, sizeof m->friction);
    if (wave_restore(&m->A, r) || wave_restore(&m->B, r) || r->failed) return 1;
    return restart_at_comm_point(m);
}

/* ---- set-up ----------------------------------------------------------------------- */

static double polar_moment(double od, double id) { return PI / 32.0 * (pow(od, 4) - pow(id, 4)); }

static int require(Instance *inst, int ok, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* log "name = value unit: must be ..." when a physical condition fails */
static int require(Instance *inst, int ok, const char *fmt, ...)
{
    char message[512];
    va_list args;
    if (ok) return 0;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fmi2ExitInitializationMode: %s", message);
    return 1;
}

static int dlpm_validate(Instance *inst)
{
    int bad = 0;
    double rho = V(inst, density), G = V(inst, shear_modulus), delay_min;
    bad |= require(inst, V(inst, pipe_length) > 0, "pipe_length = %g m: must be > 0", V(inst, pipe_length));
    bad |= require(inst, V(inst, pipe_od) > 0, "pipe_od = %g m: must be > 0", V(inst, pipe_od));
    bad |= require(inst, V(inst, pipe_id) < V(inst, pipe_od), "pipe_id = %g m: must be smaller than pipe_od = %g m",
                   V(inst, pipe_id), V(inst, pipe_od));
    if (V(inst, collar_length) > 0) {
        bad |= require(inst, V(inst, collar_od) > 0, "collar_od = %g m: must be > 0", V(inst, collar_od));
        bad |= require(inst, V(inst, collar_id) < V(inst, collar_od),
                       "collar_id = %g m: must be smaller than collar_od = %g m", V(inst, collar_id), V(inst, collar_od));
    }
    bad |= require(inst, rho > 0, "density = %g kg/m3: must be > 0", rho);
    bad |= require(inst, G > 0, "shear_modulus = %g Pa: must be > 0", G);
    bad |= require(inst, V(inst, youngs_modulus) > 0, "youngs_modulus = %g Pa: must be > 0",
                   V(inst, youngs_modulus));
    bad |= require(inst, V(inst, bha_inertia) > 0, "bha_inertia = %g kg.m2: must be > 0", V(inst, bha_inertia));
    if (V(inst, drive_mode) == DriveMode_torque)
        bad |= require(inst, V(inst, drive_inertia) > 0, "drive_inertia = %g kg.m2: must be > 0 in torque mode",
                       V(inst, drive_inertia));
    if (V(inst, friction_law) != FrictionLaw_none)
        bad |= require(inst, V(inst, bit_radius) > 0, "bit_radius = %g m: must be > 0", V(inst, bit_radius));
    if (V(inst, friction_law) == FrictionLaw_karnopp_stribeck)
        bad |= require(inst, V(inst, karnopp_band) > 0, "karnopp_band = %g rad/s: must be > 0",
                       V(inst, karnopp_band));
    if (bad) return 1;
    {
        double slowness = sqrt(rho / G), tp = V(inst, pipe_length) * slowness, tc = V(inst, collar_length) * slowness;
        delay_min = tc > 0 ? fmin(2 * tc, fmin(2 * tp, tp + tc)) : tp;
    }
    return require(inst, V(inst, wave_sample_time) <= delay_min / 8,
                   "wave_sample_time = %g s: must be at most 1/8 of the shortest wave delay (%g s)",
                   V(inst, wave_sample_time), delay_min / 8);
}

static void dlpm_free(void *model)
{
    Dlpm *m = (Dlpm *)model;
    if (!m) return;
    solver_free(m->solver);
    wave_free(&m->A);
    wave_free(&m->B);
    free(m);
}

static void compute_frequencies(Dlpm *m, Instance *inst)
{
    LineSection torsion[2], axial[2];
    double omega[5] = {0, 0, 0, 0, 0}, rho = V(inst, density), E = V(inst, youngs_modulus);
    int i, ns = m->has_collar ? 2 : 1;
    double area_p = PI / 4 * (pow(V(inst, pipe_od), 2) - pow(V(inst, pipe_id), 2));
    double area_c = PI / 4 * (pow(V(inst, collar_od), 2) - pow(V(inst, collar_id), 2));
    torsion[0].delay = m->tau_p, torsion[0].impedance = m->Zp;
    torsion[1].delay = m->tau_c, torsion[1].impedance = m->Zc;
    line_frequencies(torsion, ns, m->Jb, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_torsional_frequency_1 + i] = omega[i];
    axial[0].delay = V(inst, pipe_length) * sqrt(rho / E), axial[0].impedance = area_p * sqrt(E * rho);
    axial[1].delay = V(inst, collar_length) * sqrt(rho / E), axial[1].impedance = area_c * sqrt(E * rho);
    memset(omega, 0, sizeof omega);
    line_frequencies(axial, ns, 0.0, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_axial_frequency_1 + i] = omega[i];
}

static int dlpm_create(Instance *inst, void **model)
{
    Dlpm *m = (Dlpm *)calloc(1, sizeof *m);
    double rho = V(inst, density), G = V(inst, shear_modulus), t0 = inst->time;
    double Jp, Jc, keep, a0 = 0, b0 = 0, torque = 0, omega = V(inst, drive_speed);
    double atol[MAX_STATES];
    SolverConfig config = {0}; /* fields added later stay zero (their defaults) */
    int i;
    if (!m) return 1;
    *model = m;
    m->inst = inst;
    Jp = polar_moment(V(inst, pipe_od), V(inst, pipe_id));
    m->Zp = Jp * sqrt(G * rho);
    m->tau_p = V(inst, pipe_length) * sqrt(rho / G);
    m->compliance = V(inst, pipe_length) / (G * Jp);
    m->has_collar = V(inst, collar_length) > 0;
    m->Zb = m->Zp;
    if (m->has_collar) {
        Jc = polar_moment(V(inst, collar_od), V(inst, collar_id));
        m->Zc = Jc * sqrt(G * rho);
        m->tau_c = V(inst, collar_length) * sqrt(rho / G);
        m->compliance += V(inst, collar_length) / (G * Jc);
        m->Zb = m->Zc;
        m->Rp = (m->Zp - m->Zc) / (m->Zp + m->Zc);
        m->Tcp = 2 * m->Zc / (m->Zp + m->Zc);
        m->Tpc = 2 * m->Zp / (m->Zp + m->Zc);
        m->Rc = (m->Zc - m->Zp) / (m->Zp + m->Zc);
        m->delay_min = fmin(2 * m->tau_c, fmin(2 * m->tau_p, m->tau_p + m->tau_c));
    } else {
        m->delay_min = m->tau_p;
    }
    m->dt = V(inst, wave_sample_time);
    m->torque_mode = V(inst, drive_mode) == DriveMode_torque;
    m->Jb = V(inst, bha_inertia);
    m->Cb = V(inst, bha_damping);
    m->Jd = V(inst, drive_inertia);
    m->Cd = V(inst, drive_damping);
    read_inputs(m, inst);
    m->n = m->torque_mode ? 4 : 2;
    m->t_comm = t0;
    m->mode = MODE_FREE;

    /* initial state: rest, or steady rotation at the start value of drive_speed */
    if (V(inst, initial_state) == InitialState_steady) {
        m->dir = omega >= 0 ? 1 : -1;
        if (friction_has_stick(&m->friction) && fabs(omega) < m->friction.band) {
            omega = 0;
            torque = m->mud;
        } else {
            m->mode = friction_has_stick(&m->friction) ? MODE_SLIP : MODE_FREE;
            torque = m->mode == MODE_SLIP ? m->dir * friction_slip_torque(&m->friction, m->wob, fabs(omega))
                                          : friction_smooth_torque(&m->friction, m->wob, omega);
            torque += m->Cb * omega + m->mud;
        }
        a0 = 0.5 * (omega + torque / m->Zp);
        b0 = 0.5 * (omega - torque / m->Zb);
        m->y[W_BIT] = omega;
        m->y[W_TOP] = omega;
        m->y[THETA_TOP] = torque * m->compliance;
        m->theta_top = m->y[THETA_TOP];
        m->w_drive = m->torque_mode ? 0 : omega;
    } else {
        omega = 0;
        m->w_drive = 0; /* the top starts at rest; a non-zero drive_speed is a step at t0 */
    }
    keep = 2 * (m->tau_p + m->tau_c) + 8 * m->dt;
    if (wave_init(&m->A, t0, m->dt, keep, a0) || wave_init(&m->B, t0, m->dt, keep, b0)) return 1;
    if (friction_has_stick(&m->friction) && m->mode == MODE_FREE) settle_at_rest(m, t0);
    m->t_known = t0;
    memcpy(m->y_stuck, m->y, sizeof m->y);

    /* the importer's tolerance (fmi2SetupExperiment) can tighten ours, never loosen it */
    config.rtol = inst->tolerance > 0 ? fmin(inst->tolerance, V(inst, rel_tolerance)) : V(inst, rel_tolerance);
    for (i = 0; i < MAX_STATES; i++) atol[i] = 1e-3 * config.rtol;
    config.n = m->n;
    config.nroots = friction_has_stick(&m->friction) ? 2 : 0;
    config.method = SOLVER_ADAMS;
    config.upper_bandwidth = config.lower_bandwidth = 0;
    config.atol = atol;
    config.max_step = m->delay_min - 4 * m->dt;
    config.max_order = MAX_ORDER;
    config.rhs = rhs;
    config.roots = roots;
    config.user = m;
    m->solver = solver_create(inst, &config, t0, m->y);
    if (!m->solver || set_mode_settings(m)) return 1;

    compute_frequencies(m, inst);
    if (!m->torque_mode && V(inst, drive_speed) != m->w_drive) {
        double b = wave_in_top(m, t0);
        if (wave_push_jump(&m->A, t0, m->w_drive - b, V(inst, drive_speed) - b)) return 1;
        m->w_drive = V(inst, drive_speed);
    }
    fill_outputs(m, inst, t0);
    return 0;
}

static void dlpm_log_statistics(Instance *inst, void *model)
{
    (void)inst;
    solver_log_statistics(((Dlpm *)model)->solver, "dlpm");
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
