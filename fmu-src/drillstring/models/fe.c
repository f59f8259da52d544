/* FE: the finite-element drillstring of Bashmal (2004), thesis chapters 3-5.
 *
 * Mesh: fe_pipe_elements over the drill pipe, fe_collar_elements over the collar,
 * two-node rotating shaft elements (fe_element.c), node 0 at the top.  Boundary
 * conditions of the thesis: the top node is clamped laterally and driven in
 * rotation by the table (speed mode: prescribed by drive_speed; torque mode: a free
 * node carrying the drive inertia and damping) and axially by the hook
 * (hook_speed); the lateral displacements are locked at the bit, at the node
 * nearest the neutral point and at the nodes nearest the stabilizers.
 *
 * Coordinates are deviations from the static equilibrium under gravity and the
 * static WOB (wob_setpoint at initialization), which also sets the neutral point
 * and the axial force of the gravitational stiffening.  A string whose compressed
 * part would buckle (bending stiffness not positive definite) runs without
 * lateral motion, with a warning; a lateral initial force on it is an error.
 * Without a lateral initial deflection the bending DOFs stay exactly zero (every
 * bending force is proportional to a bending coordinate) and are not integrated.  The torsion angles are
 * measured from the top's prescribed rotation (speed mode) and the axial
 * displacements from the hook's, so the free system has no rigid-body motion and a
 * reduced modal basis needs no static correction; a jump in a held drive or hook
 * speed is an impulse on the free DOFs (consistent mass).
 *
 * Inputs read: drive_speed (speed mode; its start value is also the table speed
 * of the bending frequencies), drive_torque (torque mode), wob_setpoint (the static
 * WOB at initialization; later the W0 of the WOB law or the imposed WOB, its
 * excess over the static WOB pushing the bit up), hook_speed (the top's axial
 * motion), mud_torque (on the bit).
 *
 * Equations M q'' + Omega G q' + K q = f(t, q, q') + coupling(q, q', q''), in first-order
 * form [q, q'] for CVODE's BDF.  CVODE's Newton systems are solved through
 * M + gamma C + gamma^2 K (banded; dense modal in reduced order), with C the
 * gyroscopic matrix plus the bit law's and the dampers' slopes, so the dense
 * M^-1 K never appears (solver.h SOLVER_BDF_USER).  The coupling's acceleration
 * term Me(q) q'' (Me of order theta ~ 1e-3 of M) is applied to first order.
 *
 * The thesis' coupling (fe_coupling): axial-bending stiffness k2, k3, k4 as the
 * gradient of the cubic strain energy of eq. 3.54, torsional-bending inertia Me in
 * the rotation-invariant form of eq. 3.29 (fe_element.h); with it the gyroscopic
 * terms take the local spin rate, without it the table speed.
 *
 * Bit laws: tanh_rational (thesis eq. 4.12-4.13) with the WOB law of eq. 4.11,
 * W = W0 + kf x0 (1 - sin theta_bit), W0 = wob_setpoint; karnopp_stribeck is
 * smoothed (thesis section 4.4): T = R W [mu_c + (mu_s - mu_c) exp(-gamma |w|)]
 * tanh(w / karnopp_band).  With consistent masses a stick constraint on the bit
 * would couple every DOF through M at each switch; the smoothing keeps the
 * integration free of restarts.  For both laws the bit counts as stuck on the
 * sticking branch, |w_bit| below the speed of the friction peak (tanh_rational with
 * alpha1 2, alpha2 1: 1.40 rad/s; Karnopp: about 6 karnopp_band).
 *
 * Wall friction (wall_friction > 0, laws/wall_friction.h): the soft-string side
 * forces over the mesh's elements (well/well.h) give each element its static
 * torque level, lumped half to each of its nodes; the torque on a node turning at
 * w is the law regularised as wall_smooth_torque (static level in the Karnopp band
 * wall_karnopp_band, dynamic beyond it, both switches smoothed over a tenth of the
 * band), its slope in the Newton matrices, as the bit's smoothed Karnopp law and
 * for the same reason.  The levels follow wob_setpoint (the soft string's tension);
 * the top node's share acts on the drive (in the surface torque).  A steady start
 * twists the string by the dynamic levels too.  wall_work integrates the wall's
 * power over the solver's steps (dense output, Gauss).  Torsion only: no axial
 * drag on the axial DOFs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/laws/law.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/integrator.h"
#include "drillstring/models/fe_model.h"
#include "drillstring/models/model_common.h"
#include "drillstring/models/string_section.h"

/* ---- inputs --------------------------------------------------------------------------- */

