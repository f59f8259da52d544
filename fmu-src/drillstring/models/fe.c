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
 * alpha1 2, alpha2 1: 1.40 rad/s; Karnopp: about 6 karnopp_band). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/constants.h"
#include "drillstring/laws/law.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/integrator.h"
#include "drillstring/models/fe_element.h"
#include "drillstring/models/string_section.h"
#include "drillstring/models/fe_linalg.h"

/* the thesis' g (the other models use standard gravity, constants.h) */
#define FE_GRAVITY 9.81
#define NE FE_ELEMENT_DOFS
#define MAX_STABILIZERS 4

enum { FAMILY_AXIAL, FAMILY_TORSION, FAMILY_BENDING, FAMILIES }; /* the blocks, in this order */

typedef struct {
    Instance *inst;
    /* mesh */
    int ne, nn;
    FeElement *el;
    FeMaterial mat;
    double *me, *ke;           /* element matrices, 144 each */
    int *free_of;              /* global dof (6 node + local) -> free index or -1 */
    int *local_of;             /* free index -> local dof (FE_U ... FE_PHI) */
    int n;                     /* free dofs, numbered family by family: axial, torsion, bending */
    BlockLayout layout;        /* the linear system is block-diagonal: one band block per family */
    int bit_phi, bit_u, top_phi; /* free indices; top_phi = -1 in speed mode */
    double *M, *K, *G, *Mlu;   /* block-band (layout); G per unit spin speed */
    double weight, neutral_height;
    double mass_family[FAMILIES];
    /* Without a lateral initial deflection the bending DOFs stay exactly zero (every
     * bending force is proportional to a bending coordinate), so only the axial and
     * torsional families are integrated: na nodal DOFs, or nm modes. */
    int lateral;
    int buckled;               /* the bending stiffness is not positive definite */
    BlockLayout active;        /* the integrated blocks */
    int na;
    /* reduced order */
    int reduced;
    int modes[FAMILIES], mode_offset[FAMILIES], nm;
    double *phi[FAMILIES];     /* family size x modes, M-orthonormal */
    double *lambda;            /* nm: omega^2 */
    double *Gm;                /* bending block of Phi^T G Phi */
    double *phi_bit, *phi_top; /* nm: rows of Phi at bit_phi, top_phi */
    /* Newton system */
    double *A;                 /* block-band (full) or dense nm x nm (reduced) */
    int *pivot;
    double gamma;
    /* drive, bit and inputs */
    int torque_mode, coupling;
    double jb, cb, jd, cd;
    const FrictionLawOps *friction_law;
    Friction friction;
    double kf, x0, peak_speed;
    int peak_known;
    double omega_ref, theta_ref; /* speed mode: held table speed and top angle at t_comm */
    double hook_v, hook_u;       /* held hook speed and hook displacement at t_comm */
    double wob_static, wob_in, mud, drive_torque;
    double omega_bending;        /* table speed of the bending frequencies */
    int bending_done;
    double bending[6];
    /* state */
    Integrator loop;
    int ns;                      /* CVODE states: 2 na or 2 nm */
    double *y;                   /* at t_comm */
    double t_comm;
    /* work, n each (yd: ns) */
    double *x, *v, *a, *f, *r, *tmp, *yd;
} Fe;

/* ---- small helpers ------------------------------------------------------------------ */

static double *zeros(size_t n) { return (double *)calloc(n ? n : 1, sizeof(double)); }

static int family_of(int local) { return local == FE_U ? FAMILY_AXIAL : local == FE_PHI ? FAMILY_TORSION : FAMILY_BENDING; }

/* ---- bit laws ---------------------------------------------------------------------- */

/* speed of the friction peak (0 if the law only rises): below it the bit is on
 * the sticking branch, where friction grows with speed, and counts as stuck */
static double peak_speed(const FrictionLawOps *law, const Friction *f)
{
    double step = f->law == FrictionLaw_karnopp_stribeck ? f->band / 50 : 1e-3, limit = 2e5 * step, w = 0.0, lo, hi;
    int i;
    if (f->law == FrictionLaw_none) return 0.0;
    while (w < limit && law->smooth_torque(f, 1.0, w + step, NULL) > law->smooth_torque(f, 1.0, w, NULL)) w += step;
    if (w >= limit) return 0.0;
    lo = fmax(0.0, w - step), hi = w + step;
    for (i = 0; i < 60; i++) { /* golden section on [lo, hi] */
        double a = hi - 0.618033988749895 * (hi - lo), b = lo + 0.618033988749895 * (hi - lo);
        if (law->smooth_torque(f, 1.0, a, NULL) > law->smooth_torque(f, 1.0, b, NULL)) hi = b;
        else lo = a;
    }
    return 0.5 * (lo + hi);
}

static double wob_at(const Fe *m, double theta_bit)
{
    if (m->friction.law == FrictionLaw_tanh_rational) return m->wob_in + m->kf * m->x0 * (1.0 - sin(theta_bit));
    return m->wob_in;
}

/* friction torque on the bit and its slope d/dw (karnopp_stribeck regularised) */
static double bit_torque(const Fe *m, double wob, double w, double *slope)
{
    return m->friction_law->smooth_torque(&m->friction, wob, w, slope);
}

static int is_stuck(const Fe *m, double w) { return fabs(w) < m->peak_speed; }

/* ---- nodal state and forces ---------------------------------------------------------- */

static double reference_angle(const Fe *m, double t) { return m->theta_ref + m->omega_ref * (t - m->t_comm); }

static int integrated(const Fe *m, int f) { return f != FAMILY_BENDING || m->lateral; }

/* x (n) = Phi q over the integrated families, zero elsewhere */
static void expand(const Fe *m, const double *q, double *x)
{
    int f, i, j;
    for (f = 0; f < FAMILIES; f++) {
        int o = m->layout.offset[f], k = m->layout.size[f], nf = m->modes[f];
        const double *qf = q + m->mode_offset[f];
        if (!integrated(m, f) || !nf) {
            memset(x + o, 0, (size_t)k * sizeof *x);
            continue;
        }
        for (i = 0; i < k; i++) {
            const double *row = m->phi[f] + (size_t)i * nf;
            double s = 0;
            for (j = 0; j < nf; j++) s += row[j] * qf[j];
            x[o + i] = s;
        }
    }
}

