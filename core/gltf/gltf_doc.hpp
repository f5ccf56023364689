/* gltf_doc.hpp: the glTF shim's internal header (C++17, not installed): the
 * document behind bn_gltf.h's opaque bn_gltf_doc and the helpers that more
 * than one part of the shim uses. README.md in this folder says which file
 * holds which part.
 *
 * Why a shim: bn_gltf.h is a C API over tinygltf 2.7.0 (implementation
 * compiled in tinygltf_impl.cpp) and Draco, and tinygltf 2.7.0 alone is not
 * safe or not faithful enough (docs/ecosystem.md §2 has the details).
 *
 * Load pipeline:
 *  1. GLB container parsed and checked here (chunk bounds, truncation).
 *  2. The JSON is parsed once with nlohmann to prepare it for tinygltf:
 *     - nesting depth bounded (tinygltf converts extensions recursively);
 *     - integers used as indices must fit in int (tinygltf casts them);
 *     - every buffer and image URI is resolved with bn_uri (no escape unless
 *       allowed, data: URIs decoded with a size bound) and its bytes handed
 *       to tinygltf through FsCallbacks under a neutral token URI, so
 *       tinygltf never touches the file system or decodes data: URIs itself;
 *       the GLB BIN chunk goes the same way;
 *     - asset.version / minVersion: major version 2;
 *     - EXT_meshopt_compression bufferViews decoded into their fallback
 *       buffers (gltf_load_meshopt.cpp);
 *     - bufferViews are checked against their buffers (tinygltf reads image
 *       bytes from a bufferView without a bounds check);
 *     - each KHR_draco_mesh_compression primitive is checked and decoded once
 *       (tinygltf indexes bufferViews/accessors unchecked, does not null-check
 *       GetAttributeByUniqueId, copies up to 4 components into a fixed array
 *       and ignores a decode failure).
 *  3. tinygltf parses the prepared JSON (SetStoreOriginalJSONForExtrasAndExtensions
 *     keeps each "extensions" member as text); images go through our loader
 *     hook, which never fails a load.
 *  4. Afterwards: original URIs restored, every Draco primitive confirmed
 *     decoded, the decoded buffer views repaired (tinygltf swaps their
 *     targets and copies Draco's byte offset/stride), all indices checked,
 *     and the plain C views built (gltf_view.cpp, with the extensions they
 *     interpret); extensionsRequired checked against the extension table.
 * Save pipeline: a copy of the model gets the edit, then tinygltf serializes
 * it to JSON text; a post-pass (nlohmann) restores the raw extension/extras
 * JSON that tinygltf's Value lost, maintains extensionsUsed/Required,
 * compacts and merges all buffer views into one buffer, and writes .gltf +
 * .bin (+ copied images) or one .glb, each through bn_atomic.
 *
 * Every extern "C" function is one try block (guard below: std::bad_alloc ->
 * BN_ERR_OUT_OF_MEMORY, anything else -> BN_ERR_INTERNAL). The library never
 * prints: warnings go to bn_gltf_load_options.warn.
 *
 * tinygltf's implementation is compiled only in tinygltf_impl.cpp; every
 * other file includes tiny_gltf.h for the declarations alone.
 */
#ifndef BN_GLTF_DOC_HPP
#define BN_GLTF_DOC_HPP

#include <sys/types.h>

#include <climits>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "bn/bn_budget.h"
#include "bn/bn_gltf.h"
#include "bn/bn_uri.h"

