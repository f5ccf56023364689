/* reference.h: the reference renderer's internal data (bn_reference.h is the
 * API). reference.c opens a scene (the scene layer's level, VPL light paths
 * and radiance evaluator, as the baker runs them; the dynamic meshes, the
 * metals, the light tables) and builds a frame's Embree scene;
 * reference_trace.c is the path tracer. */
#ifndef REFERENCE_H
#define REFERENCE_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_fresnel_fit.h"
#include "bn/bn_reference.h"
#include "scn/scn.h"

/* How a dynamic material scatters. */
typedef enum ref_kind { REF_DIFFUSE = 0, REF_METAL = 1 } ref_kind;

typedef enum ref_fresnel { REF_F_TABLE = 0, REF_F_ONE, REF_F_SCHLICK } ref_fresnel;

typedef struct ref_material {
    ref_kind kind;           /* REF_METAL: metallicFactor > 0 (per texel: metal with probability m) */
    ref_fresnel fresnel;
    int spectral;            /* the table is the spectral truth of a measured metal */
    int samples;             /* REF_F_TABLE: F[c][i] at mu = i / (samples - 1) */
    double *F[3];
    double f0[3];            /* REF_F_SCHLICK */
} ref_material;

/* A skinned or morphed primitive of one instance of a dynamic node: posed
 * per frame (bn_gltf_pose_primitive with the frame's node matrices and morph
 * weights); its triangles first .. first + count - 1 of the soup. */
typedef struct ref_posed {
    int node, prim;
    size_t instance;         /* the instance of the node (0 .. instance_count - 1) */
    size_t first, count;
    uint32_t *corner;        /* count x 3 vertex indices */
    size_t vertices;         /* the POSITION accessor's count */
    int normals;             /* 1: the primitive has normals matching its positions */
} ref_posed;

/* The dynamic meshes as a triangle soup in their nodes' local frames (one
 * copy per instance of an instanced node). */
typedef struct ref_dynamic {
    size_t tri_count;
    float *position;         /* tri_count x 9, local (posed triangles: unused) */
    float *normal;           /* tri_count x 9, local (0: none, flat normals) */
    float *uv[BN_GLTF_MAX_TEXCOORD]; /* TEXCOORD_n, tri_count x 6 (uv[0] always, uv[n] when a material reads set n) */
    unsigned uv_mask;
    int32_t *material;       /* tri_count: scene material index (scene.materials) */
    int32_t *node;           /* tri_count: the glTF node */
    int32_t *instance;       /* tri_count: the node's instance */
    int32_t *posed;          /* tri_count: index into posed_list, -1 for a rigid triangle */
    uint8_t *flat;           /* tri_count: 1 when the primitive had no normals */
    ref_posed *posed_list;
    size_t posed_count;
} ref_dynamic;

/* One frame's world-space dynamic triangles and the Embree scene of static + dynamic. */
typedef struct ref_frame {
    float *position, *normal; /* tri_count x 9, world */
    void *rtc_scene;
    double eps_scene;        /* ray offset scale of the frame's geometry */
} ref_frame;

/* The bake's settings that rebuild its static radiance (the file's "bake"
 * settings, else the defaults). */
typedef struct ref_settings {
    unsigned long seed;
    long vpl_paths;
    int vpl_depth, vpl_bake;
    double vpl_clamp, vpl_threshold;
    bn_vpl_mode visibility;
    double sky_scale;
    int default_material;
    double default_base_color[3], default_metallic, default_roughness;
} ref_settings;

struct bn_ref_scene {
    ref_settings set;
    scn_level level;
    scn_vpls vpls;           /* the bounce set L_s evaluates */
    scn_radiance *rad;
    int threads;
    int bake_settings;
    ref_dynamic dyn;
    ref_material *mat;       /* per scene material (scene.materials) */
    size_t mat_count;
    int metal_materials, spectral_metals;
    double *world_rest;      /* node_count x 16, the rest pose (column-major) */
    /* per instance (level.instance_first[node] + i): TRS_i of EXT_mesh_gpu_instancing
     * (identity for a node without it); the frame's instance world = world(node) x TRS_i */
    bn_mat4d *inst_local;
    /* emitters: p_t of every static triangle (0: not an emitter) and its area */
    double *emit_pdf;
    /* sky sampling: an equal-area table (phi x y) of luminance, mixed with uniform */
    int sky_w, sky_h;
    double *sky_cdf;         /* sky_w * sky_h, normalized */
    double *sky_p;           /* the cell probabilities */
    int sky_table;           /* 0: uniform only */
    char sky_path[4096];
};

/* Frame job shared by the workers (reference_trace.c). */
typedef struct ref_job {
    const bn_ref_scene *s;
    const bn_ref_frame_desc *d;
    ref_frame fr;
    float *rgba;
    int32_t *object;
    uint8_t *metal;
    double *rays, *evals, *bad; /* per thread */
    _Atomic int rows_done;
} ref_job;

/* Trace one row (scn_parallel_for task). */
void ref_trace_row(void *user, size_t row, int thread);

/* Sky: the table's pdf of direction w (unit), and a sample. */
double ref_sky_pdf(const bn_ref_scene *s, const double w[3]);
void ref_sky_sample(const bn_ref_scene *s, double u0, double u1, double u2, double w[3], double *pdf);

#endif
