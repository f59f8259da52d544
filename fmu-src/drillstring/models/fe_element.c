#include <math.h>
#include <string.h>

#include "drillstring/models/fe_element.h"

#define N FE_ELEMENT_DOFS

/* rows of the interpolation at one point: q -> field value */
typedef struct {
    double u[N], du[N];     /* u, u' */
    double v[N], w[N];      /* lateral displacements */
    double tz[N], ty[N];    /* theta_z = v', theta_y = -w' */
    double d2v[N], d2w[N];  /* v'', w'' */
    double phi[N], dphi[N]; /* phi, phi' */
} Shape;

static void shape_at(double xi, double l, Shape *s)
{
    /* Hermite cubics on [0, l] for (value, slope) at both ends, and derivatives */
    double h[4] = {1 - 3 * xi * xi + 2 * xi * xi * xi, l * (xi - 2 * xi * xi + xi * xi * xi),
                   3 * xi * xi - 2 * xi * xi * xi, l * (-xi * xi + xi * xi * xi)};
    double dh[4] = {(-6 * xi + 6 * xi * xi) / l, 1 - 4 * xi + 3 * xi * xi, (6 * xi - 6 * xi * xi) / l,
                    -2 * xi + 3 * xi * xi};
    double d2h[4] = {(-6 + 12 * xi) / (l * l), (-4 + 6 * xi) / l, (6 - 12 * xi) / (l * l), (-2 + 6 * xi) / l};
    /* v = h0 v1 + h1 tz1 + h2 v2 + h3 tz2;  w = h0 w1 - h1 ty1 + h2 w2 - h3 ty2 */
    const int iv[4] = {FE_V, FE_TZ, FE_NODE_DOFS + FE_V, FE_NODE_DOFS + FE_TZ};
    const int iw[4] = {FE_W, FE_TY, FE_NODE_DOFS + FE_W, FE_NODE_DOFS + FE_TY};
    const double sw[4] = {1, -1, 1, -1};
    int a;
    memset(s, 0, sizeof *s);
    s->u[FE_U] = 1 - xi, s->u[FE_NODE_DOFS + FE_U] = xi;
    s->du[FE_U] = -1 / l, s->du[FE_NODE_DOFS + FE_U] = 1 / l;
    s->phi[FE_PHI] = 1 - xi, s->phi[FE_NODE_DOFS + FE_PHI] = xi;
    s->dphi[FE_PHI] = -1 / l, s->dphi[FE_NODE_DOFS + FE_PHI] = 1 / l;
    for (a = 0; a < 4; a++) {
        s->v[iv[a]] = h[a];
        s->tz[iv[a]] = dh[a];
        s->d2v[iv[a]] = d2h[a];
        s->w[iw[a]] = sw[a] * h[a];
        s->ty[iw[a]] = -sw[a] * dh[a];
        s->d2w[iw[a]] = sw[a] * d2h[a];
    }
}

/* 4-point Gauss-Legendre on [0, 1] */
static const double GAUSS_X[4] = {0.06943184420297371, 0.33000947820757187, 0.6699905217924281, 0.9305681557970262};
static const double GAUSS_W[4] = {0.17392742256872692, 0.3260725774312731, 0.3260725774312731, 0.17392742256872692};

/* m += c a^T b */
static void add_outer(double *m, double c, const double *a, const double *b)
{
    int i, j;
    for (i = 0; i < N; i++)
        if (a[i] != 0.0)
            for (j = 0; j < N; j++) m[i * N + j] += c * a[i] * b[j];
}

void fe_element_matrices(const FeElement *el, const FeMaterial *mat, double *m, double *k, double *g)
{
    double l = el->length, rho = mat->density;
    int p;
    memset(m, 0, N * N * sizeof *m);
    memset(k, 0, N * N * sizeof *k);
    memset(g, 0, N * N * sizeof *g);
    for (p = 0; p < 4; p++) {
        Shape s;
        double wl = GAUSS_W[p] * l;
        double tension = el->tension_top + (el->tension_bottom - el->tension_top) * GAUSS_X[p];
        shape_at(GAUSS_X[p], l, &s);
        /* mass: translation, rotary inertia of the cross-section, torsion */
        add_outer(m, wl * rho * el->area, s.u, s.u);
        add_outer(m, wl * rho * el->area, s.v, s.v);
        add_outer(m, wl * rho * el->area, s.w, s.w);
        add_outer(m, wl * rho * el->inertia, s.ty, s.ty);
        add_outer(m, wl * rho * el->inertia, s.tz, s.tz);
        add_outer(m, wl * rho * el->polar, s.phi, s.phi);
        /* stiffness: axial, bending, torsion, gravitational stiffening T (v'^2 + w'^2)/2 */
        add_outer(k, wl * mat->youngs * el->area, s.du, s.du);
        add_outer(k, wl * mat->youngs * el->inertia, s.d2v, s.d2v);
        add_outer(k, wl * mat->youngs * el->inertia, s.d2w, s.d2w);
        add_outer(k, wl * mat->shear * el->polar, s.dphi, s.dphi);
        add_outer(k, wl * tension, s.tz, s.tz);
        add_outer(k, wl * tension, s.ty, s.ty);
        /* gyroscopic, from rho J Omega int theta_z theta_y' dx */
        add_outer(g, wl * rho * el->polar, s.ty, s.tz);
        add_outer(g, -wl * rho * el->polar, s.tz, s.ty);
    }
}

/* The coupling terms need only the slopes, the axial strain and the spin at the
 * Gauss points: the small per-field shape vectors, without the 12-wide rows. */