/* the soft string's levels for the present inputs, lumped to the nodes */
static void wall_levels(Fe *m, const Instance *inst)
{
    int e;
    well_update(&m->well, V(inst, wob_setpoint), V(inst, hook_speed), V(inst, drive_speed));
    memset(m->wall_Fs, 0, (size_t)m->nn * sizeof *m->wall_Fs);
    for (e = 0; e < m->ne; e++) {
        double Fs = well_static_torque(&m->well, e);
        m->wall_Fs[e] += 0.5 * Fs;
        m->wall_Fs[e + 1] += 0.5 * Fs;
    }
}

static void read_inputs(Fe *m, const Instance *inst)
{
    Friction before = m->friction;
    m->wob_setpoint = V(inst, wob_setpoint);
    m->mud_torque = V(inst, mud_torque);
    m->drive_torque = V(inst, drive_torque);
    m->kf = V(inst, formation_stiffness);
    m->x0 = V(inst, depth_of_cut_amplitude);
    if (m->wall && (m->well.drag.wob != m->wob_setpoint || m->well.drag.v != V(inst, hook_speed) ||
                    m->well.drag.omega != V(inst, drive_speed)))
        wall_levels(m, inst);
    m->friction_law = friction_law_read(&m->friction, inst);
    if (!m->peak_known || before.law != m->friction.law || before.alpha1 != m->friction.alpha1 ||
        before.alpha2 != m->friction.alpha2 || before.band != m->friction.band || before.decay != m->friction.decay ||
        before.mu_static != m->friction.mu_static || before.mu_coulomb != m->friction.mu_coulomb)
        m->peak_speed = peak_speed(m->friction_law, &m->friction);
    m->peak_known = 1;
}

static int rhs_inputs_changed(const Fe *m, const Instance *inst)
{
    Friction f;
    friction_law_read(&f, inst);
    return m->wob_setpoint != V(inst, wob_setpoint) || m->mud_torque != V(inst, mud_torque) ||
           (m->torque_mode && m->drive_torque != V(inst, drive_torque)) || m->kf != V(inst, formation_stiffness) ||
           m->x0 != V(inst, depth_of_cut_amplitude) || memcmp(&f, &m->friction, sizeof f) != 0 ||
           (!m->torque_mode && m->drive_speed != V(inst, drive_speed)) || m->hook_speed != V(inst, hook_speed);
}

/* ---- stepping ------------------------------------------------------------------------ */

static int restart_at_comm_point(Fe *m) { return integrator_restart(&m->loop, m->t_comm, m->y); }

/* the integration loop's record hook: the wall's work up to the step's end, but not
 * past the communication point */
static int record_wall_work(void *model, double t_known, double t_end)
{
    return wall_record((Fe *)model, fmin(t_known, t_end));
}

static int fe_step(Instance *inst, void *model, double t_end)
{
    Fe *m = (Fe *)model;
    const double *y;
    integrator_begin_step(&m->loop, t_end - m->t_comm);
    if (inst->inputs_changed && rhs_inputs_changed(m, inst)) {
        read_inputs(m, inst);
        set_references(m, V(inst, drive_speed), V(inst, hook_speed));
        if (restart_at_comm_point(m)) return 1;
    } else if ((m->wall || m->cwork) && wall_record(m, fmin(integrator_known_time(&m->loop), t_end))) {
        return 1; /* the rest of the solver's last step, while its dense output holds */
    }
    if (integrator_advance(&m->loop, t_end, t_end) || !(y = integrator_state_at(&m->loop, t_end))) return 1;
    memcpy(m->y, y, sizeof(double) * (size_t)m->ns);
    m->theta_ref += m->drive_speed * (t_end - m->t_comm);
    m->hook_u += m->hook_speed * (t_end - m->t_comm);
    m->t_comm = t_end;
    fill_outputs(m, inst, t_end);
    return 0;
}

