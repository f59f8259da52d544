/* Richard-Germay-Detournay bit-rock law (physics.md): cutting forces proportional
 * to the depth of cut, wear-flat contact forces that do not depend on it. */
#include "drillstring/laws/bit_rock.h"

#define PI 3.141592653589793

double rgd_depth_of_cut(const BitRock *b, DelayBuffer *surface, double depth, double phi)
{
    return b->blades * (depth - delay_at(surface, phi - 2 * PI / b->blades));
}

/* the sign of the cutting power eps a d (a w/2 + zeta v) */
double rgd_cutting_direction(const BitRock *b, double w, double v) { return 0.5 * b->a * w + b->zeta * v; }

double rgd_cutting_factor(const BitRock *b, Contact mode, double w, double v)
{
    if (mode & CUT_NONE) return 0.0;
    if (mode & CUT_RAMP) return 1.0 + rgd_cutting_direction(b, w, v) / (b->zeta * b->cut_band);
    return 1.0;
}

/* wear-flat engagement: 0 off bottom, growing over d_contact, then full */
static double engagement(const BitRock *b, Contact mode, double d)
{
    int c = CONTACT_ENGAGEMENT(mode);
    return c == CONTACT_OFF ? 0.0 : c == CONTACT_PARTIAL ? d / b->d_contact : 1.0;
}

double rgd_wob(const BitRock *b, Contact mode, double d, double c)
{
    if (CONTACT_ENGAGEMENT(mode) == CONTACT_OFF) return 0.0;
    return c * b->zeta * b->eps * b->a * d + engagement(b, mode, d) * b->sigma * b->a * b->wear;
}

double rgd_torque(const BitRock *b, Contact mode, double d, double c)
{
    double contact;
    if (CONTACT_ENGAGEMENT(mode) == CONTACT_OFF) return 0.0;
    contact = engagement(b, mode, d) * b->sigma * b->a * b->wear;
    return c * 0.5 * b->eps * b->a * b->a * d + 0.5 * b->mu * b->gamma * b->a * contact;
}

double rgd_steady_depth(double omega, double v) { return 2 * PI * v / omega; }
