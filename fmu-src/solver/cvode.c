/* CVODE behind solver.h.  Creation order: context, vectors, integrator, linear
 * solver; freeing goes the other way (solver before the vectors it wraps). */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "solver/solver.h"

/* CVODE's mxstep: internal steps allowed towards one target time.  CV_ONE_STEP
 * mode never counts them (every call is one step), so solver_step does. */
#define MAX_STEPS_TOWARDS 100000L
/* CVODE warnings logged per solver; later ones are only counted (logSolver at terminate) */
#define WARNINGS_LOGGED 3
/* Nordsieck arrays hold at most q + 1 = 13 vectors (Adams order 12) */
#define MAX_NORDSIECK 13

/* every vector here is serial (N_VGetArrayPointer is an unoptimised call pair) */
#define DATA(v) NV_DATA_S(v)
#define LENGTH(v) ((long)NV_LENGTH_S(v))

typedef struct DkyStorage DkyStorage;

struct Solver {
    Instance *inst;
    SolverConfig config;
    SUNContext context;
    N_Vector y, atol, dky;
    DkyStorage *dky_storage; /* dky's data */
    double *scratch;         /* n values */
    void *cvode;
    SUNMatrix matrix;
    SUNLinearSolver linear;
    SUNNonlinearSolver nonlinear;
    long restarts;
    long warnings;     /* CVODE's warnings: the first WARNINGS_LOGGED are logged, the rest counted */
    double toward;     /* the target of the current run of solver_step calls */
    long steps_toward; /* steps taken towards it */
    long totals[5];    /* statistics before the last CVodeReInit, which zeroes CVODE's own */
    /* config.cache_dense: the Nordsieck array of the last step, y(t) = sum_j zn[j] s^j,
     * s = (t - tn)/h (see solver_state_at); valid while nordsieck_q > 0 */
    int nordsieck_q, capture_n, capture_failed;
    /* the sum of the first point of a step, taken (and checked) only if a second point follows */
    int capture_pending;
    double capture_t;
    double nordsieck_tn, nordsieck_h, nordsieck_hu;
    const double *nordsieck[MAX_NORDSIECK]; /* data of zn[0..q] */
    N_Vector capture_x[MAX_NORDSIECK];
    double capture_c[MAX_NORDSIECK];
    /* Roots that start at exactly zero.  CVODE sets a root function that is zero at
     * a (re)start aside and takes it up again once it is not, from that value: a
     * function that leaves zero in its direction is never reported (a bit stuck
     * under no torque and no static limit would then hold any torque that comes).
     * The wrapper watches such functions and reports the time they leave zero. */
    int *root_dir;        /* the directions set (0: either) */
    int *leaving_zero;    /* 1: zero at the restart and since */
    int watching;         /* any leaving_zero */
    int *missed_info;     /* the root info of a root the wrapper found (nroots), CVODE's (nroots) */
    int missed;           /* the last root return was the wrapper's */
    double t_last_return; /* where the last solver_step returned (or the restart) */
    double *g, *y_probe;  /* nroots and n values */
};

static void read_counters(Solver *s, long c[5])
{
    CVodeGetNumSteps(s->cvode, &c[0]);
    CVodeGetNumRhsEvals(s->cvode, &c[1]);
    CVodeGetNumErrTestFails(s->cvode, &c[2]);
    CVodeGetNumNonlinSolvIters(s->cvode, &c[3]);
    CVodeGetNumGEvals(s->cvode, &c[4]);
}

/* ---- serial vector operations for CVODE's hot loops.  Written when the FMU linked
 * Debian's SUNDIALS, built without optimisation; with the -O2 build they still save
 * the generic vector's set-up for the few states of the lumped ends.  Each computes what
 * the serial N_Vector computes, with the same rounding: a x + b y as such, except
 * a (x + y) for a = b and a (x - y) for a = -b, as N_VLinearSum_Serial; the fused
 * operations as the sums of products in their order. */


/* n = 2 (the DLPM's bit, torsion only) takes each operation unrolled: the loops'
 * set-up and counting cost as much as their work there */

