/* The integration loop every model shares: advance a hybrid system to a time with
 * the solver's internal steps, roots found beyond the communication point kept
 * pending until the clock reaches them (so dense output up to them stays valid),
 * restarts where the right-hand side changes discontinuously, optional segments the
 * model knows exactly without the solver (held), and dense output at any time
 * within the last step.  A model gives its equations to the solver (SolverConfig)
 * and these hooks to the loop; every hook may be NULL. */
#ifndef INTEGRATOR_H
#define INTEGRATOR_H

#include "solver/solver.h"

typedef struct {
    /* After each step (t_known: where it ended) and before a root is handled (both
     * times the root's): record what the model keeps of the solution (wave
     * histories, records) up to t_known, but nothing past t_end, the communication
     * point, that a restart there could not take back. */
    int (*record)(void *model, double t_known, double t_end);
    /* the roots in info fired at t: decide the new modes (y may be changed), then
     * integrator_restart or integrator_hold from (t, y) */
    int (*handle_root)(void *model, double t, double *y, const int *info);
    /* the solver's settings for the present modes (root directions, largest step),
     * applied after every restart */
    int (*mode_settings)(void *model);
    /* the time the next step must not pass, from where the solver stands (HUGE_VAL: none) */
    double (*stop_time)(void *model, double t_solver, const double *y_solver);
    /* holding: advance the held solution towards t_to (integrator_hold_until), or
     * leave the hold (integrator_restart) */
    int (*advance_held)(void *model, double t_to, double t_end);
} IntegratorHooks;

typedef struct {
    Instance *inst;
    const char *name; /* for messages */
    Solver *solver;
    IntegratorHooks hooks;
    void *model;
    int n;
    double *y_solver; /* where the solver stands */
    double *y_step;   /* the last step's end */
    /* a root beyond the communication point, handled when the clock reaches it */
    int root_pending;
    double t_root, *y_root;
    int *root_info;
    /* the model knows the solution exactly without the solver: y_held up to t_held */
    int holding;
    double t_held, *y_held;
    /* events within the present communication step, against a runaway */
    long events_in_step;
    double step_size;
    /* the last dense-output evaluation, reused for the same time (within dense_match relative) */
    int dense_valid;
    double dense_t, *dense_y, dense_match;
} Integrator;

/* Create the solver from (t0, y0) and apply the mode settings.  dense_match: the
 * relative distance within which a time counts as the last one evaluated. */
int integrator_init(Integrator *I, Instance *inst, const char *name, const SolverConfig *config, double t0,
                    const double *y0, const IntegratorHooks *hooks, void *model, double dense_match);
void integrator_free(Integrator *I);

/* A communication step of size h begins: the limit on events (roots handled, holds
 * left) within it is 1000 + 1e5 h (an event every 10 us of simulated time on
 * average), beyond which the modes chatter and the step fails saying so. */
void integrator_begin_step(Integrator *I, double h);
/* restart the solver from (t, y): after anything that changes the state or the right-hand side discontinuously */
int integrator_restart(Integrator *I, double t, const double *y);
/* from t on the solution is y, until the model says otherwise (advance_held) */
void integrator_hold(Integrator *I, double t, const double *y);
static inline void integrator_hold_until(Integrator *I, double t) { I->t_held = t; }
/* how far the solution is known: where the solver stands, or the hold's end */
double integrator_known_time(const Integrator *I);
/* advance until the solution is known up to t_to (t_end: the communication point) */
int integrator_advance(Integrator *I, double t_to, double t_end);
/* the solution at t within the last step (dense output), or the held one: valid
 * until the next call; NULL when the solver fails */
const double *integrator_state_at(Integrator *I, double t);
int integrator_set_root_directions(Integrator *I, int *directions);
int integrator_set_max_step(Integrator *I, double hmax);
void integrator_log_statistics(Integrator *I, const char *label);

#endif