static int fe_lazy_output(Instance *inst, void *model, unsigned int vr, double *value)
{
    Fe *m = (Fe *)model;
    if (vr == VR_string_energy) {
        *value = stored_energy(m);
        return 1;
    }
    if (vr >= VR_bending_frequency_1 && vr <= VR_bending_frequency_6) {
        if (!m->bending_done && bending_frequencies(m))
            instance_log(inst, fmi2Warning, LOG_STATUS_WARNING, "fe: the bending eigenproblem failed");
        *value = m->bending[vr - VR_bending_frequency_1];
        return 1;
    }
    return 0;
}

/* ---- FMU state ------------------------------------------------------------------------ */

/* 2: the wall's work and drag case; 3: the contacts' work */
#define FE_STATE_VERSION 3L

static void fe_release(Fe *m);
static int fe_build(Instance *inst, Fe *m, double wob_static, double omega_bending);

static int fe_save(Instance *inst, void *model, Writer *w)
{
    Fe *m = (Fe *)model;
    (void)inst;
    if (restart_at_comm_point(m)) return 1;
    put_int(w, FE_STATE_VERSION);
    put_double(w, m->wob_static);
    put_double(w, m->omega_bending);
    put_int(w, m->ns);
    put_double(w, m->t_comm);
    put_doubles(w, m->y, (size_t)m->ns);
    put_double(w, m->drive_speed);
    put_double(w, m->theta_ref);
    put_double(w, m->hook_speed);
    put_double(w, m->hook_u);
    put_double(w, m->wob_setpoint);
    put_double(w, m->mud_torque);
    put_double(w, m->drive_torque);
    put_double(w, m->kf);
    put_double(w, m->x0);
    put_bytes(w, &m->friction, sizeof m->friction);
    if (m->wall) {
        put_double(w, m->wall_work);
        put_double(w, m->wall_t);
        well_save(&m->well, w);
    }
    if (m->cwork) {
        put_double(w, m->contact_work);
        put_double(w, m->wall_t);
    }
    return w->failed;
}

static int fe_restore(Instance *inst, void *model, Reader *r)
{
    Fe *m = (Fe *)model;
    double wob_static, omega_bending;
    if (get_int(r) != FE_STATE_VERSION) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fe: the state was saved by another FE state version");
        return 1;
    }
    wob_static = get_double(r);
    omega_bending = get_double(r);
    if (r->failed) return 1;
    if (wob_static != m->wob_static) { /* rebuilt as at the saved instance's initialization */
        fe_release(m);
        if (fe_build(inst, m, wob_static, omega_bending)) return 1;
    }
    if (omega_bending != m->omega_bending) m->omega_bending = omega_bending, m->bending_done = 0;
    if (get_int(r) != m->ns) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fe: the state was saved with another mesh");
        return 1;
    }
    m->t_comm = get_double(r);
    get_doubles(r, m->y, (size_t)m->ns);
    m->drive_speed = get_double(r);
    m->theta_ref = get_double(r);
    m->hook_speed = get_double(r);
    m->hook_u = get_double(r);
    m->wob_setpoint = get_double(r);
    m->mud_torque = get_double(r);
    m->drive_torque = get_double(r);
    m->kf = get_double(r);
    m->x0 = get_double(r);
    get_bytes(r, &m->friction, sizeof m->friction);
    if (m->wall) {
        int e;
        m->wall_work = get_double(r);
        m->wall_t = get_double(r);
        if (r->failed || well_restore(&m->well, r)) return 1;
        memset(m->wall_Fs, 0, (size_t)m->nn * sizeof *m->wall_Fs);
        for (e = 0; e < m->ne; e++) {
            m->wall_Fs[e] += 0.5 * well_static_torque(&m->well, e);
            m->wall_Fs[e + 1] += 0.5 * well_static_torque(&m->well, e);
        }
    }
    if (m->cwork) {
        m->contact_work = get_double(r);
        m->wall_t = get_double(r);
    }
    if (r->failed) return 1;
    m->peak_speed = peak_speed(m->friction_law, &m->friction);
    return restart_at_comm_point(m);
}