static void fast_linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z)
{
    const double *xd = DATA(x), *yd = DATA(y);
    double *zd = DATA(z);
    long i, n = LENGTH(x);
    if (n == 2) {
        double x0 = xd[0], x1 = xd[1], y0 = yd[0], y1 = yd[1];
        if (a == b) zd[0] = a * (x0 + y0), zd[1] = a * (x1 + y1);
        else if (a == -b)
            zd[0] = a * (x0 - y0), zd[1] = a * (x1 - y1);
        else
            zd[0] = a * x0 + b * y0, zd[1] = a * x1 + b * y1;
        return;
    }
    if (a == b) {
        for (i = 0; i < n; i++) zd[i] = a * (xd[i] + yd[i]);
    } else if (a == -b) {
        for (i = 0; i < n; i++) zd[i] = a * (xd[i] - yd[i]);
    } else {
        for (i = 0; i < n; i++) zd[i] = a * xd[i] + b * yd[i];
    }
}

static void fast_scale(realtype c, N_Vector x, N_Vector z)
{
    const double *xd = DATA(x);
    double *zd = DATA(z);
    long i, n = LENGTH(x);
    if (n == 2) {
        double x0 = xd[0], x1 = xd[1];
        zd[0] = c * x0, zd[1] = c * x1;
        return;
    }
    for (i = 0; i < n; i++) zd[i] = c * xd[i];
}

static void fast_const(realtype c, N_Vector z)
{
    double *zd = DATA(z);
    long i, n = LENGTH(z);
    for (i = 0; i < n; i++) zd[i] = c;
}

static void fast_abs(N_Vector x, N_Vector z)
{
    const double *xd = DATA(x);
    double *zd = DATA(z);
    long i, n = LENGTH(x);
    for (i = 0; i < n; i++) zd[i] = fabs(xd[i]);
}

static void fast_inv(N_Vector x, N_Vector z)
{
    const double *xd = DATA(x);
    double *zd = DATA(z);
    long i, n = LENGTH(x);
    for (i = 0; i < n; i++) zd[i] = 1.0 / xd[i];
}

static realtype fast_min(N_Vector x)
{
    const double *xd = DATA(x);
    long i, n = LENGTH(x);
    double m = xd[0];
    for (i = 1; i < n; i++)
        if (xd[i] < m) m = xd[i];
    return m;
}

static realtype fast_wsqrsum(N_Vector x, N_Vector w)
{
    const double *xd = DATA(x), *wd = DATA(w);
    long i, n = LENGTH(x);
    double sum = 0.0;
    if (n == 2) {
        double p0 = xd[0] * wd[0], p1 = xd[1] * wd[1];
        return (sum + p0 * p0) + p1 * p1;
    }
    for (i = 0; i < n; i++) {
        double p = xd[i] * wd[i];
        sum += p * p;
    }
    return sum;
}

static realtype fast_wrms_norm(N_Vector x, N_Vector w)
{
    double m = fast_wsqrsum(x, w) / (double)LENGTH(x);
    return m <= 0 ? 0.0 : sqrt(m);
}

static int fast_linear_combination(int nvec, realtype *c, N_Vector *X, N_Vector z)
{
    double *zd = DATA(z);
    long j, n = LENGTH(z);
    int i;
    if (nvec < 1) return -1;
    if (nvec == 1) {
        fast_scale(c[0], X[0], z);
        return 0;
    }
    if (nvec == 2) {
        fast_linear_sum(c[0], X[0], c[1], X[1], z);
        return 0;
    }
    if (X[0] != z || c[0] != 1.0) {
        const double *xd = DATA(X[0]);
        for (j = 0; j < n; j++) zd[j] = c[0] * xd[j];
    }
    for (i = 1; i < nvec; i++) {
        const double *xd = DATA(X[i]);
        double ci = c[i];
        for (j = 0; j < n; j++) zd[j] += ci * xd[j];
    }
    return 0;
}

static int fast_scale_add_multi(int nvec, realtype *a, N_Vector x, N_Vector *Y, N_Vector *Z)
{
    const double *xd = DATA(x);
    long j, n = LENGTH(x);
    int i;
    if (nvec < 1) return -1;
    if (n == 2) {
        for (i = 0; i < nvec; i++) {
            /* x read again for each: a Z may be x itself, as in the loops below */
            const double *yd = DATA(Y[i]);
            double *zd = DATA(Z[i]), ai = a[i], y0 = yd[0], y1 = yd[1], x0 = xd[0], x1 = xd[1];
            zd[0] = ai * x0 + y0, zd[1] = ai * x1 + y1;
        }
        return 0;
    }
    for (i = 0; i < nvec; i++) {
        const double *yd = DATA(Y[i]);
        double *zd = DATA(Z[i]), ai = a[i];
        for (j = 0; j < n; j++) zd[j] = ai * xd[j] + yd[j];
    }
    return 0;
}

