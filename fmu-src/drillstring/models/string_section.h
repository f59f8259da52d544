/* The drill pipe and optional collar of the distributed models (dlpm, fe): the
 * parameter checks they share and the section properties. */
#ifndef STRING_SECTION_H
#define STRING_SECTION_H

#include "fmi2/instance.h"

/* pipe and collar geometry, density and moduli, the drive inertia in torque mode
 * (logs each violation, returns non-zero if any) */
int string_validate(Instance *inst);
/* polar second moment of area of a tube [m^4] */
double section_polar_moment(double od, double id);

#endif
