/* The two-node rotating shaft element of the thesis (Bashmal 2004, ch. 3, App. B).
 *
 * 12 DOF: node 1 (u, v, w, theta_y, theta_z, phi), then node 2 the same.  x runs
 * down the string; u axial (positive down), v and w lateral, theta_z = v' and
 * theta_y = -w' the bending rotations, phi the torsion angle.  Euler-Bernoulli
 * bending with cubic Hermite shape functions, linear axial and torsional shape
 * functions.  Every matrix and force is integrated with 4-point Gauss quadrature,
 * exact for all the polynomial products involved (degree <= 6). */
#ifndef FE_ELEMENT_H
#define FE_ELEMENT_H

enum { FE_U, FE_V, FE_W, FE_TY, FE_TZ, FE_PHI, FE_NODE_DOFS };
#define FE_ELEMENT_DOFS 12

typedef struct {
    double length;                      /* l [m] */
    double area, inertia, polar;        /* A [m2], I [m4], J = 2 I [m4] */
    double tension_top, tension_bottom; /* static axial force at the ends, tension > 0 [N] */
} FeElement;

typedef struct {
    double density, youngs, shear; /* rho, E, G */
} FeMaterial;

/* Consistent mass (translational, rotary, torsional), stiffness (elastic, axial,
 * torsional, gravitational axial stiffening from the static tension) and the
 * gyroscopic matrix per unit spin speed (skew: G[ty][tz] = +rho J int Nty^T Ntz),
 * all 12 x 12 row-major, in M q'' + Omega G q' + K q = f. */
void fe_element_matrices(const FeElement *el, const FeMaterial *mat, double *m, double *k, double *g);

/* The state-dependent coupling of the thesis, from the cubic energy terms
 *   U_c = EA/2 int (u'^3 + u' (v'^2 + w'^2)) dx                  (eq. 3.54: k2, k3, k4)
 *   T_c = rho J/2 int phi' (theta_z theta_y' - theta_y theta_z') dx (eq. 3.26-3.35: Me)
 * T_c in the thesis' alternative form (eq. 3.29), which is invariant under a
 * rotation of the lateral axes; phi' is the absolute spin rate.  Adds to f[12] the
 * generalized forces on the right-hand side: -dU_c/dq and the velocity terms of
 * Lagrange's equations for T_c, less the linear gyroscopic part omega_g G q' that
 * the linear system already carries.  q is the element displacement, qd the
 * element velocity with absolute torsional rates. */
void fe_element_coupling_force(const FeElement *el, const FeMaterial *mat, const double *q, const double *qd,
                               double omega_g, double *f);

/* out[12] += Me(q) a: the acceleration terms of T_c (a symmetric matrix linear in q;
 * its phi rows are the thesis' Table B-11) */
void fe_element_coupling_mass(const FeElement *el, const FeMaterial *mat, const double *q, const double *a,
                              double *out);

/* U_c + T_c of the element */
double fe_element_coupling_energy(const FeElement *el, const FeMaterial *mat, const double *q, const double *qd);

#endif
