/* bn_exr_chain.c: probe cube chains in OpenEXR (write and read), on the
 * source, sink and decoding of bn_exr.c. See bn_exr.h for the normative chain
 * layout and bn_exr.c for the safety rules on input files. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_budget.h"
#include "bn/bn_checked.h"
#include "bn/bn_exr.h"
#include "bn_exr_internal.h"

/* ------------------------------------------------------------------------ */
/* Chains. */

static int level_size(int size0, int i)
{
    int s = size0 >> i;
    return s < 1 ? 1 : s;
}

bn_result bn_cube_chain_alloc(bn_cube_chain *c, int size, int levels, int with_distance, bn_error *err)
{
    if (!c)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_cube_chain_alloc: NULL chain");
    memset(c, 0, sizeof *c);
    if (size < 1 || size > BN_EXR_MAX_FACE)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "cube face size %d is outside 1..%d", size, (int)BN_EXR_MAX_FACE);
    if (levels < 1 || levels > BN_EXR_MAX_LEVELS)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "cube chain of %d levels is outside 1..%d", levels,
                            (int)BN_EXR_MAX_LEVELS);
    c->level = bn_calloc_array((size_t)levels, sizeof *c->level);
    if (!c->level)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for a cube chain");
    c->levels = levels;
    for (int i = 0; i < levels; i++) {
        bn_cube_level *l = &c->level[i];
        l->size = level_size(size, i);
        size_t texels;
        if (!bn_size_mul((size_t)l->size * (size_t)l->size, 6, &texels)) {
            bn_cube_chain_free(c);
            return bn_error_set(err, BN_ERR_OVERFLOW, "cube chain size overflows");
        }
        l->rgb = bn_calloc_array(texels, 3 * sizeof(float));
        if (with_distance)
            l->distance = bn_calloc_array(texels, sizeof(float));
        if (!l->rgb || (with_distance && !l->distance)) {
            bn_cube_chain_free(c);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory for a cube chain of face size %d", size);
        }
    }
    return BN_OK;
}

void bn_cube_chain_free(bn_cube_chain *c)
{
    if (!c)
        return;
    if (c->level) {
        for (int i = 0; i < c->levels; i++) {
            free(c->level[i].rgb);
            free(c->level[i].distance);
        }
        free(c->level);
    }
    memset(c, 0, sizeof *c);
}
static const char *const dist_names[1] = {"distance"};

static int valid_chain_name(const char *s) { return strcmp(s, "radiance") == 0 || strcmp(s, "specular") == 0; }

