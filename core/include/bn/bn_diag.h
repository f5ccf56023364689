/* bn_diag.h: the diagnostics of the BURNISH_metals validation rules.
 *
 * One table (BN_DIAG_LIST) generates the enum, the stable code strings, the
 * severities and the one-line descriptions. The numbers are the rule numbers
 * of spec/BURNISH_metals/README.md, "Validation rules", one to one.
 */
#ifndef BN_DIAG_H
#define BN_DIAG_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum bn_severity {
    BN_SEV_ERROR = 0, /* the glTF-Validator's numbering */
    BN_SEV_WARNING = 1,
    BN_SEV_INFO = 2,
    BN_SEV_HINT = 3
} bn_severity;

/*          number, code,                  severity,        description */
#define BN_DIAG_LIST(X)                                                                                      \
    X(1, IO_ERROR, BN_SEV_ERROR, "the file cannot be read")                                                  \
    X(2, JSON_SYNTAX, BN_SEV_ERROR, "the JSON is not valid (RFC 8259, UTF-8)")                               \
    X(3, GLB_CONTAINER, BN_SEV_ERROR, "the GLB header or chunks are malformed")                              \
    X(4, ASSET_VERSION, BN_SEV_ERROR, "asset.version is missing or not 2.x")                                 \
    X(5, UNDECLARED_EXTENSION, BN_SEV_ERROR, "BURNISH_metals is used but not listed in extensionsUsed")       \
    X(6, EXTENSION_REQUIRED, BN_SEV_ERROR, "BURNISH_metals is listed in extensionsRequired")                 \
    X(7, UNSUPPORTED_VERSION, BN_SEV_ERROR, "the extension's major version is not 1")                         \
    X(8, TYPE_MISMATCH, BN_SEV_ERROR, "a property has the wrong JSON type")                                  \
    X(9, REQUIRED_MISSING, BN_SEV_ERROR, "a required property is missing")                                   \
    X(10, VALUE_OUT_OF_RANGE, BN_SEV_ERROR, "a value is outside its allowed range")                          \
    X(11, ARRAY_LENGTH, BN_SEV_ERROR, "an array has the wrong number of items")                              \
    X(12, ENUM_VALUE, BN_SEV_ERROR, "a string is not one of its allowed values")                             \
    X(13, UNEXPECTED_PROPERTY, BN_SEV_WARNING, "a property the spec does not define")                        \
    X(14, DUPLICATE_KEY, BN_SEV_ERROR, "a JSON object repeats a member name")                                \
    X(15, ONE_OF, BN_SEV_ERROR, "a resource needs exactly one of uri and bufferView")                        \
    X(16, NON_FINITE_NUMBER, BN_SEV_ERROR, "a number overflows to infinity")                                 \
    X(17, INDEX_OUT_OF_RANGE, BN_SEV_ERROR, "an index is outside its array")                                 \
    X(18, ACCESSOR_OUT_OF_BOUNDS, BN_SEV_ERROR, "accessor or bufferView data lies beyond its storage")       \
    X(19, BUFFER_UNREADABLE, BN_SEV_ERROR, "a buffer cannot be loaded or is shorter than its byteLength")    \
    X(20, URI_ESCAPES, BN_SEV_ERROR, "a URI leaves the asset's folder or has a scheme other than data:")     \
    X(21, NODE_HIERARCHY, BN_SEV_ERROR, "a node has two parents, or the hierarchy has a cycle")              \
    X(22, ACCESSOR_TYPE, BN_SEV_ERROR, "an accessor's type or componentType is not what the spec requires")  \
    X(23, VPL_COUNT_MISMATCH, BN_SEV_ERROR, "the virtual light accessors' counts differ or are 0")           \
    X(24, VPL_NOT_FINITE, BN_SEV_ERROR, "virtual light data is not finite")                                 \
    X(25, VPL_NEGATIVE_FLUX, BN_SEV_ERROR, "a virtual light has negative flux")                              \
    X(26, VPL_NORMAL_NOT_UNIT, BN_SEV_ERROR, "a virtual light normal is not unit length")                    \
    X(27, VPL_NOT_SORTED, BN_SEV_WARNING, "virtual lights are not sorted by decreasing flux luminance")      \
    X(28, RESOURCE_UNREADABLE, BN_SEV_ERROR, "a resource is missing or unreadable")                          \
    X(29, RESOURCE_NOT_EXR, BN_SEV_ERROR, "a resource is not an EXR in the probe layout")                    \
    X(30, PROBE_IMAGE_SIZE, BN_SEV_ERROR, "a probe image's levels or sizes do not match the probe")          \
    X(31, PROBE_IMAGE_NOT_FINITE, BN_SEV_ERROR, "a probe image holds a NaN or infinity")                     \
    X(32, PROBE_RADIANCE_NEGATIVE, BN_SEV_ERROR, "a probe image holds negative radiance")                    \
    X(33, PROBE_DISTANCE_INVALID, BN_SEV_ERROR, "a probe distance is <= 0 or > far")                         \
    X(34, PROBE_SIZE_NOT_POW2, BN_SEV_ERROR, "a probe face size is not a power of two")                      \
    X(35, PROBE_INFLUENCE_EMPTY, BN_SEV_ERROR, "a probe influence box has min > max")                        \
    X(36, SPECULAR_ROUGHNESS_ORDER, BN_SEV_ERROR, "specular roughness is not increasing within [0, 1]")      \
    X(37, PROBE_UNUSED, BN_SEV_WARNING, "no node refers to the probe")                                       \
    X(38, NONPHYSICAL_IOR, BN_SEV_ERROR, "ior <= 0 or extinction < 0")                                       \
    X(39, FRESNEL_PARAMS_MISSING, BN_SEV_ERROR, "the Fresnel model lacks a parameter it needs")              \
    X(40, FRESNEL_INCONSISTENT, BN_SEV_ERROR, "the Fresnel model disagrees with ior/extinction")             \
    X(41, UNKNOWN_METAL, BN_SEV_WARNING, "metal is not one of the 16 measured metals")                       \
    X(42, BASE_COLOR_FALLBACK, BN_SEV_WARNING, "the core baseColorFactor is not the fitted F0")              \
    X(43, METALLIC_NOT_ONE, BN_SEV_WARNING, "a material with the extension has metallicFactor != 1")         \
    X(44, NODE_PROBE_NO_MESH, BN_SEV_WARNING, "a node with a probe has no mesh in its subtree")              \
    X(45, DYNAMIC_WITHOUT_PROBE, BN_SEV_INFO, "a dynamic node with a mesh has no probe")                     \
    X(46, UNSUPPORTED_EXTENSION, BN_SEV_ERROR, "extensionsRequired lists an extension burnish cannot honour") \
    X(47, EXTENSION_NOT_INTERPRETED, BN_SEV_INFO, "extensionsUsed lists an extension burnish does not fully interpret") \
    X(48, NODE_TRANSFORM, BN_SEV_ERROR, "a node has matrix and TRS, or a rotation that is not a unit quaternion") \
    X(49, MORPH_WEIGHTS, BN_SEV_ERROR, "weights do not match the morph target count")                      \
    X(50, LIGHT_SPOT_ANGLES, BN_SEV_ERROR, "a spot light's innerConeAngle is not below its outerConeAngle")  \
    X(51, INSTANCING_INVALID, BN_SEV_ERROR, "EXT_mesh_gpu_instancing: no mesh, accessor types or counts")    \
    X(52, COMPRESSION_PARAMS, BN_SEV_ERROR, "a Draco or meshopt extension object is inconsistent")          \
    X(53, COMPRESSED_DATA_INVALID, BN_SEV_ERROR, "a Draco or meshopt payload does not decode")              \
    X(54, EXTENSION_STRIPPED, BN_SEV_WARNING, "BURNISH_metals was probably removed by a tool")              \
    X(55, INSTANCE_PROBES, BN_SEV_ERROR, "instanceProbes does not match the node's EXT_mesh_gpu_instancing") \
    X(56, LOAD_REFUSED, BN_SEV_ERROR, "the loader that bake and render use refuses the asset")              \
    X(57, COORDINATE_RANGE, BN_SEV_ERROR, "a world-space coordinate is not finite or exceeds the limit") \
    X(58, MEMORY_BUDGET, BN_SEV_ERROR, "the sizes the asset declares pass the memory budget (--max-memory)")

typedef enum bn_diag_id {
    BN_DIAG_NONE = 0,
#define BN__DIAG_ENUM(num, code, sev, desc) BN_DIAG_##code = num,
    BN_DIAG_LIST(BN__DIAG_ENUM)
#undef BN__DIAG_ENUM
    BN_DIAG_COUNT
} bn_diag_id;

/* Stable code ("UNDECLARED_EXTENSION"), severity, description of an id. */
const char *bn_diag_code(bn_diag_id id);
bn_severity bn_diag_severity(bn_diag_id id);
const char *bn_diag_description(bn_diag_id id);
/* Look an id up by its code; BN_DIAG_NONE if unknown. */
bn_diag_id bn_diag_from_code(const char *code);
const char *bn_severity_name(bn_severity s); /* "error", "warning", "info", "hint" */

/* A diagnostic as emitted by the parsers and the validator. */
typedef struct bn_diag {
    bn_diag_id id;
    char pointer[256];   /* JSON pointer, "" for the document */
    char message[384];
} bn_diag;

/* Sink for diagnostics: called once per issue. */
typedef void (*bn_diag_fn)(void *user, const bn_diag *d);

#ifdef __cplusplus
}
#endif
#endif
