/* fuzz_load.c: libFuzzer target for the whole load path as bake and render
 * use it: bytes (.gltf JSON or .glb, chosen by the magic) -> bn_gltf_load_memory
 * (tinygltf + the shim: GLB container, data: URIs, Draco,
 * EXT_meshopt_compression, KHR_mesh_quantization, KHR_texture_transform,
 * skins, morph targets, EXT_mesh_gpu_instancing) -> the plain views ->
 * bn_ext_read (BURNISH_metals) -> every accessor read as the consumers read
 * them (floats, indices, posed positions and normals, instance matrices,
 * texture transforms, decoded image pixels).
 *
 * Memory only (base_dir ""): no file is opened, the run is deterministic.
 * Oracles besides the sanitizers: every failure carries a message; every
 * index of the view is -1 or in range (the shim promises it, gltf_load_check.cpp);
 * a read with one float too little capacity is refused.
 *
 * A GLB-aware mutator (LLVMFuzzerCustomMutator) repairs, for half of the
 * mutations of a GLB input, the header's total length and the chunk lengths,
 * so the mutations of the JSON and BIN chunks get past the container checks
 * (the other half keeps the container mutations: bad lengths, truncations).
 *
 * bn_fuzz_load_one is also called by tests/unit/unit_fuzz_regressions.c on
 * tests/fuzz/regressions/load/ (the fuzzer's entry points are compiled only
 * with BN_FUZZ_ENTRY). tests/README.md and docs/testing.md say how to run it. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"
#include "bn/bn_ext.h"
#include "bn/bn_gltf.h"
#include "bn/bn_math.h"
#include "fuzz_targets.h"

/* Elements the harness reads from one accessor at most (count x components
 * floats, 64 MiB): a larger declared count is legal glTF (an accessor without
 * a bufferView is all zeros) and its refusal is the load budget's job (issue
 * 14 section 2), not the fuzzer's. */
#define FUZZ_MAX_FLOATS ((size_t)1 << 24)
/* data: URI bytes and file bytes the load may decode (the load options). */
#define FUZZ_MAX_DATA_URI ((size_t)1 << 22)
/* Instances read per node at most. */
#define FUZZ_MAX_INSTANCES 4096

static void on_warn(void *user, const char *message)
{
    if (!message || !message[0])
        abort(); /* a warning without text */
    (*(size_t *)user)++;
}

static void check_index(int v, size_t n)
{
    if (v != -1 && (v < 0 || (size_t)v >= n))
        abort();
}

