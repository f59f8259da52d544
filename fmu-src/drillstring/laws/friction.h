/* Bit friction laws: torque on bit from weight on bit and bit speed. */
#ifndef FRICTION_H
#define FRICTION_H

#include "fmi2/instance.h"

typedef struct {
    int law;             /* FrictionLaw */
    double radius;       /* bit radius [m] */
    double mu_static, mu_coulomb, decay; /* Karnopp-Stribeck [1], [1], [s/rad] */
    double band;         /* Karnopp band [rad/s] */
    double k, alpha1, alpha2;            /* tanh_rational [m], [1], [1] */
} Friction;

void friction_read(Friction *f, const Instance *inst);
/* the law's parameters beyond the table's limits: bit_radius, karnopp_band (logs, returns non-zero) */
int friction_validate(Instance *inst);
/* 1 if the law has a stick phase (a static friction to overcome) */
int friction_has_stick(const Friction *f);
/* largest static friction torque [N.m] at weight on bit w [N] */
double friction_static_torque(const Friction *f, double wob);
/* friction torque [N.m] opposing a bit sliding at speed >= 0 [rad/s] */
double friction_slip_torque(const Friction *f, double wob, double speed);
/* friction torque of a smooth law at signed speed (no stick phase) */
double friction_smooth_torque(const Friction *f, double wob, double speed);

#endif
