/* bake_output.c: the bake's output as one step (bake.h; docs/conventions.md
 * "Output files"): every file under a new name (content-addressed), staged
 * by bn_atomic, one rename of the .gltf/.glb to switch, then the files only
 * the previous output named are removed (never an input's). */
#define _XOPEN_SOURCE 700 /* realpath, kill */
#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "bake.h"
#include "bn/bn_atomic.h"
#include "bn/bn_fs.h"
#include "bn/bn_json.h"
#include "bn/bn_uri.h"

void bake_output_free_list(char **l, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(l[i]);
    free(l);
}

static int push(char ***l, size_t *n, const char *s)
{
    char **nl = realloc(*l, (*n + 1) * sizeof *nl);
    if (!nl)
        return 0;
    *l = nl;
    size_t len = strlen(s);
    if (!(nl[*n] = malloc(len + 1)))
        return 0;
    memcpy(nl[*n], s, len + 1);
    (*n)++;
    return 1;
}

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void add_uris(const bn_json *arr, const char *dir, char ***l, size_t *n)
{
    for (size_t i = 0; i < bn_json_count(arr); i++) {
        const char *uri = bn_json_string(bn_json_get(bn_json_at(arr, i), "uri"));
        char path[4096];
        bn_error e = {0};
        if (!uri || bn_uri_is_data(uri) || bn_uri_resolve(dir, uri, 0, path, sizeof path, &e) != BN_OK)
            continue;
        if (bn_path_inside(path, dir))
            (void)push(l, n, path);
    }
}

char **bake_output_refs(const char *gltf, size_t *n)
{
    *n = 0;
    uint8_t *data = NULL;
    size_t size = 0;
    bn_error e = {0};
    if (bn_input_slurp(gltf, NULL, 1, (uint64_t)1 << 30, &data, &size, NULL, &e) != BN_OK)
        return NULL;
    const char *json = (const char *)data;
    size_t jl = size;
    if (size >= 20 && memcmp(data, "glTF", 4) == 0) {
        uint32_t cl = rd32(data + 12);
        if (rd32(data + 16) != 0x4E4F534Au || cl > size - 20) {
            free(data);
            return NULL;
        }
        json = (const char *)data + 20;
        jl = cl;
    }
    bn_json *root = NULL;
    char **l = NULL;
    if (bn_json_parse(json, jl, gltf, &root, &e) == BN_OK) {
        char dir[4096];
        bn_path_dirname(gltf, dir, sizeof dir);
        add_uris(bn_json_get(root, "buffers"), dir, &l, n);
        add_uris(bn_json_get(root, "images"), dir, &l, n);
        add_uris(bn_json_get(bn_json_get(bn_json_get(root, "extensions"), "BURNISH_metals"), "resources"), dir, &l, n);
    }
    bn_json_free(root);
    free(data);
    return l;
}