/* ---- set-up ----------------------------------------------------------------------------- */

/* the narrowest Karnopp band the FE model integrates at a usable speed [rad/s] */
#define FE_MIN_KARNOPP_BAND 1e-8

static int fe_validate(Instance *inst)
{
    int bad = 0, s;
    double length = V(inst, pipe_length) + V(inst, collar_length);
    bad |= string_validate(inst);
    if (V(inst, collar_length) > 0)
        bad |= instance_require(inst, V(inst, fe_collar_elements) >= 1,
                                "fe_collar_elements = %g: must be >= 1 when collar_length = %g m > 0",
                                V(inst, fe_collar_elements), V(inst, collar_length));
    bad |= laws_validate(inst, "fe", 0);
    bad |= well_validate(inst);
    bad |= contact_validate(inst);
    bad |= model_tolerance_validate(inst);
    /* the FE's Karnopp law is smooth over the band: a narrower band makes the ODE too
     * stiff to integrate (1e-10 rad/s ran 1.5 s in 52 s; 1e-8 as fast as 1e-4) */
    if (V(inst, friction_law) == FrictionLaw_karnopp_stribeck)
        bad |= instance_require(inst, V(inst, karnopp_band) >= FE_MIN_KARNOPP_BAND,
                                "karnopp_band = %g rad/s: the FE model smooths the Karnopp law over the band and "
                                "needs at least %g rad/s",
                                V(inst, karnopp_band), FE_MIN_KARNOPP_BAND);
    for (s = 0; s < MAX_STABILIZERS; s++) {
        double h = inst->values[VR_stabilizer_1_height + s];
        bad |= instance_require(inst, h < length, "stabilizer_%d_height = %g m: must be below the string length %g m",
                                s + 1, h, length);
    }
    {
        int ne = (int)V(inst, fe_pipe_elements) + (V(inst, collar_length) > 0 ? (int)V(inst, fe_collar_elements) : 0);
        bad |= instance_require(inst, V(inst, fe_modes) <= ne,
                                "fe_modes = %g: must be at most the number of elements (%d), the number of axial modes",
                                V(inst, fe_modes), ne);
    }
    return bad;
}

/* free everything m owns and zero it */
static void fe_release(Fe *m)
{
    int f;
    integrator_free(&m->loop);
    free(m->el), free(m->me), free(m->ke), free(m->free_of), free(m->local_of);
    free(m->M), free(m->K), free(m->G), free(m->Mlu);
    for (f = 0; f < FAMILIES; f++) free(m->phi[f]);
    free(m->lambda), free(m->Gm), free(m->phi_bit), free(m->phi_top);
    free(m->A), free(m->pivot), free(m->y);
    free(m->x), free(m->v), free(m->a), free(m->f), free(m->r), free(m->tmp), free(m->yd);
    if (m->wall) well_free(&m->well);
    free(m->wall_Fs), free(m->wall_dof), free(m->wall_w);
    contact_free(m);
    memset(m, 0, sizeof *m);
}

static void fe_free(void *model)
{
    if (!model) return;
    fe_release((Fe *)model);
    free(model);
}

/* calculated parameters: torsional (top clamped: the drive DOF of torque mode left
 * out, it comes first in its family) and axial frequencies, top clamped, bit free */
static int compute_frequencies(Fe *m, Instance *inst)
{
    double omega[5];
    int i, status;
    status = family_frequencies(m, FAMILY_TORSION, m->torque_mode ? 1 : 0, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_torsional_frequency_1 + i] = omega[i];
    status |= family_frequencies(m, FAMILY_AXIAL, 0, omega, 5);
    for (i = 0; i < 5; i++) inst->values[VR_axial_frequency_1 + i] = omega[i];
    if (status) instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fe: the modal analysis failed");
    return status;
}