static int fast_scale_vector_array(int nvec, realtype *c, N_Vector *X, N_Vector *Z)
{
    int i;
    if (nvec < 1) return -1;
    for (i = 0; i < nvec; i++) fast_scale(c[i], X[i], Z[i]);
    return 0;
}

/* ---- config.cache_dense.  CVodeGetDky (k = 0) sums the Nordsieck array,
 * y(t) = sum_j zn[j] s^j with s = (t - tn)/h, in one N_VLinearCombination into its
 * output vector.  The output vector dky carries its own linear combination, which
 * notes the vectors and coefficients of that sum; further points within the same
 * step are then summed here, a few flops instead of CVodeGetDky's unoptimised
 * bookkeeping.  Every capture is checked against CVodeGetDky's own result, and
 * anything unexpected falls back to CVodeGetDky for good.  The capture is taken at
 * the second point of a step: most steps of a short-stepping model have one point,
 * and its check alone cost as much as the point. */

/* dky's data lives behind a pointer to its solver, so its operations find it */
struct DkyStorage {
    Solver *owner;
    double data[];
};

static Solver *dky_owner(N_Vector z)
{
    return ((DkyStorage *)(void *)((char *)DATA(z) - offsetof(DkyStorage, data)))->owner;
}

static int dky_linear_combination(int nvec, realtype *c, N_Vector *X, N_Vector z)
{
    Solver *s = dky_owner(z);
    if (nvec >= 1 && nvec <= MAX_NORDSIECK) {
        memcpy(s->capture_x, X, (size_t)nvec * sizeof *X);
        memcpy(s->capture_c, c, (size_t)nvec * sizeof *c);
        s->capture_n = nvec;
    } else {
        s->capture_n = 0;
    }
    return fast_linear_combination(nvec, c, X, z);
}

/* sum_j zn[j] s^j by Horner */
static void nordsieck_sum(const Solver *s, double t, double *restrict y)
{
    const double *const *z = s->nordsieck;
    int n = s->config.n, q = s->nordsieck_q, i, j;
    double x = (t - s->nordsieck_tn) / s->nordsieck_h;
    for (i = 0; i < n; i++) {
        double v = z[q][i];
        for (j = q - 1; j >= 0; j--) v = v * x + z[j][i];
        y[i] = v;
    }
}

/* After CVodeGetDky(t, 0) into dky: take the Nordsieck array from the sum it made
 * (X[i] = zn[q - i], c[i] = s^(q - i)), if it is that sum and agrees with it. */
static void take_nordsieck(Solver *s, double t)
{
    int q = s->capture_n - 1, n = s->config.n, i, j;
    realtype tn = 0, hu = 0;
    double x, *y = s->scratch;
    s->nordsieck_q = 0;
    if (q < 1 || s->capture_c[q] != 1.0 || CVodeGetCurrentTime(s->cvode, &tn) || CVodeGetLastStep(s->cvode, &hu))
        return;
    x = s->capture_c[q - 1];
    if (x == 0.0 || !(hu > 0)) return; /* t = tn: s does not give h; the next point will */
    for (j = 0; j <= q; j++) s->nordsieck[j] = DATA(s->capture_x[q - j]);
    s->nordsieck_q = q;
    s->nordsieck_tn = tn;
    s->nordsieck_h = (t - tn) / x;
    s->nordsieck_hu = hu;
    nordsieck_sum(s, t, y);
    for (i = 0; i < n; i++) {
        double bound = 0.0, d = DATA(s->dky)[i];
        for (j = 0; j <= q; j++) bound += fabs(s->capture_c[j] * DATA(s->capture_x[j])[i]);
        if (!(fabs(y[i] - d) <= 64 * DBL_EPSILON * bound + DBL_MIN)) {
            instance_log(s->inst, fmi2OK, LOG_SOLVER,
                         "CVODE: dense output from the Nordsieck array disagrees with CVodeGetDky at t = %.17g "
                         "(%.17g vs %.17g): CVodeGetDky from now on",
                         t, y[i], d);
            s->capture_failed = 1;
            s->nordsieck_q = 0;
            return;
        }
    }
}