/* out (nm) = Phi^T f */
static void project(const Fe *m, const double *f, double *out)
{
    int fam, i, j;
    memset(out, 0, (size_t)m->nm * sizeof *out);
    for (fam = 0; fam < FAMILIES; fam++) {
        int o = m->layout.offset[fam], k = m->layout.size[fam], nf = m->modes[fam];
        double *of = out + m->mode_offset[fam];
        if (!nf) continue; /* no modes: phi is NULL, and NULL + 0 is undefined */
        for (i = 0; i < k; i++) {
            const double *row = m->phi[fam] + (size_t)i * nf;
            double fi = f[o + i];
            if (fi != 0.0)
                for (j = 0; j < nf; j++) of[j] += row[j] * fi;
        }
    }
}

/* nodal displacements and velocities of the free DOFs from the CVODE state */
static void nodal(Fe *m, const double *y, double *x, double *v)
{
    if (m->reduced) {
        expand(m, y, x);
        expand(m, y + m->nm, v);
        return;
    }
    memcpy(x, y, (size_t)m->na * sizeof *x);
    memcpy(v, y + m->na, (size_t)m->na * sizeof *v);
    memset(x + m->na, 0, (size_t)(m->n - m->na) * sizeof *x);
    memset(v + m->na, 0, (size_t)(m->n - m->na) * sizeof *v);
}

/* the element's displacements and velocities (absolute torsional and axial rates) */
static void gather(const Fe *m, int e, const double *x, const double *v, double *q, double *qd)
{
    int j;
    for (j = 0; j < NE; j++) {
        int k = m->free_of[6 * e + j], local = j % FE_NODE_DOFS;
        q[j] = k >= 0 ? x[k] : 0.0;
        qd[j] = k >= 0 ? v[k] : 0.0;
        if (local == FE_PHI) qd[j] += m->omega_ref;
        if (local == FE_U) qd[j] += m->hook_v;
    }
}

static double gyro_speed(const Fe *m, const double *v) { return m->torque_mode ? v[m->top_phi] : m->omega_ref; }

/* f = every force on the free DOFs except -K x: bit, drive, gyroscopic, coupling */
static void nodal_forces(Fe *m, double t, const double *x, const double *v, double *f)
{
    double w_bit = m->omega_ref + v[m->bit_phi], theta_bit = reference_angle(m, t) + x[m->bit_phi];
    double wob = wob_at(m, theta_bit), omega_g = gyro_speed(m, v);
    int i, e, j;
    if (m->lateral) {
        blocks_matvec(&m->layout, m->G, v, f);
        for (i = 0; i < m->n; i++) f[i] *= -omega_g;
    } else {
        memset(f, 0, (size_t)m->n * sizeof *f);
    }
    f[m->bit_phi] -= bit_torque(m, wob, w_bit, NULL) + m->cb * w_bit + m->mud;
    f[m->bit_u] -= wob - m->wob_static;
    if (m->torque_mode) f[m->top_phi] += m->drive_torque - m->cd * v[m->top_phi];
    if (m->coupling && m->lateral)
        for (e = 0; e < m->ne; e++) {
            double q[NE], qd[NE], fe[NE] = {0};
            gather(m, e, x, v, q, qd);
            fe_element_coupling_force(&m->el[e], &m->mat, q, qd, omega_g, fe);
            for (j = 0; j < NE; j++) {
                int k = m->free_of[6 * e + j];
                if (k >= 0) f[k] += fe[j];
            }
        }
}

/* out = Me(x) a over the free DOFs */
static void coupling_mass(Fe *m, const double *x, const double *a, double *out)
{
    int e, j;
    memset(out, 0, (size_t)m->n * sizeof *out);
    for (e = 0; e < m->ne; e++) {
        double q[NE], qa[NE], o[NE] = {0};
        for (j = 0; j < NE; j++) {
            int k = m->free_of[6 * e + j];
            q[j] = k >= 0 ? x[k] : 0.0;
            qa[j] = k >= 0 ? a[k] : 0.0;
        }
        fe_element_coupling_mass(&m->el[e], &m->mat, q, qa, o);
        for (j = 0; j < NE; j++) {
            int k = m->free_of[6 * e + j];
            if (k >= 0) out[k] += o[j];
        }
    }
}

/* reduced order: the nodal value at free DOF k from the modal coordinates q, and
 * the projection of a force fk at k added to acc */
static double modal_row(const Fe *m, int k, const double *q)
{
    int f = m->local_of[k] == FE_U ? FAMILY_AXIAL : FAMILY_TORSION, nf = m->modes[f], j;
    const double *row = m->phi[f] + (size_t)(k - m->layout.offset[f]) * nf, *qf = q + m->mode_offset[f];
    double s = 0;
    for (j = 0; j < nf; j++) s += row[j] * qf[j];
    return s;
}

static void modal_add(const Fe *m, int k, double fk, double *acc)
{
    int f = m->local_of[k] == FE_U ? FAMILY_AXIAL : FAMILY_TORSION, nf = m->modes[f], j;
    const double *row = m->phi[f] + (size_t)(k - m->layout.offset[f]) * nf;
    double *af = acc + m->mode_offset[f];
    for (j = 0; j < nf; j++) af[j] += row[j] * fk;
}

/* Reduced order without lateral motion: the forces act at the bit and the drive
 * only, so only those rows of Phi are needed. */
static void rhs_reduced_axial_torsional(Fe *m, double t, const double *y, double *ydot)
{
    double *acc = ydot + m->nm;
    double w_bit = m->omega_ref + modal_row(m, m->bit_phi, y + m->nm);
    double wob = wob_at(m, reference_angle(m, t) + modal_row(m, m->bit_phi, y));
    int i;
    memcpy(ydot, y + m->nm, (size_t)m->nm * sizeof *ydot);
    for (i = 0; i < m->nm; i++) acc[i] = -m->lambda[i] * y[i];
    modal_add(m, m->bit_phi, -(bit_torque(m, wob, w_bit, NULL) + m->cb * w_bit + m->mud), acc);
    modal_add(m, m->bit_u, -(wob - m->wob_static), acc);
    if (m->torque_mode)
        modal_add(m, m->top_phi, m->drive_torque - m->cd * modal_row(m, m->top_phi, y + m->nm), acc);
}

