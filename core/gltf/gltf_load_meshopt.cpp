/* gltf_load_meshopt.cpp: EXT_meshopt_compression decoded before tinygltf
 * sees the document (load step 2; docs/ecosystem.md §7.1). Each bufferView carrying the extension is
 * decoded with libmeshoptimizer from its compressed source range into the
 * bytes of its own (fallback) buffer, which the rest of the load then reads
 * as plain data:
 *  - a fallback buffer without data (no uri; `"fallback": true`, or only
 *    meshopt bufferViews on it) is allocated zero-filled at its declared
 *    byteLength, and every view on it is decoded into it;
 *  - a fallback buffer with real data is overwritten by the decoded bytes
 *    (the decoded data is preferred; both should be equal).
 * Every declared size is checked before anything is allocated, and the
 * arguments libmeshoptimizer asserts on (vertex size, index size, index
 * count) are checked first: a bad file is an error, never an abort. */
#include <climits>
#include <cstring>
#include <string>
#include <vector>

#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include "bn/bn_checked.h"
#include "gltf_doc.hpp"
#include "gltf_load.hpp"

namespace bn_gltf_internal {

namespace {

using json = nlohmann::json;

const json *member(const json &o, const char *k)
{
    if (!o.is_object())
        return nullptr;
    auto it = o.find(k);
    return it == o.end() ? nullptr : &*it;
}

/* A non-negative integer member (absent: def when def >= 0, else Fail). */
unsigned long long uint_member(const json &o, const char *k, long long def, const std::string &where)
{
    const json *v = member(o, k);
    if (!v) {
        if (def < 0)
            fail(BN_ERR_INVALID, where + "/" + k + ": missing");
        return static_cast<unsigned long long>(def);
    }
    if (v->is_number_unsigned())
        return v->get<unsigned long long>();
    if (v->is_number_integer() && v->get<long long>() >= 0)
        return static_cast<unsigned long long>(v->get<long long>());
    fail(BN_ERR_INVALID, where + "/" + k + ": not a non-negative integer");
}

const json *meshopt_ext(const json &o)
{
    const json *e = member(o, "extensions");
    return e ? member(*e, kMeshopt) : nullptr;
}

} // namespace

bool is_meshopt_fallback_buffer(const json &root, size_t buffer)
{
    const json *bufs = member(root, "buffers");
    if (!bufs || !bufs->is_array() || buffer >= bufs->size())
        return false;
    if (const json *e = meshopt_ext((*bufs)[buffer])) {
        const json *f = member(*e, "fallback");
        if (f && f->is_boolean() && f->get<bool>())
            return true;
    }
    /* without the flag: every bufferView on the buffer is a meshopt one */
    const json *views = member(root, "bufferViews");
    if (!views || !views->is_array())
        return false;
    size_t on = 0;
    for (const json &v : *views) {
        const json *b = member(v, "buffer");
        if (!b || !b->is_number_integer() || b->get<long long>() != static_cast<long long>(buffer))
            continue;
        if (!meshopt_ext(v))
            return false;
        on++;
    }
    return on > 0;
}

void decode_meshopt(const json &root, const std::vector<std::string> &buf_token, LoadCtx *ctx,
                    const bn_gltf_doc *doc, std::vector<char> *view_meshopt)
{
    const json *views = member(root, "bufferViews");
    if (!views || !views->is_array())
        return;
    view_meshopt->assign(views->size(), 0);
    struct Decoded {
        size_t target_buffer, target_offset;
        std::vector<unsigned char> bytes;
    };
    std::vector<Decoded> out;
    for (size_t i = 0; i < views->size(); i++) {
        const json &v = (*views)[i];
        const json *e = meshopt_ext(v);
        if (!e)
            continue;
        const std::string where = doc->name + ": /bufferViews/" + num(i) + "/extensions/" + kMeshopt;
        if (!e->is_object())
            fail(BN_ERR_INVALID, where + ": not an object");
        /* the parent view: where the decoded bytes go */
        const std::string pw = doc->name + ": /bufferViews/" + num(i);
        const unsigned long long pbuf = uint_member(v, "buffer", -1, pw);
        const unsigned long long poff = uint_member(v, "byteOffset", 0, pw);
        const unsigned long long plen = uint_member(v, "byteLength", -1, pw);
        if (pbuf >= buf_token.size())
            fail(BN_ERR_INVALID, pw + "/buffer: " + num(size_t(pbuf)) + " out of range");
        /* the compressed source */
        const unsigned long long sbuf = uint_member(*e, "buffer", -1, where);
        const unsigned long long soff = uint_member(*e, "byteOffset", 0, where);
        const unsigned long long slen = uint_member(*e, "byteLength", -1, where);
        const unsigned long long stride = uint_member(*e, "byteStride", -1, where);
        const unsigned long long count = uint_member(*e, "count", -1, where);
        const json *mj = member(*e, "mode");
        if (!mj || !mj->is_string())
            fail(BN_ERR_INVALID, where + "/mode: missing or not a string");
        const std::string mode = mj->get<std::string>();
        std::string filter = "NONE";
        if (const json *fj = member(*e, "filter")) {
            if (!fj->is_string())
                fail(BN_ERR_INVALID, where + "/filter: not a string");
            filter = fj->get<std::string>();
        }
        if (mode != "ATTRIBUTES" && mode != "TRIANGLES" && mode != "INDICES")
            fail(BN_ERR_INVALID, where + "/mode: \"" + mode + "\" is not ATTRIBUTES, TRIANGLES or INDICES");
        if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" && filter != "EXPONENTIAL")
            fail(BN_ERR_INVALID, where + "/filter: \"" + filter + "\" is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
        if (mode == "ATTRIBUTES") {
            if (stride == 0 || stride > 256 || stride % 4 != 0)
                fail(BN_ERR_INVALID, where + "/byteStride: " + num(size_t(stride)) +
                                         " (ATTRIBUTES needs a multiple of 4 in 4..256)");
        } else {
            if (stride != 2 && stride != 4)
                fail(BN_ERR_INVALID, where + "/byteStride: " + num(size_t(stride)) + " (" + mode + " needs 2 or 4)");
            if (filter != "NONE")
                fail(BN_ERR_INVALID, where + "/filter: " + filter + " applies to ATTRIBUTES only");
            if (mode == "TRIANGLES" && count % 3 != 0)
                fail(BN_ERR_INVALID, where + "/count: " + num(size_t(count)) + " is not a multiple of 3 (TRIANGLES)");
        }
        if (filter == "OCTAHEDRAL" && stride != 4 && stride != 8)
            fail(BN_ERR_INVALID, where + "/byteStride: OCTAHEDRAL needs 4 or 8, not " + num(size_t(stride)));
        if (filter == "QUATERNION" && stride != 8)
            fail(BN_ERR_INVALID, where + "/byteStride: QUATERNION needs 8, not " + num(size_t(stride)));
        /* sizes: count * stride fits the parent view, which lies in its buffer (checked
         * by the caller against the buffer's declared byteLength, itself bounded by the
         * file budget), so the allocation below is bounded by that budget */
        size_t size;
        if (count > SIZE_MAX || !bn_size_mul(size_t(count), size_t(stride), &size))
            fail(BN_ERR_OVERFLOW, where + ": count * byteStride overflows");
        if (size > plen)
            fail(BN_ERR_INVALID, where + ": count * byteStride = " + num(size) + " exceeds the bufferView's byteLength " +
                                     num(size_t(plen)));
        auto tit = ctx->res.find(buf_token[size_t(pbuf)]);
        if (tit == ctx->res.end() || poff > tit->second.bytes.size() ||
            plen > tit->second.bytes.size() - size_t(poff))
            fail(BN_ERR_INVALID, pw + ": byteOffset + byteLength exceeds buffer " + num(size_t(pbuf)));
        if (size > doc->max_file_bytes)
            fail(BN_ERR_INVALID, where + ": decoded size " + num(size) + " over the limit of " +
                                     num(doc->max_file_bytes));
        if (sbuf >= buf_token.size())
            fail(BN_ERR_INVALID, where + "/buffer: " + num(size_t(sbuf)) + " out of range");
        auto sit = ctx->res.find(buf_token[size_t(sbuf)]);
        if (sit == ctx->res.end() || soff > sit->second.bytes.size() ||
            slen > sit->second.bytes.size() - size_t(soff))
            fail(BN_ERR_INVALID, where + ": byteOffset + byteLength (" + num(size_t(soff)) + " + " +
                                     num(size_t(slen)) + ") exceeds buffer " + num(size_t(sbuf)));
        doc->take(size, where + "/count", "an EXT_meshopt_compression bufferView decoded (count x byteStride)");
        Decoded d;
        d.target_buffer = size_t(pbuf);
        d.target_offset = size_t(poff);
        d.bytes.assign(size, 0);
        const unsigned char *src = sit->second.bytes.data() + soff;
        int rc = 0;
        if (count > 0) {
            if (mode == "ATTRIBUTES")
                rc = meshopt_decodeVertexBuffer(d.bytes.data(), size_t(count), size_t(stride), src, size_t(slen));
            else if (mode == "TRIANGLES")
                rc = meshopt_decodeIndexBuffer(d.bytes.data(), size_t(count), size_t(stride), src, size_t(slen));
            else
                rc = meshopt_decodeIndexSequence(d.bytes.data(), size_t(count), size_t(stride), src, size_t(slen));
        }
        if (rc != 0)
            fail(BN_ERR_PARSE, where + ": " + mode + " decode failed (libmeshoptimizer error " + num(rc) + ")");
        /* the filters work in place on the decoded elements (std::vector's storage is
         * suitably aligned for the 16/32-bit access they make) */
        if (count > 0) {
            if (filter == "OCTAHEDRAL")
                meshopt_decodeFilterOct(d.bytes.data(), size_t(count), size_t(stride));
            else if (filter == "QUATERNION")
                meshopt_decodeFilterQuat(d.bytes.data(), size_t(count), size_t(stride));
            else if (filter == "EXPONENTIAL")
                meshopt_decodeFilterExp(d.bytes.data(), size_t(count), size_t(stride));
        }
        (*view_meshopt)[i] = 1;
        out.push_back(std::move(d));
    }
    /* written only after every view decoded: a source range may lie in a
     * buffer that is also a target */
    for (Decoded &d : out) {
        if (d.bytes.empty()) /* a view of count 0: nothing to write (memcpy of NULL is undefined) */
            continue;
        std::vector<unsigned char> &b = ctx->res[buf_token[d.target_buffer]].bytes;
        std::memcpy(b.data() + d.target_offset, d.bytes.data(), d.bytes.size());
    }
}

} // namespace bn_gltf_internal
