/* scn_trace.c: the static scene in Embree 3 (one triangle geometry, robust
 * build quality), closest-hit and occlusion queries. */
#include <embree3/rtcore.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scn/scn.h"

static void embree_error(void *user, enum RTCError code, const char *str)
{
    (void)code;
    bn_error *err = user;
    if (err && err->code == BN_OK)
        bn_error_set(err, BN_ERR_INTERNAL, "Embree: %s", str ? str : "error");
}

bn_result scn_trace_build(scn_scene *s, int threads, bn_error *err)
{
    char cfg[64];
    snprintf(cfg, sizeof cfg, "threads=%d", threads > 0 ? threads : 1);
    RTCDevice dev = rtcNewDevice(cfg);
    if (!dev)
        return bn_error_set(err, BN_ERR_INTERNAL, "Embree: cannot create a device (%d)", (int)rtcGetDeviceError(NULL));
    bn_error local = {0};
    rtcSetDeviceErrorFunction(dev, embree_error, &local);
    RTCScene scene = rtcNewScene(dev);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    if (s->tri_count > 0) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
        float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                           s->tri_count * 3);
        unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                s->tri_count);
        if (!v || !idx) {
            rtcReleaseGeometry(g);
            rtcReleaseScene(scene);
            rtcReleaseDevice(dev);
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "Embree: out of memory for %zu triangles", s->tri_count);
        }
        memcpy(v, s->position, s->tri_count * 9 * sizeof(float));
        for (size_t t = 0; t < s->tri_count * 3; t++)
            idx[t] = (unsigned)t;
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
    if (local.code != BN_OK) {
        rtcReleaseScene(scene);
        rtcReleaseDevice(dev);
        if (err)
            *err = local;
        return local.code;
    }
    rtcSetDeviceErrorFunction(dev, NULL, NULL);
    s->rtc_device = dev;
    s->rtc_scene = scene;
    return BN_OK;
}

void scn_trace_free(scn_scene *s)
{
    if (s->rtc_scene)
        rtcReleaseScene((RTCScene)s->rtc_scene);
    if (s->rtc_device)
        rtcReleaseDevice((RTCDevice)s->rtc_device);
    s->rtc_scene = s->rtc_device = NULL;
}

/* Embree's own bound on ray origins and directions (its ray.valid(): every
 * component within +-FLT_LARGE = 1.844e18; tnear >= 0). The loader bounds
 * world-space coordinates far below it (BN_GLTF_MAX_COORD, docs/conventions.md
 * §4), so a ray outside it is a bug upstream: it is not traced (a miss, not
 * occluded) and counted, never handed to Embree (which asserts or misbehaves). */
#define SCN_RAY_LARGE 1.844e18f
static _Atomic unsigned long g_invalid_rays;

static int ray_valid(const float org[3], const float dir[3], float tmin, float tmax)
{
    for (int k = 0; k < 3; k++)
        if (!(fabsf(org[k]) < SCN_RAY_LARGE) || !(fabsf(dir[k]) < SCN_RAY_LARGE))
            return 0;
    if (!(dir[0] != 0.0f || dir[1] != 0.0f || dir[2] != 0.0f))
        return 0;
    return tmin >= 0.0f && tmin < SCN_RAY_LARGE && tmax >= tmin; /* tmax may be +inf, not NaN */
}

unsigned long scn_trace_invalid_rays(void) { return g_invalid_rays; }

void scn_rtc_closest(void *rtc_scene, const float org[3], const float dir[3], float tmin, float tmax, scn_hit *hit,
                     unsigned *geom)
{
    hit->hit = 0;
    if (!rtc_scene)
        return;
    if (!ray_valid(org, dir, tmin, tmax)) {
        g_invalid_rays++;
        return;
    }
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    rh.ray.org_x = org[0];
    rh.ray.org_y = org[1];
    rh.ray.org_z = org[2];
    rh.ray.dir_x = dir[0];
    rh.ray.dir_y = dir[1];
    rh.ray.dir_z = dir[2];
    rh.ray.tnear = tmin;
    rh.ray.tfar = tmax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1((RTCScene)rtc_scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return;
    hit->hit = 1;
    hit->t = rh.ray.tfar;
    hit->tri = rh.hit.primID;
    hit->u = rh.hit.u;
    hit->v = rh.hit.v;
    if (geom)
        *geom = rh.hit.geomID;
}

int scn_rtc_occluded(void *rtc_scene, const float org[3], const float dir[3], float tmin, float tmax)
{
    if (!rtc_scene)
        return 0;
    if (!ray_valid(org, dir, tmin, tmax)) {
        g_invalid_rays++;
        return 0;
    }
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRay r;
    r.org_x = org[0];
    r.org_y = org[1];
    r.org_z = org[2];
    r.dir_x = dir[0];
    r.dir_y = dir[1];
    r.dir_z = dir[2];
    r.tnear = tmin;
    r.tfar = tmax;
    r.time = 0.0f;
    r.mask = 0xFFFFFFFFu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1((RTCScene)rtc_scene, &ctx, &r);
    return r.tfar < 0.0f; /* Embree sets tfar to -inf on a hit */
}

void scn_trace_closest(const scn_scene *s, const float org[3], const float dir[3], float tmin, float tmax,
                       scn_hit *hit)
{
    scn_rtc_closest(s->rtc_scene, org, dir, tmin, tmax, hit, NULL);
}

int scn_trace_occluded(const scn_scene *s, const float org[3], const float dir[3], float tmin, float tmax)
{
    return scn_rtc_occluded(s->rtc_scene, org, dir, tmin, tmax);
}
