/* rt_asset.h: the runtime's asset record (rt_asset*.c load it, rt_render*.c
 * draw it, rt_camera.c reads its cameras), the animation sampler, which
 * needs no GL and is tested on its own (tests/render/test_render.c), and the
 * probe upload the GPU parity tests share with the loader.
 *
 * Ownership: the asset owns every array below and every GL object named in
 * them (0 = none). GL objects exist only when the asset was loaded with a
 * context (a->gl != NULL).
 */
#ifndef RT_ASSET_H
#define RT_ASSET_H

#include <stdint.h>

#include "bn/bn_exr.h"
#include "bn/bn_fresnel_fit.h"
#include "bn/bn_gltf.h"
#include "bn/bn_runtime.h"
#include "rt_gl.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- animation ---- */

typedef enum rt_anim_path { RT_PATH_TRANSLATION = 1, RT_PATH_ROTATION, RT_PATH_SCALE } rt_anim_path;
typedef enum rt_anim_interp { RT_INTERP_LINEAR = 0, RT_INTERP_STEP, RT_INTERP_CUBICSPLINE } rt_anim_interp;

/* One channel with its sampler's data. values: count keys of `comps`
 * floats (3 translation / scale, 4 rotation x, y, z, w); CUBICSPLINE keys
 * hold (in-tangent, value, out-tangent), 3 * comps floats each. */
typedef struct rt_anim_channel {
    int node;
    rt_anim_path path;
    rt_anim_interp interp;
    int comps;
    int count;
    float *times;   /* count, strictly increasing (checked at load) */
    float *values;
} rt_anim_channel;

/* The channel's value at time t (seconds; clamped to [times[0],
 * times[count - 1]]) into out[comps]:
 *   STEP         the value of the last key at or before t;
 *   LINEAR       lerp; rotations slerp along the shorter arc (q and -q are
 *                the same rotation), normalized;
 *   CUBICSPLINE  the glTF 2.0 Hermite spline (Appendix C):
 *                p(u) = (2u^3 - 3u^2 + 1) v_k + (u^3 - 2u^2 + u) td b_k
 *                     + (-2u^3 + 3u^2) v_k+1 + (u^3 - u^2) td a_k+1,
 *                td = t_k+1 - t_k, u = (t - t_k) / td; rotations normalized. */
void rt_anim_sample(const rt_anim_channel *c, double t, double out[4]);

/* A morph-weight channel (glTF path "weights"): count keys of `comps`
 * weights (CUBICSPLINE: in-tangent, value, out-tangent per key). */
typedef struct rt_weight_channel {
    int node;
    rt_anim_interp interp;
    int comps;
    int count;
    float *times;
    float *values;
} rt_weight_channel;

/* The weights at time t into out[comps], with rt_anim_sample's rules (no
 * normalization). */
void rt_anim_sample_weights(const rt_weight_channel *c, double t, double *out);

/* Quaternion slerp (x, y, z, w), shorter arc, normalized result. */
void rt_quat_slerp(const double a[4], const double b[4], double u, double out[4]);

/* ---- scene ---- */

typedef struct rt_node {
    char *name;
    int parent;              /* -1 for a root */
    int mesh, camera, light;
    int has_matrix;
    double matrix[16];       /* column-major, when has_matrix */
    double t[3], r[4], s[3]; /* TRS otherwise */
    int dynamic;             /* flag, animated, or under a dynamic node */
    int probe_own;           /* BURNISH_metals node.probe, -1 */
    int probe;               /* nearest probe on the path to the root (this node first), -1 */
    int in_scene;            /* reachable from the default scene */
    int animated;            /* some channel targets it */
    int metal_probe_warned;
    int skin;                /* glTF skin index, -1 */
    int skeleton_root;       /* skinned: the skin's root joint (skeleton, else the joints' common root), -1 */
    /* EXT_mesh_gpu_instancing: inst_count local matrices (column-major) and
     * the probe of each instance (BURNISH_metals node.instanceProbes, -1
     * where absent: the node's probe) */
    int inst_count;
    double *inst;
    int *inst_probe;
    /* morph weights: the node's (node.weights, else the mesh's), weight_count */
    double *weights;
    int weight_count;
    int weights_animated;    /* a "weights" channel targets it */
    /* the channels that target it: a->node_chan[chan_first .. + chan_count]
     * (indices of a->channels, in their order), likewise the weight channels */
    int chan_first, chan_count;
    int wchan_first, wchan_count;
} rt_node;

/* Texture-coordinate slots of a primitive's vertex array (surface.vert's
 * a_uv0 .. a_uv3). */
enum { RT_UV_SLOTS = 4 };