/* CVODE's own vectors are cloned from these and inherit the table */
static void use_fast_ops(N_Vector v)
{
    v->ops->nvlinearsum = fast_linear_sum;
    v->ops->nvscale = fast_scale;
    v->ops->nvconst = fast_const;
    v->ops->nvabs = fast_abs;
    v->ops->nvinv = fast_inv;
    v->ops->nvmin = fast_min;
    v->ops->nvwsqrsumlocal = fast_wsqrsum;
    v->ops->nvwrmsnorm = fast_wrms_norm;
    v->ops->nvlinearcombination = fast_linear_combination;
    v->ops->nvscaleaddmulti = fast_scale_add_multi;
    v->ops->nvscalevectorarray = fast_scale_vector_array;
}

static int rhs_adapter(realtype t, N_Vector y, N_Vector ydot, void *data)
{
    Solver *s = (Solver *)data;
    return s->config.rhs(t, DATA(y), DATA(ydot), s->config.user);
}

static void *roots_user(const Solver *s) { return s->config.roots_user ? s->config.roots_user : s->config.user; }

static int roots_adapter(realtype t, N_Vector y, realtype *g, void *data)
{
    Solver *s = (Solver *)data;
    return s->config.roots(t, DATA(y), g, roots_user(s));
}

/* ---- SOLVER_BDF_USER: a SUNLinearSolver that hands CVODE's Newton systems to the
 * model.  CVLS calls linsys_adapter (with t, y and gamma) where it would form
 * I - gamma J, then solves through user_ls_solve; the 1 x 1 matrix only satisfies
 * CVLS's rule that a direct solver has one, it is never used. */

static SUNLinearSolver_Type user_ls_type(SUNLinearSolver ls)
{
    (void)ls;
    return SUNLINEARSOLVER_DIRECT;
}

static int user_ls_setup(SUNLinearSolver ls, SUNMatrix a)
{
    (void)ls, (void)a;
    return SUNLS_SUCCESS;
}

static int user_ls_solve(SUNLinearSolver ls, SUNMatrix a, N_Vector x, N_Vector b, realtype tol)
{
    Solver *s = (Solver *)ls->content;
    (void)a, (void)tol;
    N_VScale(1.0, b, x);
    return s->config.lin_solve(DATA(x), s->config.user) ? SUNLS_PACKAGE_FAIL_REC : SUNLS_SUCCESS;
}

static int user_ls_free(SUNLinearSolver ls)
{
    ls->content = NULL;
    SUNLinSolFreeEmpty(ls);
    return 0;
}

static int linsys_adapter(realtype t, N_Vector y, N_Vector fy, SUNMatrix a, booleantype jok, booleantype *jcur,
                          realtype gamma, void *data, N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    Solver *s = (Solver *)data;
    (void)fy, (void)a, (void)jok, (void)tmp1, (void)tmp2, (void)tmp3;
    *jcur = SUNTRUE; /* the model re-evaluates its Jacobian at every setup */
    return s->config.lin_setup(t, DATA(y), gamma, s->config.user);
}

static SUNLinearSolver user_linear_solver(Solver *s)
{
    SUNLinearSolver ls = SUNLinSolNewEmpty(s->context);
    if (!ls) return NULL;
    ls->content = s;
    ls->ops->gettype = user_ls_type;
    ls->ops->setup = user_ls_setup;
    ls->ops->solve = user_ls_solve;
    ls->ops->free = user_ls_free;
    return ls;
}

static void error_handler(int code, const char *module, const char *function, char *msg, void *data)
{
    Solver *s = (Solver *)data;
    char *name;
    /* a runaway can warn at every step: a few tell the story, the rest are counted */
    if (code == CV_WARNING && ++s->warnings > WARNINGS_LOGGED) return;
    name = code == CV_WARNING ? NULL : CVodeGetReturnFlagName(code);
    instance_log(s->inst, code < 0 ? fmi2Error : fmi2Warning, code < 0 ? LOG_STATUS_ERROR : LOG_STATUS_WARNING,
                 "%s %s (%s): %s", module, function,
                 code == CV_WARNING ? "CV_WARNING"
                 : name             ? name
                                    : "?",
                 msg);
    free(name);
}

