/* A thin wrapper over CVODE: one SUNContext per solver, so instances share nothing. */
#ifndef SOLVER_H
#define SOLVER_H

#include "fmi2/instance.h"

typedef int (*SolverRhs)(double t, const double *y, double *ydot, void *user);
typedef int (*SolverRoots)(double t, const double *y, double *g, void *user);

/* SOLVER_BDF_USER: BDF whose Newton systems (I - gamma J) x = b the model solves
 * itself (lin_setup / lin_solve), e.g. a second-order system with a mass matrix,
 * where J = [0 I; -M^-1 K -M^-1 C] is dense but M + gamma C + gamma^2 K is banded. */
typedef enum { SOLVER_ADAMS, SOLVER_BDF_DENSE, SOLVER_BDF_BAND, SOLVER_BDF_USER } SolverMethod;

/* SOLVER_BDF_USER: prepare to solve with I - gamma J(t, y); 0 ok, > 0 recoverable
 * failure (CVODE retries with a smaller step), < 0 fatal */
typedef int (*SolverLinSetup)(double t, const double *y, double gamma, void *user);
/* SOLVER_BDF_USER: b <- (I - gamma J)^-1 b with the gamma and J of the last setup */
typedef int (*SolverLinSolve)(double *b, void *user);

typedef struct {
    int n;      /* number of states */
    int nroots; /* number of root functions (0 = none) */
    SolverMethod method;
    int upper_bandwidth, lower_bandwidth; /* SOLVER_BDF_BAND */
    double rtol;
    const double *atol; /* n absolute tolerances */
    double max_step;    /* 0 = unlimited */
    int max_order;      /* 0 = CVODE's default (12 Adams, 5 BDF) */
    SolverRhs rhs;
    SolverRoots roots;
    SolverLinSetup lin_setup; /* SOLVER_BDF_USER */
    SolverLinSolve lin_solve; /* SOLVER_BDF_USER */
    /* 1: solver_state_at takes the last step's interpolating polynomial from CVODE
     * once (q + 1 derivatives at its end) and evaluates it itself, cheap when small
     * systems ask for many points within one step; 0: CVodeGetDky per call */
    int cache_dense;
    void *user;
    void *roots_user; /* the roots' user data (NULL: user) */
} SolverConfig;

typedef struct Solver Solver;

Solver *solver_create(Instance *inst, const SolverConfig *config, double t0, const double *y0);
void solver_free(Solver *s);

/* Restart from (t0, y0): after anything that changes the state or the right-hand
 * side discontinuously. */
int solver_reinit(Solver *s, double t0, const double *y0);
int solver_set_root_directions(Solver *s, int *directions);
int solver_set_stop_time(Solver *s, double tstop);
int solver_set_max_step(Solver *s, double hmax);

/* One internal step (CV_ONE_STEP). Returns 0 ok (*root = 1 if it stopped at a root,
 * with y at *t_reached), non-zero on failure (logged with CVODE's flag name).  As
 * CVODE's mxstep in normal mode: at most 100000 steps towards one t_toward (more
 * fail with CV_TOO_MUCH_WORK), so step towards nearer targets if you need more. */
int solver_step(Solver *s, double t_toward, double *t_reached, double *y, int *root);
/* Roots found at the last root return: info[i] = +1/-1 for a crossing, else 0 */
int solver_root_info(Solver *s, int *info);
/* The solution at t within the last step (dense output). */
int solver_state_at(Solver *s, double t, double *y);
double solver_time(const Solver *s);
void solver_log_statistics(Solver *s, const char *model);

#endif