typedef struct rt_prim {
    int mesh, index;         /* glTF mesh and primitive index */
    int material;            /* -1: the default material */
    GLuint vao, vbo, ebo;
    int index_count, vertex_count, triangles;
    int has_tangents, has_color;
    int uv_set[RT_UV_SLOTS]; /* the TEXCOORD_n each slot holds, -1: empty */
    double bmin[3], bmax[3]; /* object space */
    /* morph targets or skin: the positions and normals are rewritten per
     * pose (bn_gltf_pose_primitive), vertex_count x 3 floats each at the
     * VBO's start; src maps each GPU vertex to its POSITION index (NULL:
     * the identity), flat: normals are the posed triangles' */
    int morphs;              /* target count */
    int poseable;            /* the VBO takes pose updates */
    int pose_count;          /* the POSITION accessor's count */
    uint32_t *src;
    int flat;
} rt_prim;

/* The slot that holds TEXCOORD_set in the primitive, -1: none. */
int rt_prim_uv_slot(const rt_prim *P, int set);

typedef struct rt_mesh {
    int first, count;        /* into prims; count 0 when nothing drawable */
} rt_mesh;

typedef struct rt_texref {
    GLuint tex;              /* 0: none */
    GLuint sampler;          /* 0: the texture's own state */
    int uv;                  /* TEXCOORD_0 or _1 */
    float scale;             /* normal scale, occlusion strength */
    float xform[6];          /* KHR_texture_transform, rows of the 2x3 matrix (identity when absent) */
} rt_texref;

typedef struct rt_material {
    char *name;
    float base_color[4];
    float metallic, roughness;
    /* over the metallicRoughness texture's texels (factor x texel; the
     * factors when there is no texture): the mean roughness, which picks a
     * metal's glossy path (the shader reads roughness per texel), and the
     * least metallic value (below 1: the dielectric lobe is needed) */
    float path_roughness, metallic_min;
    float emissive[3];       /* emissiveFactor x emissive strength */
    rt_texref base_tex, mr_tex, normal_tex, occlusion_tex, emissive_tex;
    int alpha_mode;          /* bn_gltf_alpha_mode */
    float alpha_cutoff;
    int double_sided;
    /* BURNISH_metals */
    int metal;               /* a usable block */
    bn_fresnel_kind kind;
    float f0[3], a[3], alpha[3], tint[3], t[3];
    int nk_valid;
    float ior[3], extinction[3];
    GLuint lut_tex;          /* lut model: RGB32F 1D, one texel per node */
    int lut_size;
    float *lut_values;       /* lut model: lut_size RGB nodes (for the E_F table) */
    /* E_F tables of the prefiltered path (RGB32F, BN_GLOSSY_DFG_SIZE^2) per
     * Fresnel mode of the frame (bn_rt_fresnel FITTED, EXACT, SCHLICK: index
     * - 1); 0 until a draw needs one (rt_asset_material_dfg) */
    GLuint dfg_tex[3];
} rt_material;

typedef struct rt_probe {
    char *name;
    int loaded;              /* the radiance chain is on the GPU */
    float position[3];
    float far_distance;
    int size, levels;
    int has_box;
    float box_min[3], box_max[3];
    GLuint radiance, distance; /* cube textures: radiance (RGB16F or RGBA32F), distance (R32F) */
    GLenum radiance_format;
    GLuint specular;           /* optional GGX chain, 0 when absent or unusable */
    GLuint specular_roughness; /* R32F 1D: roughness of each specular level */
    int specular_levels;
    GLuint radiance_layers, distance_layers; /* the cubes as 2D arrays of their faces (texture
                                                views, every level): the clusters' texelFetch */
} rt_probe;

/* The VPL set (spec #virtualLights), as three std430 storage buffers of
 * tightly packed VEC3 floats (common_vpl.glsl). count 0: none. */
typedef struct rt_vpls {
    int count;
    float clamp_dist;
    GLuint position, normal, flux;
} rt_vpls;

typedef struct rt_light {
    bn_gltf_light_type type;
    float color[3];
    float intensity;
    float range;             /* 0: infinite */
    float inner, outer;      /* cone angles (radians) */
} rt_light;

typedef struct rt_camdef {
    int perspective;
    double yfov, aspect, znear, zfar, xmag, ymag;
} rt_camdef;

/* One primitive of one scene node (of one of its instances), in draw order
 * (opaque first). */
typedef struct rt_draw {
    int node, prim;
    int instance;            /* EXT_mesh_gpu_instancing: the instance, -1: the node itself */
    int posed;               /* skinned or morphed: drawn from posed world-space vertices */
    int material;            /* -1: default */
    bn_rt_draw_kind kind;
    int probe;               /* METAL, and dynamic non-metals with a probe (its diffuse irradiance); else -1 */
    int blend;               /* alphaMode BLEND: drawn after the opaque ones */
} rt_draw;