/* Every index of the view: -1 (absent) or in range. */
static void check_view(const bn_gltf_view *v)
{
    for (size_t i = 0; i < v->buffer_view_count; i++) {
        const bn_gltf_buffer_view *bv = &v->buffer_views[i];
        if (bv->buffer < 0 || (size_t)bv->buffer >= v->buffer_count)
            abort();
        const bn_gltf_buffer *b = &v->buffers[bv->buffer];
        if (bv->offset > b->size || bv->length > b->size - bv->offset)
            abort();
    }
    for (size_t i = 0; i < v->accessor_count; i++) {
        check_index(v->accessors[i].buffer_view, v->buffer_view_count);
        if (v->accessors[i].components < 1 || v->accessors[i].components > 16)
            abort();
    }
    for (size_t m = 0; m < v->mesh_count; m++)
        for (size_t p = 0; p < v->meshes[m].primitive_count; p++) {
            const bn_gltf_primitive *pr = &v->meshes[m].primitives[p];
            const int acc[] = {pr->indices, pr->position, pr->normal, pr->tangent, pr->texcoord0, pr->texcoord1,
                               pr->color0, pr->joints0, pr->weights0};
            for (size_t k = 0; k < sizeof acc / sizeof acc[0]; k++)
                check_index(acc[k], v->accessor_count);
            for (int k = 0; k < BN_GLTF_MAX_TEXCOORD; k++)
                check_index(pr->texcoord[k], v->accessor_count);
            for (size_t t = 0; t < pr->target_count; t++) {
                check_index(pr->targets[t].position, v->accessor_count);
                check_index(pr->targets[t].normal, v->accessor_count);
                check_index(pr->targets[t].tangent, v->accessor_count);
            }
            check_index(pr->material, v->material_count);
        }
    for (size_t i = 0; i < v->node_count; i++) {
        const bn_gltf_node *n = &v->nodes[i];
        check_index(n->mesh, v->mesh_count);
        check_index(n->camera, v->camera_count);
        check_index(n->light, v->light_count);
        check_index(n->skin, v->skin_count);
        for (size_t k = 0; k < n->child_count; k++)
            if (n->children[k] < 0 || (size_t)n->children[k] >= v->node_count)
                abort();
        check_index(n->instance_translation, v->accessor_count);
        check_index(n->instance_rotation, v->accessor_count);
        check_index(n->instance_scale, v->accessor_count);
    }
    for (size_t s = 0; s < v->scene_count; s++)
        for (size_t k = 0; k < v->scenes[s].node_count; k++)
            if (v->scenes[s].nodes[k] < 0 || (size_t)v->scenes[s].nodes[k] >= v->node_count)
                abort();
    check_index(v->default_scene, v->scene_count);
    for (size_t i = 0; i < v->skin_count; i++) {
        for (size_t k = 0; k < v->skins[i].joint_count; k++)
            if (v->skins[i].joints[k] < 0 || (size_t)v->skins[i].joints[k] >= v->node_count)
                abort();
        check_index(v->skins[i].inverse_bind_matrices, v->accessor_count);
        check_index(v->skins[i].skeleton, v->node_count);
    }
    for (size_t i = 0; i < v->texture_count; i++) {
        check_index(v->textures[i].source, v->image_count);
        check_index(v->textures[i].sampler, v->sampler_count);
        check_index(v->textures[i].image_extension_source, v->image_count);
    }
    for (size_t i = 0; i < v->image_count; i++)
        check_index(v->images[i].buffer_view, v->buffer_view_count);
    for (size_t a = 0; a < v->animation_count; a++) {
        const bn_gltf_animation *an = &v->animations[a];
        for (size_t k = 0; k < an->channel_count; k++) {
            if (an->channels[k].sampler < 0 || (size_t)an->channels[k].sampler >= an->sampler_count)
                abort();
            check_index(an->channels[k].node, v->node_count);
        }
        for (size_t k = 0; k < an->sampler_count; k++) {
            if (an->samplers[k].input < 0 || (size_t)an->samplers[k].input >= v->accessor_count)
                abort();
            if (an->samplers[k].output < 0 || (size_t)an->samplers[k].output >= v->accessor_count)
                abort();
        }
    }
}

/* Floats in an accessor (count x components), 0 when over the harness's bound. */
static size_t accessor_floats(const bn_gltf_accessor *a)
{
    size_t n;
    if (!bn_size_mul(a->count, (size_t)a->components, &n) || n > FUZZ_MAX_FLOATS)
        return 0;
    return n;
}

/* Read every accessor as floats (and the scalar integer ones as indices),
 * into buffers of exactly the size needed, and once with one element too
 * little room, which must be refused. */
static void read_accessors(const bn_gltf_doc *doc, const bn_gltf_view *v)
{
    for (size_t i = 0; i < v->accessor_count; i++) {
        const bn_gltf_accessor *a = &v->accessors[i];
        size_t n = accessor_floats(a);
        if (!n)
            continue;
        float *f = malloc(n * sizeof *f);
        if (!f)
            continue;
        bn_error err = {BN_OK, ""};
        if (bn_gltf_accessor_read_float(doc, (int)i, f, n, &err) != BN_OK && !err.msg[0])
            abort();
        err.msg[0] = '\0';
        if (bn_gltf_accessor_read_float(doc, (int)i, f, n - 1, &err) == BN_OK || !err.msg[0])
            abort(); /* one float too little room */
        free(f);
        if (a->components == 1 && a->component_type != BN_GLTF_FLOAT) {
            uint32_t *u = malloc(n * sizeof *u);
            if (!u)
                continue;
            err.msg[0] = '\0';
            if (bn_gltf_accessor_read_index(doc, (int)i, u, n, &err) != BN_OK && !err.msg[0])
                abort();
            free(u);
        }
    }
}

/* The node's local matrix (the view's, as the scene uses it). */
static bn_mat4d node_local(const bn_gltf_node *n)
{
    bn_mat4d m;
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            m.m[c][r] = n->local[c * 4 + r];
    return m;
}

/* Rest-pose world matrices of the default scene (node_count x 16 doubles);
 * a node outside it keeps its local matrix (as scn_level_pose does). The
 * hierarchy is a forest (the shim checks), the walk an explicit stack. */
