/* The drill pipe and optional collar of the distributed models (dlpm, fe): the
 * parameter checks they share and the section properties. */
#ifndef STRING_SECTION_H
#define STRING_SECTION_H

#include "drillstring/waves/transmission_line.h"
#include "fmi2/instance.h"

/* pipe and collar geometry, density and moduli, the drive inertia in torque mode
 * (logs each violation, returns non-zero if any) */
int string_validate(Instance *inst);
/* polar second moment of area of a tube [m^4] */
double section_polar_moment(double od, double id);
/* The pipe and collar as the DLPM's torsional and axial transmission lines; the
 * torsional compliance sum L/(G J) [rad/(N.m)] and the mass of the sections [kg]. */
void string_lines(const Instance *inst, Line *torsion, Line *axial, double *compliance, double *mass);

#endif