bn_result bn_exr_write_cube_chain(const char *path, const bn_cube_chain *c, const bn_exr_write_options *opt,
                                  bn_error *err)
{
    if (!path || !*path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_write_cube_chain: no path");
    if (!c || !c->level || c->levels < 1 || c->levels > BN_EXR_MAX_LEVELS)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: a cube chain needs 1..%d levels", path,
                            (int)BN_EXR_MAX_LEVELS);
    bn_exr_pixel rgb_type = opt && opt->rgb_type != BN_EXR_PIXEL_DEFAULT ? opt->rgb_type : BN_EXR_PIXEL_HALF;
    bn_exr_pixel dist_type =
        opt && opt->distance_type != BN_EXR_PIXEL_DEFAULT ? opt->distance_type : BN_EXR_PIXEL_FLOAT;
    const char *chain = opt && opt->chain ? opt->chain : "radiance";
    if ((rgb_type != BN_EXR_PIXEL_HALF && rgb_type != BN_EXR_PIXEL_FLOAT) ||
        (dist_type != BN_EXR_PIXEL_HALF && dist_type != BN_EXR_PIXEL_FLOAT))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: unknown pixel type", path);
    if (!valid_chain_name(chain))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: chain \"%.40s\" is neither \"radiance\" nor \"specular\"",
                            path, chain);
    int size0 = c->level[0].size;
    if (size0 < 1 || size0 > BN_EXR_MAX_FACE)
        return bn_error_set(err, BN_ERR_INVALID, "%s: level 0 face size %d is outside 1..%d", path, size0,
                            (int)BN_EXR_MAX_FACE);
    int with_distance = c->level[0].distance != NULL;
    for (int i = 0; i < c->levels; i++) {
        const bn_cube_level *l = &c->level[i];
        if (l->size != level_size(size0, i))
            return bn_error_set(err, BN_ERR_INVALID, "%s: level %d has face size %d, expected %d (= max(1, %d >> %d))",
                                path, i, l->size, level_size(size0, i), size0, i);
        if (!l->rgb)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: level %d has no RGB data", path, i);
        if ((l->distance != NULL) != with_distance)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: level %d %s a distance channel but level 0 %s", path, i,
                                l->distance ? "has" : "lacks", with_distance ? "has one" : "does not");
    }
    /* Every value before anything is created. */
    for (int i = 0; i < c->levels; i++) {
        const bn_cube_level *l = &c->level[i];
        size_t texels = (size_t)6 * (size_t)l->size * (size_t)l->size;
        char where[32];
        snprintf(where, sizeof where, "level %d", i);
        bn_result r = bn_exr_check_values(l->rgb, texels, 3, bn_exr_rgb_names, rgb_type == BN_EXR_PIXEL_HALF, l->size,
                                          0, path, where, BN_ERR_INVALID, err);
        if (r == BN_OK && l->distance)
            r = bn_exr_check_values(l->distance, texels, 1, dist_names, dist_type == BN_EXR_PIXEL_HALF, l->size, 0,
                                    path, where, BN_ERR_INVALID, err);
        if (r != BN_OK)
            return r;
    }

    bn_exr_writer w;
    exr_result_t rv;
    bn_result r = bn_exr_write_begin(&w, path, &rv, err);
    if (r != BN_OK)
        return r;
    int part[BN_EXR_MAX_LEVELS];
    for (int i = 0; rv == EXR_ERR_SUCCESS && i < c->levels; i++) {
        int s = c->level[i].size;
        char pname[16];
        snprintf(pname, sizeof pname, "level%d", i);
        w.what = "cannot set up the header";
        rv = EXR(exr_add_part(w.ctx, pname, EXR_STORAGE_SCANLINE, &part[i]));
        /* Multi-part files must share displayWindow across parts (the C++
         * library refuses them otherwise): level 0's for all, while each
         * data window is the level's own. */
        exr_attr_box2i_t data, disp;
        data.min.x = data.min.y = disp.min.x = disp.min.y = 0;
        data.max.x = s - 1;
        data.max.y = 6 * s - 1;
        disp.max.x = size0 - 1;
        disp.max.y = 6 * size0 - 1;
        exr_attr_v2f_t swc;
        swc.x = swc.y = 0.0f;
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_initialize_required_attr(w.ctx, part[i], &disp, &data, 1.0f, &swc, 1.0f,
                                                  EXR_LINEORDER_INCREASING_Y, EXR_COMPRESSION_ZIP));
        for (int ch = 0; rv == EXR_ERR_SUCCESS && ch < 3; ch++)
            rv = EXR(exr_add_channel(w.ctx, part[i], bn_exr_rgb_names[ch], bn_exr_exr_type(rgb_type),
                                     EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1));
        if (rv == EXR_ERR_SUCCESS && with_distance)
            rv = EXR(
                exr_add_channel(w.ctx, part[i], "distance", bn_exr_exr_type(dist_type), EXR_PERCEPTUALLY_LINEAR, 1, 1));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_attr_set_string(w.ctx, part[i], "burnishLayout", "gl-cube-strip"));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_attr_set_int(w.ctx, part[i], "burnishLevel", i));
        if (rv == EXR_ERR_SUCCESS)
            rv = EXR(exr_attr_set_string(w.ctx, part[i], "burnishChain", chain));
    }
    rv = bn_exr_write_header(&w, rv);
    for (int i = 0; rv == EXR_ERR_SUCCESS && i < c->levels; i++) {
        const bn_cube_level *l = &c->level[i];
        plane pl[4] = {{"R", l->rgb, 3, 0}, {"G", l->rgb, 3, 1}, {"B", l->rgb, 3, 2}, {"distance", l->distance, 1, 0}};
        w.what = "cannot write the pixels";
        rv = bn_exr_encode_part(w.ctx, part[i], l->size, 6 * l->size, pl, with_distance ? 4 : 3);
    }
    return bn_exr_write_end(&w, rv, path, err);
}

