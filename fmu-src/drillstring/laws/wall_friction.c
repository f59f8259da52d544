/* Wall friction (wall_friction.h). */
#include <math.h>

#include "drillstring/laws/wall_friction.h"

void wall_friction_read(WallFriction *w, const Instance *inst)
{
    w->mu_static = V(inst, wall_friction);
    w->ratio = V(inst, wall_friction_ratio);
    w->band = V(inst, wall_karnopp_band);
}

int wall_friction_active(const Instance *inst) { return V(inst, wall_friction) > 0; }

int wall_friction_validate(Instance *inst)
{
    if (!wall_friction_active(inst)) return 0;
    return instance_require(inst, V(inst, wall_karnopp_band) > 0, "wall_karnopp_band = %g rad/s: must be > 0",
                            V(inst, wall_karnopp_band));
}

/* the torque level while sliding: static in the band, dynamic outside it */
static double sliding_level(double Fs, double ratio, double band, double speed)
{
    return speed < band ? Fs : ratio * Fs;
}

/* the Coulomb cone |(F, F_other)| <= Fs: what the other direction, held or in its
 * band with the friction F_other, leaves of the static level */
static double static_level_left(double Fs, double F_other)
{
    double left = Fs * Fs - F_other * F_other;
    return left > 0 ? sqrt(left) : 0.0;
}

double wall_node_speed(double S, double Zsum, double Fs, double ratio, double band, double v, double r, double F_other,
                       double *friction, int *stuck)
{
    double sign = S >= 0 ? 1.0 : -1.0, a = fabs(S), w;
    if (fabs(v) < band * r) {
        if (F_other != 0) Fs = static_level_left(Fs, F_other);
        w = wall_node_speed_turning(S, Zsum, Fs, ratio, band, friction);
        *stuck = w == 0.0;
        return w;
    }
    {
        /* sliding axially: the torque F r w / sqrt((r w)^2 + v^2) of the dynamic level
         * F = ratio Fs grows smoothly with w; Zsum w + torque(w) = a has one root */
        double F = ratio * Fs, lo = 0, hi = a / Zsum, g;
        int i;
        w = hi;
        for (i = 0; i < 60; i++) {
            double q = sqrt(r * r * w * w + v * v), torque = F * r * w / q;
            double slope = Zsum + F * r * v * v / (q * q * q);
            g = Zsum * w + torque - a;
            if (fabs(g) <= 1e-13 * a) break; /* w is the root */
            if (g > 0) hi = w;
            else
                lo = w;
            w -= g / slope;
            /* a Newton step out of the bracket falls back to bisection */
            if (!(w >= lo && w <= hi)) w = 0.5 * (lo + hi);
            if (hi - lo < 1e-15 * (1 + hi)) break;
        }
        *friction = sign * F * r * w / sqrt(r * r * w * w + v * v);
        return sign * w;
    }
}

double wall_axial_drag(double Fs, double ratio, double band, double omega, double v, double r)
{
    double vs = sqrt(r * r * omega * omega + v * v);
    if (v == 0 || r <= 0) return 0.0;
    /* the force level is the torque level over the radius */
    return -sliding_level(Fs, ratio, band, vs / r) / r * v / vs;
}

double wall_smooth_torque(double Fs, double ratio, double band, double w, double *slope)
{
    double e = 0.1 * band, a = fabs(w), s = tanh(w / e), q = tanh((a - band) / e);
    double level = ratio + (1 - ratio) * 0.5 * (1 - q);
    if (slope) {
        /* d/dw: the tanh through zero times the level, plus the level's fall across the band */
        double ds = (1 - s * s) / e, dlevel = -(1 - ratio) * 0.5 * (1 - q * q) / e * (w >= 0 ? 1.0 : -1.0);
        *slope = Fs * (ds * level + s * dlevel);
    }
    return Fs * s * level;
}