/* Wall friction: the well over the mesh's elements, its levels at the nodes */
static int wall_init(Fe *m, Instance *inst)
{
    double *tops = zeros((size_t)m->ne + 1);
    int e, failed;
    m->wall_Fs = zeros((size_t)m->nn);
    m->wall_w = zeros((size_t)m->nn);
    m->wall_dof = (int *)calloc((size_t)m->nn, sizeof *m->wall_dof);
    if (!tops || !m->wall_Fs || !m->wall_w || !m->wall_dof) {
        free(tops);
        return 1;
    }
    for (e = 0; e < m->ne; e++) tops[e + 1] = tops[e] + m->el[e].length;
    for (e = 0; e < m->nn; e++) m->wall_dof[e] = m->free_of[6 * e + FE_PHI];
    m->wall = 1; /* from here fe_release frees the well */
    /* the FE string has no BHA point mass: its weight is the elements' */
    failed = well_init(&m->well, inst, tops, m->ne, 0.0);
    free(tops);
    if (failed) return 1;
    m->wall_ratio = V(inst, wall_friction_ratio);
    m->wall_band = V(inst, wall_karnopp_band);
    m->wall_t = m->t_comm;
    wall_levels(m, inst);
    return 0;
}

/* A steady start at omega: the torque in element e grows by the wall's torque on
 * the nodes below it, so node i twists by that much more (the top's share acts on
 * the drive and twists nothing) */
static void wall_steady_twist(Fe *m, double omega, double *x)
{
    double carried = 0.0, *twist = m->tmp;
    int e;
    /* carried: the wall torque below element e, from the bit up */
    for (e = m->ne - 1; e >= 0; e--) {
        carried += wall_node_torque(m, e + 1, omega, NULL);
        twist[e] = carried * m->el[e].length / (m->mat.shear * m->el[e].polar);
    }
    for (e = 1; e < m->ne; e++) twist[e] += twist[e - 1];
    for (e = 0; e < m->ne; e++) x[m->free_of[6 * (e + 1) + FE_PHI]] -= twist[e];
}

/* Build the model into the zeroed m.  The structure depends on the static WOB (the
 * neutral point, the stiffening, the lateral locks): wob_setpoint at
 * initialization, which a restored state carries. */