static int rhs(double t, const double *y, double *ydot, void *user)
{
    Fe *m = (Fe *)user;
    int i, coupled = m->coupling && m->lateral;
    if (m->reduced && !m->lateral) {
        rhs_reduced_axial_torsional(m, t, y, ydot);
        for (i = 0; i < m->ns; i++)
            if (!isfinite(ydot[i])) return 1;
        return 0;
    }
    nodal(m, y, m->x, m->v);
    nodal_forces(m, t, m->x, m->v, m->f);
    if (!m->reduced) {
        /* M a = f - K x, then a -= M^-1 Me a (first order in Me) */
        blocks_matvec(&m->layout, m->K, m->x, m->r);
        for (i = 0; i < m->n; i++) m->a[i] = m->f[i] - m->r[i];
        blocks_lu_solve(&m->layout, m->Mlu, m->a);
        if (coupled) {
            coupling_mass(m, m->x, m->a, m->tmp);
            blocks_lu_solve(&m->layout, m->Mlu, m->tmp);
            for (i = 0; i < m->n; i++) m->a[i] -= m->tmp[i];
        }
        memcpy(ydot, y + m->na, (size_t)m->na * sizeof *ydot);
        memcpy(ydot + m->na, m->a, (size_t)m->na * sizeof *ydot);
    } else {
        double *acc = ydot + m->nm;
        memcpy(ydot, y + m->nm, (size_t)m->nm * sizeof *ydot);
        project(m, m->f, acc);
        for (i = 0; i < m->nm; i++) acc[i] -= m->lambda[i] * y[i];
        if (coupled) {
            expand(m, acc, m->a);
            coupling_mass(m, m->x, m->a, m->tmp);
            project(m, m->tmp, m->r);
            for (i = 0; i < m->nm; i++) acc[i] -= m->r[i];
        }
    }
    for (i = 0; i < m->ns; i++)
        if (!isfinite(ydot[i])) return 1; /* recoverable: CVODE retries with a smaller step */
    return 0;
}

/* ---- Newton systems: (I - gamma J) d = b through M + gamma C + gamma^2 K ----------------- */

static int lin_setup(double t, const double *y, double gamma, void *user)
{
    Fe *m = (Fe *)user;
    double w_bit, wob, slope, omega_g;
    int i, j;
    if (m->reduced && !m->lateral) {
        w_bit = m->omega_ref + modal_row(m, m->bit_phi, y + m->nm);
        wob = wob_at(m, reference_angle(m, t) + modal_row(m, m->bit_phi, y));
        omega_g = 0.0;
    } else {
        nodal(m, y, m->x, m->v);
        w_bit = m->omega_ref + m->v[m->bit_phi];
        wob = wob_at(m, reference_angle(m, t) + m->x[m->bit_phi]);
        omega_g = gyro_speed(m, m->v);
    }
    bit_torque(m, wob, w_bit, &slope);
    slope += m->cb;
    m->gamma = gamma;
    if (!m->reduced) {
        size_t k;
        for (k = 0; k < m->active.total; k++)
            m->A[k] = m->M[k] + gamma * omega_g * m->G[k] + gamma * gamma * m->K[k];
        *blocks_at(&m->active, m->A, m->bit_phi, m->bit_phi) += gamma * slope;
        if (m->torque_mode) *blocks_at(&m->active, m->A, m->top_phi, m->top_phi) += gamma * m->cd;
        return blocks_lu(&m->active, m->A) ? 1 : 0;
    }
    for (i = 0; i < m->nm; i++)
        for (j = 0; j < m->nm; j++) {
            double c = slope * m->phi_bit[i] * m->phi_bit[j];
            if (m->torque_mode) c += m->cd * m->phi_top[i] * m->phi_top[j];
            m->A[i * m->nm + j] = (i == j ? 1.0 + gamma * gamma * m->lambda[i] : 0.0) + gamma * c;
        }
    if (m->lateral) {
        int o = m->mode_offset[FAMILY_BENDING], nb = m->modes[FAMILY_BENDING];
        for (i = 0; i < nb; i++)
            for (j = 0; j < nb; j++) m->A[(o + i) * m->nm + o + j] += gamma * omega_g * m->Gm[i * nb + j];
    }
    return dense_lu(m->nm, m->A, m->pivot) ? 1 : 0;
}

static int lin_solve(double *b, void *user)
{
    Fe *m = (Fe *)user;
    double g = m->gamma;
    int i;
    if (!m->reduced) {
        double *b1 = b, *b2 = b + m->na;
        blocks_matvec(&m->active, m->M, b2, m->r);
        blocks_matvec(&m->active, m->K, b1, m->tmp);
        for (i = 0; i < m->na; i++) b2[i] = m->r[i] - g * m->tmp[i];
        blocks_lu_solve(&m->active, m->A, b2);
        for (i = 0; i < m->na; i++) b1[i] += g * b2[i];
    } else {
        double *b1 = b, *b2 = b + m->nm;
        for (i = 0; i < m->nm; i++) b2[i] -= g * m->lambda[i] * b1[i];
        dense_lu_solve(m->nm, m->A, m->pivot, b2);
        for (i = 0; i < m->nm; i++) b1[i] += g * b2[i];
    }
    return 0;
}

/* ---- outputs ----------------------------------------------------------------------- */

/* reaction at a constrained DOF of the top node: row of M a + K x of element 0 */
static double top_reaction(const Fe *m, int local, const double *x, const double *a)
{
    double s = 0;
    int j;
    for (j = 0; j < NE; j++) {
        int k = m->free_of[j];
        if (k >= 0) s += m->me[local * NE + j] * a[k] + m->ke[local * NE + j] * x[k];
    }
    return s;
}