typedef struct part_meta {
    int size;
    exr_pixel_type_t rgb_type, dist_type;
    int has_distance;
    size_t pixel_bytes;
} part_meta;

static const exr_compression_t chain_codecs[] = {EXR_COMPRESSION_NONE, EXR_COMPRESSION_RLE, EXR_COMPRESSION_ZIPS,
                                                 EXR_COMPRESSION_ZIP, EXR_COMPRESSION_PIZ};

/* Check the header of part i against the chain layout. */
static bn_result check_chain_part(exr_const_context_t ctx, int i, int size0, part_meta *m, const src *s,
                                  const char *name, bn_exr_read_info *info, bn_error *err)
{
    char want[16];
    snprintf(want, sizeof want, "level%d", i);
    const char *pname = NULL;
    exr_result_t rv = EXR(exr_get_name(ctx, i, &pname));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, "part name");
    if (!pname || strcmp(pname, want) != 0)
        return bn_error_set(err, BN_ERR_INVALID, "%s: part %d is named \"%.40s\", expected \"%s\"", name, i,
                            pname ? pname : "", want);
    exr_storage_t st;
    rv = EXR(exr_get_storage(ctx, i, &st));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, want);
    if (st != EXR_STORAGE_SCANLINE)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s is not a scanline part", name, want);
    exr_compression_t comp;
    rv = EXR(exr_get_compression(ctx, i, &comp));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, want);
    int codec_ok = 0;
    for (size_t k = 0; k < sizeof chain_codecs / sizeof chain_codecs[0]; k++)
        codec_ok |= comp == chain_codecs[k];
    if (!codec_ok)
        return bn_error_set(err, BN_ERR_INVALID,
                            "%s: %s: %s compression; a cube chain is lossless (NONE, RLE, ZIPS, ZIP or PIZ)", name,
                            want, bn_exr_compression_name((int)comp));
    exr_attr_box2i_t dw;
    rv = EXR(exr_get_data_window(ctx, i, &dw));
    if (rv != EXR_ERR_SUCCESS)
        return bn_exr_read_fail(err, s, rv, name, want);
    int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
    if (dw.min.x != 0 || dw.min.y != 0 || w < 1 || h < 1)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: data window (%d, %d)-(%d, %d) does not start at (0, 0)",
                            name, want, dw.min.x, dw.min.y, dw.max.x, dw.max.y);
    if (i == 0 && w > BN_EXR_MAX_FACE)
        return bn_error_set(err, BN_ERR_INVALID, "%s: level0: face size %lld is outside 1..%d", name, (long long)w,
                            (int)BN_EXR_MAX_FACE);
    int expect = i == 0 ? (int)w : level_size(size0, i);
    if (w != expect || h != 6 * (int64_t)expect)
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s is %lld x %lld, expected %d x %d (faces of %d texels)", name,
                            want, (long long)w, (long long)h, expect, 6 * expect, expect);
    m->size = expect;

    const exr_attr_chlist_t *cl = NULL;
    rv = EXR(exr_get_channels(ctx, i, &cl));
    if (rv != EXR_ERR_SUCCESS || !cl)
        return bn_exr_read_fail(err, s, rv, name, want);
    int found[4] = {0, 0, 0, 0};
    exr_pixel_type_t type[4] = {EXR_PIXEL_HALF, EXR_PIXEL_HALF, EXR_PIXEL_HALF, EXR_PIXEL_HALF};
    static const char *const want_ch[4] = {"R", "G", "B", "distance"};
    for (int c = 0; c < cl->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &cl->entries[c];
        const char *cn = e->name.str ? e->name.str : "";
        if (e->x_sampling != 1 || e->y_sampling != 1)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: channel \"%.40s\" is subsampled (%d, %d)", name, want,
                                cn, e->x_sampling, e->y_sampling);
        int known = 0;
        for (int k = 0; k < 4; k++)
            known |= strcmp(cn, want_ch[k]) == 0;
        if (!known)
            return bn_error_set(err, BN_ERR_INVALID,
                                "%s: %s: channel \"%.40s\" is not one of R, G, B, distance (no other channel is"
                                " allowed: spec, Probe images)",
                                name, want, cn);
        for (int k = 0; k < 4; k++) {
            if (strcmp(cn, want_ch[k]) != 0)
                continue;
            if (e->pixel_type != EXR_PIXEL_HALF && e->pixel_type != EXR_PIXEL_FLOAT)
                return bn_error_set(err, BN_ERR_INVALID, "%s: %s: channel %s is %s; HALF or FLOAT expected", name,
                                    want, cn, bn_exr_pixel_name(e->pixel_type));
            found[k] = 1;
            type[k] = e->pixel_type;
        }
    }
    for (int k = 0; k < 3; k++)
        if (!found[k])
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s has no channel %s", name, want, want_ch[k]);
    if (type[0] != type[1] || type[0] != type[2])
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: channels R, G, B have different pixel types", name, want);
    m->rgb_type = type[0];
    m->has_distance = found[3];
    m->dist_type = type[3];
    if (!bn_exr_channel_bytes(cl, &m->pixel_bytes))
        return bn_error_set(err, BN_ERR_OVERFLOW, "%s: %s: too many channels", name, want);

    /* Attributes: required on every part (spec, Probe images), and must agree. */
    int32_t len = 0;
    const char *str = NULL;
    rv = EXR(exr_attr_get_string(ctx, i, "burnishLayout", &len, &str));
    if (rv == EXR_ERR_SUCCESS) {
        if (!bn_exr_attr_string_is(str, len, "gl-cube-strip"))
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLayout is not \"gl-cube-strip\"", name, want);
    } else if (rv == EXR_ERR_NO_ATTR_BY_NAME) {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s has no burnishLayout attribute", name, want);
    } else {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLayout is not a string", name, want);
    }
    int32_t lv = 0;
    rv = EXR(exr_attr_get_int(ctx, i, "burnishLevel", &lv));
    if (rv == EXR_ERR_SUCCESS) {
        if (lv != i)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLevel is %d", name, want, (int)lv);
    } else if (rv == EXR_ERR_NO_ATTR_BY_NAME) {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s has no burnishLevel attribute", name, want);
    } else {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishLevel is not an int", name, want);
    }
    rv = EXR(exr_attr_get_string(ctx, i, "burnishChain", &len, &str));
    if (rv == EXR_ERR_SUCCESS) {
        char v[16] = "";
        if (str && len > 0 && (size_t)len < sizeof v)
            memcpy(v, str, (size_t)len);
        if (!valid_chain_name(v) || !bn_exr_attr_string_is(str, len, v))
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishChain is neither \"radiance\" nor \"specular\"",
                                name, want);
        if (info->chain[0] && strcmp(info->chain, v) != 0)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishChain \"%s\" differs from an earlier level's",
                                name, want, v);
        snprintf(info->chain, sizeof info->chain, "%s", v);
        if (m->has_distance && strcmp(v, "specular") == 0)
            return bn_error_set(err, BN_ERR_INVALID, "%s: %s: a specular chain has a distance channel", name, want);
    } else if (rv == EXR_ERR_NO_ATTR_BY_NAME) {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s has no burnishChain attribute", name, want);
    } else {
        return bn_error_set(err, BN_ERR_INVALID, "%s: %s: burnishChain is not a string", name, want);
    }
    return bn_exr_check_chunk_table(ctx, i, s, name, want, err);
}