/* Report a failed CVODE call by its flag name. */
static int check(Solver *s, int flag, const char *call)
{
    char *name;
    if (flag >= 0) return 0;
    name = CVodeGetReturnFlagName(flag);
    instance_log(s->inst, fmi2Error, LOG_STATUS_ERROR, "CVODE: %s failed with %s", call, name ? name : "?");
    free(name);
    return 1;
}

static int eval_roots(Solver *s, double t, const double *y)
{
    if (!s->config.roots(t, y, s->g, roots_user(s))) return 0;
    instance_log(s->inst, fmi2Error, LOG_STATUS_ERROR, "CVODE: the root functions failed at t = %.17g", t);
    return 1;
}

/* at a (re)start (t0, y0): watch the root functions that are exactly zero */
static int watch_zero_roots(Solver *s, double t0, const double *y0)
{
    int i;
    s->watching = 0;
    s->missed = 0;
    s->t_last_return = t0;
    if (eval_roots(s, t0, y0)) return 1;
    for (i = 0; i < s->config.nroots; i++) {
        s->leaving_zero[i] = s->g[i] == 0.0;
        s->watching |= s->leaving_zero[i];
    }
    return 0;
}

/* 1 if a watched function in s->g has left zero in its direction (info: which,
 * +1 rising / -1 falling); stop watching those that left against it (CVODE has
 * taken them up) when forget is set */
static int left_zero(Solver *s, int *info, int forget)
{
    int i, any = 0;
    for (i = 0; i < s->config.nroots; i++) {
        double g = s->g[i];
        info[i] = 0;
        if (!s->leaving_zero[i] || g == 0.0) continue;
        if (s->root_dir[i] == 0 || s->root_dir[i] * g > 0) {
            info[i] = g > 0 ? 1 : -1;
            any = 1;
        } else if (forget) {
            s->leaving_zero[i] = 0;
        }
    }
    return any;
}

/* CVODE's own roots at the time the wrapper found one: both are reported */
static int merge_cvode_roots(Solver *s)
{
    int i, n = s->config.nroots, *cvode_info = s->missed_info + n;
    if (check(s, CVodeGetRootInfo(s->cvode, cvode_info), "CVodeGetRootInfo")) return 1;
    for (i = 0; i < n; i++)
        if (!s->missed_info[i]) s->missed_info[i] = cvode_info[i];
    return 0;
}

/* After a step that returned at (t, y): a watched function that has left zero in
 * its direction is a root, at the first time it is off zero (bisection on the last
 * step's dense output, to CVODE's own root tolerance).  Returns 1 with that time
 * and state in (t, y) and its info in missed_info, 0 if none, -1 on failure. */
static int find_root_leaving_zero(Solver *s, double *t, double *y)
{
    double lo = s->t_last_return, hi = *t, tn = 0, hu = 0, tol;
    int i, still = 0;
    if (eval_roots(s, hi, y)) return -1;
    if (!left_zero(s, s->missed_info, 1)) {
        for (i = 0; i < s->config.nroots; i++) still |= s->leaving_zero[i];
        s->watching = still;
        return 0;
    }
    CVodeGetCurrentTime(s->cvode, &tn);
    CVodeGetLastStep(s->cvode, &hu);
    tol = 100 * DBL_EPSILON * (fabs(tn) + fabs(hu));
    memcpy(s->y_probe, y, (size_t)s->config.n * sizeof(double));
    while (hi - lo > tol) {
        double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        if (solver_state_at(s, mid, y) || eval_roots(s, mid, y)) return -1;
        if (left_zero(s, s->missed_info, 0)) {
            hi = mid;
            memcpy(s->y_probe, y, (size_t)s->config.n * sizeof(double));
        } else {
            lo = mid;
        }
    }
    memcpy(y, s->y_probe, (size_t)s->config.n * sizeof(double));
    if (eval_roots(s, hi, y)) return -1;
    left_zero(s, s->missed_info, 0);
    *t = hi;
    return 1;
}