static void fill_outputs(Fe *m, Instance *inst, double t)
{
    double theta_bit, w_bit, wob, max_lat = 0.0;
    int node;
    rhs(t, m->y, m->yd, m); /* leaves the nodal accelerations in m->a (full order) */
    if (m->reduced && !m->lateral) {
        /* only the nodal values the outputs read: bit, drive, and the top element */
        int j;
        memset(m->x, 0, (size_t)m->n * sizeof *m->x);
        memset(m->v, 0, (size_t)m->n * sizeof *m->v);
        memset(m->a, 0, (size_t)m->n * sizeof *m->a);
        for (j = 0; j < 2 * NE; j++) {
            int k = j < NE ? m->free_of[j] : (j - NE == FE_U ? m->bit_u : j - NE == FE_PHI ? m->bit_phi : -1);
            if (k < 0 || m->local_of[k] == FE_V || m->local_of[k] == FE_W || m->local_of[k] == FE_TY ||
                m->local_of[k] == FE_TZ)
                continue;
            m->x[k] = modal_row(m, k, m->y);
            m->v[k] = modal_row(m, k, m->y + m->nm);
            m->a[k] = modal_row(m, k, m->yd + m->nm);
        }
    } else {
        nodal(m, m->y, m->x, m->v);
        if (m->reduced) expand(m, m->yd + m->nm, m->a);
        else if (m->na < m->n) memset(m->a + m->na, 0, (size_t)(m->n - m->na) * sizeof *m->a);
    }
    theta_bit = m->theta_ref + m->x[m->bit_phi];
    w_bit = m->omega_ref + m->v[m->bit_phi];
    wob = wob_at(m, theta_bit);
    V(inst, bit_speed) = w_bit;
    V(inst, bit_angle) = theta_bit;
    V(inst, wob) = wob;
    V(inst, tob) = bit_torque(m, wob, w_bit, NULL);
    V(inst, stuck) = is_stuck(m, w_bit);
    if (m->torque_mode) {
        double w_top = m->v[m->top_phi];
        V(inst, surface_speed) = w_top;
        V(inst, surface_torque) = m->drive_torque - m->cd * w_top - m->jd * m->a[m->top_phi];
        V(inst, twist) = m->x[m->top_phi] - m->x[m->bit_phi];
    } else {
        V(inst, surface_speed) = m->omega_ref;
        V(inst, surface_torque) = top_reaction(m, FE_PHI, m->x, m->a);
        V(inst, twist) = -m->x[m->bit_phi];
    }
    V(inst, bit_depth) = m->hook_u + m->x[m->bit_u];
    V(inst, rop) = m->hook_v + m->v[m->bit_u];
    V(inst, hook_load) = m->weight - m->wob_static - top_reaction(m, FE_U, m->x, m->a);
    V(inst, depth_of_cut) = m->friction.law == FrictionLaw_tanh_rational ? m->x0 * (1.0 - sin(theta_bit)) : 0.0;
    V(inst, bit_bounce) = 0.0;
    if (m->lateral)
        for (node = 0; node < m->nn; node++) {
            int kv = m->free_of[6 * node + FE_V], kw = m->free_of[6 * node + FE_W];
            double dv = kv >= 0 ? m->x[kv] : 0.0, dw = kw >= 0 ? m->x[kw] : 0.0;
            max_lat = fmax(max_lat, hypot(dv, dw));
        }
    V(inst, lateral_max) = max_lat;
}

/* kinetic + strain energy of the string (and the drive in torque mode) at t_comm */
static double stored_energy(Fe *m)
{
    double e = 0.0, w_bit;
    int el, i, j;
    nodal(m, m->y, m->x, m->v);
    for (el = 0; el < m->ne; el++) {
        double q[NE], qd[NE];
        const double *me = m->me + (size_t)el * NE * NE, *ke = m->ke + (size_t)el * NE * NE;
        gather(m, el, m->x, m->v, q, qd);
        for (i = 0; i < NE; i++)
            for (j = 0; j < NE; j++) e += 0.5 * (me[i * NE + j] * qd[i] * qd[j] + ke[i * NE + j] * q[i] * q[j]);
        if (m->coupling && m->lateral) e += fe_element_coupling_energy(&m->el[el], &m->mat, q, qd);
    }
    w_bit = m->omega_ref + m->v[m->bit_phi];
    e += 0.5 * m->jb * w_bit * w_bit;
    if (m->torque_mode) e += 0.5 * m->jd * m->v[m->top_phi] * m->v[m->top_phi];
    return e;
}

/* ---- eigenproblems ----------------------------------------------------------------- */

/* dense copy of family f's block of the block-band matrix b */
static void family_block(const Fe *m, const double *b, int f, double *out)
{
    int k = m->layout.size[f], bw = m->layout.bw[f], i, j;
    const double *a = b + m->layout.start[f];
    for (i = 0; i < k; i++)
        for (j = 0; j < k; j++) out[i * k + j] = (j - i <= bw && i - j <= bw) ? BAND_AT(a, bw, i, j) : 0.0;
}

/* lowest natural frequencies of family f, the first `skip` DOFs left out (clamped) */
static int family_frequencies(Fe *m, int f, int skip, double *omega, int count)
{
    int k0 = m->layout.size[f], k = k0 - skip, i, j, status = 3;
    double *kk = zeros((size_t)k0 * k0), *mm = zeros((size_t)k0 * k0), *w = zeros((size_t)k0);
    if (kk && mm && w) {
        family_block(m, m->K, f, kk);
        family_block(m, m->M, f, mm);
        for (i = 0; i < k; i++) /* drop the first `skip` rows and columns */
            for (j = 0; j < k; j++) {
                kk[i * k + j] = kk[(i + skip) * k0 + j + skip];
                mm[i * k + j] = mm[(i + skip) * k0 + j + skip];
            }
        status = generalized_eigen(k, kk, mm, w, NULL);
        for (i = 0; i < count; i++) omega[i] = (status == 0 && i < k) ? sqrt(fmax(w[i], 0.0)) : 0.0;
    }
    free(kk), free(mm), free(w);
    return status;
}

/* a <- L^-1 a, column by column (L lower triangular, k x k) */
static void forward_columns(int k, const double *l, double *a)
{
    int i, j, q;
    for (j = 0; j < k; j++)
        for (i = 0; i < k; i++) {
            double s = a[i * k + j];
            for (q = 0; q < i; q++) s -= l[i * k + q] * a[q * k + j];
            a[i * k + j] = s / l[i * k + i];
        }
}

static void transpose(int k, const double *a, double *out)
{
    int i, j;
    for (i = 0; i < k; i++)
        for (j = 0; j < k; j++) out[j * k + i] = a[i * k + j];
}

/* Bending frequencies at table speed W: M x'' + W G x' + K x = 0 is A z' = H z with
 * A = diag(K, M) and H = [0 K; -K -W G] skew, so S = L^-1 H L^-T (A = L L^T) is
 * skew with eigenvalues +-i w, and S^T S is symmetric with each w^2 twice. */