static bn_result read_chain(src *s, const char *name, void *out_, void *info_, bn_error *err)
{
    bn_cube_chain *out = out_;
    bn_exr_read_info *info_out = info_;
    bn_exr_read_info info;
    memset(&info, 0, sizeof info);
    exr_context_initializer_t init = bn_exr_read_init(s, BN_EXR_MAX_FACE, 6 * BN_EXR_MAX_FACE, 0, 1);
    exr_context_t ctx;
    bn_result r = bn_exr_read_start(s, name, &init, &ctx, err);
    if (r != BN_OK)
        return r;
    exr_result_t rv;
    int n = 0;
    rv = EXR(exr_get_count(ctx, &n));
    if (rv != EXR_ERR_SUCCESS)
        r = bn_exr_read_fail(err, s, rv, name, "part count");
    else if (n < 1 || n > BN_EXR_MAX_LEVELS)
        r = bn_error_set(err, BN_ERR_INVALID, "%s: %d parts; a cube chain has 1..%d levels", name, n,
                         (int)BN_EXR_MAX_LEVELS);
    part_meta meta[BN_EXR_MAX_LEVELS];
    size_t decoded = 0;
    for (int i = 0; r == BN_OK && i < n; i++) {
        r = check_chain_part(ctx, i, i ? meta[0].size : 0, &meta[i], s, name, &info, err);
        if (r != BN_OK)
            break;
        if (i > 0 && meta[i].rgb_type != meta[0].rgb_type)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: level%d: RGB pixel type differs from level0's", name, i);
        else if (i > 0 && meta[i].has_distance != meta[0].has_distance)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: level%d %s a distance channel but level0 %s", name, i,
                             meta[i].has_distance ? "has" : "lacks", meta[0].has_distance ? "has one" : "does not");
        else if (i > 0 && meta[i].has_distance && meta[i].dist_type != meta[0].dist_type)
            r = bn_error_set(err, BN_ERR_INVALID, "%s: level%d: distance pixel type differs from level0's", name, i);
        size_t bytes;
        if (r == BN_OK && (!bn_size_mul((size_t)meta[i].size * (size_t)meta[i].size * 6, meta[i].pixel_bytes, &bytes) ||
                           !bn_size_add(decoded, bytes, &decoded)))
            r = bn_error_set(err, BN_ERR_OVERFLOW, "%s: chain size overflows", name);
    }
    if (r == BN_OK)
        r = bn_exr_check_ratio(decoded, s, name, err);
    for (int i = 0; r == BN_OK && i < n; i++)
        r = bn_exr_check_chunks_fit(ctx, i, s, name, "level", err);
    if (r == BN_OK) {
        /* the floats the chain decodes into (6 faces x s^2 x RGB[+distance]
         * per level), against the budget, before any pixel is allocated */
        uint64_t need = 0;
        const uint64_t limit = bn_budget_limit(s->max_bytes);
        for (int i = 0; i < n; i++)
            bn_budget_add(&need, bn_budget_image_bytes(6u * (uint64_t)meta[i].size, (uint64_t)meta[i].size,
                                                       meta[0].has_distance ? 4u : 3u, sizeof(float)),
                          UINT64_MAX);
        if (need > limit) {
            char what[128], msg[768];
            snprintf(what, sizeof what, "a cube chain of %d levels from %d x %d faces decoded as floats", n,
                     meta[0].size, meta[0].size);
            bn_budget_message(msg, sizeof msg, name, what, need, need, limit);
            r = bn_error_set(err, BN_ERR_INVALID, "%s", msg);
        }
    }
    if (r == BN_OK)
        r = bn_cube_chain_alloc(out, meta[0].size, n, meta[0].has_distance, err);
    for (int i = 0; r == BN_OK && i < n; i++) {
        bn_cube_level *l = &out->level[i];
        char where[16];
        snprintf(where, sizeof where, "level%d", i);
        plane pl[4] = {{"R", l->rgb, 3, 0}, {"G", l->rgb, 3, 1}, {"B", l->rgb, 3, 2}, {"distance", l->distance, 1, 0}};
        r = bn_exr_decode_scanlines(ctx, i, pl, l->distance ? 4 : 3, 0, l->size, 6 * l->size, s, name, where, err);
        size_t texels = (size_t)6 * (size_t)l->size * (size_t)l->size;
        snprintf(where, sizeof where, "level %d", i);
        if (r == BN_OK)
            r = bn_exr_check_values(l->rgb, texels, 3, bn_exr_rgb_names, 0, l->size, 0, name, where, BN_ERR_INVALID,
                                    err);
        if (r == BN_OK && l->distance)
            r = bn_exr_check_values(l->distance, texels, 1, dist_names, 0, l->size, 0, name, where, BN_ERR_INVALID,
                                    err);
    }
    bn_exr_finish(&ctx);
    if (r != BN_OK) {
        bn_cube_chain_free(out);
        return r;
    }
    info.has_distance = meta[0].has_distance;
    info.rgb_type = meta[0].rgb_type == EXR_PIXEL_FLOAT ? BN_EXR_PIXEL_FLOAT : BN_EXR_PIXEL_HALF;
    info.distance_type = !info.has_distance                     ? BN_EXR_PIXEL_DEFAULT
                         : meta[0].dist_type == EXR_PIXEL_FLOAT ? BN_EXR_PIXEL_FLOAT
                                                                : BN_EXR_PIXEL_HALF;
    if (info_out)
        *info_out = info;
    return BN_OK;
}

