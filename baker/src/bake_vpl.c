/* bake_vpl.c: stage 3, the virtual point lights: the light paths of the
 * scene layer (scn_vpl_trace), the written set clustered down to
 * desc->vpl_out, and the bounce set the radiance stage evaluates
 * (scn_vpl_radiance_set, at most desc->vpl_bake). */
#include <string.h>

#include "bake.h"

bn_result bake_vpl(bake_ctx *c, bn_error *err)
{
    const scn_scene *s = &c->level.scene;
    scn_vpls_free(&c->vpls_all);
    scn_vpls_free(&c->vpls_out);
    double rays = 0;
    scn_vpls all;
    bn_result r = scn_vpl_trace(s, c->desc ? c->desc->vpl_paths : 0, c->desc ? c->desc->vpl_depth : 0,
                                c->desc ? c->desc->seed : 1, c->threads, &all, &rays, err);
    if (r != BN_OK)
        return r;
    size_t raw_count = all.count;

    int want = c->desc ? c->desc->vpl_out : 0;
    if (want > 0 && (size_t)want < all.count) {
        r = scn_vpl_cluster(s, &all, (size_t)want, &c->vpls_out, err);
        if (r != BN_OK) {
            scn_vpls_free(&c->vpls_out);
            scn_vpls_free(&all);
            return r;
        }
    } else if (all.count > 0) {
        if (!scn_vpls_alloc(&c->vpls_out, all.count)) {
            scn_vpls_free(&all);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for %zu VPLs", all.count);
        }
        memcpy(c->vpls_out.position, all.position, 3 * all.count * sizeof(float));
        memcpy(c->vpls_out.normal, all.normal, 3 * all.count * sizeof(float));
        memcpy(c->vpls_out.flux, all.flux, 3 * all.count * sizeof(float));
        memcpy(c->vpls_out.depth, all.depth, all.count * sizeof(int32_t));
    }
    /* The set the radiance stage evaluates at every probe texel: the bounce
     * VPLs (depth >= 1; the emitter starts are direct light, sampled there
     * explicitly), clustered to at most desc->vpl_bake so that the per-point
     * cost is bounded. Clustering conserves flux; the error it adds is
     * measured by `burnish bench bake` (vplBake). */
    if ((r = scn_vpl_radiance_set(s, c->desc ? c->desc->vpl_bake : 0, &all, err)) != BN_OK)
        return r;
    c->vpls_all = all;
    if (c->stats) {
        c->stats->vpls_baked = raw_count;
        c->stats->vpls_written = c->vpls_out.count;
        c->stats->stage[BN_STAGE_VPL].rays += rays;
    }
    return BN_OK;
}