static int bending_frequencies(Fe *m)
{
    int k = m->layout.size[FAMILY_BENDING], k2 = 2 * k, i, j, l, status = 3;
    double *lk = zeros((size_t)k * k), *lm = zeros((size_t)k * k), *b = zeros((size_t)k * k);
    double *d = zeros((size_t)k * k), *s = zeros((size_t)k2 * k2), *w = zeros((size_t)k2);
    m->bending_done = 1;
    if (!lk || !lm || !b || !d || !s || !w) goto done;
    family_block(m, m->K, FAMILY_BENDING, lk);
    family_block(m, m->M, FAMILY_BENDING, lm);
    family_block(m, m->G, FAMILY_BENDING, d);
    if (m->buckled) {
        /* K indefinite: the frequencies of the stable modes of the non-rotating string
         * (each twice, one per plane) */
        status = generalized_eigen(k, lk, lm, w, NULL) ? 2 : 0;
        for (i = 0, j = 0; i < k && j < 6 && status == 0; i++)
            if (w[i] > 0) m->bending[j++] = sqrt(w[i]);
        if (m->omega_bending != 0.0)
            instance_log(m->inst, fmi2Warning, LOG_STATUS_WARNING,
                         "fe: bending frequencies of a buckled string: the stable modes at 0 rpm, no gyroscopic split");
        goto done;
    }
    status = 1;
    if (dense_cholesky(k, lk) || dense_cholesky(k, lm)) goto done;
    /* B = L_K^T L_M^-T (B^T = L_M^-1 L_K); D = -W L_M^-1 G L_M^-T = W L_M^-1 (L_M^-1 G)^T, G skew;
     * s serves as k x k scratch first */
    forward_columns(k, lm, lk);
    transpose(k, lk, b);
    forward_columns(k, lm, d);
    transpose(k, d, s);
    forward_columns(k, lm, s);
    for (i = 0; i < k * k; i++) d[i] = m->omega_bending * s[i];
    /* S = [0 B; -B^T D]:  S^T S = [B B^T, -B D; -D^T B^T, B^T B + D^T D] */
    for (i = 0; i < k; i++)
        for (j = 0; j < k; j++) {
            double bb = 0, btb = 0, bd = 0, dtd = 0;
            for (l = 0; l < k; l++) {
                bb += b[i * k + l] * b[j * k + l];
                btb += b[l * k + i] * b[l * k + j];
                bd += b[i * k + l] * d[l * k + j];
                dtd += d[l * k + i] * d[l * k + j];
            }
            s[i * k2 + j] = bb;
            s[(k + i) * k2 + k + j] = btb + dtd;
            s[i * k2 + k + j] = -bd;
            s[(k + j) * k2 + i] = -bd;
        }
    status = symmetric_eigen(k2, s, w, NULL) ? 2 : 0;
    for (i = 0; i < 6; i++) m->bending[i] = (status == 0 && 2 * i < k2) ? sqrt(fmax(w[2 * i], 0.0)) : 0.0;
done:
    free(lk), free(lm), free(b), free(d), free(s), free(w);
    return status;
}

/* Reduced order: the nf lowest modes of the axial and torsional families and, with a
 * lateral deflection, the 2 nf lowest bending modes (both planes). */
static int build_modes(Fe *m, int nf)
{
    int want[FAMILIES], f, i, j;
    want[FAMILY_AXIAL] = nf, want[FAMILY_TORSION] = nf, want[FAMILY_BENDING] = m->lateral ? 2 * nf : 0;
    m->nm = 0;
    for (f = 0; f < FAMILIES; f++) {
        int k = m->layout.size[f], status;
        double *kk, *mm, *w, *z;
        m->mode_offset[f] = m->nm;
        m->modes[f] = want[f] < k ? want[f] : k;
        m->nm += m->modes[f];
        if (!m->modes[f]) continue;
        kk = zeros((size_t)k * k), mm = zeros((size_t)k * k), w = zeros((size_t)k), z = zeros((size_t)k * k);
        m->phi[f] = zeros((size_t)k * m->modes[f]);
        m->lambda = (double *)realloc(m->lambda, (size_t)m->nm * sizeof *m->lambda);
        status = !kk || !mm || !w || !z || !m->phi[f] || !m->lambda ? 3 : 0;
        if (!status) {
            family_block(m, m->K, f, kk);
            family_block(m, m->M, f, mm);
            status = generalized_eigen(k, kk, mm, w, z);
        }
        if (!status)
            for (j = 0; j < m->modes[f]; j++) {
                m->lambda[m->mode_offset[f] + j] = fmax(w[j], 0.0);
                for (i = 0; i < k; i++) m->phi[f][(size_t)i * m->modes[f] + j] = z[i * k + j];
            }
        free(kk), free(mm), free(w), free(z);
        if (status) {
            instance_log(m->inst, fmi2Error, LOG_STATUS_ERROR, "fe: the modal analysis failed (code %d)", status);
            return 1;
        }
    }
    m->phi_bit = zeros((size_t)m->nm), m->phi_top = zeros((size_t)m->nm);
    if (!m->phi_bit || !m->phi_top) return 1;
    {
        int o = m->layout.offset[FAMILY_TORSION], nt = m->modes[FAMILY_TORSION], mo = m->mode_offset[FAMILY_TORSION];
        for (j = 0; j < nt; j++) {
            m->phi_bit[mo + j] = m->phi[FAMILY_TORSION][(size_t)(m->bit_phi - o) * nt + j];
            if (m->torque_mode) m->phi_top[mo + j] = m->phi[FAMILY_TORSION][(size_t)(m->top_phi - o) * nt + j];
        }
    }
    if (m->modes[FAMILY_BENDING]) { /* Gm = Phi_b^T G_b Phi_b */
        int nb = m->modes[FAMILY_BENDING], k = m->layout.size[FAMILY_BENDING], o = m->layout.offset[FAMILY_BENDING];
        m->Gm = zeros((size_t)nb * nb);
        if (!m->Gm) return 1;
        for (j = 0; j < nb; j++) {
            int l;
            memset(m->tmp, 0, (size_t)m->n * sizeof *m->tmp);
            for (i = 0; i < k; i++) m->tmp[o + i] = m->phi[FAMILY_BENDING][(size_t)i * nb + j];
            blocks_matvec(&m->layout, m->G, m->tmp, m->r);
            for (i = 0; i < nb; i++) {
                double s = 0;
                for (l = 0; l < k; l++) s += m->phi[FAMILY_BENDING][(size_t)l * nb + i] * m->r[o + l];
                m->Gm[i * nb + j] = s;
            }
        }
    }
    return 0;
}

