#include <math.h>

#include "drillstring/waves/line_modes.h"

/* Transfer matrices in (angle, torque) from the clamped top (0, 1) to the bottom;
 * for a section: [cos kL, sin kL/(w Z); -w Z sin kL, cos kL] with kL = w*delay.
 * The frequency equation is the bottom balance T = w^2 J_tip angle. */
static double frequency_function(const LineSection *s, int n, double tip, double w)
{
    double angle = 0.0, torque = 1.0;
    int i;
    for (i = 0; i < n; i++) {
        double c = cos(w * s[i].delay), sn = sin(w * s[i].delay);
        double a = c * angle + sn / (w * s[i].impedance) * torque;
        double t = -w * s[i].impedance * sn * angle + c * torque;
        angle = a;
        torque = t;
    }
    return torque - w * w * tip * angle;
}

int line_frequencies(const LineSection *sections, int n_sections, double tip_inertia, double *omega, int n)
{
    double total = 0.0, step, w0, f0;
    int i, found = 0;
    long k, kmax;
    for (i = 0; i < n_sections; i++) total += sections[i].delay;
    if (total <= 0 || n <= 0) return 0;
    /* roots are about pi/total apart; a fine scan cannot step over two of them */
    step = 3.141592653589793 / total / 64.0;
    kmax = 64L * 4 * (n + 2) * (n_sections + 1);
    w0 = 1e-9 * step;
    f0 = frequency_function(sections, n_sections, tip_inertia, w0);
    for (k = 1; k <= kmax && found < n; k++) {
        double w1 = k * step, f1 = frequency_function(sections, n_sections, tip_inertia, w1);
        if ((f0 < 0) != (f1 < 0)) {
            double lo = w0, hi = w1, flo = f0;
            int it;
            for (it = 0; it < 200 && hi - lo > 1e-15 * hi; it++) {
                double mid = 0.5 * (lo + hi), fm = frequency_function(sections, n_sections, tip_inertia, mid);
                if ((fm < 0) == (flo < 0)) lo = mid, flo = fm;
                else
                    hi = mid;
            }
            omega[found++] = 0.5 * (lo + hi);
        }
        w0 = w1;
        f0 = f1;
    }
    return found;
}