namespace bn_gltf_internal {

inline constexpr const char *kExtName = "BURNISH_metals";
inline constexpr const char *kDraco = "KHR_draco_mesh_compression";
inline constexpr const char *kMeshopt = "EXT_meshopt_compression";

/* tinygltf takes the JSON length as unsigned int and image sizes as int, so
 * no single file or resource may exceed INT_MAX bytes (2 GiB - 1). */
inline constexpr size_t kHardMaxBytes = static_cast<size_t>(INT_MAX);

/* OpenEXR's magic number (76 2F 31 01). */
inline constexpr uint8_t kExrMagic[4] = {0x76, 0x2F, 0x31, 0x01};

/* A failure inside a C++ body, turned into a bn_result at the C boundary. */
struct Fail {
    bn_result code;
    std::string msg;
};

[[noreturn]] inline void fail(bn_result code, const std::string &msg) { throw Fail{code, msg}; }

/* T * R * S (column-major) from glTF's translation, rotation quaternion
 * (x, y, z, w) and scale (gltf_pose.cpp). */
void trs_matrix(const double t[3], const double q[4], const double s[3], double out[16]);

template <class F> bn_result guard(bn_error *err, F &&body)
{
    try {
        return body();
    } catch (const Fail &f) {
        return bn_error_set(err, f.code, "%s", f.msg.c_str());
    } catch (const std::bad_alloc &) {
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    } catch (const std::exception &e) {
        return bn_error_set(err, BN_ERR_INTERNAL, "internal error: %s", e.what());
    } catch (...) {
        return bn_error_set(err, BN_ERR_INTERNAL, "internal error (unknown exception)");
    }
}

inline std::string num(size_t v) { return std::to_string(v); }
inline std::string num(long long v) { return std::to_string(v); }
inline std::string num(int v) { return std::to_string(v); }

/* JSON pointer token escaping (RFC 6901). */
std::string ptr_token(const std::string &k);

inline std::string prim_ptr(size_t m, size_t p) { return "/meshes/" + num(m) + "/primitives/" + num(p); }

std::string path_dirname(const std::string &p);

struct FileId {
    dev_t dev;
    ino_t ino;
    bool operator==(const FileId &o) const { return dev == o.dev && ino == o.ino; }
};

bool file_id(const std::string &path, FileId *id);

/* Read a whole regular file, refusing more than max bytes (bn_fs.h: never
 * blocks, refuses FIFOs, devices and directories). With a folder (and
 * allow_outside false) the file's real path must lie inside the folder's. */
void read_file(const std::string &path, size_t max, std::vector<unsigned char> *out, FileId *id,
               const std::string &what, const char *folder = nullptr, bool allow_outside = false);

/* The bytes of a data: URI, at most max of them; its media type into *mime
 * when mime is not null. A failure is reported as where + "/uri: ...". */
std::vector<unsigned char> data_uri_bytes(const std::string &uri, size_t max, std::string *mime,
                                          const std::string &where);

inline uint32_t rd32(const uint8_t *p)
{
    return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

/* Bytes of one component of a glTF componentType, 0 for an unknown type. */
int component_size(int ct);
/* Components of a tinygltf accessor type (TINYGLTF_TYPE_*), 0 for unknown. */
int type_components(int type);

inline bool is_null_json_text(const std::string &s) { return s.empty() || s == "null"; }

} // namespace bn_gltf_internal

/* The document: the model tinygltf filled, what the load learnt about its
 * files, and the plain C views bn_gltf_get_view returns. */
struct bn_gltf_doc {
    tinygltf::Model model;
    std::string name;     /* file name for messages ("<memory>" when loaded from memory) */
    std::string base_dir; /* folder the URIs were resolved against */
    bool is_binary = false;
    bool allow_outside_uris = false;
    size_t max_file_bytes = bn_gltf_internal::kHardMaxBytes, max_data_uri_bytes = BN_DATA_URI_MAX;
    void (*warn)(void *, const char *) = nullptr;
    void *warn_user = nullptr;
    uint64_t max_memory = BN_MAX_MEMORY_DEFAULT; /* bn_budget.h */
    mutable uint64_t declared = 0;               /* the sum so far */
    std::vector<bn_gltf_internal::FileId> inputs; /* every file read: the document and its resources */
    std::vector<std::string> image_path;          /* resolved external image file, "" when data:/bufferView */
    std::vector<char> image_missing;              /* external image that could not be read at load */
    std::vector<std::vector<char>> was_draco;
    std::vector<char> view_meshopt; /* per bufferView: its bytes were decoded from EXT_meshopt_compression */
    /* EXT_mesh_gpu_instancing of each node, decoded at load (empty when the node has none):
     * 3 translation, 4 rotation (x, y, z, w), 3 scale floats per instance. */
    struct Instances {
        std::vector<float> t, r, s;
    };
    std::vector<Instances> instances;
    size_t json_buffer_views = 0; /* bufferViews in the file (tinygltf appends decoded ones) */

    /* The C views (pointers into model and the vectors below). */
    std::vector<bn_gltf_buffer> v_buffers;
    std::vector<bn_gltf_buffer_view> v_views;
    std::vector<bn_gltf_accessor> v_accessors;
    std::vector<std::vector<bn_gltf_primitive>> v_prims;
    std::vector<bn_gltf_mesh> v_meshes;
    std::vector<bn_gltf_material> v_materials;
    std::vector<bn_gltf_node> v_nodes;
    std::vector<bn_gltf_scene> v_scenes;
    std::vector<bn_gltf_light> v_lights;
    std::vector<bn_gltf_camera> v_cameras;
    std::vector<bn_gltf_image> v_images;
    std::vector<bn_gltf_sampler> v_samplers;
    std::vector<bn_gltf_texture> v_textures;
    std::vector<std::vector<bn_gltf_anim_channel>> v_channels;
    std::vector<std::vector<bn_gltf_anim_sampler>> v_asamplers;
    std::vector<bn_gltf_animation> v_animations;
    std::vector<std::vector<std::vector<bn_gltf_morph_target>>> v_targets; /* mesh, primitive, target */
    std::vector<bn_gltf_skin> v_skins;
    std::vector<std::string> tex_image_ext; /* bn_gltf_texture.image_extension storage */
    std::vector<const char *> v_used, v_required;
    bn_gltf_view view{};

    /* Add `bytes` that `where` (file: JSON pointer) declares to the budget;
     * over it, the load fails (BN_ERR_INVALID) naming where and what. */
    void take(uint64_t bytes, const std::string &where, const char *what) const
    {
        if (!bn_budget_add(&declared, bytes, max_memory)) {
            char msg[1024];
            bn_budget_message(msg, sizeof msg, where.c_str(), what, bytes, declared, max_memory);
            bn_gltf_internal::fail(BN_ERR_INVALID, msg);
        }
    }

    void warning(const std::string &msg) const
    {
        if (warn)
            warn(warn_user, (name + ": " + msg).c_str());
    }
};

#endif
