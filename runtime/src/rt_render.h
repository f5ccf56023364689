/* rt_render.h: the renderer's record (bn_rt_frames) and what its parts
 * share: rt_render_program.c (names, defines, programs, each draw's plan),
 * rt_render.c (the frame) and rt_text.c (on-screen text).
 *
 * Texture units and storage buffer bindings are rt_unit / rt_binding below;
 * every program gets them as defines (BN_UNIT_*, BN_BINDING_*, and the VPL
 * set's BN_VPL_*_BINDING of common_vpl.glsl), and the shaders' layout
 * (binding = ...) qualifiers use those names, so C and GLSL cannot drift.
 */
#ifndef RT_RENDER_H
#define RT_RENDER_H

#include <stddef.h>

#include "bn/bn_runtime.h"
#include "rt_asset.h"
#include "rt_gl.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Static surfaces in the debug views: this grey x n.v (dim, so that the
 * metal's quantity stands out and the room stays readable). */
#define RT_DEBUG_STATIC_GREY 0.15f
/* The converged search of BN_RT_METHOD_REFERENCE: linear samples per probe
 * texel of level 0 and secant steps. */
enum { RT_REFERENCE_PER_TEXEL = 4, RT_REFERENCE_SECANT = 8 };
/* A dynamic non-metal's diffuse irradiance sums the probe level with faces
 * of this many texels (surface_probe.glsl; 96 texels in all). */
enum { RT_PROBE_DIFFUSE_FACE = 4 };

enum {
    U_MODEL, U_NORMAL_MATRIX, U_VIEW_PROJ, U_CAMERA, U_BASE_COLOR, U_METALLIC, U_ROUGHNESS, U_EMISSIVE,
    U_NORMAL_SCALE, U_OCCLUSION_STRENGTH, U_ALPHA_CUTOFF, U_UV_BASE, U_UV_MR, U_UV_NORMAL, U_UV_OCCLUSION,
    U_UV_EMISSIVE, U_LIGHT_COUNT, U_DEBUG_GREY, U_F0, U_FA, U_FALPHA, U_FTINT, U_FT, U_IOR, U_EXTINCTION,
    U_LUT_SIZE, U_PROBE_POSITION, U_PROBE_FAR, U_PROBE_SIZE, U_PROBE_LEVELS, U_BOX_MIN, U_BOX_MAX, U_LINEAR_MIN,
    U_LINEAR_MAX, U_SECANT_STEPS, U_SEARCH_OPTIONS, U_SPECULAR_LEVELS, U_DEBUG_MAX_READS, U_EXPOSURE, U_ORIGIN,
    U_SCALE, U_LENGTH, U_CLUSTER_LOD, U_CLUSTER_MODE, U_DFG_SIZE, U_VPL_COUNT, U_VPL_CLAMP, U_VPL_TAU,
    U_VPL_FRESNEL, U_VPL_F0, U_VPL_FA, U_VPL_FB, U_DRAW_INDEX, U_UV_XFORM, U_PROBE_LOD, U_COUNT
};

/* Texture units (injected as BN_UNIT_<name>: the shaders' layout(binding)).
 * The surface programs' units, then those of the present and text passes
 * (programs of their own: they reuse units 0 and 1). */
typedef enum rt_unit {
    T_BASE = 0,                 /* BN_UNIT_BASE_COLOR */
    T_MR = 1,                   /* BN_UNIT_METALLIC_ROUGHNESS */
    T_NORMAL = 2,               /* BN_UNIT_NORMAL */
    T_OCCLUSION = 3,            /* BN_UNIT_OCCLUSION */
    T_EMISSIVE = 4,             /* BN_UNIT_EMISSIVE */
    T_LUT = 5,                  /* BN_UNIT_LUT */
    T_RADIANCE = 6,             /* BN_UNIT_RADIANCE */
    T_DISTANCE = 7,             /* BN_UNIT_DISTANCE */
    T_SPECULAR = 8,             /* BN_UNIT_SPECULAR */
    T_SPECULAR_ROUGHNESS = 9,   /* BN_UNIT_SPECULAR_ROUGHNESS */
    T_RADIANCE_LAYERS = 10,     /* BN_UNIT_RADIANCE_LAYERS */
    T_DISTANCE_LAYERS = 11,     /* BN_UNIT_DISTANCE_LAYERS */
    T_DFG = 12,                 /* BN_UNIT_DFG */
    T_KARIS = 13,               /* BN_UNIT_KARIS */
    T_HDR = 0,                  /* BN_UNIT_HDR: present.frag's input */
    T_FONT = 0,                 /* BN_UNIT_FONT: text.frag */
    T_TEXT = 1                  /* BN_UNIT_TEXT: text.frag */
} rt_unit;
/* Storage buffer bindings: the lights (surface_lights.glsl, BN_BINDING_LIGHTS),
 * the VPL set (common_vpl.glsl's BN_VPL_*_BINDING), the VPL counters
 * (surface_vpl.glsl, BN_BINDING_VPL_STATS). */
typedef enum rt_binding { B_LIGHTS = 0, B_VPL_POSITION = 8, B_VPL_NORMAL = 9, B_VPL_FLUX = 10, B_VPL_STATS = 11 } rt_binding;
/* words per draw in the VPL stats buffer (injected: BN_VPL_STAT_WORDS) */
enum { RT_VPL_STAT_WORDS = 6 };