bn_result bn_exr_read_cube_chain_mem(const void *data, size_t size, const char *name, bn_cube_chain *out,
                                     bn_exr_read_info *info, bn_error *err)
{
    return bn_exr_read_cube_chain_mem_limit(data, size, name, 0, out, info, err);
}

bn_result bn_exr_read_cube_chain_mem_limit(const void *data, size_t size, const char *name, uint64_t max_bytes,
                                           bn_cube_chain *out, bn_exr_read_info *info, bn_error *err)
{
    if (!name)
        name = "<memory>";
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: no output chain", name);
    memset(out, 0, sizeof *out);
    if (!data && size)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: no data", name);
    static const unsigned char empty[1] = {0};
    src s = {data ? data : empty, -1, size, 0, max_bytes};
    return read_chain(&s, name, out, info, err);
}

bn_result bn_exr_read_cube_chain(const char *path, bn_cube_chain *out, bn_exr_read_info *info, bn_error *err)
{
    return bn_exr_read_cube_chain_in(path, NULL, 0, 0, out, info, err);
}

bn_result bn_exr_read_cube_chain_limit(const char *path, uint64_t max_bytes, bn_cube_chain *out,
                                       bn_exr_read_info *info, bn_error *err)
{
    return bn_exr_read_cube_chain_in(path, NULL, 0, max_bytes, out, info, err);
}

bn_result bn_exr_read_cube_chain_in(const char *path, const char *folder, int allow_outside, uint64_t max_bytes,
                                    bn_cube_chain *out, bn_exr_read_info *info, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_cube_chain: no output chain");
    memset(out, 0, sizeof *out);
    if (!path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_exr_read_cube_chain: no path");
    return bn_exr_read_file(path, folder, allow_outside, read_chain, out, info, err, max_bytes);
}