Solver *solver_create(Instance *inst, const SolverConfig *config, double t0, const double *y0)
{
    Solver *s = (Solver *)calloc(1, sizeof *s);
    int lmm = config->method == SOLVER_ADAMS ? CV_ADAMS : CV_BDF;
    if (!s) return NULL;
    s->inst = inst;
    s->config = *config;
    if (SUNContext_Create(NULL, &s->context)) goto failed;
    s->y = N_VNew_Serial(config->n, s->context);
    s->atol = N_VNew_Serial(config->n, s->context);
    s->dky_storage = (DkyStorage *)malloc(sizeof(DkyStorage) + (size_t)config->n * sizeof(double));
    if (!s->dky_storage) goto failed;
    s->dky_storage->owner = s;
    s->scratch = (double *)malloc((size_t)config->n * sizeof(double));
    if (!s->scratch) goto failed;
    if (config->nroots > 0) {
        size_t m = (size_t)config->nroots;
        s->root_dir = (int *)calloc(m, sizeof(int));
        s->leaving_zero = (int *)calloc(m, sizeof(int));
        s->missed_info = (int *)calloc(2 * m, sizeof(int)); /* and CVODE's, to merge */
        s->g = (double *)malloc(m * sizeof(double));
        s->y_probe = (double *)malloc((size_t)config->n * sizeof(double));
        if (!s->root_dir || !s->leaving_zero || !s->missed_info || !s->g || !s->y_probe) goto failed;
    }
    s->dky = N_VMake_Serial(config->n, s->dky_storage->data, s->context);
    if (!s->y || !s->atol || !s->dky) goto failed;
    /* fused vector operations: one loop per linear combination instead of a chain of
     * calls; for small systems this halves the cost of a step and of dense output
     * (CVODE's internal vectors are cloned from y and inherit it) */
    if (N_VEnableFusedOps_Serial(s->y, SUNTRUE) || N_VEnableFusedOps_Serial(s->dky, SUNTRUE)) goto failed;
    use_fast_ops(s->y);
    use_fast_ops(s->dky);
    if (config->cache_dense) s->dky->ops->nvlinearcombination = dky_linear_combination;
    use_fast_ops(s->atol);
    memcpy(DATA(s->y), y0, (size_t)config->n * sizeof(double));
    memcpy(DATA(s->atol), config->atol, (size_t)config->n * sizeof(double));
    s->cvode = CVodeCreate(lmm, s->context);
    if (!s->cvode) goto failed;
    if (check(s, CVodeSetErrHandlerFn(s->cvode, error_handler, s), "CVodeSetErrHandlerFn")) goto failed;
    if (check(s, CVodeInit(s->cvode, rhs_adapter, t0, s->y), "CVodeInit")) goto failed;
    if (check(s, CVodeSetUserData(s->cvode, s), "CVodeSetUserData")) goto failed;
    if (check(s, CVodeSVtolerances(s->cvode, config->rtol, s->atol), "CVodeSVtolerances")) goto failed;
    if (check(s, CVodeSetMaxNumSteps(s->cvode, MAX_STEPS_TOWARDS), "CVodeSetMaxNumSteps")) goto failed;
    if (config->max_step > 0 && check(s, CVodeSetMaxStep(s->cvode, config->max_step), "CVodeSetMaxStep")) goto failed;
    if (config->max_order > 0 && check(s, CVodeSetMaxOrd(s->cvode, config->max_order), "CVodeSetMaxOrd")) goto failed;
    switch (config->method) {
    case SOLVER_ADAMS:
        s->nonlinear = SUNNonlinSol_FixedPoint(s->y, 0, s->context);
        if (!s->nonlinear || check(s, CVodeSetNonlinearSolver(s->cvode, s->nonlinear), "CVodeSetNonlinearSolver"))
            goto failed;
        break;
    case SOLVER_BDF_DENSE:
        s->matrix = SUNDenseMatrix(config->n, config->n, s->context);
        if (!s->matrix) goto failed;
        s->linear = SUNLinSol_Dense(s->y, s->matrix, s->context);
        break;
    case SOLVER_BDF_BAND:
        s->matrix = SUNBandMatrix(config->n, config->upper_bandwidth, config->lower_bandwidth, s->context);
        if (!s->matrix) goto failed;
        s->linear = SUNLinSol_Band(s->y, s->matrix, s->context);
        break;
    case SOLVER_BDF_USER:
        s->matrix = SUNDenseMatrix(1, 1, s->context);
        if (!s->matrix) goto failed;
        s->linear = user_linear_solver(s);
        break;
    }
    if (s->matrix &&
        (!s->linear || check(s, CVodeSetLinearSolver(s->cvode, s->linear, s->matrix), "CVodeSetLinearSolver")))
        goto failed;
    if (config->method == SOLVER_BDF_USER && check(s, CVodeSetLinSysFn(s->cvode, linsys_adapter), "CVodeSetLinSysFn"))
        goto failed;
    if (config->nroots > 0) {
        if (check(s, CVodeRootInit(s->cvode, config->nroots, roots_adapter), "CVodeRootInit")) goto failed;
        if (check(s, CVodeSetNoInactiveRootWarn(s->cvode), "CVodeSetNoInactiveRootWarn")) goto failed;
        if (watch_zero_roots(s, t0, y0)) goto failed;
    }
    return s;
failed:
    instance_log(inst, fmi2Error, LOG_STATUS_ERROR, "CVODE: could not create the solver for %d states", config->n);
    solver_free(s);
    return NULL;
}

