/* bake_log.c: what every stage shares of the pipeline's context: the log
 * and progress callbacks of the desc, and the context's cleanup. */
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "bake.h"

void bake_log(const bake_ctx *c, int verbose, const char *fmt, ...)
{
    if (!c || !c->desc->log)
        return;
    va_list ap;
    va_start(ap, fmt);
    scn_vlog(c->desc->log, c->desc->user, verbose, fmt, ap);
    va_end(ap);
}

void bake_progress(const bake_ctx *c, bn_bake_stage stage, double done, double total)
{
    if (c && c->desc->progress)
        c->desc->progress(c->desc->user, stage, done, total);
}

void bake_ctx_free(bake_ctx *c)
{
    scn_level_free(&c->level);
    free(c->dynamic);
    free(c->metals);
    free(c->prim_texels);
    for (size_t i = 0; i < c->selector_count; i++)
        free(c->selectors[i].nodes);
    free(c->selectors);
    free(c->pose);
    free(c->prim_first);
    free(c->prim_done);
    free(c->material_metal);
    free(c->material_texels);
    free(c->material_mark);
    for (size_t i = 0; i < c->warning_count; i++)
        free(c->warnings[i]);
    free(c->warnings);
    scn_vpls_free(&c->vpls_all);
    scn_vpls_free(&c->vpls_out);
    for (size_t i = 0; i < c->probe_count; i++) {
        bn_cube_chain_free(&c->probes[i].radiance);
        bn_cube_chain_free(&c->probes[i].specular);
        free(c->probes[i].specular_roughness);
    }
    free(c->probes);
    for (size_t i = 0; i < c->skipped_count; i++)
        free(c->skipped[i]);
    free(c->skipped);
    for (size_t i = 0; i < c->output_count; i++)
        free(c->outputs[i]);
    free(c->outputs);
    bake_output_free_list(c->old_refs, c->old_ref_count);
    memset(c, 0, sizeof *c);
}
