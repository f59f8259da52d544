#include <math.h>

#include "drillstring/constants.h"
#include "drillstring/models/string_section.h"


int string_validate(Instance *inst)
{
    int bad = 0;
    bad |= instance_require(inst, V(inst, pipe_length) > 0, "pipe_length = %g m: must be > 0", V(inst, pipe_length));
    bad |= instance_require(inst, V(inst, pipe_od) > 0, "pipe_od = %g m: must be > 0", V(inst, pipe_od));
    bad |= instance_require(inst, V(inst, pipe_id) < V(inst, pipe_od),
                            "pipe_id = %g m: must be smaller than pipe_od = %g m", V(inst, pipe_id), V(inst, pipe_od));
    if (V(inst, collar_length) > 0) {
        bad |= instance_require(inst, V(inst, collar_od) > 0, "collar_od = %g m: must be > 0", V(inst, collar_od));
        bad |= instance_require(inst, V(inst, collar_id) < V(inst, collar_od),
                                "collar_id = %g m: must be smaller than collar_od = %g m", V(inst, collar_id),
                                V(inst, collar_od));
    }
    bad |= instance_require(inst, V(inst, density) > 0, "density = %g kg/m3: must be > 0", V(inst, density));
    bad |= instance_require(inst, V(inst, shear_modulus) > 0, "shear_modulus = %g Pa: must be > 0",
                            V(inst, shear_modulus));
    bad |= instance_require(inst, V(inst, youngs_modulus) > 0, "youngs_modulus = %g Pa: must be > 0",
                            V(inst, youngs_modulus));
    if (V(inst, drive_mode) == DriveMode_torque)
        bad |= instance_require(inst, V(inst, drive_inertia) > 0,
                                "drive_inertia = %g kg.m2: must be > 0 in torque mode", V(inst, drive_inertia));
    return bad;
}

double section_polar_moment(double od, double id) { return PI / 32.0 * (pow(od, 4) - pow(id, 4)); }

static double section_area(double od, double id) { return PI / 4.0 * (od * od - id * id); }

void string_lines(const Instance *inst, Line *torsion, Line *axial, double *compliance, double *mass)
{
    double rho = V(inst, density), G = V(inst, shear_modulus), E = V(inst, youngs_modulus);
    double Jp, Jc = 0, Ap, Ac = 0;
    int has_collar = V(inst, collar_length) > 0;
    Jp = section_polar_moment(V(inst, pipe_od), V(inst, pipe_id));
    Ap = section_area(V(inst, pipe_od), V(inst, pipe_id));
    *compliance = V(inst, pipe_length) / (G * Jp);
    if (has_collar) {
        Jc = section_polar_moment(V(inst, collar_od), V(inst, collar_id));
        Ac = section_area(V(inst, collar_od), V(inst, collar_id));
        *compliance += V(inst, collar_length) / (G * Jc);
    }
    line_setup(torsion, Jp * sqrt(G * rho), Jc * sqrt(G * rho), V(inst, pipe_length) * sqrt(rho / G),
               V(inst, collar_length) * sqrt(rho / G), has_collar);
    line_setup(axial, Ap * sqrt(E * rho), Ac * sqrt(E * rho), V(inst, pipe_length) * sqrt(rho / E),
               V(inst, collar_length) * sqrt(rho / E), has_collar);
    *mass = rho * (Ap * V(inst, pipe_length) + Ac * V(inst, collar_length));
}
