/* bn_probe_check.c: the probe-image rules (bn_probe_check.h). */
#include "bn/bn_probe_check.h"

#include <stdio.h>

int bn_probe_distance_ok(float d, double far_distance)
{
    return d > 0.0f && d <= (float)far_distance;
}

static int fault(bn_probe_fault_fn fn, void *user, bn_diag_id id, const char *msg)
{
    if (fn)
        fn(user, id, msg);
    return 1;
}

int bn_probe_chain_check(const bn_cube_chain *c, const bn_probe_chain_want *w, int first_only, bn_probe_fault_fn fn,
                         void *user)
{
    char msg[256];
    int n = 0;
    /* rule 30: level count and sizes */
    int size_bad = c->levels != w->levels || c->levels < 1;
    for (int l = 0; !size_bad && l < c->levels; l++) {
        int s = w->size >> l;
        size_bad = c->level[l].size != (s > 0 ? s : 1);
    }
    if (size_bad) {
        snprintf(msg, sizeof msg, "%d levels from %d texels, the probe needs %d from %d", c->levels,
                 c->levels > 0 ? c->level[0].size : 0, w->levels, w->size);
        n += fault(fn, user, BN_DIAG_PROBE_IMAGE_SIZE, msg);
        if (first_only)
            return n;
    }
    int with_distance = w->radiance && c->levels > 0;
    for (int l = 0; l < c->levels && with_distance; l++)
        with_distance = c->level[l].distance != NULL;
    if (w->radiance && !with_distance) {
        n += fault(fn, user, BN_DIAG_RESOURCE_NOT_EXR, "a radiance chain needs the \"distance\" channel");
        if (first_only)
            return n;
    }
    /* rules 32 and 33 over every texel of every level */
    int neg = 0, bad_d = 0;
    for (int l = 0; l < c->levels && !(neg && (bad_d || !with_distance)); l++) {
        const bn_cube_level *lv = &c->level[l];
        size_t nt = (size_t)6 * (size_t)lv->size * (size_t)lv->size;
        for (size_t t = 0; t < nt; t++) {
            if (!neg && !(lv->rgb[3 * t] >= 0.0f && lv->rgb[3 * t + 1] >= 0.0f && lv->rgb[3 * t + 2] >= 0.0f)) {
                neg = 1;
                snprintf(msg, sizeof msg, "level %d texel %zu: negative radiance", l, t);
                n += fault(fn, user, BN_DIAG_PROBE_RADIANCE_NEGATIVE, msg);
                if (first_only)
                    return n;
            }
            if (with_distance && w->far_distance > 0 && !bad_d && !bn_probe_distance_ok(lv->distance[t], w->far_distance)) {
                bad_d = 1;
                snprintf(msg, sizeof msg, "level %d texel %zu: distance %g not in (0, far = %g]", l, t,
                         (double)lv->distance[t], w->far_distance);
                n += fault(fn, user, BN_DIAG_PROBE_DISTANCE_INVALID, msg);
                if (first_only)
                    return n;
            }
        }
    }
    return n;
}