/* ---- mesh and assembly ----------------------------------------------------------------- */

static int nearest_node(const Fe *m, double depth)
{
    double s = 0.0, best = fabs(depth);
    int e, node = 0;
    for (e = 0; e < m->ne; e++) {
        s += m->el[e].length;
        if (fabs(s - depth) < best) best = fabs(s - depth), node = e + 1;
    }
    return node;
}

static int build_mesh(Fe *m, Instance *inst)
{
    int np = (int)V(inst, fe_pipe_elements), nc = V(inst, collar_length) > 0 ? (int)V(inst, fe_collar_elements) : 0;
    double rho = V(inst, density), length = V(inst, pipe_length) + (nc ? V(inst, collar_length) : 0.0);
    double below = 0.0, h = 0.0;
    int e, i, j, *locked, s, f;
    m->ne = np + nc;
    m->nn = m->ne + 1;
    m->el = (FeElement *)calloc((size_t)m->ne, sizeof *m->el);
    m->free_of = (int *)calloc((size_t)(6 * m->nn), sizeof *m->free_of);
    m->local_of = (int *)calloc((size_t)(6 * m->nn), sizeof *m->local_of);
    locked = (int *)calloc((size_t)m->nn, sizeof *locked);
    if (!m->el || !m->free_of || !m->local_of || !locked) {
        free(locked);
        return 1;
    }
    for (e = 0; e < m->ne; e++) {
        int collar = e >= np;
        double od = collar ? V(inst, collar_od) : V(inst, pipe_od), id = collar ? V(inst, collar_id) : V(inst, pipe_id);
        FeElement *el = &m->el[e];
        el->length = collar ? V(inst, collar_length) / nc : V(inst, pipe_length) / np;
        el->area = PI / 4.0 * (od * od - id * id);
        el->inertia = PI / 64.0 * (pow(od, 4) - pow(id, 4));
        el->polar = section_polar_moment(od, id);
        m->weight += rho * FE_GRAVITY * el->area * el->length;
    }
    /* static axial force from the bit up: weight below minus the static WOB */
    m->neutral_height = -1.0;
    for (e = m->ne - 1; e >= 0; e--) {
        FeElement *el = &m->el[e];
        double w = rho * FE_GRAVITY * el->area * el->length;
        el->tension_bottom = below - m->wob_static;
        el->tension_top = below + w - m->wob_static;
        if (m->neutral_height < 0 && el->tension_top >= 0)
            m->neutral_height = el->tension_bottom >= 0 ? h : h + (m->wob_static - below) / (w / el->length);
        below += w;
        h += el->length;
    }
    if (m->neutral_height < 0) m->neutral_height = length; /* all in compression */
    m->mat.density = rho, m->mat.youngs = V(inst, youngs_modulus), m->mat.shear = V(inst, shear_modulus);

    /* lateral locks: bit, neutral point, stabilizers */
    locked[m->nn - 1] = 1;
    locked[nearest_node(m, length - m->neutral_height)] = 1;
    for (s = 0; s < MAX_STABILIZERS; s++) {
        double height = inst->values[VR_stabilizer_1_height + s];
        if (height > 0) locked[nearest_node(m, length - height)] = 1;
    }
    /* free DOFs family by family, node by node within a family */
    for (i = 0; i < 6 * m->nn; i++) m->free_of[i] = -1;
    m->n = 0;
    m->layout.count = FAMILIES;
    for (f = 0; f < FAMILIES; f++) {
        m->layout.offset[f] = m->n;
        for (i = 0; i < m->nn; i++)
            for (j = 0; j < FE_NODE_DOFS; j++) {
                int fixed = 0;
                if (family_of(j) != f) continue;
                if (i == 0) fixed = !(j == FE_PHI && m->torque_mode);
                else if (locked[i] && (j == FE_V || j == FE_W)) fixed = 1;
                if (fixed) continue;
                m->local_of[m->n] = j;
                m->free_of[6 * i + j] = m->n++;
            }
        m->layout.size[f] = m->n - m->layout.offset[f];
        m->layout.bw[f] = 0;
    }
    free(locked);
    for (e = 0; e < m->ne; e++)
        for (f = 0; f < FAMILIES; f++) {
            int lo = m->n, hi = -1;
            for (j = 0; j < NE; j++) {
                int k = m->free_of[6 * e + j];
                if (k < 0 || family_of(j % FE_NODE_DOFS) != f) continue;
                if (k < lo) lo = k;
                if (k > hi) hi = k;
            }
            if (hi - lo > m->layout.bw[f]) m->layout.bw[f] = hi - lo;
        }
    blocks_layout(&m->layout);
    m->bit_phi = m->free_of[6 * (m->nn - 1) + FE_PHI];
    m->bit_u = m->free_of[6 * (m->nn - 1) + FE_U];
    m->top_phi = m->torque_mode ? m->free_of[FE_PHI] : -1;
    return 0;
}

