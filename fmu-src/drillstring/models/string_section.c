#include <math.h>

#include "drillstring/models/string_section.h"

#define PI 3.141592653589793

int string_validate(Instance *inst)
{
    int bad = 0;
    bad |= instance_require(inst, V(inst, pipe_length) > 0, "pipe_length = %g m: must be > 0", V(inst, pipe_length));
    bad |= instance_require(inst, V(inst, pipe_od) > 0, "pipe_od = %g m: must be > 0", V(inst, pipe_od));
    bad |= instance_require(inst, V(inst, pipe_id) < V(inst, pipe_od), "pipe_id = %g m: must be smaller than pipe_od = %g m",
                            V(inst, pipe_id), V(inst, pipe_od));
    if (V(inst, collar_length) > 0) {
        bad |= instance_require(inst, V(inst, collar_od) > 0, "collar_od = %g m: must be > 0", V(inst, collar_od));
        bad |= instance_require(inst, V(inst, collar_id) < V(inst, collar_od),
                                "collar_id = %g m: must be smaller than collar_od = %g m", V(inst, collar_id),
                                V(inst, collar_od));
    }
    bad |= instance_require(inst, V(inst, density) > 0, "density = %g kg/m3: must be > 0", V(inst, density));
    bad |= instance_require(inst, V(inst, shear_modulus) > 0, "shear_modulus = %g Pa: must be > 0", V(inst, shear_modulus));
    bad |= instance_require(inst, V(inst, youngs_modulus) > 0, "youngs_modulus = %g Pa: must be > 0",
                            V(inst, youngs_modulus));
    if (V(inst, drive_mode) == DriveMode_torque)
        bad |= instance_require(inst, V(inst, drive_inertia) > 0, "drive_inertia = %g kg.m2: must be > 0 in torque mode",
                                V(inst, drive_inertia));
    return bad;
}

double section_polar_moment(double od, double id) { return PI / 32.0 * (pow(od, 4) - pow(id, 4)); }