static int same_inode(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* Do two paths name one file, or (for a file not there yet) one place? */
static int same_place(const char *a, const char *b)
{
    if (same_inode(a, b))
        return 1;
    char da[4096], db[4096];
    bn_path_dirname(a, da, sizeof da);
    bn_path_dirname(b, db, sizeof db);
    const char *ba = strrchr(a, '/'), *bb = strrchr(b, '/');
    ba = ba ? ba + 1 : a;
    bb = bb ? bb + 1 : b;
    return strcmp(ba, bb) == 0 && same_inode(da, db);
}

bn_result bake_output_check_clash(const char *input, const char *output, bn_error *err)
{
    if (same_place(input, output))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: is the input; refusing to overwrite it", output);
    size_t n = 0;
    char **refs = bake_output_refs(input, &n);
    bn_result r = BN_OK;
    for (size_t i = 0; i < n && r == BN_OK; i++)
        if (same_place(refs[i], output))
            r = bn_error_set(err, BN_ERR_INVALID_ARG, "%s: is a file the input %s uses; refusing to overwrite it",
                             output, input);
    bake_output_free_list(refs, n);
    return r;
}

/* "name.tmp-<pid>-..." of a process that is gone? */
static int stale_temp(const char *name)
{
    const char *t = strstr(name, ".tmp-");
    while (t) {
        const char *p = t + 5;
        char *end;
        long pid = strtol(p, &end, 10);
        if (end != p && *end == '-' && pid > 0 && pid != (long)getpid())
            return kill((pid_t)pid, 0) != 0 && errno == ESRCH;
        t = strstr(t + 1, ".tmp-");
    }
    return 0;
}

static int hex16_at(const char *s)
{
    for (int i = 0; i < 16; i++)
        if (!isxdigit((unsigned char)s[i]) || isupper((unsigned char)s[i]))
            return 0;
    return 1;
}

/* One of the names a bake of `stem` writes: stem.bin, stem.<16hex>.bin,
 * stem.probe<N>[.<16hex>].radiance.exr / .specular.exr. */
static int bake_owned_name(const char *name, const char *stem)
{
    size_t sl = strlen(stem);
    if (strncmp(name, stem, sl) != 0 || name[sl] != '.')
        return 0;
    const char *p = name + sl + 1;
    if (strcmp(p, "bin") == 0 || (strlen(p) == 20 && hex16_at(p) && strcmp(p + 16, ".bin") == 0))
        return 1;
    if (strncmp(p, "probe", 5) != 0)
        return 0;
    p += 5;
    if (!isdigit((unsigned char)*p))
        return 0;
    while (isdigit((unsigned char)*p))
        p++;
    if (*p++ != '.')
        return 0;
    if (strlen(p) >= 17 && hex16_at(p) && p[16] == '.')
        p += 17;
    return strcmp(p, "radiance.exr") == 0 || strcmp(p, "specular.exr") == 0;
}

/* Files of this output's folder a bake of `stem` may remove: stale temps
 * (dead processes) and, when `keep` is given, owned names not in keep. */
static void sweep(const char *dir, const char *stem, char **keep, size_t nkeep, int owned)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    size_t sl = strlen(stem);
    struct dirent *de;
    while ((de = readdir(d)) != NULL) {
        const char *nm = de->d_name;
        const char *s = nm[0] == '.' ? nm + 1 : nm;
        if (strncmp(s, stem, sl) != 0 || s[sl] != '.')
            continue;
        char path[4400];
        snprintf(path, sizeof path, "%s/%s", dir, nm);
        struct stat st;
        if (lstat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue;
        int rm = stale_temp(nm);
        if (!rm && owned && nm[0] != '.' && bake_owned_name(nm, stem)) {
            rm = 1;
            for (size_t i = 0; i < nkeep && rm; i++)
                if (same_inode(keep[i], path))
                    rm = 0;
        }
        if (rm && bn_fault_step("unlink") == 0)
            unlink(path);
    }
    closedir(d);
}

static void protect_path(const char *p)
{
    struct stat st;
    if (stat(p, &st) == 0)
        bn_atomic_stage_protect((unsigned long long)st.st_dev, (unsigned long long)st.st_ino);
}

bn_result bake_output_begin(bake_ctx *c, bn_error *err)
{
    (void)err;
    const char *out = c->desc->output;
    char dir[4096], stem[1024];
    bake_split_output(out, dir, sizeof dir, stem, sizeof stem);
    struct stat st;
    c->had_previous = stat(out, &st) == 0;
    c->switched = 0;
    bake_output_free_list(c->old_refs, c->old_ref_count);
    c->old_refs = c->had_previous ? bake_output_refs(out, &c->old_ref_count) : NULL;
    if (!c->old_refs)
        c->old_ref_count = 0;
    sweep(dir, stem, NULL, 0, 0);
    bn_atomic_stage_begin();
    protect_path(c->desc->input);
    size_t n = 0;
    char **in = bake_output_refs(c->desc->input, &n);
    for (size_t i = 0; i < n; i++)
        protect_path(in[i]);
    bake_output_free_list(in, n);
    return BN_OK;
}

void bake_output_abort(bake_ctx *c)
{
    (void)c;
    bn_atomic_stage_abort();
}

static int is_input_file(const char *p, char **in, size_t n, const char *input)
{
    if (same_inode(p, input))
        return 1;
    for (size_t i = 0; i < n; i++)
        if (same_inode(p, in[i]))
            return 1;
    return 0;
}

bn_result bake_output_finish(bake_ctx *c, bn_error *err)
{
    const char *out = c->desc->output;
    bn_result r = bn_atomic_stage_commit(out, scn_cancelled, err);
    c->switched = bn_atomic_stage_switched();
    if (!c->switched)
        return r;
    /* the new output is in place: what only the previous one named goes */
    size_t nnew = bn_atomic_stage_count();
    char **keep = NULL;
    size_t nkeep = 0;
    for (size_t i = 0; i < nnew; i++)
        (void)push(&keep, &nkeep, bn_atomic_stage_final(i));
    size_t nin = 0;
    char **in = bake_output_refs(c->desc->input, &nin);
    for (size_t i = 0; i < c->old_ref_count; i++) {
        const char *p = c->old_refs[i];
        int kept = is_input_file(p, in, nin, c->desc->input);
        for (size_t k = 0; k < nkeep && !kept; k++)
            kept = same_inode(p, keep[k]);
        if (!kept && bn_fault_step("unlink") == 0)
            unlink(p);
    }
    char dir[4096], stem[1024];
    bake_split_output(out, dir, sizeof dir, stem, sizeof stem);
    /* files of our own naming left by a bake killed before its switch (the
     * files the other output of this stem, .gltf beside .glb, names stay) */
    char sib[4400];
    size_t ol = strlen(out);
    snprintf(sib, sizeof sib, "%s/%s.%s", dir, stem, ol >= 4 && tolower((unsigned char)out[ol - 1]) == 'b' ? "gltf" : "glb");
    size_t nsib = 0;
    char **sibr = bake_output_refs(sib, &nsib);
    for (size_t i = 0; i < nsib; i++)
        (void)push(&keep, &nkeep, sibr[i]);
    bake_output_free_list(sibr, nsib);
    for (size_t i = 0; i < nin; i++)
        (void)push(&keep, &nkeep, in[i]);
    (void)push(&keep, &nkeep, c->desc->input);
    sweep(dir, stem, keep, nkeep, 1);
    bake_output_free_list(keep, nkeep);
    bake_output_free_list(in, nin);
    for (size_t i = 0; i < nnew; i++) {
        char **nl = realloc(c->outputs, (c->output_count + 1) * sizeof *nl);
        if (!nl)
            break;
        c->outputs = nl;
        const char *f = bn_atomic_stage_final(i);
        size_t l = strlen(f);
        if (!(c->outputs[c->output_count] = malloc(l + 1)))
            break;
        memcpy(c->outputs[c->output_count++], f, l + 1);
    }
    return r;
}