static int assemble(Fe *m)
{
    size_t band = m->layout.total;
    int e, i, j;
    double ge[NE * NE];
    m->me = zeros((size_t)m->ne * NE * NE);
    m->ke = zeros((size_t)m->ne * NE * NE);
    m->M = zeros(band), m->K = zeros(band), m->G = zeros(band), m->Mlu = zeros(band);
    if (!m->me || !m->ke || !m->M || !m->K || !m->G || !m->Mlu) return 1;
    for (e = 0; e < m->ne; e++) {
        double *me = m->me + (size_t)e * NE * NE, *ke = m->ke + (size_t)e * NE * NE;
        fe_element_matrices(&m->el[e], &m->mat, me, ke, ge);
        for (i = 0; i < NE; i++) {
            int a = m->free_of[6 * e + i];
            if (a < 0) continue;
            for (j = 0; j < NE; j++) {
                int b = m->free_of[6 * e + j];
                double *pm;
                if (b < 0) continue;
                pm = blocks_at(&m->layout, m->M, a, b);
                if (!pm) { /* the families do not couple in the linear system */
                    if (me[i * NE + j] != 0.0 || ke[i * NE + j] != 0.0 || ge[i * NE + j] != 0.0) return 1;
                    continue;
                }
                *pm += me[i * NE + j];
                *blocks_at(&m->layout, m->K, a, b) += ke[i * NE + j];
                *blocks_at(&m->layout, m->G, a, b) += ge[i * NE + j];
            }
        }
    }
    *blocks_at(&m->layout, m->M, m->bit_phi, m->bit_phi) += m->jb;
    if (m->torque_mode) *blocks_at(&m->layout, m->M, m->top_phi, m->top_phi) += m->jd;
    memcpy(m->Mlu, m->M, band * sizeof *m->M);
    if (blocks_lu(&m->layout, m->Mlu)) return 1;
    for (e = 0; e < m->ne; e++) {
        m->mass_family[FAMILY_TORSION] += m->mat.density * m->el[e].polar * m->el[e].length;
        m->mass_family[FAMILY_AXIAL] += m->mat.density * m->el[e].area * m->el[e].length;
    }
    m->mass_family[FAMILY_TORSION] += m->jb + m->jd * m->torque_mode;
    m->mass_family[FAMILY_BENDING] = m->mass_family[FAMILY_AXIAL];
    return 0;
}

/* ---- initial state -------------------------------------------------------------------- */

/* free-DOF velocity change dv (n) of a held reference speed stepping by dw: the free
 * DOFs keep their momentum (M_ff dv_abs = -M_f,top dw), the relative rates lose dw */
static void reference_jump(Fe *m, int local, double dw, double *dv)
{
    int i, j, f = family_of(local);
    memset(m->tmp, 0, (size_t)m->n * sizeof *m->tmp);
    for (j = 0; j < NE; j++) {
        int k = m->free_of[j];
        if (k >= 0) m->tmp[k] = m->me[j * NE + local];
    }
    blocks_lu_solve(&m->layout, m->Mlu, m->tmp);
    for (i = 0; i < m->n; i++) dv[i] -= m->tmp[i] * dw;
    for (i = 0; i < m->layout.size[f]; i++) dv[m->layout.offset[f] + i] -= dw;
}

/* add nodal velocity changes dv to the CVODE state (modal: dq' = Phi^T M dv) */
static void add_velocity(Fe *m, double *y, const double *dv)
{
    int i;
    if (!m->reduced) {
        for (i = 0; i < m->na; i++) y[m->na + i] += dv[i];
        return;
    }
    blocks_matvec(&m->layout, m->M, dv, m->r);
    project(m, m->r, m->a);
    for (i = 0; i < m->nm; i++) y[m->nm + i] += m->a[i];
}

static void set_references(Fe *m, double omega, double hook)
{
    double *dv = m->f; /* scratch */
    memset(dv, 0, (size_t)m->n * sizeof *dv);
    if (!m->torque_mode && omega != m->omega_ref) reference_jump(m, FE_PHI, omega - m->omega_ref, dv);
    if (hook != m->hook_v) reference_jump(m, FE_U, hook - m->hook_v, dv);
    add_velocity(m, m->y, dv);
    m->omega_ref = m->torque_mode ? 0.0 : omega;
    m->hook_v = hook;
}

/* nodal initial displacements and velocities -> CVODE state (modal: q = Phi^T M x) */
static void set_state(Fe *m, const double *x, const double *v)
{
    if (!m->reduced) {
        memcpy(m->y, x, (size_t)m->na * sizeof *x);
        memcpy(m->y + m->na, v, (size_t)m->na * sizeof *v);
        return;
    }
    blocks_matvec(&m->layout, m->M, x, m->r);
    project(m, m->r, m->y);
    blocks_matvec(&m->layout, m->M, v, m->r);
    project(m, m->r, m->y + m->nm);
}

/* The bending stiffness must be positive definite (the compressed part must not
 * buckle); then the static lateral deflection under the force at the node nearest
 * mid string is added to x (thesis Table 5-9: "approximately midway", its peak is
 * at node 13 of 25, 600 m down string A).  Returns 2 if the string buckles. */
static int lateral_deflection(Fe *m, Instance *inst, double *x)
{
    int f = FAMILY_BENDING, k = m->layout.size[f], o = m->layout.offset[f], i, l;
    double length = V(inst, pipe_length) + (V(inst, collar_length) > 0 ? V(inst, collar_length) : 0.0);
    int target = m->free_of[6 * nearest_node(m, 0.5 * length) + FE_V];
    double *kk = zeros((size_t)k * k), *b = zeros((size_t)k);
    int status = 1;
    if (!kk || !b) goto done;
    family_block(m, m->K, f, kk);
    status = 2;
    if (dense_cholesky(k, kk)) goto done;
    status = 0;
    if (target < 0 || V(inst, lateral_initial_force) == 0.0) goto done;
    b[target - o] = V(inst, lateral_initial_force);
    for (i = 0; i < k; i++) {
        for (l = 0; l < i; l++) b[i] -= kk[i * k + l] * b[l];
        b[i] /= kk[i * k + i];
    }
    for (i = k - 1; i >= 0; i--) {
        for (l = i + 1; l < k; l++) b[i] -= kk[l * k + i] * b[l];
        b[i] /= kk[i * k + i];
    }
    for (i = 0; i < k; i++) x[o + i] += b[i];
done:
    free(kk), free(b);
    return status;
}

static void read_inputs(Fe *m, const Instance *inst)
{
    Friction before = m->friction;
    m->wob_in = V(inst, wob_setpoint);
    m->mud = V(inst, mud_torque);
    m->drive_torque = V(inst, drive_torque);
    m->kf = V(inst, formation_stiffness);
    m->x0 = V(inst, depth_of_cut_amplitude);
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
    return m->wob_in != V(inst, wob_setpoint) || m->mud != V(inst, mud_torque) ||
           (m->torque_mode && m->drive_torque != V(inst, drive_torque)) || m->kf != V(inst, formation_stiffness) ||
           m->x0 != V(inst, depth_of_cut_amplitude) || memcmp(&f, &m->friction, sizeof f) != 0 ||
           (!m->torque_mode && m->omega_ref != V(inst, drive_speed)) || m->hook_v != V(inst, hook_speed);
}

