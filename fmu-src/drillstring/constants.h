/* Physical and mathematical constants of the drillstring models: one definition each. */
#ifndef DRILLSTRING_CONSTANTS_H
#define DRILLSTRING_CONSTANTS_H

#define PI 3.141592653589793
/* standard gravity [m/s2] */
#define GRAVITY 9.80665

#endif
