/* bn_probe_check.h: the probe-image rules (spec #probe-images, validation
 * rules 30, 32 and 33, and the distance channel a radiance chain needs), in
 * one place for the validator and the runtime loader.
 *
 * Finiteness (rule 31) is the EXR reader's (bn_exr_read_*): a chain handed
 * here holds only finite values.
 *
 * The one tolerance, rule 33: a distance d is valid when 0 < d <= far, with
 * far rounded to binary32 first (bn_probe_distance_ok). The chain stores d
 * as binary32 (FLOAT) or binary16 (HALF, read back as binary32) while `far`
 * is a JSON binary64: a writer that stores "no surface" as exactly far
 * writes (float)far, which may lie up to 2^-24 relative above the JSON
 * value. A HALF writer chooses far exactly representable in HALF (spec
 * #probe-images), so the same comparison is exact for it.
 */
#ifndef BN_PROBE_CHECK_H
#define BN_PROBE_CHECK_H

#include "bn/bn_diag.h"
#include "bn/bn_exr.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a chain must be for its probe. */
typedef struct bn_probe_chain_want {
    int size;            /* face edge of level 0 */
    int levels;          /* level count; level i has faces of max(1, size >> i) */
    int radiance;        /* 1: a radiance chain (distance channel, 0 < d <= far); 0: specular */
    double far_distance; /* the probe's far (radiance chains); <= 0: not known (an error of its
                          * own), the distance range is then not checked */
} bn_probe_chain_want;

/* Rule 33's comparison, with far rounded to binary32. */
int bn_probe_distance_ok(float d, double far_distance);

/* Called once per kind of fault found, with the rule's diagnostic id
 * (PROBE_IMAGE_SIZE, RESOURCE_NOT_EXR for a missing distance channel,
 * PROBE_RADIANCE_NEGATIVE, PROBE_DISTANCE_INVALID) and a message that
 * names the level and texel. */
typedef void (*bn_probe_fault_fn)(void *user, bn_diag_id id, const char *msg);

/* Check chain c against w. Each kind of fault is reported once (its first
 * occurrence), in the order: level count / level sizes, distance channel,
 * negative radiance, distance range; the texels are scanned over the
 * chain's own levels even when the sizes do not match. first_only: stop at
 * the first fault. Returns the number of faults reported (0: valid). fn may
 * be NULL. */
int bn_probe_chain_check(const bn_cube_chain *c, const bn_probe_chain_want *w, int first_only, bn_probe_fault_fn fn,
                         void *user);

#ifdef __cplusplus
}
#endif
#endif
