/* imposed_wob: W = wob_setpoint; the string is axially rigid, the bit follows the hook. */
#include "drillstring/laws/law.h"

static void imposed_read(BitRock *b, const Instance *inst) { (void)b, (void)inst; }

static int imposed_validate(Instance *inst)
{
    (void)inst;
    return 0;
}

static double imposed_engagement(const BitRock *b, DepthRecord *d, double gap, double x, double phi)
{
    (void)b, (void)d, (void)gap, (void)x, (void)phi;
    return 0.0;
}

static double imposed_wob(const BitRock *b, Contact mode, const BitLoad *L)
{
    (void)mode, (void)L;
    return b->wob0;
}

const BitRockLawOps IMPOSED_WOB_LAW = {
    .name = "imposed_wob",
    .read = imposed_read,
    .validate = imposed_validate,
    .engagement = imposed_engagement,
    .wob = imposed_wob,
};