static double *rest_pose(const bn_gltf_view *v)
{
    size_t nn = v->node_count;
    double *pose = calloc(nn ? nn * 16 : 1, sizeof *pose);
    int *stack = malloc((nn ? nn : 1) * sizeof *stack);
    unsigned char *seen = calloc(nn ? nn : 1, 1);
    if (!pose || !stack || !seen) {
        free(pose);
        free(stack);
        free(seen);
        return NULL;
    }
    for (size_t i = 0; i < nn; i++) {
        bn_mat4d m = node_local(&v->nodes[i]);
        memcpy(pose + 16 * i, &m.m[0][0], sizeof m.m);
    }
    int scene = v->default_scene >= 0 ? v->default_scene : (v->scene_count ? 0 : -1);
    size_t top = 0;
    if (scene >= 0)
        for (size_t k = 0; k < v->scenes[scene].node_count && top < nn; k++) {
            int r = v->scenes[scene].nodes[k];
            if (!seen[r]) {
                seen[r] = 1;
                stack[top++] = r;
            }
        }
    while (top > 0) {
        int p = stack[--top];
        bn_mat4d pw;
        memcpy(&pw.m[0][0], pose + 16 * (size_t)p, sizeof pw.m);
        for (size_t k = 0; k < v->nodes[p].child_count; k++) {
            int ch = v->nodes[p].children[k];
            if (seen[ch])
                continue; /* a forest: cannot happen twice */
            seen[ch] = 1;
            bn_mat4d w = bn_mat4_muld(pw, node_local(&v->nodes[ch]));
            memcpy(pose + 16 * (size_t)ch, &w.m[0][0], sizeof w.m);
            if (top < nn)
                stack[top++] = ch;
        }
    }
    free(stack);
    free(seen);
    return pose;
}

/* Every primitive of every mesh node posed as bake and render pose it:
 * morphs with the default weights, skins with the rest pose. */
static void pose_primitives(const bn_gltf_doc *doc, const bn_gltf_view *v, const double *pose)
{
    for (size_t i = 0; i < v->node_count; i++) {
        const bn_gltf_node *n = &v->nodes[i];
        if (n->mesh < 0)
            continue;
        const bn_gltf_mesh *me = &v->meshes[n->mesh];
        for (size_t p = 0; p < me->primitive_count; p++) {
            const bn_gltf_primitive *pr = &me->primitives[p];
            if (pr->position < 0)
                continue;
            size_t cap;
            const bn_gltf_accessor *pa = &v->accessors[pr->position];
            if (!bn_size_mul(pa->count, 3, &cap) || cap > FUZZ_MAX_FLOATS)
                continue;
            float *pos = malloc((cap ? cap : 1) * sizeof *pos);
            float *nrm = pr->normal >= 0 ? malloc((cap ? cap : 1) * sizeof *nrm) : NULL;
            if (pos && (pr->normal < 0 || nrm)) {
                bn_error err = {BN_OK, ""};
                const double *w = n->weights ? n->weights : me->weights;
                size_t wc = n->weights ? n->weight_count : me->weight_count;
                if (bn_gltf_pose_primitive(doc, (int)i, (int)p, pose, w, wc, pos, nrm, cap, &err) != BN_OK &&
                    !err.msg[0])
                    abort();
                err.msg[0] = '\0';
                if (bn_gltf_pose_primitive(doc, (int)i, (int)p, pose, NULL, 0, pos, NULL, cap, &err) != BN_OK &&
                    !err.msg[0])
                    abort();
                if (cap > 0) {
                    err.msg[0] = '\0';
                    if (bn_gltf_pose_primitive(doc, (int)i, (int)p, pose, NULL, 0, pos, NULL, cap - 1, &err) == BN_OK)
                        abort(); /* one float too little room */
                }
            }
            free(pos);
            free(nrm);
        }
    }
}

static void read_instances(const bn_gltf_doc *doc, const bn_gltf_view *v)
{
    for (size_t i = 0; i < v->node_count; i++) {
        size_t k = v->nodes[i].instance_count;
        double m[16];
        for (size_t q = 0; q < k && q < FUZZ_MAX_INSTANCES; q++) {
            bn_error err = {BN_OK, ""};
            if (bn_gltf_instance_matrix(doc, (int)i, q, m, &err) != BN_OK && !err.msg[0])
                abort();
        }
        bn_error err = {BN_OK, ""};
        if (bn_gltf_instance_matrix(doc, (int)i, k, m, &err) == BN_OK && k > 0)
            abort(); /* past the last instance */
    }
}

