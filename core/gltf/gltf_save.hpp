/* gltf_save.hpp: the steps of a save (bn_gltf_save in gltf_save.cpp, see
 * gltf_doc.hpp, save pipeline), each in its own file: the edit
 * (gltf_save_edit.cpp), the model copy and its added buffer views, Draco
 * included (gltf_save_model.cpp), EXT_meshopt_compression
 * (gltf_save_meshopt.cpp), and the post-pass on tinygltf's JSON
 * (gltf_save_json.cpp). */
#ifndef BN_GLTF_SAVE_HPP
#define BN_GLTF_SAVE_HPP

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "gltf_doc.hpp"

namespace bn_gltf_internal {

/* The bytes of one buffer of the model being written. */
struct Span {
    const uint8_t *p;
    size_t n;
};

/* One buffer view of the model that the post-pass writes with
 * EXT_meshopt_compression: its bytes are count elements of stride bytes. */
struct MeshoptView {
    enum Mode { ATTRIBUTES = 0, TRIANGLES, INDICES } mode = ATTRIBUTES;
    size_t stride = 0, count = 0;
};

/* The model being written (S, a copy of the document's), the bytes of each of
 * its buffers (the document's, then one per added bufferView) and what the
 * edit and the Draco encoding did. */
struct SaveCtx {
    const bn_gltf_doc *doc = nullptr;
    tinygltf::Model S;
    std::vector<Span> src;                /* bytes of each buffer index of S.bufferViews */
    std::deque<std::vector<uint8_t>> own; /* storage for added buffers */
    bool edited_root = false;
    std::vector<char> edited_mat, edited_node;
    bool any_burnish = false;
    int draco_encoded = 0;
    bool draco_required = false;
    int draco_kept = 0;                      /* input Draco primitives written compressed as they came */
    std::vector<std::vector<char>> keep_draco; /* [mesh][primitive]: written with its input Draco bytes */
    /* EXT_meshopt_compression: views of S to encode; fallback: real
     * uncompressed copies in the main buffer, else a placeholder buffer 1 */
    std::map<int, MeshoptView> meshopt;
    bool meshopt_fallback = false;
    size_t meshopt_placeholder_bytes = 0;    /* byteLength of the placeholder buffer (0: none) */
    /* the edit's blobs: bufferViews 0 .. n-1 of the output (bn_gltf_blob_view_index) */
    const bn_gltf_new_blob *blobs = nullptr;
    size_t blob_count = 0;

    int add_view(std::vector<uint8_t> &&bytes, int target)
    {
        own.push_back(std::move(bytes));
        src.push_back(Span{own.back().data(), own.back().size()});
        tinygltf::BufferView v;
        v.buffer = int(src.size() - 1);
        v.byteOffset = 0;
        v.byteLength = own.back().size();
        v.target = target;
        S.bufferViews.push_back(v);
        return int(S.bufferViews.size() - 1);
    }
};

/* Little-endian bytes of n 32-bit values. */
template <class T> inline std::vector<uint8_t> le_bytes(const T *v, size_t n)
{
    static_assert(sizeof(T) == 4, "32-bit values only");
    std::vector<uint8_t> out(n * 4);
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        std::memcpy(&u, &v[i], 4);
        for (int k = 0; k < 4; k++)
            out[4 * i + size_t(k)] = static_cast<uint8_t>((u >> (8 * k)) & 0xFF);
    }
    return out;
}

/* gltf_save_edit.cpp */

/* Step 1: the edit (BURNISH_metals objects, base colours, generator) applied
 * to the copy, validated before anything is written. */
void apply_edit(SaveCtx *ctx, const bn_gltf_edit *edit);
/* Step 4: the edit's new float accessors, indices accessor_count + i. */
void add_new_accessors(SaveCtx *ctx, const bn_gltf_edit *edit);

/* gltf_save_model.cpp */

/* The document's model without buffers and decoded image pixels. */
void copy_model(const tinygltf::Model &M, tinygltf::Model *S);
/* Per-component min and max of count elements of nc floats. */
void minmax_of(const float *v, size_t count, int nc, std::vector<double> *mn, std::vector<double> *mx);
/* Steps 2 and 3: sparse accessors written dense; Draco-decoded primitives
 * written as plain data with the min/max of that data. */
void dense_sparse_accessors(SaveCtx *ctx);
void plain_decoded_draco(SaveCtx *ctx);
/* Draco primitives of the input kept compressed (ctx->keep_draco): their
 * input KHR_draco_mesh_compression object and bytes are written again, the
 * accessors keep the input's min/max and get no bufferView unless fallback
 * (then the decoded data is the fallback). */
void keep_input_draco(SaveCtx *ctx, bool fallback);
/* Step 5: Draco-encode every primitive that can be (fallback: keep the
 * decoded data in plain buffer views too); primitives kept compressed from
 * the input are left as they are. */
void draco_encode_all(SaveCtx *ctx, bool fallback);

/* gltf_save_meshopt.cpp */

/* Step 5 (meshopt): every accessor of meshes, animations and skins whose
 * data the codecs take gets a view of its own, recorded in ctx->meshopt. */
void meshopt_plan(SaveCtx *ctx);
/* The EXT_meshopt_compression bytes of one planned view (vertex codec
 * version 0, index codecs version 1: the extension's bitstreams). */
std::vector<uint8_t> meshopt_encode(const MeshoptView &mv, const uint8_t *bytes, size_t n, const std::string &where);
const char *meshopt_mode_name(MeshoptView::Mode m);

/* gltf_save_json.cpp: the post-pass on the JSON tinygltf wrote. */

/* Put back the raw extensions/extras tinygltf's Value lost, and the integer
 * min/max it cast through int. */
void restore_all(nlohmann::json &J, const SaveCtx &ctx);
/* extensionsUsed/extensionsRequired as the written document needs them. */
void fix_extension_lists(nlohmann::json &J, SaveCtx *ctx);
/* All bufferViews compacted into one buffer, the edit's blobs first, the
 * planned views meshopt-encoded; returns its bytes. */
std::vector<uint8_t> merge_views(nlohmann::json &J, SaveCtx &ctx);

} // namespace bn_gltf_internal

#endif
