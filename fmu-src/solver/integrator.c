/* The shared integration loop (integrator.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solver/integrator.h"

static void copy(double *to, const double *from, int n) { memcpy(to, from, (size_t)n * sizeof(double)); }

int integrator_init(Integrator *I, Instance *inst, const char *name, const SolverConfig *config, double t0,
                    const double *y0, const IntegratorHooks *hooks, void *model, double dense_match)
{
    size_t n = (size_t)(config->n > 0 ? config->n : 1), size = n * sizeof(double);
    memset(I, 0, sizeof *I);
    I->inst = inst;
    I->name = name;
    I->hooks = *hooks;
    I->model = model;
    I->n = config->n;
    I->dense_match = dense_match;
    I->y_solver = (double *)malloc(size);
    I->y_step = (double *)malloc(size);
    I->y_root = (double *)malloc(size);
    I->y_held = (double *)malloc(size);
    I->dense_y = (double *)malloc(size);
    I->root_info = (int *)calloc((size_t)(config->nroots > 0 ? config->nroots : 1), sizeof(int));
    if (!I->y_solver || !I->y_step || !I->y_root || !I->y_held || !I->dense_y || !I->root_info) return 1;
    memcpy(I->y_solver, y0, (size_t)I->n * sizeof(double));
    I->solver = solver_create(inst, config, t0, y0);
    if (!I->solver) return 1;
    return I->hooks.mode_settings ? I->hooks.mode_settings(model) : 0;
}

void integrator_free(Integrator *I)
{
    solver_free(I->solver);
    free(I->y_solver);
    free(I->y_step);
    free(I->y_root);
    free(I->y_held);
    free(I->dense_y);
    free(I->root_info);
    memset(I, 0, sizeof *I);
}

void integrator_begin_step(Integrator *I, double h)
{
    I->events_in_step = 0;
    I->step_size = h;
}

/* one more event (a root handled, a hold left) in this step: too many is a runaway */
static int count_event(Integrator *I, double t)
{
    if (++I->events_in_step <= 1000 + 1e5 * I->step_size) return 0;
    instance_log(I->inst, fmi2Error, LOG_STATUS_ERROR,
                 "%s: %ld events (stick/slip or contact changes) within one communication step of %g s, at t = %.9g "
                 "s: the modes chatter without the solution moving on (a stiffness, damping or speed too large to "
                 "resolve?)",
                 I->name, I->events_in_step, I->step_size, t);
    return 1;
}

int integrator_restart(Integrator *I, double t, const double *y)
{
    I->root_pending = 0;
    I->holding = 0;
    I->dense_valid = 0;
    if (y != I->y_solver) copy(I->y_solver, y, I->n);
    if (solver_reinit(I->solver, t, I->y_solver)) return 1;
    return I->hooks.mode_settings ? I->hooks.mode_settings(I->model) : 0;
}

void integrator_hold(Integrator *I, double t, const double *y)
{
    I->root_pending = 0;
    I->holding = 1;
    I->t_held = t;
    if (y != I->y_held) copy(I->y_held, y, I->n);
}

double integrator_known_time(const Integrator *I) { return I->holding ? I->t_held : solver_time(I->solver); }

static int record(Integrator *I, double t_known, double t_end)
{
    return I->hooks.record ? I->hooks.record(I->model, t_known, t_end) : 0;
}

int integrator_advance(Integrator *I, double t_to, double t_end)
{
    for (;;) {
        double t_reached;
        int root;
        if (I->root_pending) {
            if (I->t_root > t_to) break;
            I->root_pending = 0;
            if (count_event(I, I->t_root) || record(I, I->t_root, I->t_root) ||
                I->hooks.handle_root(I->model, I->t_root, I->y_root, I->root_info))
                return 1;
        }
        if (I->holding) {
            if (I->t_held >= t_to) break;
            if (I->hooks.advance_held(I->model, t_to, t_end) || (!I->holding && count_event(I, I->t_held))) return 1;
            continue;
        }
        if (solver_time(I->solver) >= t_to) break;
        if (I->hooks.stop_time) {
            double stop = I->hooks.stop_time(I->model, solver_time(I->solver), I->y_solver);
            if (stop < HUGE_VAL && solver_set_stop_time(I->solver, stop)) return 1;
        }
        I->dense_valid = 0;
        if (solver_step(I->solver, t_to, &t_reached, I->y_step, &root)) {
            instance_log(I->inst, fmi2Error, LOG_STATUS_ERROR, "%s: the integration failed at t = %.9g s", I->name,
                         solver_time(I->solver));
            return 1;
        }
        copy(I->y_solver, I->y_step, I->n);
        if (record(I, t_reached, t_end)) return 1;
        if (root) {
            I->root_pending = 1;
            I->t_root = t_reached;
            copy(I->y_root, I->y_step, I->n);
            if (solver_root_info(I->solver, I->root_info)) return 1;
        }
    }
    return 0;
}

static int dense_holds(const Integrator *I, double t)
{
    return I->dense_valid &&
           (t == I->dense_t || (I->dense_match > 0 && fabs(t - I->dense_t) <= I->dense_match * fmax(1.0, fabs(t))));
}

const double *integrator_state_at(Integrator *I, double t)
{
    if (I->holding) return I->y_held;
    if (!dense_holds(I, t)) {
        if (solver_state_at(I->solver, t, I->dense_y)) return NULL;
        I->dense_t = t;
        I->dense_valid = 1;
    }
    return I->dense_y;
}

int integrator_set_root_directions(Integrator *I, int *directions)
{
    return solver_set_root_directions(I->solver, directions);
}

int integrator_set_max_step(Integrator *I, double hmax) { return solver_set_max_step(I->solver, hmax); }

void integrator_log_statistics(Integrator *I, const char *label) { solver_log_statistics(I->solver, label); }