/* What a draw computes under the frame's settings (prepare). */
typedef struct rt_plan {
    bn_rt_path path;     /* METAL: the probe term */
    int define_path;     /* the GLOSSY_PATH_* compiled (bn_rt_path; NONE compiles MIRROR) */
    int face, lod;       /* CLUSTERS: the level's face size and index */
    bn_vpl_mode vpl;       /* OFF or the mode run */
    int diffuse_only;    /* the VPLs light the diffuse lobe only */
    int dielectric;      /* METAL: metallic can be < 1 */
    int probe_diffuse;   /* the probe's diffuse irradiance, no VPL term: a dynamic non-metal with a
                            probe, or a metal's dielectric texels where no VPL term lights them */
    int diffuse_lod;     /* probe_diffuse: the level with RT_PROBE_DIFFUSE_FACE^2 texels a face */
    GLuint dfg;          /* PREFILTERED: the material's E_F table */
} rt_plan;

typedef struct rt_program {
    char *key;   /* vert|frag|define|define... */
    char *name;  /* frag without ".frag" + the permutation defines */
    GLuint prog;
    GLint loc[U_COUNT];
} rt_program;

/* A blended draw and its sort key (view z of its bounds' centre). */
typedef struct rt_blend_key {
    double depth;
    int draw;
} rt_blend_key;

struct bn_rt_frames {
    bn_rt_context *ctx;
    const bn_gl *gl;
    bn_rt_log_fn log;
    void *log_user;
    rt_program *progs;
    int prog_count, prog_cap;
    int built;
    GLuint fbo, color, depth;
    int w, h;
    GLuint vao_empty;
    GLuint lights_buf;
    size_t lights_cap;
    GLuint font_tex, text_tex;
    bn_rt_draw_stats *stats;
    GLuint *queries;
    int stats_cap;
    double *world;
    int world_cap;
    rt_blend_key *blend;       /* the blended draws of a frame, with their sort keys */
    int blend_cap;
    /* the programs and plans of the last frame's draws, valid while the
     * asset and the permutation settings stay the same */
    int *draw_prog;
    rt_plan *plan;
    double *world_rest;        /* the default pose (posed draws of static nodes) */
    double *weights;           /* a posed draw's animated morph weights */
    int weights_cap;
    unsigned long cache_asset; /* its serial */
    int cache_key[8], cache_valid;
    GLuint karis_tex;          /* Karis' scale / bias table (RG32F), for dielectric lobes */
    GLuint vpl_stats_buf;      /* RT_VPL_STAT_WORDS uints per draw (count_vpl) */
    int vpl_stats_cap;
};

/* The frame desc with its defaults applied. */
typedef struct frame {
    const bn_rt_frame_desc *d;
    int w, h;
    bn_rt_method method;
    bn_rt_fresnel fresnel;
    bn_rt_debug debug;
    int linear, linear_min, secant, options;
    bn_rt_glossy glossy;
    int cluster_face, cluster_mode;
    bn_vpl_mode vpl, vpl_static;
    float vpl_tau;
    int vpl_count, count_vpl;
    double exposure;
    float view_proj[16];
    float camera[3];
    double view[16];
} frame;

/* ---- programs (rt_render_program.c) ---- */

enum { RT_MAX_DEFINES = 64 };
typedef struct rt_defines {
    char buf[RT_MAX_DEFINES][72];
    const char *ptr[RT_MAX_DEFINES];
    int n;
    int nconst; /* the first nconst are the C twins' constants and the units (left out of program labels) */
} rt_defines;

/* Empty, then the constants every program gets: the C twins' values and
 * the texture units and buffer bindings. */
void rt_defines_init(rt_defines *d);
/* The program of vert + frag with the defines, from the cache or built
 * (r->built counts the builds); *out indexes r->progs. */
bn_result rt_frames_get_program(bn_rt_frames *r, const char *vert, const char *frag, const rt_defines *d, int *out,
                                bn_error *err);
/* The Fresnel model a metal draw evaluates under the frame's mode. */
bn_fresnel_kind rt_draw_fresnel(const rt_material *m, bn_rt_fresnel mode);
/* The probe method a metal draw uses. */
bn_rt_method rt_draw_method(const rt_probe *p, bn_rt_method m);
/* The VPL modes that trace shadow rays (they need a probe's distance impostor). */
int rt_vpl_tests(bn_vpl_mode v);
/* The draw's plan under the frame's settings, and its program. */
void rt_draw_plan(const bn_rt_asset *a, const rt_draw *dr, const frame *f, rt_plan *pl);
bn_result rt_draw_program(bn_rt_frames *r, const bn_rt_asset *a, const rt_draw *dr, const rt_plan *pl,
                          const frame *f, int *out, bn_error *err);

/* ---- uniforms (a location of -1 is skipped) ---- */

static inline void set3(const bn_gl *gl, GLint loc, const float *v)
{
    if (loc >= 0)
        gl->Uniform3f(loc, v[0], v[1], v[2]);
}
static inline void set1f(const bn_gl *gl, GLint loc, float v)
{
    if (loc >= 0)
        gl->Uniform1f(loc, v);
}
static inline void set1i(const bn_gl *gl, GLint loc, int v)
{
    if (loc >= 0)
        gl->Uniform1i(loc, v);
}

#ifdef __cplusplus
}
#endif
#endif