void solver_free(Solver *s)
{
    if (!s) return;
    if (s->cvode) CVodeFree(&s->cvode);
    if (s->linear) SUNLinSolFree(s->linear);
    if (s->nonlinear) SUNNonlinSolFree(s->nonlinear);
    if (s->matrix) SUNMatDestroy(s->matrix);
    if (s->y) N_VDestroy(s->y);
    if (s->atol) N_VDestroy(s->atol);
    if (s->dky) N_VDestroy(s->dky);
    if (s->context) SUNContext_Free(&s->context);
    free(s->dky_storage);
    free(s->scratch);
    free(s->root_dir);
    free(s->leaving_zero);
    free(s->missed_info);
    free(s->g);
    free(s->y_probe);
    free(s);
}

int solver_reinit(Solver *s, double t0, const double *y0)
{
    long c[5] = {0, 0, 0, 0, 0};
    int i;
    read_counters(s, c);
    for (i = 0; i < 5; i++) s->totals[i] += c[i];
    s->restarts++;
    /* steps_toward runs on: a run of restarts towards one target must not reset the limit */
    s->nordsieck_q = 0;
    s->capture_pending = 0;
    memcpy(DATA(s->y), y0, (size_t)s->config.n * sizeof(double));
    if (check(s, CVodeReInit(s->cvode, t0, s->y), "CVodeReInit")) return 1;
    return s->config.nroots > 0 ? watch_zero_roots(s, t0, y0) : 0;
}

int solver_set_root_directions(Solver *s, int *directions)
{
    if (s->root_dir) memcpy(s->root_dir, directions, (size_t)s->config.nroots * sizeof(int));
    return check(s, CVodeSetRootDirection(s->cvode, directions), "CVodeSetRootDirection");
}

int solver_set_stop_time(Solver *s, double tstop)
{
    return check(s, CVodeSetStopTime(s->cvode, tstop), "CVodeSetStopTime");
}

int solver_set_max_step(Solver *s, double hmax) { return check(s, CVodeSetMaxStep(s->cvode, hmax), "CVodeSetMaxStep"); }

