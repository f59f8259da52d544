/* Natural frequencies of a chain of uniform line sections (torsional or axial),
 * clamped at the top, with a lumped inertia at the free bottom. */
#ifndef LINE_MODES_H
#define LINE_MODES_H

typedef struct {
    double delay;     /* travel time L/c [s] */
    double impedance; /* characteristic impedance [N.m.s/rad] or [N.s/m] */
} LineSection;

/* the n lowest roots [rad/s] of the frequency equation; returns how many were found */
int line_frequencies(const LineSection *sections, int n_sections, double tip_inertia, double *omega, int n);

#endif