static int fe_build(Instance *inst, Fe *m, double wob_static, double omega_bending)
{
    SolverConfig config = {0}; /* fields added later stay zero (their defaults) */
    double *atol;
    int i, f, nx;
    m->inst = inst;
    m->wob_static = wob_static;
    m->torque_mode = V(inst, drive_mode) == DriveMode_torque;
    m->coupling = V(inst, fe_coupling) != 0.0;
    m->jb = V(inst, bha_inertia), m->cb = V(inst, bha_damping);
    m->jd = V(inst, drive_inertia), m->cd = V(inst, drive_damping);
    m->t_comm = inst->time;
    m->omega_bending = omega_bending;
    read_inputs(m, inst);
    if (build_mesh(m, inst) || assemble(m)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fe: the mesh could not be built (out of memory)");
        return 1;
    }
    m->x = zeros((size_t)m->n), m->v = zeros((size_t)m->n), m->a = zeros((size_t)m->n);
    m->f = zeros((size_t)m->n), m->r = zeros((size_t)m->n), m->tmp = zeros((size_t)m->n);
    if (!m->x || !m->v || !m->a || !m->f || !m->r || !m->tmp) return 1;
    V(inst, neutral_point_height) = m->neutral_height;
    V(inst, fe_dofs) = m->n;
    if (compute_frequencies(m, inst)) return 1;
    /* the FE's own wall contact resolves the side forces and replaces the soft string's levels */
    if (wall_friction_active(inst) && !(V(inst, hole_diameter) > 0) && wall_init(m, inst)) return 1;
    if (contact_init(m, inst)) return 1;
    m->wall_t = m->t_comm;
    if (initial_nodal_state(m, inst, m->x, m->v)) return 1;
    /* a wall or an imbalance moves the string laterally from rest */
    if (!m->buckled && (m->contact || m->eccentric)) m->lateral = 1;
    /* a steady start in an inclined hole rests on the low side */
    if (m->lateral && m->contact && V(inst, initial_state) == InitialState_steady &&
        V(inst, lateral_initial_force) == 0.0 && contact_rest(m, m->x)) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "fe: the string's rest on the low side was not found");
        return 1;
    }
    if (m->lateral && m->contact && V(inst, initial_state) == InitialState_steady)
        contact_steady(m, V(inst, drive_speed), m->x, m->v);
    if (m->wall && V(inst, initial_state) == InitialState_steady) wall_steady_twist(m, V(inst, drive_speed), m->x);
    /* the integrated blocks */
    m->active = m->layout;
    m->active.count = m->lateral ? FAMILIES : FAMILY_BENDING;
    blocks_layout(&m->active);
    m->na = m->lateral ? m->n : m->layout.offset[FAMILY_BENDING];
    m->reduced = V(inst, fe_modes) > 0;
    if (m->reduced && build_modes(m, (int)V(inst, fe_modes))) return 1;
    nx = m->reduced ? m->nm : m->na;
    m->ns = 2 * nx;
    m->y = zeros((size_t)m->ns), m->yd = zeros((size_t)m->ns);
    m->A = zeros(m->reduced ? (size_t)m->nm * m->nm : m->layout.total);
    m->pivot = (int *)calloc((size_t)(m->nm + 1), sizeof *m->pivot);
    atol = zeros((size_t)m->ns);
    if (!m->y || !m->yd || !m->A || !m->pivot || !atol) {
        free(atol);
        return 1;
    }
    set_state(m, m->x, m->v);
    /* the top starts at the held speeds; a non-zero start value is a step at t0 */
    set_references(m, V(inst, drive_speed), V(inst, hook_speed));

    memset(&config, 0, sizeof config);
    config.rtol = model_relative_tolerance(inst, FE_REL_TOLERANCE);
    /* absolute tolerances from typical magnitudes: 1 rad of twist, 1 mm axially and
     * laterally, 1e-5 rad of bending rotation (and per second for the rates); modal
     * coordinates carry the square root of their family's mass */
    for (i = 0; i < nx; i++) {
        double scale;
        if (m->reduced) {
            for (f = FAMILIES - 1; f > 0 && i < m->mode_offset[f]; f--) continue;
            scale = (f == FAMILY_TORSION ? 1.0 : 1e-3) * sqrt(m->mass_family[f]);
        } else {
            int local = m->local_of[i];
            scale = local == FE_PHI ? 1.0 : (local == FE_TY || local == FE_TZ) ? 1e-5 : 1e-3;
        }
        atol[i] = atol[nx + i] = config.rtol * scale;
    }
    config.n = m->ns;
    /* BDF: the bit laws' slopes near zero speed are stiff (Adams took 850 times BDF's
     * steps on string B's Karnopp bit with 12 modes, from rest); `solver = adams` serves
     * a string reduced to modes whose bit stays well away from zero speed */
    config.method = model_solver_method(inst, SOLVER_BDF_USER, SOLVER_BDF_USER);
    config.atol = atol;
    config.rhs = rhs;
    config.lin_setup = lin_setup;
    config.lin_solve = lin_solve;
    config.user = m;
    {
        static const IntegratorHooks no_events = {NULL, NULL, NULL, NULL, NULL};
        static const IntegratorHooks wall_hooks = {record_wall_work, NULL, NULL, NULL, NULL};
        int failed = integrator_init(&m->loop, inst, "fe", &config, m->t_comm, m->y,
                                     m->wall || m->cwork ? &wall_hooks : &no_events, m, 0.0);
        free(atol);
        if (failed) return 1;
    }
    fill_outputs(m, inst, m->t_comm);
    return 0;
}

static int fe_create(Instance *inst, void **model)
{
    Fe *m = (Fe *)calloc(1, sizeof *m);
    if (!m) return 1;
    *model = m;
    return fe_build(inst, m, V(inst, wob_setpoint), V(inst, drive_speed));
}

static void fe_log_statistics(Instance *inst, void *model)
{
    (void)inst;
    integrator_log_statistics(&((Fe *)model)->loop, ((Fe *)model)->reduced ? "fe reduced order" : "fe");
}

const ModelOps FE_MODEL = MODEL_OPS(fe, "fe");