int solver_step(Solver *s, double t_toward, double *t_reached, double *y, int *root)
{
    realtype t = 0, tn = 0, h = 0;
    long nst = 0;
    int flag;
    if (t_toward != s->toward) {
        s->toward = t_toward;
        s->steps_toward = 0;
    }
    if (++s->steps_toward > MAX_STEPS_TOWARDS) {
        /* e.g. steps below the resolution of t (CVODE warns "t + h = t" and goes on) */
        CVodeGetCurrentTime(s->cvode, &tn);
        CVodeGetLastStep(s->cvode, &h);
        instance_log(s->inst, fmi2Error, LOG_STATUS_ERROR,
                     "CVODE: CVode failed with CV_TOO_MUCH_WORK (mxstep = %ld steps towards t = %.17g, counted by "
                     "the wrapper in CV_ONE_STEP mode): reached t = %.17g, last step h = %g s",
                     MAX_STEPS_TOWARDS, t_toward, tn, h);
        return 1;
    }
    /* The first step after a (re)start towards a target within roundoff of t
     * (a communication step of an ulp or two) would fail with CV_TOO_CLOSE; in
     * CV_ONE_STEP mode the target only sizes that first step, so aim a little further. */
    CVodeGetNumSteps(s->cvode, &nst);
    CVodeGetCurrentTime(s->cvode, &tn);
    if (nst == 0 && fabs(t_toward - tn) < 8 * DBL_EPSILON * fmax(fabs(tn), fabs(t_toward)))
        t_toward = tn + copysign(8 * DBL_EPSILON * fmax(1.0, fabs(tn)), t_toward - tn);
    s->nordsieck_q = 0;
    s->capture_pending = 0;
    flag = CVode(s->cvode, t_toward, s->y, &t, CV_ONE_STEP);
    if (check(s, flag, "CVode")) return 1;
    *root = flag == CV_ROOT_RETURN;
    memcpy(y, DATA(s->y), (size_t)s->config.n * sizeof(double));
    s->missed = 0;
    if (s->watching) {
        double t_cvode = t;
        int found = find_root_leaving_zero(s, &t, y);
        if (found < 0) return 1;
        if (found && *root && t == t_cvode && merge_cvode_roots(s)) return 1;
        if (found) s->missed = *root = 1;
    }
    *t_reached = s->t_last_return = t;
    return 0;
}

int solver_root_info(Solver *s, int *info)
{
    if (s->missed) {
        memcpy(info, s->missed_info, (size_t)s->config.nroots * sizeof(int));
        return 0;
    }
    return check(s, CVodeGetRootInfo(s->cvode, info), "CVodeGetRootInfo");
}

int solver_state_at(Solver *s, double t, double *y)
{
    if (s->capture_pending) {
        /* the step's first point is still in dky, its sum's vectors are CVODE's own */
        s->capture_pending = 0;
        take_nordsieck(s, s->capture_t);
    }
    if (s->nordsieck_q > 0) {
        /* CVodeGetDky's test: t within the last step, up to roundoff */
        double tn = s->nordsieck_tn, hu = s->nordsieck_hu, fuzz = 100 * DBL_EPSILON * (fabs(tn) + hu);
        if ((t - (tn - hu - fuzz)) * (t - (tn + fuzz)) > 0) {
            instance_log(s->inst, fmi2Error, LOG_STATUS_ERROR,
                         "CVODE: dense output at t = %.17g outside the last step [%.17g, %.17g]", t, tn - hu, tn);
            return 1;
        }
        nordsieck_sum(s, t, y);
        return 0;
    }
    s->capture_n = 0;
    if (check(s, CVodeGetDky(s->cvode, t, 0, s->dky), "CVodeGetDky")) return 1;
    memcpy(y, DATA(s->dky), (size_t)s->config.n * sizeof(double));
    if (s->config.cache_dense && !s->capture_failed) {
        s->capture_pending = 1;
        s->capture_t = t;
    }
    return 0;
}

double solver_time(const Solver *s)
{
    realtype t = 0;
    CVodeGetCurrentTime(s->cvode, &t);
    return t;
}

void solver_log_statistics(Solver *s, const char *model)
{
    long c[5] = {0, 0, 0, 0, 0};
    int i;
    read_counters(s, c);
    for (i = 0; i < 5; i++) c[i] += s->totals[i];
    instance_log(s->inst, fmi2OK, LOG_SOLVER,
                 "CVODE statistics (%s, %d states, %s): %ld steps, %ld right-hand-side evaluations, %ld error test "
                 "failures, %ld nonlinear iterations, %ld root-function evaluations, %ld restarts",
                 model, s->config.n, s->config.method == SOLVER_ADAMS ? "Adams" : "BDF", c[0], c[1], c[2], c[3], c[4],
                 s->restarts);
    if (s->warnings > WARNINGS_LOGGED)
        instance_log(s->inst, fmi2OK, LOG_SOLVER, "CVODE (%s): %ld warnings, the first %d of them logged", model,
                     s->warnings, WARNINGS_LOGGED);
}