/* nodal initial state into x, v: rest, or uniform rotation twisted by the steady
 * bit torque (and the axial static deflection under the WOB in excess of the
 * static WOB); plus the lateral deflection */
static int initial_nodal_state(Fe *m, Instance *inst, double *x, double *v)
{
    double omega = V(inst, drive_speed), torque = 0.0, wob = m->wob_in, theta = 0.0;
    int i, e, it, status;
    memset(x, 0, (size_t)m->n * sizeof *x);
    memset(v, 0, (size_t)m->n * sizeof *v);
    if (V(inst, initial_state) == InitialState_steady) {
        double compliance = 0.0, ct = 0.0, ca = 0.0;
        for (e = 0; e < m->ne; e++) compliance += m->el[e].length / (m->mat.shear * m->el[e].polar);
        for (it = 0; it < 3; it++) { /* the WOB law depends on the bit angle */
            wob = wob_at(m, theta);
            torque = bit_torque(m, wob, omega, NULL) + m->cb * omega + m->mud;
            theta = -torque * compliance;
        }
        for (e = 0; e < m->ne; e++) {
            ct += m->el[e].length / (m->mat.shear * m->el[e].polar);
            ca += m->el[e].length / (m->mat.youngs * m->el[e].area);
            x[m->free_of[6 * (e + 1) + FE_PHI]] = -torque * ct;
            x[m->free_of[6 * (e + 1) + FE_U]] = -(wob - m->wob_static) * ca;
        }
        if (m->torque_mode)
            for (i = 0; i < m->layout.size[FAMILY_TORSION]; i++) v[m->layout.offset[FAMILY_TORSION] + i] = omega;
        m->omega_ref = m->torque_mode ? 0.0 : omega;
    }
    status = lateral_deflection(m, inst, x);
    m->buckled = status == 2;
    if (m->buckled && V(inst, lateral_initial_force) != 0.0) {
        instance_log(inst, fmi2Error, LOG_STATUS_ERROR,
                     "fmi2ExitInitializationMode: fe: lateral_initial_force = %g N on a string that buckles: its "
                     "bending stiffness is not positive definite with the neutral point %.6g m above the bit "
                     "(wob_setpoint = %g N); lock the compressed section with stabilizer_1_height.."
                     "stabilizer_4_height or lower wob_setpoint",
                     V(inst, lateral_initial_force), m->neutral_height, m->wob_static);
        return 1;
    }
    if (m->buckled) {
        /* no lateral motion is excited, so none is simulated; say so */
        instance_log(inst, fmi2Warning, LOG_STATUS_WARNING,
                     "fe: the compressed part of the string would buckle laterally (bending stiffness not positive "
                     "definite, neutral point %.6g m above the bit); no lateral motion is excited or simulated",
                     m->neutral_height);
        status = 0;
    }
    m->lateral = 0;
    for (i = m->layout.offset[FAMILY_BENDING]; i < m->n; i++)
        if (x[i] != 0.0) m->lateral = 1;
    return status;
}

/* ---- stepping ------------------------------------------------------------------------ */

static int restart_at_comm_point(Fe *m) { return integrator_restart(&m->loop, m->t_comm, m->y); }

static int fe_step(Instance *inst, void *model, double t_end)
{
    Fe *m = (Fe *)model;
    const double *y;
    if (inst->inputs_changed && rhs_inputs_changed(m, inst)) {
        read_inputs(m, inst);
        set_references(m, V(inst, drive_speed), V(inst, hook_speed));
        if (restart_at_comm_point(m)) return 1;
    }
    if (integrator_advance(&m->loop, t_end, t_end) || !(y = integrator_state_at(&m->loop, t_end))) return 1;
    memcpy(m->y, y, sizeof(double) * (size_t)m->ns);
    m->theta_ref += m->omega_ref * (t_end - m->t_comm);
    m->hook_u += m->hook_v * (t_end - m->t_comm);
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

#define FE_STATE_VERSION 1L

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
    put_double(w, m->omega_ref);
    put_double(w, m->theta_ref);
    put_double(w, m->hook_v);
    put_double(w, m->hook_u);
    put_double(w, m->wob_in);
    put_double(w, m->mud);
    put_double(w, m->drive_torque);
    put_double(w, m->kf);
    put_double(w, m->x0);
    put_bytes(w, &m->friction, sizeof m->friction);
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
    m->omega_ref = get_double(r);
    m->theta_ref = get_double(r);
    m->hook_v = get_double(r);
    m->hook_u = get_double(r);
    m->wob_in = get_double(r);
    m->mud = get_double(r);
    m->drive_torque = get_double(r);
    m->kf = get_double(r);
    m->x0 = get_double(r);
    get_bytes(r, &m->friction, sizeof m->friction);
    if (r->failed) return 1;
    m->peak_speed = peak_speed(m->friction_law, &m->friction);
    return restart_at_comm_point(m);
}

/* ---- set-up ----------------------------------------------------------------------------- */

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
    for (s = 0; s < MAX_STABILIZERS; s++) {
        double h = inst->values[VR_stabilizer_1_height + s];
        bad |= instance_require(inst, h < length, "stabilizer_%d_height = %g m: must be below the string length %g m", s + 1,
                       h, length);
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
    if (initial_nodal_state(m, inst, m->x, m->v)) return 1;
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
    config.rtol = inst->tolerance > 0 ? fmin(inst->tolerance, V(inst, rel_tolerance)) : V(inst, rel_tolerance);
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
    config.method = SOLVER_BDF_USER;
    config.atol = atol;
    config.rhs = rhs;
    config.lin_setup = lin_setup;
    config.lin_solve = lin_solve;
    config.user = m;
    {
        static const IntegratorHooks no_events = {NULL, NULL, NULL, NULL, NULL};
        int failed = integrator_init(&m->loop, inst, "fe", &config, m->t_comm, m->y, &no_events, m, 0.0);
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

const ModelOps FE_MODEL = {
    .name = "fe",
    .validate = fe_validate,
    .create = fe_create,
    .step = fe_step,
    .lazy_output = fe_lazy_output,
    .save = fe_save,
    .restore = fe_restore,
    .log_statistics = fe_log_statistics,
    .free = fe_free,
};
