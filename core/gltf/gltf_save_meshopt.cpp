/* gltf_save_meshopt.cpp: EXT_meshopt_compression on save, with Debian's
 * libmeshoptimizer (0.18). The accessors of meshes (attributes, indices,
 * morph targets), animation samplers and skins each get a buffer view of
 * their own holding exactly their elements, which the post-pass
 * (merge_views) encodes: vertex data in mode ATTRIBUTES (filter NONE: the
 * data is written losslessly, as it came), triangle-list indices in mode
 * TRIANGLES, other indices in mode INDICES. docs/conventions.md §3 has the
 * layout rules and the codec versions. */
#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "gltf_accessor.hpp"
#include "gltf_doc.hpp"
#include "gltf_save.hpp"

namespace bn_gltf_internal {

namespace {

/* Views referenced by anything but accessors (images): those keep theirs. */
struct Use {
    bool index = false;          /* indices of some primitive */
    bool triangles = true;       /* ... of triangle-list primitives only */
    bool vertex = false;         /* a vertex attribute or morph target */
    bool other = false;          /* animation sampler or skin */
};

} // namespace

const char *meshopt_mode_name(MeshoptView::Mode m)
{
    switch (m) {
    case MeshoptView::TRIANGLES: return "TRIANGLES";
    case MeshoptView::INDICES: return "INDICES";
    default: return "ATTRIBUTES";
    }
}

void meshopt_plan(SaveCtx *ctx)
{
    const bn_gltf_doc *doc = ctx->doc;
    tinygltf::Model &S = ctx->S;
    const size_t n_doc = doc->model.accessors.size();
    std::vector<Use> use(S.accessors.size());
    auto at = [&](int a) -> Use * { return a >= 0 && size_t(a) < use.size() ? &use[size_t(a)] : nullptr; };
    std::vector<char> skip(S.accessors.size(), 0); /* accessors of primitives kept Draco-compressed */
    for (size_t mi = 0; mi < S.meshes.size(); mi++)
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            const tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            if (mi < ctx->keep_draco.size() && pi < ctx->keep_draco[mi].size() && ctx->keep_draco[mi][pi]) {
                if (p.indices >= 0 && size_t(p.indices) < skip.size())
                    skip[size_t(p.indices)] = 1;
                for (const auto &kv : p.attributes)
                    if (kv.second >= 0 && size_t(kv.second) < skip.size())
                        skip[size_t(kv.second)] = 1;
                continue;
            }
            if (Use *u = at(p.indices)) {
                u->index = true;
                if (p.mode != TINYGLTF_MODE_TRIANGLES)
                    u->triangles = false;
            }
            for (const auto &kv : p.attributes)
                if (Use *u = at(kv.second))
                    u->vertex = true;
            for (const auto &t : p.targets)
                for (const auto &kv : t)
                    if (Use *u = at(kv.second))
                        u->vertex = true;
        }
    for (const auto &an : S.animations)
        for (const auto &s : an.samplers) {
            if (Use *u = at(s.input))
                u->other = true;
            if (Use *u = at(s.output))
                u->other = true;
        }
    for (const auto &s : S.skins)
        if (Use *u = at(s.inverseBindMatrices))
            u->other = true;

    for (size_t ai = 0; ai < S.accessors.size() && ai < n_doc; ai++) {
        const Use &u = use[ai];
        tinygltf::Accessor &a = S.accessors[ai];
        if (!(u.index || u.vertex || u.other) || skip[ai] || a.count == 0 || a.bufferView < 0)
            continue;
        if (u.index && (u.vertex || u.other))
            continue; /* one accessor as indices and as data: left plain */
        const Layout l = layout_of(a, doc->name + ": /accessors/" + num(ai));
        MeshoptView mv;
        mv.count = a.count;
        std::vector<uint8_t> raw = read_raw(doc, int(ai));
        int target = 0;
        if (u.index) {
            /* index codecs take 2- or 4-byte indices */
            if (l.csize != 2 && l.csize != 4)
                continue;
            mv.stride = size_t(l.csize);
            mv.mode = u.triangles && a.count % 3 == 0 ? MeshoptView::TRIANGLES : MeshoptView::INDICES;
            target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
        } else {
            /* ATTRIBUTES: stride a multiple of 4, at most 256. A vertex
             * attribute may be padded (the view's byteStride says so); other
             * data must be tightly packed (glTF allows byteStride only for
             * vertex attributes). */
            size_t stride = (l.elem_size + 3) / 4 * 4;
            if (stride > 256 || (stride != l.elem_size && !u.vertex))
                continue;
            mv.stride = stride;
            mv.mode = MeshoptView::ATTRIBUTES;
            if (stride != l.elem_size) {
                std::vector<uint8_t> padded(a.count * stride, 0);
                for (size_t i = 0; i < a.count; i++)
                    std::memcpy(padded.data() + i * stride, raw.data() + i * l.elem_size, l.elem_size);
                raw.swap(padded);
            }
            target = u.vertex ? TINYGLTF_TARGET_ARRAY_BUFFER : 0;
        }
        const int v = ctx->add_view(std::move(raw), target);
        if (u.vertex)
            S.bufferViews[size_t(v)].byteStride = mv.stride;
        a.bufferView = v;
        a.byteOffset = 0;
        ctx->meshopt[v] = mv;
    }
}

std::vector<uint8_t> meshopt_encode(const MeshoptView &mv, const uint8_t *bytes, size_t n, const std::string &where)
{
    if (mv.stride == 0 || n != mv.stride * mv.count)
        fail(BN_ERR_INTERNAL, where + ": meshopt view of " + num(n) + " bytes is not " + num(mv.count) + " x " +
                                  num(mv.stride));
    std::vector<uint8_t> out;
    size_t len = 0;
    if (mv.mode == MeshoptView::ATTRIBUTES) {
        /* version 0: the bitstream EXT_meshopt_compression specifies (header 0xa0) */
        meshopt_encodeVertexVersion(0);
        out.resize(meshopt_encodeVertexBufferBound(mv.count, mv.stride));
        len = meshopt_encodeVertexBuffer(out.data(), out.size(), bytes, mv.count, mv.stride);
    } else {
        std::vector<unsigned int> idx(mv.count);
        size_t max_index = 0;
        for (size_t i = 0; i < mv.count; i++) {
            const uint8_t *p = bytes + i * mv.stride;
            idx[i] = mv.stride == 2 ? unsigned(p[0] | (p[1] << 8)) : rd32(p);
            max_index = std::max(max_index, size_t(idx[i]));
        }
        /* version 1: headers 0xe1 (TRIANGLES) and 0xd1 (INDICES), as the extension specifies */
        meshopt_encodeIndexVersion(1);
        if (mv.mode == MeshoptView::TRIANGLES) {
            out.resize(meshopt_encodeIndexBufferBound(mv.count, max_index + 1));
            len = meshopt_encodeIndexBuffer(out.data(), out.size(), idx.data(), mv.count);
        } else {
            out.resize(meshopt_encodeIndexSequenceBound(mv.count, max_index + 1));
            len = meshopt_encodeIndexSequence(out.data(), out.size(), idx.data(), mv.count);
        }
    }
    if (len == 0)
        fail(BN_ERR_INTERNAL, where + ": meshopt could not encode the view");
    out.resize(len);
    return out;
}

} // namespace bn_gltf_internal