struct bn_rt_asset {
    unsigned long serial;    /* unique per load (caches of the renderer key on it) */
    bn_rt_context *ctx;      /* NULL: CPU only */
    const bn_gl *gl;
    char *path;
    rt_node *nodes;
    int node_count;
    int *order;              /* scene nodes, parents before children */
    int order_count;
    rt_mesh *meshes;
    int mesh_count;
    rt_prim *prims;
    int prim_count;
    rt_material *materials;
    int material_count;
    rt_material default_material;
    rt_probe *probes;
    int probe_count;
    rt_light *lights;
    int light_count;
    rt_camdef *cameras;
    int camera_count;
    rt_anim_channel *channels;
    int channel_count;
    rt_weight_channel *wchannels;
    int wchannel_count;
    int *node_chan;          /* channel_count: channel indices grouped by node (rt_node.chan_first) */
    int *node_wchan;         /* wchannel_count: weight channel indices grouped by node */
    /* kept for posing (bn_gltf_pose_primitive) when a draw is skinned or
     * morphed; NULL otherwise */
    bn_gltf_doc *doc;
    int posed_draws;
    int animation_count;
    rt_draw *draws;
    int draw_count;
    rt_vpls vpls;
    GLuint *textures;        /* every GL texture of the material textures, for freeing */
    int texture_count, texture_cap;
    GLuint *samplers;
    int sampler_count;
    bn_rt_asset_info info;
};

/* World matrices of every node at time t into world[node_count * 16]
 * (nodes outside the default scene get their local chain as well). */
void rt_asset_world(const bn_rt_asset *a, double t, double *world);
/* The world-space box of the meshes under the roots of the scene order, in
 * one pass over the nodes; 0 when there is none. */
int rt_asset_scene_bounds(const bn_rt_asset *a, double t, double mn[3], double mx[3]);
/* The same with no animation applied (the default pose). */
void rt_asset_world_rest(const bn_rt_asset *a, double *world);
/* The world matrix of a draw (its node's, times its instance's local matrix). */
void rt_draw_world(const bn_rt_asset *a, const rt_draw *d, const double *world, double out[16]);
/* The morph weights of a node at time t (animated: the channel's; else the
 * node's or mesh's defaults) into out[n]; n = the node's weight_count. */
void rt_node_weights(const bn_rt_asset *a, int node, double t, int animate, double *out);
/* Pose a skinned or morphed draw's primitive with the world matrices and
 * weights, and write it into its VBO (world-space positions and normals);
 * bounds (world space) into mn/mx. weights NULL: the defaults. */
bn_result rt_pose_draw(const bn_rt_asset *a, const rt_draw *d, const double *world, const double *weights,
                       double mn[3], double mx[3], bn_error *err);
/* The material of a draw (the default material for -1). */
const rt_material *rt_asset_material(const bn_rt_asset *a, int material);
/* The Fresnel model a metal material evaluates under the frame's Fresnel
 * mode (bn_rt_fresnel): its fitted model, the exact conductor of its n, k
 * (when valid; else the fitted model), or Schlick from its F0. */
void rt_material_fresnel_model(const rt_material *m, int fresnel_mode, bn_fresnel_model *out);
/* The material's E_F table for the Fresnel mode (bn_glossy_dfg_table of
 * rt_material_fresnel_model, BN_GLOSSY_DFG_SIZE^2, BN_GGX_DFG_SAMPLES),
 * computed and uploaded on first use and kept with the asset (the asset is
 * logically const: the table is a cache). */
bn_result rt_asset_material_dfg(const bn_rt_asset *a, int material, int fresnel_mode, GLuint *tex, bn_error *err);

/* ---- probe textures (rt_asset_probe.c) ---- */

/* An immutable cube texture of the chain's first `levels` levels: face f of
 * each level as-is to GL_TEXTURE_CUBE_MAP_POSITIVE_X + f (bn_exr.h), the
 * rgb channels in format fmt, or (distance) the distance channel as GL_RED;
 * clamped to the edge; radiance trilinear, distance bilinear within a level
 * (GL_LINEAR_MIPMAP_NEAREST). Needs GL_TEXTURE_CUBE_MAP_SEAMLESS for seamless
 * filtering (the renderer enables it). */
GLuint rt_probe_upload_cube(const bn_gl *gl, const bn_cube_chain *c, int levels, GLenum fmt, int distance);
/* The cube seen as a 2D array of its six faces (a texture view, layer f =
 * face f, every level, nearest): what the clusters read with texelFetch. */
GLuint rt_probe_array_view(const bn_gl *gl, GLuint cube, GLenum fmt, int levels);

#ifdef __cplusplus
}
#endif
#endif
