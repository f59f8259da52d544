/* What the DLPM and the lumped model share about the bit: its Karnopp mode and
 * bit-rock contact (the decisions at a root, the event log, the FMU state), and
 * the record of its depth by angle (rgd reads the depth one blade passage back,
 * depth_of_cut one revolution back). */
#ifndef BIT_STATE_H
#define BIT_STATE_H

#include "drillstring/waves/delay_buffer.h"
#include "fmi2/instance.h"
#include "fmi2/serialize.h"
#include "drillstring/laws/bit_rock.h"

typedef enum { MODE_FREE, MODE_STICK, MODE_SLIP } BitMode;
typedef struct DepthRecord DepthRecord; /* below */

typedef struct {
    BitMode mode;    /* MODE_FREE: a friction law without a stick phase */
    int dir;         /* MODE_SLIP: +1/-1, the sliding direction */
    Contact contact; /* axial laws: the contact mode, for the event log and the outputs */
} BitState;

const char *bit_mode_name(const BitState *b);
const char *bit_contact_name(Contact c);
/* a bit at rest under the applied torque Tab: stuck if |Tab| <= Ts, else sliding towards Tab */
void bit_settle(BitState *b, double Tab, double Ts);
/* stuck, and the applied torque Tab reached the static friction: slide towards it
 * (no re-test: the root's rounding could read as "still stuck" and loop) */
void bit_break_away(BitState *b, double Tab);
/* log what changed from before to b at t (applied and static torque of the new mode) */
void bit_log_changes(Instance *inst, double t, const BitState *before, const BitState *b, double Tab, double Ts);
/* the outputs of the bit and its law that every model gives alike: wob, stuck,
 * bit_depth, depth_of_cut and bit_bounce, for the bit at angle phi and depth x */
void bit_outputs(Instance *inst, const BitState *b, DepthRecord *d, const BitRock *rock, int axial, const BitLoad *L,
                 double x, double phi);
void bit_state_save(const BitState *b, Writer *w);
void bit_state_restore(BitState *b, Reader *r);

/* Depth of the bit by the largest bit angle it has reached, sampled on the grid
 * t0 + k dt (the samples before t0 of a steady start are seeded directly). */
struct DepthRecord {
    DelayBuffer surface;
    double t0, dt;
    long k;             /* grid index of the next sample */
    double key_max;     /* the largest bit angle recorded */
    long late_queries;  /* rgd: depth-of-cut queries past the record (diagnostics) */
};

/* enough history for one revolution back, plus margin for the interpolation */
int depth_record_init(DepthRecord *d, double t0, double dt);
void depth_record_free(DepthRecord *d);
/* a sample at (t, angle, depth) outside the grid: the surface a start has cut */
int depth_record_seed(DepthRecord *d, double t, double angle, double depth);
double depth_record_next_time(const DepthRecord *d);
/* the sample at depth_record_next_time(d) of a bit at angle phi and depth x */
int depth_record_push(DepthRecord *d, double phi, double x);
/* rgd: the depth of cut of a bit at angle phi and depth x (counts late queries) */
double depth_record_cut(DepthRecord *d, const BitRock *rock, double x, double phi);
/* the depth advanced over the last revolution by a bit at angle phi and depth x */
double depth_record_advance(DepthRecord *d, double x, double phi);
/* how far the bit at phi may turn before the depth one blade passage back is past the record */
double depth_record_room(const DepthRecord *d, const BitRock *rock, double phi);
/* logSolver: the late queries, if any */
void depth_record_log_statistics(Instance *inst, const DepthRecord *d, const char *model);
void depth_record_save(const DepthRecord *d, Writer *w);
int depth_record_restore(DepthRecord *d, Reader *r);

#endif