typedef struct {
    double dh[4];  /* Hermite slopes for (v1, tz1, v2, tz2); theta_y uses (-, +, -, +) on (w1, ty1, w2, ty2) */
    double l1, l2; /* linear shape functions */
    double dl;     /* their slope: -dl, +dl */
} Slopes;

static const int IV[4] = {FE_V, FE_TZ, FE_NODE_DOFS + FE_V, FE_NODE_DOFS + FE_TZ};
static const int IW[4] = {FE_W, FE_TY, FE_NODE_DOFS + FE_W, FE_NODE_DOFS + FE_TY};
static const double SW[4] = {-1, 1, -1, 1}; /* theta_y = -w' in terms of (w1, ty1, w2, ty2) */

static void slopes_at(double xi, double l, Slopes *s)
{
    s->dh[0] = (-6 * xi + 6 * xi * xi) / l;
    s->dh[1] = 1 - 4 * xi + 3 * xi * xi;
    s->dh[2] = -s->dh[0];
    s->dh[3] = -2 * xi + 3 * xi * xi;
    s->l1 = 1 - xi, s->l2 = xi, s->dl = 1 / l;
}

/* theta_z, theta_y, u', phi at a point from an element vector */
static double slope_z(const Slopes *s, const double *q)
{
    return s->dh[0] * q[IV[0]] + s->dh[1] * q[IV[1]] + s->dh[2] * q[IV[2]] + s->dh[3] * q[IV[3]];
}

static double slope_y(const Slopes *s, const double *q)
{
    return -s->dh[0] * q[IW[0]] + s->dh[1] * q[IW[1]] - s->dh[2] * q[IW[2]] + s->dh[3] * q[IW[3]];
}

static double strain(const Slopes *s, const double *q) { return s->dl * (q[FE_NODE_DOFS + FE_U] - q[FE_U]); }

static double spin(const Slopes *s, const double *q) { return s->l1 * q[FE_PHI] + s->l2 * q[FE_NODE_DOFS + FE_PHI]; }

/* f += c * (row of the field) */
static void add_z(double *f, double c, const Slopes *s)
{
    int a;
    for (a = 0; a < 4; a++) f[IV[a]] += c * s->dh[a];
}

static void add_y(double *f, double c, const Slopes *s)
{
    int a;
    for (a = 0; a < 4; a++) f[IW[a]] += c * SW[a] * s->dh[a];
}

static void add_u(double *f, double c, const Slopes *s)
{
    f[FE_U] -= c * s->dl;
    f[FE_NODE_DOFS + FE_U] += c * s->dl;
}

static void add_phi(double *f, double c, const Slopes *s)
{
    f[FE_PHI] += c * s->l1;
    f[FE_NODE_DOFS + FE_PHI] += c * s->l2;
}

void fe_element_coupling_force(const FeElement *el, const FeMaterial *mat, const double *q, const double *qd,
                               double omega_g, double *f)
{
    double l = el->length, ea = mat->youngs * el->area, rj = mat->density * el->polar;
    int p;
    for (p = 0; p < 4; p++) {
        Slopes s;
        double wl = GAUSS_W[p] * l, du, tz, ty, tzd, tyd, rate;
        slopes_at(GAUSS_X[p], l, &s);
        du = strain(&s, q), tz = slope_z(&s, q), ty = slope_y(&s, q);
        tzd = slope_z(&s, qd), tyd = slope_y(&s, qd), rate = spin(&s, qd);
        /* -dU_c/dq: axial rows and bending rows */
        add_u(f, -wl * ea * (1.5 * du * du + 0.5 * (tz * tz + ty * ty)), &s);
        add_z(f, -wl * ea * du * tz, &s);
        add_y(f, -wl * ea * du * ty, &s);
        /* velocity terms of T_c (the phi row has none): theta_y row rho J phi' tz',
         * theta_z row -rho J phi' ty', less the linear gyroscopic part */
        add_y(f, -wl * rj * (rate - omega_g) * tzd, &s);
        add_z(f, wl * rj * (rate - omega_g) * tyd, &s);
    }
}

void fe_element_coupling_mass(const FeElement *el, const FeMaterial *mat, const double *q, const double *a, double *out)
{
    double l = el->length, rj = mat->density * el->polar;
    int p;
    for (p = 0; p < 4; p++) {
        Slopes s;
        double wl = GAUSS_W[p] * l, tz, ty, phia;
        slopes_at(GAUSS_X[p], l, &s);
        tz = slope_z(&s, q), ty = slope_y(&s, q), phia = spin(&s, a);
        /* phi row (thesis Table B-11): rho J (tz ty'' - ty tz'') / 2;
         * theta_y row rho J tz phi'' / 2, theta_z row -rho J ty phi'' / 2 */
        add_phi(out, 0.5 * wl * rj * (tz * slope_y(&s, a) - ty * slope_z(&s, a)), &s);
        add_y(out, 0.5 * wl * rj * tz * phia, &s);
        add_z(out, -0.5 * wl * rj * ty * phia, &s);
    }
}

double fe_element_coupling_energy(const FeElement *el, const FeMaterial *mat, const double *q, const double *qd)
{
    double l = el->length, ea = mat->youngs * el->area, rj = mat->density * el->polar, e = 0;
    int p;
    for (p = 0; p < 4; p++) {
        Slopes s;
        double du, tz, ty;
        slopes_at(GAUSS_X[p], l, &s);
        du = strain(&s, q), tz = slope_z(&s, q), ty = slope_y(&s, q);
        e += GAUSS_W[p] * l *
             (0.5 * ea * (du * du * du + du * (tz * tz + ty * ty)) +
              0.5 * rj * spin(&s, qd) * (tz * slope_y(&s, qd) - ty * slope_z(&s, qd)));
    }
    return e;
}
