/* The laws at the bit, each one file behind an operations table, shared by every
 * model (theory: docs/theory/bit_rock.md).
 *
 * A bit-rock law (bit_rock_law) says how the rock loads the bit: the weight on
 * bit from an engagement (penetration, depth of cut), its contact modes and the
 * root functions that end them, and for rgd the torque too.  A friction law
 * (friction_law) gives the torque on bit from the weight on bit and the bit speed
 * where the bit-rock law gives none.  Within one contact mode every force is
 * smooth in the state; modes change only at roots, where the solver restarts. */
#ifndef LAW_H
#define LAW_H

#include "drillstring/bit/depth_record.h"
#include "fmi2/instance.h"

/* contact mode: the engagement (two low bits) and, for rgd, the cutting state */
enum { CONTACT_OFF = 0, CONTACT_PARTIAL = 1, CONTACT_FULL = 2, CUT_RAMP = 4, CUT_NONE = 8 };
typedef int Contact;
#define CONTACT_ENGAGEMENT(c) ((c)&3)

/* the parameters of the bit-rock laws; a law reads its own, the rest stay zero
 * (models compare and save the struct as bytes) */
typedef struct {
    int law;       /* BitRockLawOps */
    double wob0;   /* wob_setpoint: imposed or nominal WOB [N] */
    double kf, s0; /* formation_contact: stiffness [N/m], lobe amplitude [m] */
    int lobes;
    int blades; /* rgd */
    double a, eps, zeta, sigma, wear, mu, gamma, d_contact, cut_band;
} BitRock;

/* the parameters of the friction laws (karnopp_band: the bit end's Karnopp band) */
typedef struct {
    int law;                             /* FrictionLawOps */
    double radius;                       /* bit radius [m] */
    double mu_static, mu_coulomb, decay; /* Karnopp-Stribeck [1], [1], [s/rad] */
    double band;                         /* Karnopp band [rad/s] */
    double k, alpha1, alpha2;            /* tanh_rational [m], [1], [1] */
} Friction;

/* the bit's state as a bit-rock law sees it */
typedef struct {
    double e;    /* engagement: penetration (formation_contact) or depth of cut (rgd) [m] */
    double w, v; /* bit speed (0 when stuck) [rad/s], bit axial velocity (down) [m/s] */
    double wob;  /* the law's WOB [N] */
} BitLoad;

/* the most contact roots any bit-rock law has (rgd) */
#define BIT_ROCK_MAX_ROOTS 4

typedef struct {
    const char *name;
    int axial;        /* the bit moves axially: the law gives the WOB from its engagement (else W = wob0) */
    int nroots;       /* contact root functions */
    int holds_torque; /* the law gives the torque on bit itself and holds the bit at rest (rgd) */
    void (*read)(BitRock *b, const Instance *inst);
    /* checks of its parameters beyond the table's limits (logs, returns non-zero) */
    int (*validate)(Instance *inst);
    /* the engagement of a bit gap [m] below the rock frame, at depth x and angle phi */
    double (*engagement)(const BitRock *b, DepthRecord *d, double gap, double x, double phi);
    /* the WOB [N] in a contact mode */
    double (*wob)(const BitRock *b, Contact mode, const BitLoad *L);
    /* holds_torque: the torque on bit [N.m], the largest held at rest and the one of a sliding bit alike */
    double (*torque)(const BitRock *b, Contact mode, const BitLoad *L);
    /* nroots root functions, their directions in a mode, the mode after the roots in
     * info fired (all NULL when nroots = 0) */
    void (*roots)(const BitRock *b, const BitLoad *L, double *g);
    void (*root_directions)(const BitRock *b, Contact mode, int *dir);
    Contact (*after_root)(const BitRock *b, Contact mode, const int *info);
    /* the mode a state implies, given the load pressing the bit down (NULL:
     * CONTACT_FULL when law_engaged, else CONTACT_OFF) */
    Contact (*contact_of)(const BitRock *b, const BitLoad *L, double load);
    /* how far [rad] the bit at phi may turn before the law reads the depth record past
     * its end (NULL: the law reads no delayed depth) */
    double (*room)(const BitRock *b, const DepthRecord *d, double phi);
    /* Steady drilling at bit speed omega with the rock frame moving down at feed:
     * fills L (engagement, speed, rate of penetration, WOB) and the contact mode and
     * returns 1, or returns 0 if the law has no steady drilling there.  The bit
     * either follows the feed, or (hook_holds_load) hangs from a hook that holds the
     * load W0 + hook_damping (feed - rate of penetration).  NULL when not axial. */
    int (*steady)(const BitRock *b, double omega, double feed, int hook_holds_load, double hook_damping, BitLoad *L,
                  Contact *mode);
    /* the depth_of_cut output, or NULL: the advance over the last revolution */
    double (*depth_of_cut)(const BitRock *b, Contact mode, const BitLoad *L);
} BitRockLawOps;

/* Every friction law's torque is the WOB times a factor (bit_end_carries_no_torque
 * relies on it). */
typedef struct {
    const char *name;
    int has_stick; /* a static friction to overcome: the bit sticks (Karnopp) */
    void (*read)(Friction *f, const Instance *inst);
    int (*validate)(Instance *inst);
    /* largest static friction torque [N.m] at weight on bit wob [N] */
    double (*static_torque)(const Friction *f, double wob);
    /* friction torque [N.m] opposing a bit sliding at speed >= 0 [rad/s] */
    double (*slip_torque)(const Friction *f, double wob, double speed);
    /* friction torque at signed speed w of a model without stick phases, and its
     * slope d/dw when slope != NULL (a law with a stick phase gives its
     * regularised form) */
    double (*smooth_torque)(const Friction *f, double wob, double w, double *slope);
} FrictionLawOps;

extern const BitRockLawOps IMPOSED_WOB_LAW, FORMATION_CONTACT_LAW, RGD_LAW;
extern const FrictionLawOps NO_FRICTION_LAW, KARNOPP_STRIBECK_LAW, TANH_RATIONAL_LAW;

/* in contact: engaged, or touching (e == 0) and pressed down (load > 0) */
int law_engaged(const BitLoad *L, double load);

/* the laws the parameters select (NULL: not an item), read with their parameters */
const BitRockLawOps *bit_rock_law_read(BitRock *b, const Instance *inst);
const FrictionLawOps *friction_law_read(Friction *f, const Instance *inst);
/* Checks at fmi2ExitInitializationMode: model (its name) supports the selected laws
 * (axial: its bit can move axially), and their parameters.  Logs what fails,
 * returns non-zero. */
int laws_validate(Instance *inst, const char *model, int axial);

#endif
