/* gltf_load.hpp: the steps of a load (bn_gltf_load, bn_gltf_load_memory in
 * gltf_load.cpp), each in its own file: the resources handed to tinygltf
 * (gltf_load_resources.cpp), the JSON prepared for tinygltf
 * (gltf_load_prepare.cpp), the checks after tinygltf (gltf_load_check.cpp)
 * and the C views (gltf_view.cpp). */
#ifndef BN_GLTF_LOAD_HPP
#define BN_GLTF_LOAD_HPP

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "gltf_doc.hpp"

namespace bn_gltf_internal {

/* gltf_load_resources.cpp: every buffer and image reaches tinygltf from
 * memory, under a token URI, through FsCallbacks. */
struct Resource {
    std::vector<unsigned char> bytes;
};

struct LoadCtx {
    const bn_gltf_doc *doc = nullptr;
    bool skip_images = false;
    std::map<std::string, Resource> res; /* token -> bytes */
    std::vector<std::pair<std::string, std::string>> token_uri; /* for messages */
    std::vector<char> image_skip; /* images the hook must leave undecoded (already reported) */
    std::string budget_error;     /* an image over the memory budget (the hook cannot fail the load) */
};

/* Hand ctx's resources to the loader (file system callbacks that serve only
 * them, never writing) and install the image hook, which never fails a load. */
void hand_resources(tinygltf::TinyGLTF *loader, LoadCtx *ctx);

/* Add the bytes of uri under token (the URI is kept, shortened, for untoken). */
void add_resource(LoadCtx *ctx, const std::string &token, const std::string &uri, std::vector<unsigned char> &&bytes);

/* s with every token replaced by its URI (for tinygltf's messages). */
std::string untoken(std::string s, const LoadCtx &ctx);

/* gltf_load_prepare.cpp: the JSON handed to tinygltf. */
struct Prepared {
    std::string text; /* JSON handed to tinygltf */
    std::vector<std::string> buffer_uri, image_uri, image_mime, image_data_mime;
    bool glb_bin_buffer0 = false;
    size_t n_buffers = 0, n_views = 0, n_images = 0;
    std::vector<char> view_meshopt; /* per bufferView: decoded from EXT_meshopt_compression */
};

/* Parse data (GLB when glb) and prepare its JSON: depth and integer range
 * checked, buffers and images read into ctx under tokens, bufferViews and
 * Draco primitives checked. Every file read is added to *inputs. */
Prepared prepare(const uint8_t *data, size_t size, bool glb, const bn_gltf_doc *doc, bool base_dir_given,
                 bool skip_images, LoadCtx *ctx, std::vector<FileId> *inputs, std::vector<std::string> *image_path,
                 std::vector<char> *image_missing);

/* gltf_load_meshopt.cpp: EXT_meshopt_compression, before tinygltf. */

/* Buffer i is an EXT_meshopt_compression fallback: its extension says
 * "fallback": true, or every bufferView on it carries the extension. */
bool is_meshopt_fallback_buffer(const nlohmann::json &root, size_t buffer);
/* Decode every bufferView carrying the extension into the bytes of its own
 * buffer (ctx's resources, by buf_token); view_meshopt[i] = 1 for each. */
void decode_meshopt(const nlohmann::json &root, const std::vector<std::string> &buf_token, LoadCtx *ctx,
                    const bn_gltf_doc *doc, std::vector<char> *view_meshopt);

/* gltf_load_check.cpp: after tinygltf. */

/* The node's KHR_lights_punctual light: -1 none, -2 not an integer. */
int node_light(const tinygltf::Node &n);
/* Every index of the model in range, the node hierarchy a forest. */
void check_references(const bn_gltf_doc *doc);
/* Confirm every Draco primitive decoded and repair its buffer views. */
void finish_draco(bn_gltf_doc *doc);

/* gltf_pose.cpp: every FLOAT accessor finite, every primitive's attribute
 * counts equal and its indices below its vertex count. */
void check_geometry(const bn_gltf_doc *doc);

/* gltf_view.cpp: the plain C views of bn_gltf.h. */
void build_views(bn_gltf_doc *doc);
/* The world-space copies of meshes: each node of a scene that places a mesh
 * (times its EXT_mesh_gpu_instancing count) declares the mesh's accessor
 * bytes again (gltf_load_check.cpp; docs/conventions.md "Memory budget"). */
void check_placed_meshes(const bn_gltf_doc *doc);

} // namespace bn_gltf_internal

#endif
