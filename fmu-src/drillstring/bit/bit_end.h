/* The bit end every model shares: the bit's Karnopp mode and bit-rock contact, the
 * laws that load it, the root functions of stick/slip and contact and what happens
 * at them, the decisions at a restart, the rock frame moved by the hook, the record
 * of depth by angle, the event log, the outputs of the bit and its FMU state.
 *
 * A model supplies only how the string drives the bit (BitDrive: the torque applied
 * by everything but the rock, and the axial load pressing the bit down) and where
 * the bit's kinematics sit in its state vector. */
#ifndef BIT_END_H
#define BIT_END_H

#include "drillstring/bit/depth_record.h"
#include "drillstring/laws/law.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "solver/integrator.h"

typedef enum { MODE_FREE, MODE_STICK, MODE_SLIP } BitMode;

/* the Karnopp pair, then the bit-rock law's contact roots */
#define BIT_END_MAX_ROOTS (2 + BIT_ROCK_MAX_ROOTS)

typedef struct {
    /* torque [N.m] applied to the bit by everything but the rock, at bit speed w */
    double (*applied_torque)(void *model, double t, const double *y, double w);
    /* axial laws: the force [N] pressing the bit down (the static WOB included) */
    double (*axial_load)(void *model, double t, const double *y);
} BitDrive;

typedef struct {
    Instance *inst;
    const BitDrive *drive;
    void *model;
    const BitRockLawOps *law;
    const FrictionLawOps *friction_law;
    BitRock rock;
    Friction friction;
    int axial;         /* the law moves the bit axially */
    int has_stick;     /* the bit can stick: Karnopp roots 0 and 1 */
    int kroot, nroots; /* first contact root, all roots */
    /* state indices of the bit's speed and angle, and (axial) of its gap u = x - z
     * below the rock frame and its axial velocity */
    int iw, ith, iu, iv;
    BitMode mode;    /* MODE_FREE: a friction law without a stick phase */
    int dir;         /* MODE_SLIP: +1/-1, the sliding direction */
    Contact contact; /* the bit-rock law's contact mode */
    /* the rock frame z(t) = z_hook0 + hook_speed (t - t_hook) moves with the hook */
    double hook_speed, t_hook, z_hook0;
    DepthRecord depth;
} BitEnd;

/* Read the laws and their parameters; the bit at rest and off bottom (axial laws)
 * or in contact; the depth record starts at t0 on the grid dt.  iu, iv: -1 when
 * the law is not axial. */
int bit_end_init(BitEnd *b, Instance *inst, const BitDrive *drive, void *model, double t0, double dt);
void bit_end_set_indices(BitEnd *b, int iw, int ith, int iu, int iv);
void bit_end_free(BitEnd *b);

/* the hook moves on at speed v from t */
void bit_end_rebase_hook(BitEnd *b, double t, double v);

/* inline: the right-hand side and root functions ask for these at every evaluation */
static inline double bit_end_hook_depth(const BitEnd *b, double t)
{
    return b->z_hook0 + b->hook_speed * (t - b->t_hook);
}

static inline double bit_end_depth(const BitEnd *b, double t, const double *y)
{
    return bit_end_hook_depth(b, t) + (b->axial ? y[b->iu] : 0.0);
}

/* the bit's downward velocity: its own (axial laws), else the hook's */
static inline double bit_end_velocity(const BitEnd *b, const double *y) { return b->axial ? y[b->iv] : b->hook_speed; }

/* what the law sees at (t, y) in the present modes, WOB included */
BitLoad bit_end_load(BitEnd *b, double t, const double *y);
/* the bit's torque is 0 whatever its speed: not axial, and no WOB or no friction law
 * (every friction law's torque is the WOB times a factor) */
int bit_end_carries_no_torque(const BitEnd *b);
/* the largest torque the bit holds at rest */
double bit_end_static_torque(const BitEnd *b, const BitLoad *L);
/* torque on bit in the present mode (stuck: what is applied) */
double bit_end_torque(BitEnd *b, double t, const double *y, const BitLoad *L);
/* steady sliding at omega (signed), for a model's steady start */
double bit_end_steady_torque(const BitEnd *b, const BitLoad *L, double omega);

/* The root functions as a SolverConfig.roots with roots_user = the bit end:
 * Karnopp (slipping: the bit entering the band from either side; stuck: the
 * applied torque reaching the static friction either way), then the law's contact
 * changes */
int bit_end_root_functions(double t, const double *y, double *g, void *bit_end);
/* the root directions of the present modes into dir[0 .. nroots - 1] (a model with
 * roots of its own after the bit's) */
void bit_end_root_directions(const BitEnd *b, int *dir);
/* the root directions of the present modes, set on the loop's solver (no roots: nothing) */
int bit_end_set_root_directions(const BitEnd *b, Integrator *loop);
/* the roots in info fired at (t, y): the new modes (y's bit speed is zeroed at a
 * Karnopp root), logged */
void bit_end_handle_root(BitEnd *b, double t, double *y, const int *info);
/* a bit at rest at (t, y): stuck if the applied torque is within the static limit, else sliding towards it */
void bit_end_settle(BitEnd *b, double t, const double *y);
/* stuck, and the applied torque reached the static friction at (t, y): slide towards it (logged) */
void bit_end_break_away(BitEnd *b, double t, const double *y);
/* the first state (t, y), at rest or in steady drilling (contact set by
 * bit_end_steady): contact and stick decided from it */
void bit_end_start(BitEnd *b, double t, const double *y, int at_rest);
/* a bit that moved without its Karnopp events (it carried no torque) takes them up
 * again at (t, y): sliding the way it turns outside the band, settled inside it (its
 * speed zeroed, as at a band root) */
void bit_end_resume_events(BitEnd *b, double t, double *y);
/* a restart at (t, y): contact and stick decided afresh from the state */
void bit_end_restart(BitEnd *b, double t, const double *y);
/* how far the solver may go from (ts, y): the law's delayed reads stay within the record (HUGE_VAL: no limit) */
double bit_end_stop_time(const BitEnd *b, double ts, const double *y);
/* Steady drilling at omega, for a model's steady start: fills L and the contact
 * mode, returns 0 when the law has none there (not axial, or rgd at rest). */
int bit_end_steady(BitEnd *b, double omega, int hook_holds_load, double hook_damping, BitLoad *L);

/* tunable parameters of the laws: 1 if the instance's differ from those in use; take them */
int bit_end_laws_differ(const BitEnd *b, const Instance *inst);
void bit_end_read_laws(BitEnd *b, const Instance *inst);

/* bit_speed, bit_angle, tob, wob, stuck, bit_depth, rop, depth_of_cut and bit_bounce at (t, y) */
void bit_end_outputs(BitEnd *b, double t, const double *y);
/* logSolver: the loop's solver statistics and the depth record's */
void bit_end_log_statistics(const BitEnd *b, Integrator *loop, const char *model);
void bit_end_save(const BitEnd *b, Writer *w);
int bit_end_restore(BitEnd *b, Reader *r);

#endif