/* Texture references as the material code uses them: the texcoord set, the
 * transform applied to a corner, the decoded pixels touched at both ends. */
static void use_textures(const bn_gltf_view *v)
{
    volatile double sink = 0;
    for (size_t i = 0; i < v->material_count; i++) {
        const bn_gltf_material *m = &v->materials[i];
        const bn_gltf_texture_ref *refs[] = {&m->base_color_texture, &m->metallic_roughness_texture,
                                             &m->normal_texture, &m->occlusion_texture, &m->emissive_texture};
        for (size_t k = 0; k < sizeof refs / sizeof refs[0]; k++) {
            const bn_gltf_texture_ref *r = refs[k];
            check_index(r->texture, v->texture_count);
            if (r->texture < 0)
                continue;
            const double *t = r->uv_transform;
            sink += t[0] + t[1] + t[2] + t[3] + t[4] + t[5];
            int src = v->textures[r->texture].source;
            if (src < 0)
                continue;
            const bn_gltf_image *im = &v->images[src];
            if (im->rgba8) {
                if (im->width < 1 || im->height < 1)
                    abort();
                size_t last = (size_t)im->width * (size_t)im->height * 4 - 1;
                sink += im->rgba8[0] + im->rgba8[last];
            }
        }
    }
    (void)sink;
}

int bn_fuzz_load_one(const uint8_t *data, size_t size)
{
    size_t warnings = 0;
    bn_gltf_load_options o;
    memset(&o, 0, sizeof o);
    o.max_file_bytes = size ? size : 1;
    o.max_data_uri_bytes = FUZZ_MAX_DATA_URI;
    o.warn = on_warn;
    o.warn_user = &warnings;
    bn_gltf_doc *doc = NULL;
    bn_error err = {BN_OK, ""};
    bn_result r = bn_gltf_load_memory(data, size, "", &o, &doc, &err);
    if (r != BN_OK) {
        if (doc || !err.msg[0])
            abort(); /* a failure leaves nothing behind and says why */
        return 0;
    }
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    if (!v)
        abort();
    check_view(v);
    bn_ext_doc *ext = NULL;
    bn_error e2 = {BN_OK, ""};
    if (bn_ext_read(v, NULL, &ext, &e2) == BN_OK) {
        if (ext->material_count != v->material_count || ext->node_count != v->node_count)
            abort();
        for (size_t i = 0; i < ext->node_count; i++)
            if (ext->nodes[i].probe < -1 || (ext->nodes[i].probe >= 0 &&
                                            (size_t)ext->nodes[i].probe >= ext->root.probe_count))
                abort();
        bn_ext_doc_free(ext);
    }
    read_accessors(doc, v);
    double *pose = rest_pose(v);
    if (pose)
        pose_primitives(doc, v, pose);
    free(pose);
    read_instances(doc, v);
    use_textures(v);
    bn_gltf_free(doc);
    return 1;
}

/* ---- the GLB-aware mutation ---- */

static uint32_t rd32(const uint8_t *p) { return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24; }

static void wr32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v, p[1] = (uint8_t)(v >> 8), p[2] = (uint8_t)(v >> 16), p[3] = (uint8_t)(v >> 24);
}

size_t bn_fuzz_glb_repair(uint8_t *data, size_t size)
{
    if (size < 20 || memcmp(data, "glTF", 4) != 0 || size > 0xffffffffu)
        return size;
    wr32(data + 8, (uint32_t)size);
    /* chunk 0 (JSON) spans what is left unless a BIN chunk header is found after it */
    size_t off = 12;
    while (off + 8 <= size) {
        size_t len = rd32(data + off);
        size_t room = size - off - 8;
        if (len > room) {
            len = room;
            wr32(data + off, (uint32_t)len);
        }
        off += 8 + len;
    }
    return size;
}

#ifdef BN_FUZZ_ENTRY
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
size_t LLVMFuzzerMutate(uint8_t *data, size_t size, size_t max_size);
size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned int seed);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bn_fuzz_load_one(data, size);
    return 0;
}

size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned int seed)
{
    size = LLVMFuzzerMutate(data, size, max_size);
    if (seed & 1u)
        size = bn_fuzz_glb_repair(data, size);
    return size;
}
#endif
