/* formation_contact (3-DOF paper): the bit presses on an elastic formation whose
 * surface carries a sinusoidal lobe profile; the surface moves down with the hook,
 * so in the static state (bit at the rock frame, no lobes) the contact carries the
 * nominal WOB W0. */
#include <math.h>

#include "drillstring/laws/bit_rock.h"

double formation_penetration(const BitRock *b, double gap, double phi)
{
    return gap + b->wob0 / b->kf - b->s0 * sin(b->lobes * phi);
}

double formation_wob(const BitRock *b, Contact mode, double e)
{
    return CONTACT_ENGAGEMENT(mode) == CONTACT_OFF ? 0.0 : b->kf * e;
}
