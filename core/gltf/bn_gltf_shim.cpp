/* bn_gltf_shim.cpp: the extern "C" glTF API of bn_gltf.h over tinygltf 2.7.0
 * (implementation compiled in tinygltf_impl.cpp) and Draco.
 *
 * Load pipeline (every step exists because tinygltf 2.7.0 alone is not safe
 * or not faithful enough; ECOSYSTEM.md section 3 has the details):
 *  1. GLB container parsed and checked here (chunk bounds, truncation).
 *  2. The JSON is parsed once with nlohmann to prepare it for tinygltf:
 *     - nesting depth bounded (tinygltf converts extensions recursively);
 *     - integers used as indices must fit in int (tinygltf casts them);
 *     - every buffer and image URI is resolved with bn_uri (no escape unless
 *       allowed, data: URIs decoded with a size bound) and its bytes handed
 *       to tinygltf through FsCallbacks under a neutral token URI, so
 *       tinygltf never touches the file system or decodes data: URIs itself;
 *       the GLB BIN chunk goes the same way;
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
 *     and the plain C views built.
 * Save pipeline: a copy of the model gets the edit, then tinygltf serializes
 * it to JSON text; a post-pass (nlohmann) restores the raw extension/extras
 * JSON that tinygltf's Value lost, maintains extensionsUsed/Required,
 * compacts and merges all buffer views into one buffer, and writes .gltf +
 * .bin (+ copied images) or one .glb, each through bn_atomic.
 *
 * Every extern "C" function is one try block (std::bad_alloc ->
 * BN_ERR_OUT_OF_MEMORY, anything else -> BN_ERR_INTERNAL). The library never
 * prints: warnings go to bn_gltf_load_options.warn.
 */
#include "bn/bn_gltf.h"

#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>
#include <tiny_gltf.h>

#include "bn/bn_atomic.h"
#include "bn/bn_checked.h"
#include "bn/bn_uri.h"
#include "bn_draco_enc.h"

namespace {

using json = nlohmann::json;
using bn_gltf_internal::DracoInput;
using bn_gltf_internal::DracoOutput;

const char *const kExtName = "BURNISH_metals";
const char *const kDraco = "KHR_draco_mesh_compression";

/* tinygltf takes the JSON length as unsigned int and image sizes as int, so
 * no single file or resource may exceed INT_MAX bytes (2 GiB - 1). */
const size_t kHardMaxBytes = static_cast<size_t>(INT_MAX);
/* Deepest JSON nesting accepted: tinygltf converts extensions and extras to
 * its Value recursively; a glTF core object is about 6 levels deep. */
const int kMaxJsonDepth = 128;

/* A failure inside a C++ body, turned into a bn_result at the C boundary. */
struct Fail {
    bn_result code;
    std::string msg;
};

[[noreturn]] void fail(bn_result code, const std::string &msg) { throw Fail{code, msg}; }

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

std::string num(size_t v) { return std::to_string(v); }
std::string num(long long v) { return std::to_string(v); }
std::string num(int v) { return std::to_string(v); }

/* JSON pointer token escaping (RFC 6901). */
std::string ptr_token(const std::string &k)
{
    std::string o;
    for (char c : k) {
        if (c == '~')
            o += "~0";
        else if (c == '/')
            o += "~1";
        else
            o += c;
    }
    return o;
}

std::string prim_ptr(size_t m, size_t p) { return "/meshes/" + num(m) + "/primitives/" + num(p); }

bool ends_with_nocase(const std::string &s, const char *suffix)
{
    const size_t n = std::strlen(suffix);
    if (s.size() < n)
        return false;
    for (size_t i = 0; i < n; i++) {
        char a = s[s.size() - n + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z')
            a = static_cast<char>(a + 32);
        if (a != b)
            return false;
    }
    return true;
}

/* Strict UTF-8 check (no overlongs, no surrogates), for strings the caller
 * gives to the writer: nlohmann refuses to serialize invalid UTF-8. */
bool valid_utf8(const char *s)
{
    const unsigned char *p = reinterpret_cast<const unsigned char *>(s);
    while (*p) {
        unsigned c = *p++;
        int n;
        unsigned cp;
        if (c < 0x80)
            continue;
        if ((c & 0xE0) == 0xC0) {
            n = 1;
            cp = c & 0x1F;
        } else if ((c & 0xF0) == 0xE0) {
            n = 2;
            cp = c & 0x0F;
        } else if ((c & 0xF8) == 0xF0) {
            n = 3;
            cp = c & 0x07;
        } else {
            return false;
        }
        for (int i = 0; i < n; i++) {
            if ((*p & 0xC0) != 0x80)
                return false;
            cp = (cp << 6) | (*p++ & 0x3F);
        }
        if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) || cp > 0x10FFFF ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
    }
    return true;
}

/* Percent-encode a relative path for a URI (keeps unreserved bytes and '/'). */
std::string pct_encode(const std::string &s)
{
    static const char hex[] = "0123456789ABCDEF";
    std::string o;
    for (unsigned char c : s) {
        if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.' ||
            c == '_' || c == '~' || c == '/') {
            o += static_cast<char>(c);
        } else {
            o += '%';
            o += hex[c >> 4];
            o += hex[c & 15];
        }
    }
    return o;
}

std::string path_basename(const std::string &p)
{
    const size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

std::string path_dirname(const std::string &p)
{
    std::vector<char> buf(p.size() + 2);
    bn_path_dirname(p.c_str(), buf.data(), buf.size());
    return std::string(buf.data());
}

struct FileId {
    dev_t dev;
    ino_t ino;
    bool operator==(const FileId &o) const { return dev == o.dev && ino == o.ino; }
};

bool file_id(const std::string &path, FileId *id)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        return false;
    id->dev = st.st_dev;
    id->ino = st.st_ino;
    return true;
}

/* Read a whole regular file, refusing more than max bytes. */
void read_file(const std::string &path, size_t max, std::vector<unsigned char> *out, FileId *id,
               const std::string &what)
{
    FILE *f = std::fopen(path.c_str(), "rb");
    if (!f)
        fail(BN_ERR_IO, what + ": cannot open " + path + ": " + std::strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        std::fclose(f);
        fail(BN_ERR_IO, what + ": " + path + " is not a regular file");
    }
    if (id) {
        id->dev = st.st_dev;
        id->ino = st.st_ino;
    }
    const unsigned long long sz = static_cast<unsigned long long>(st.st_size);
    if (sz > max) {
        std::fclose(f);
        if (sz > kHardMaxBytes)
            fail(BN_ERR_UNSUPPORTED, what + ": " + path + " is " + std::to_string(sz) +
                                         " bytes; files of 2 GiB and more are not supported (tinygltf sizes are 32-bit)");
        fail(BN_ERR_INVALID, what + ": " + path + " is " + std::to_string(sz) + " bytes, over the limit of " +
                                 num(max));
    }
    try {
        out->resize(static_cast<size_t>(sz));
    } catch (...) {
        std::fclose(f);
        throw;
    }
    const size_t got = sz ? std::fread(out->data(), 1, static_cast<size_t>(sz), f) : 0;
    const bool bad = got != sz || std::ferror(f);
    std::fclose(f);
    if (bad)
        fail(BN_ERR_IO, what + ": read error on " + path);
}

uint32_t rd32(const uint8_t *p)
{
    return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

void wr32(std::string *s, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        s->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

int component_size(int ct)
{
    switch (ct) {
    case BN_GLTF_BYTE:
    case BN_GLTF_UNSIGNED_BYTE: return 1;
    case BN_GLTF_SHORT:
    case BN_GLTF_UNSIGNED_SHORT: return 2;
    case BN_GLTF_UNSIGNED_INT:
    case BN_GLTF_FLOAT: return 4;
    default: return 0;
    }
}

int type_components(int type)
{
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
    }
}

int type_for_components(int n)
{
    switch (n) {
    case 1: return TINYGLTF_TYPE_SCALAR;
    case 2: return TINYGLTF_TYPE_VEC2;
    case 3: return TINYGLTF_TYPE_VEC3;
    default: return TINYGLTF_TYPE_VEC4;
    }
}

bool is_null_json_text(const std::string &s) { return s.empty() || s == "null"; }

} // namespace

// >>document

struct bn_gltf_doc {
    tinygltf::Model model;
    std::string name;     /* file name for messages ("<memory>" when loaded from memory) */
    std::string base_dir; /* folder the URIs were resolved against */
    bool is_binary = false;
    bool allow_outside_uris = false;
    size_t max_file_bytes = kHardMaxBytes, max_data_uri_bytes = BN_DATA_URI_MAX;
    void (*warn)(void *, const char *) = nullptr;
    void *warn_user = nullptr;
    std::vector<FileId> inputs;           /* every file read: the document and its resources */
    std::vector<std::string> image_path;  /* resolved external image file, "" when data:/bufferView */
    std::vector<char> image_missing;      /* external image that could not be read at load */
    std::vector<std::vector<char>> was_draco;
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
    std::vector<const char *> v_used, v_required;
    bn_gltf_view view{};

    void warning(const std::string &msg) const
    {
        if (warn)
            warn(warn_user, (name + ": " + msg).c_str());
    }
};

namespace {

// >>accessor reading

double read_component(const uint8_t *p, int ct)
{
    switch (ct) {
    case BN_GLTF_BYTE: return static_cast<int8_t>(p[0]);
    case BN_GLTF_UNSIGNED_BYTE: return p[0];
    case BN_GLTF_SHORT: return static_cast<int16_t>(uint16_t(p[0] | (p[1] << 8)));
    case BN_GLTF_UNSIGNED_SHORT: return uint16_t(p[0] | (p[1] << 8));
    case BN_GLTF_UNSIGNED_INT: return rd32(p);
    case BN_GLTF_FLOAT: {
        const uint32_t u = rd32(p);
        float f;
        std::memcpy(&f, &u, 4);
        return f;
    }
    default: return 0.0;
    }
}

/* glTF 2.0 "Animations / normalized integers": c / (2^(n-1) - 1) clamped at
 * -1 for signed, c / (2^n - 1) for unsigned. */
double normalize(double v, int ct)
{
    switch (ct) {
    case BN_GLTF_BYTE: return std::max(v / 127.0, -1.0);
    case BN_GLTF_UNSIGNED_BYTE: return v / 255.0;
    case BN_GLTF_SHORT: return std::max(v / 32767.0, -1.0);
    case BN_GLTF_UNSIGNED_SHORT: return v / 65535.0;
    case BN_GLTF_UNSIGNED_INT: return v / 4294967295.0;
    default: return v;
    }
}

/* Element layout of an accessor: matrix columns of 1- and 2-byte components
 * start on 4-byte boundaries (glTF 2.0 "Data Alignment"). */
struct Layout {
    int ct = 0, csize = 0, ncomp = 0, rows = 0, cols = 0;
    size_t col_stride = 0, elem_size = 0;
};

Layout layout_of(const tinygltf::Accessor &a, const std::string &where)
{
    Layout l;
    l.ct = a.componentType;
    l.csize = component_size(a.componentType);
    l.ncomp = type_components(a.type);
    if (!l.csize)
        fail(BN_ERR_INVALID, where + ": componentType " + num(a.componentType) + " is not a glTF 2.0 type");
    if (!l.ncomp)
        fail(BN_ERR_INVALID, where + ": unknown accessor type");
    if (a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3 || a.type == TINYGLTF_TYPE_MAT4) {
        l.rows = l.cols = a.type == TINYGLTF_TYPE_MAT2 ? 2 : a.type == TINYGLTF_TYPE_MAT3 ? 3 : 4;
        l.col_stride = (size_t(l.rows) * size_t(l.csize) + 3u) & ~size_t(3);
    } else {
        l.rows = l.ncomp;
        l.cols = 1;
        l.col_stride = size_t(l.rows) * size_t(l.csize);
    }
    l.elem_size = l.col_stride * size_t(l.cols);
    return l;
}

/* The bytes [off, off + need) of bufferView bv, checked against the view and
 * its buffer with overflow-checked arithmetic. */
const uint8_t *view_bytes(const tinygltf::Model &m, int bv, size_t off, size_t need, const std::string &where)
{
    if (bv < 0 || size_t(bv) >= m.bufferViews.size())
        fail(BN_ERR_INVALID, where + ": bufferView " + num(bv) + " out of range");
    const tinygltf::BufferView &v = m.bufferViews[size_t(bv)];
    if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size())
        fail(BN_ERR_INVALID, where + ": buffer " + num(v.buffer) + " out of range");
    const std::vector<unsigned char> &data = m.buffers[size_t(v.buffer)].data;
    size_t vend, end;
    if (!bn_size_add(v.byteOffset, v.byteLength, &vend) || vend > data.size())
        fail(BN_ERR_INVALID, where + ": bufferView " + num(bv) + " exceeds its buffer");
    if (!bn_size_add(off, need, &end) || end > v.byteLength)
        fail(BN_ERR_INVALID, where + ": data exceeds bufferView " + num(bv) + " (" + num(v.byteLength) + " bytes)");
    return data.data() + v.byteOffset + off;
}

/* Calls put(i, c, value) for every component c of every element i, sparse
 * substitution applied; values are the raw numbers (not normalized). */
template <class Put> void for_each_value(const bn_gltf_doc *doc, int index, Put &&put)
{
    const tinygltf::Model &m = doc->model;
    const std::string where = doc->name + ": /accessors/" + num(index);
    if (index < 0 || size_t(index) >= m.accessors.size())
        fail(BN_ERR_INVALID_ARG, doc->name + ": accessor " + num(index) + " out of range (" +
                                     num(m.accessors.size()) + " accessors)");
    const tinygltf::Accessor &a = m.accessors[size_t(index)];
    const Layout l = layout_of(a, where);
    const size_t count = a.count;
    if (count == 0)
        return;
    auto element = [&](const uint8_t *e, size_t i) {
        int c = 0;
        for (int col = 0; col < l.cols; col++)
            for (int row = 0; row < l.rows; row++, c++)
                put(i, c, read_component(e + size_t(col) * l.col_stride + size_t(row) * size_t(l.csize), l.ct));
    };
    if (a.bufferView >= 0) {
        if (size_t(a.bufferView) >= m.bufferViews.size())
            fail(BN_ERR_INVALID, where + ": bufferView out of range");
        const size_t vstride = m.bufferViews[size_t(a.bufferView)].byteStride;
        const size_t stride = vstride ? vstride : l.elem_size;
        if (stride < l.elem_size)
            fail(BN_ERR_INVALID, where + ": byteStride " + num(stride) + " is smaller than an element (" +
                                     num(l.elem_size) + " bytes)");
        size_t span;
        if (!bn_size_mul_add(stride, count - 1, l.elem_size, &span))
            fail(BN_ERR_OVERFLOW, where + ": size overflows");
        const uint8_t *base = view_bytes(m, a.bufferView, a.byteOffset, span, where);
        for (size_t i = 0; i < count; i++)
            element(base + i * stride, i);
    } else {
        for (size_t i = 0; i < count; i++)
            for (int c = 0; c < l.ncomp; c++)
                put(i, c, 0.0);
    }
    if (a.sparse.isSparse) {
        const auto &sp = a.sparse;
        if (sp.count <= 0 || size_t(sp.count) > count)
            fail(BN_ERR_INVALID, where + ": sparse.count " + num(sp.count) + " is not in 1.." + num(count));
        const int ict = sp.indices.componentType;
        const int isz = component_size(ict);
        if (ict != BN_GLTF_UNSIGNED_BYTE && ict != BN_GLTF_UNSIGNED_SHORT && ict != BN_GLTF_UNSIGNED_INT)
            fail(BN_ERR_INVALID, where + ": sparse.indices.componentType " + num(ict) + " is not an unsigned integer");
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
            fail(BN_ERR_INVALID, where + ": negative sparse byteOffset");
        const size_t s = size_t(sp.count);
        size_t ineed, vneed;
        if (!bn_size_mul(s, size_t(isz), &ineed) || !bn_size_mul(s, l.elem_size, &vneed))
            fail(BN_ERR_OVERFLOW, where + ": sparse size overflows");
        const uint8_t *ib = view_bytes(m, sp.indices.bufferView, size_t(sp.indices.byteOffset), ineed,
                                       where + "/sparse/indices");
        const uint8_t *vb = view_bytes(m, sp.values.bufferView, size_t(sp.values.byteOffset), vneed,
                                       where + "/sparse/values");
        for (size_t k = 0; k < s; k++) {
            const double di = read_component(ib + k * size_t(isz), ict);
            if (di >= double(count))
                fail(BN_ERR_INVALID, where + ": sparse index " + std::to_string(static_cast<unsigned long long>(di)) +
                                         " out of range");
            element(vb + k * l.elem_size, static_cast<size_t>(di));
        }
    }
}

size_t checked_count(const bn_gltf_doc *doc, int index, size_t cap, bool index_mode)
{
    const tinygltf::Model &m = doc->model;
    if (index < 0 || size_t(index) >= m.accessors.size())
        fail(BN_ERR_INVALID_ARG, doc->name + ": accessor " + num(index) + " out of range (" +
                                     num(m.accessors.size()) + " accessors)");
    const tinygltf::Accessor &a = m.accessors[size_t(index)];
    const std::string where = doc->name + ": /accessors/" + num(index);
    const int nc = type_components(a.type);
    if (index_mode) {
        if (a.type != TINYGLTF_TYPE_SCALAR ||
            (a.componentType != BN_GLTF_UNSIGNED_BYTE && a.componentType != BN_GLTF_UNSIGNED_SHORT &&
             a.componentType != BN_GLTF_UNSIGNED_INT))
            fail(BN_ERR_INVALID, where + ": not an index accessor (SCALAR of unsigned byte/short/int)");
    }
    size_t n;
    if (!nc || !bn_size_mul(a.count, size_t(nc), &n))
        fail(BN_ERR_OVERFLOW, where + ": count overflows");
    if (n > cap)
        fail(BN_ERR_INVALID_ARG, where + ": needs " + num(n) + " values, out_capacity is " + num(cap));
    return n;
}

void read_float_impl(const bn_gltf_doc *doc, int index, float *out, size_t cap)
{
    checked_count(doc, index, cap, false);
    const tinygltf::Accessor &a = doc->model.accessors[size_t(index)];
    const int nc = type_components(a.type);
    const int ct = a.componentType;
    const bool norm = a.normalized && ct != BN_GLTF_FLOAT;
    for_each_value(doc, index, [&](size_t i, int c, double v) {
        out[i * size_t(nc) + size_t(c)] = static_cast<float>(norm ? normalize(v, ct) : v);
    });
}

void read_index_impl(const bn_gltf_doc *doc, int index, uint32_t *out, size_t cap)
{
    checked_count(doc, index, cap, true);
    for_each_value(doc, index, [&](size_t i, int, double v) { out[i] = static_cast<uint32_t>(v); });
}

std::vector<float> read_floats(const bn_gltf_doc *doc, int index)
{
    const tinygltf::Accessor &a = doc->model.accessors.at(size_t(index));
    std::vector<float> v(a.count * size_t(type_components(a.type)));
    read_float_impl(doc, index, v.data(), v.size());
    return v;
}

/* Raw, tightly packed elements (matrix column padding kept), sparse applied:
 * used to write a sparse accessor densely with its own component type. */
std::vector<uint8_t> read_raw(const bn_gltf_doc *doc, int index)
{
    const tinygltf::Accessor &a = doc->model.accessors.at(size_t(index));
    const Layout l = layout_of(a, doc->name + ": /accessors/" + num(index));
    std::vector<uint8_t> out(a.count * l.elem_size, 0);
    for_each_value(doc, index, [&](size_t i, int c, double v) {
        const int col = c / l.rows, row = c % l.rows;
        uint8_t *p = out.data() + i * l.elem_size + size_t(col) * l.col_stride + size_t(row) * size_t(l.csize);
        switch (l.ct) {
        case BN_GLTF_BYTE: p[0] = static_cast<uint8_t>(static_cast<int8_t>(v)); break;
        case BN_GLTF_UNSIGNED_BYTE: p[0] = static_cast<uint8_t>(v); break;
        case BN_GLTF_SHORT:
        case BN_GLTF_UNSIGNED_SHORT: {
            const uint16_t u = l.ct == BN_GLTF_SHORT ? static_cast<uint16_t>(static_cast<int16_t>(v))
                                                     : static_cast<uint16_t>(v);
            p[0] = static_cast<uint8_t>(u & 0xFF);
            p[1] = static_cast<uint8_t>(u >> 8);
            break;
        }
        case BN_GLTF_UNSIGNED_INT:
        case BN_GLTF_FLOAT: {
            uint32_t u;
            if (l.ct == BN_GLTF_FLOAT) {
                const float f = static_cast<float>(v);
                std::memcpy(&u, &f, 4);
            } else {
                u = static_cast<uint32_t>(v);
            }
            for (int k = 0; k < 4; k++)
                p[k] = static_cast<uint8_t>((u >> (8 * k)) & 0xFF);
            break;
        }
        default: break;
        }
    });
    return out;
}

// >>load: resources handed to tinygltf

struct Resource {
    std::vector<unsigned char> bytes;
};

struct LoadCtx {
    const bn_gltf_doc *doc = nullptr;
    bool skip_images = false;
    std::map<std::string, Resource> res; /* token -> bytes */
    std::vector<std::pair<std::string, std::string>> token_uri; /* for messages */
    std::vector<char> image_skip; /* images the hook must leave undecoded (already reported) */
};

bool fs_exists(const std::string &path, void *user)
{
    const LoadCtx *ctx = static_cast<const LoadCtx *>(user);
    return ctx->res.count(path) != 0;
}

std::string fs_expand(const std::string &path, void *) { return path; }

bool fs_read(std::vector<unsigned char> *out, std::string *err, const std::string &path, void *user)
{
    LoadCtx *ctx = static_cast<LoadCtx *>(user);
    auto it = ctx->res.find(path);
    if (it == ctx->res.end()) {
        if (err)
            *err = "not a resource of this document";
        return false;
    }
    out->swap(it->second.bytes); /* each token is read once */
    return true;
}

bool fs_write(std::string *err, const std::string &, const std::vector<unsigned char> &, void *)
{
    if (err)
        *err = "writing through tinygltf is disabled";
    return false;
}

const uint8_t kExrMagic[4] = {0x76, 0x2F, 0x31, 0x01};

/* Image loader hook: never fails the load. EXR (magic 76 2F 31 01) and data
 * stb cannot decode stay undecoded (uri/bufferView kept) with a warning;
 * decoded images are always 8-bit RGBA. */
bool image_hook(tinygltf::Image *img, const int idx, std::string *, std::string *, int, int,
                const unsigned char *bytes, int size, void *user)
{
    LoadCtx *ctx = static_cast<LoadCtx *>(user);
    if (ctx->skip_images)
        return true;
    if (idx >= 0 && size_t(idx) < ctx->image_skip.size() && ctx->image_skip[size_t(idx)])
        return true;
    const std::string label = "image " + num(idx) + (img->name.empty() ? "" : " (\"" + img->name + "\")");
    if (size >= 4 && std::memcmp(bytes, kExrMagic, 4) == 0) {
        img->as_is = true;
        ctx->doc->warning(label + ": OpenEXR data is not decoded (kept as is)");
        return true;
    }
    int w = 0, h = 0, comp = 0;
    unsigned char *px = stbi_load_from_memory(bytes, size, &w, &h, &comp, 4);
    if (!px || w < 1 || h < 1) {
        if (px)
            stbi_image_free(px);
        const char *why = stbi_failure_reason();
        img->as_is = true;
        ctx->doc->warning(label + ": cannot decode (" + (why ? why : "unknown format") + "); kept undecoded");
        return true;
    }
    size_t n;
    if (!bn_size_mul(size_t(w), size_t(h), &n) || !bn_size_mul(n, 4, &n)) {
        stbi_image_free(px);
        ctx->doc->warning(label + ": image too large; kept undecoded");
        return true;
    }
    try {
        img->image.assign(px, px + n);
    } catch (...) {
        stbi_image_free(px);
        throw;
    }
    stbi_image_free(px);
    img->width = w;
    img->height = h;
    img->component = 4;
    img->bits = 8;
    img->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    return true;
}

// >>load: prepare the JSON for tinygltf

const json *member(const json &o, const char *k)
{
    if (!o.is_object())
        return nullptr;
    auto it = o.find(k);
    return it == o.end() ? nullptr : &*it;
}

/* Integer member of an object: absent -> false; not an integer in [lo, hi] -> Fail. */
bool int_member(const json &o, const char *k, long long lo, long long hi, long long *out, const std::string &where)
{
    const json *v = member(o, k);
    if (!v)
        return false;
    if (v->is_number_unsigned()) {
        const unsigned long long u = v->get<unsigned long long>();
        if (u > static_cast<unsigned long long>(hi) || static_cast<long long>(u) < lo)
            fail(BN_ERR_INVALID, where + "/" + k + ": " + std::to_string(u) + " out of range");
        *out = static_cast<long long>(u);
        return true;
    }
    if (v->is_number_integer()) {
        const long long s = v->get<long long>();
        if (s < lo || s > hi)
            fail(BN_ERR_INVALID, where + "/" + k + ": " + std::to_string(s) + " out of range");
        *out = s;
        return true;
    }
    fail(BN_ERR_INVALID, where + "/" + k + ": not an integer");
}

/* Depth bound, and integers that tinygltf stores in an int must fit one
 * (it casts silently). byteLength/byteOffset/count are size_t there; min/max
 * are doubles; extensions/extras are kept raw (and truncated only in Value). */
void walk_json(const json &v, const std::string &ptr, int depth, bool raw, const std::string &key, bool in_sparse,
               bool in_minmax)
{
    if (depth > kMaxJsonDepth)
        fail(BN_ERR_INVALID, ptr + ": JSON nested deeper than " + num(kMaxJsonDepth) + " levels");
    if (v.is_object()) {
        for (auto it = v.begin(); it != v.end(); ++it) {
            const std::string &k = it.key();
            walk_json(*it, ptr + "/" + ptr_token(k), depth + 1, raw || k == "extensions" || k == "extras", k,
                      in_sparse || k == "sparse", k == "min" || k == "max");
        }
    } else if (v.is_array()) {
        size_t i = 0;
        for (const json &c : v)
            walk_json(c, ptr + "/" + num(i++), depth + 1, raw, key, in_sparse, in_minmax);
    } else if ((v.is_number_integer() || v.is_number_unsigned()) && !raw && !in_minmax) {
        const bool big_ok = !in_sparse && (key == "byteLength" || key == "byteOffset" || key == "count");
        if (!big_ok) {
            bool out_of_int;
            if (v.is_number_unsigned())
                out_of_int = v.get<unsigned long long>() > static_cast<unsigned long long>(INT_MAX);
            else
                out_of_int = v.get<long long>() > INT_MAX || v.get<long long>() < INT_MIN;
            if (out_of_int)
                fail(BN_ERR_INVALID, (ptr.empty() ? "/" : ptr) + ": integer out of the 32-bit range");
        }
    }
}

struct Prepared {
    std::string text; /* JSON handed to tinygltf */
    std::vector<std::string> buffer_uri, image_uri, image_mime, image_data_mime;
    bool glb_bin_buffer0 = false;
    size_t n_buffers = 0, n_views = 0, n_images = 0;
};

struct GlbParts {
    const uint8_t *json = nullptr;
    size_t json_len = 0;
    const uint8_t *bin = nullptr;
    size_t bin_len = 0;
    bool has_bin = false;
};

GlbParts parse_glb(const uint8_t *d, size_t size, const bn_gltf_doc *doc)
{
    const std::string &nm = doc->name;
    if (size < 12)
        fail(BN_ERR_PARSE, nm + ": GLB header truncated (" + num(size) + " of 12 bytes)");
    const uint32_t version = rd32(d + 4), length = rd32(d + 8);
    if (version != 2)
        fail(BN_ERR_UNSUPPORTED, nm + ": GLB version " + std::to_string(version) + " (only 2 is supported)");
    if (length > size)
        fail(BN_ERR_PARSE, nm + ": GLB truncated: the header says " + std::to_string(length) + " bytes, the data has " +
                               num(size));
    if (length < size)
        doc->warning(num(size - length) + " bytes after the end of the GLB ignored");
    if (length < 20)
        fail(BN_ERR_PARSE, nm + ": GLB has no JSON chunk");
    GlbParts g;
    const uint32_t jlen = rd32(d + 12), jtype = rd32(d + 16);
    if (jtype != 0x4E4F534Au)
        fail(BN_ERR_PARSE, nm + ": GLB: the first chunk is not JSON");
    if (uint64_t(jlen) + 20u > length)
        fail(BN_ERR_PARSE, nm + ": GLB: the JSON chunk (" + std::to_string(jlen) + " bytes) exceeds the file");
    g.json = d + 20;
    g.json_len = jlen;
    uint64_t off = 20u + uint64_t(jlen);
    while (off < length) {
        if (off + 8u > length)
            fail(BN_ERR_PARSE, nm + ": GLB: truncated chunk header at byte " + std::to_string(off));
        const uint32_t clen = rd32(d + off), ctype = rd32(d + off + 4);
        if (off + 8u + clen > length)
            fail(BN_ERR_PARSE, nm + ": GLB: chunk at byte " + std::to_string(off) + " (" + std::to_string(clen) +
                                   " bytes) exceeds the file");
        if (ctype == 0x004E4942u && !g.has_bin) {
            g.bin = d + off + 8;
            g.bin_len = clen;
            g.has_bin = true;
        }
        off += 8u + clen;
    }
    return g;
}

void add_resource(LoadCtx *ctx, const std::string &token, const std::string &uri, std::vector<unsigned char> &&bytes)
{
    ctx->res[token].bytes = std::move(bytes);
    ctx->token_uri.emplace_back(token, uri.size() > 80 ? uri.substr(0, 77) + "..." : uri);
}

/* Check a Draco primitive before tinygltf decodes it (see the file head). */
void check_draco(const json &root, const json &prim, size_t mi, size_t pi, const std::vector<std::string> &buf_token,
                 const LoadCtx &ctx, const bn_gltf_doc *doc)
{
    const std::string where = doc->name + ": " + prim_ptr(mi, pi) + "/extensions/" + kDraco;
    const json *ext = member(*member(prim, "extensions"), kDraco);
    auto bad = [&](const std::string &why) { fail(BN_ERR_PARSE, where + ": " + why); };
    if (!ext->is_object())
        bad("not an object");
    const json *views = member(root, "bufferViews");
    const json *accs = member(root, "accessors");
    const json *attrs = member(prim, "attributes");
    const json *dattrs = member(*ext, "attributes");
    const json *bvj = member(*ext, "bufferView");
    if (!bvj || !bvj->is_number_integer())
        bad("bufferView missing or not an integer");
    const long long bv = bvj->get<long long>();
    if (!views || bv < 0 || size_t(bv) >= views->size())
        bad("bufferView " + num(bv) + " out of range");
    if (!dattrs || !dattrs->is_object() || dattrs->empty())
        bad("attributes missing or empty");
    if (!attrs || !attrs->is_object())
        bad("primitive has no attributes");
    auto accessor_of = [&](const json &idxj, const std::string &what) -> const json & {
        if (!idxj.is_number_integer())
            bad(what + ": accessor index not an integer");
        const long long a = idxj.get<long long>();
        if (!accs || a < 0 || size_t(a) >= accs->size() || !(*accs)[size_t(a)].is_object())
            bad(what + ": accessor " + num(a) + " out of range");
        return (*accs)[size_t(a)];
    };
    const json &view = (*views)[size_t(bv)];
    long long b = -1, boff = 0, blen = 0;
    int_member(view, "buffer", 0, INT_MAX, &b, where);
    int_member(view, "byteOffset", 0, LLONG_MAX, &boff, where);
    int_member(view, "byteLength", 0, LLONG_MAX, &blen, where);
    if (b < 0 || size_t(b) >= buf_token.size())
        bad("bufferView's buffer out of range");
    auto rit = ctx.res.find(buf_token[size_t(b)]);
    if (rit == ctx.res.end() || uint64_t(boff) + uint64_t(blen) > rit->second.bytes.size())
        bad("bufferView exceeds its buffer");

    draco::DecoderBuffer db;
    db.Init(reinterpret_cast<const char *>(rit->second.bytes.data()) + boff, static_cast<size_t>(blen));
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok())
        bad(std::string("Draco decode failed: ") + res.status().error_msg_string());
    const std::unique_ptr<draco::Mesh> &mesh = res.value();
    if (!mesh)
        bad("Draco decode returned no mesh");
    for (auto it = dattrs->begin(); it != dattrs->end(); ++it) {
        const json *glt = member(*attrs, it.key().c_str());
        if (!glt)
            bad("attribute " + it.key() + " is not an attribute of the primitive");
        const json &acc = accessor_of(*glt, it.key());
        if (!it->is_number_integer() || it->get<long long>() < 0 || it->get<long long>() > INT_MAX)
            bad("attribute " + it.key() + ": Draco id not a non-negative integer");
        const draco::PointAttribute *pa = mesh->GetAttributeByUniqueId(static_cast<uint32_t>(it->get<long long>()));
        if (!pa)
            bad("attribute " + it.key() + ": no Draco attribute with id " + num(it->get<long long>()));
        const json *ct = member(acc, "componentType");
        const json *ty = member(acc, "type");
        if (!ct || !ct->is_number_integer() || !component_size(ct->get<int>()))
            bad("attribute " + it.key() + ": accessor componentType invalid");
        int nc = 0;
        if (ty && ty->is_string()) {
            const std::string t = ty->get<std::string>();
            nc = t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" ? 4 : 0;
        }
        if (!nc)
            bad("attribute " + it.key() + ": accessor type must be SCALAR or VEC2..VEC4");
        if (pa->num_components() != nc)
            bad("attribute " + it.key() + ": Draco has " + num(int(pa->num_components())) +
                " components, the accessor " + num(nc));
    }
    if (const json *ind = member(prim, "indices")) {
        const json &acc = accessor_of(*ind, "indices");
        const json *ct = member(acc, "componentType");
        const int c = ct && ct->is_number_integer() ? ct->get<int>() : 0;
        if (c != BN_GLTF_UNSIGNED_BYTE && c != BN_GLTF_UNSIGNED_SHORT && c != BN_GLTF_UNSIGNED_INT)
            bad("indices accessor is not unsigned byte/short/int");
        if (mesh->num_faces() == 0)
            bad("Draco mesh has no faces");
        const uint64_t maxv = c == BN_GLTF_UNSIGNED_BYTE ? 256u : c == BN_GLTF_UNSIGNED_SHORT ? 65536u : 1ull << 32;
        if (uint64_t(mesh->num_points()) > maxv)
            bad("the indices' component type cannot address " + num(size_t(mesh->num_points())) + " vertices");
    }
}

Prepared prepare(const uint8_t *data, size_t size, bool glb, const bn_gltf_doc *doc, bool base_dir_given,
                 bool skip_images, LoadCtx *ctx, std::vector<FileId> *inputs, std::vector<std::string> *image_path,
                 std::vector<char> *image_missing)
{
    const std::string &nm = doc->name;
    Prepared P;
    GlbParts g;
    const uint8_t *jb = data;
    size_t jl = size;
    if (glb) {
        g = parse_glb(data, size, doc);
        jb = g.json;
        jl = g.json_len;
        while (jl && (jb[jl - 1] == ' ' || jb[jl - 1] == '\0' || jb[jl - 1] == '\n' || jb[jl - 1] == '\r' ||
                      jb[jl - 1] == '\t'))
            jl--;
    }
    json root;
    try {
        root = json::parse(jb, jb + jl);
    } catch (const json::exception &e) {
        fail(BN_ERR_PARSE, nm + ": JSON: " + e.what());
    }
    if (!root.is_object())
        fail(BN_ERR_PARSE, nm + ": the JSON root is not an object");
    walk_json(root, "", 0, false, "", false, false);
    const std::string pre = nm + ": ";

    /* buffers */
    std::vector<std::string> buf_token;
    std::vector<unsigned long long> buf_len;
    if (json *bufs = root.contains("buffers") ? &root["buffers"] : nullptr) {
        if (!bufs->is_array())
            fail(BN_ERR_INVALID, pre + "/buffers is not an array");
        for (size_t i = 0; i < bufs->size(); i++) {
            json &b = (*bufs)[i];
            const std::string where = pre + "/buffers/" + num(i);
            if (!b.is_object())
                fail(BN_ERR_INVALID, where + " is not an object");
            long long bl = 0;
            if (!int_member(b, "byteLength", 0, LLONG_MAX, &bl, where))
                fail(BN_ERR_INVALID, where + ": byteLength missing");
            std::string uri;
            if (const json *u = member(b, "uri")) {
                if (!u->is_string())
                    fail(BN_ERR_INVALID, where + "/uri is not a string");
                uri = u->get<std::string>();
            }
            std::vector<unsigned char> bytes;
            if (uri.empty() && member(b, "uri"))
                fail(BN_ERR_INVALID, where + ": empty uri");
            if (uri.empty()) {
                if (!(glb && i == 0 && g.has_bin))
                    fail(BN_ERR_INVALID, where + ": no uri" + (glb ? " and no GLB BIN chunk" : ""));
                if (static_cast<unsigned long long>(bl) > g.bin_len)
                    fail(BN_ERR_INVALID, where + ": byteLength " + num(bl) + " exceeds the BIN chunk (" +
                                             num(g.bin_len) + " bytes)");
                bytes.assign(g.bin, g.bin + bl);
                P.glb_bin_buffer0 = true;
            } else if (bn_uri_is_data(uri.c_str())) {
                uint8_t *dd = nullptr;
                size_t dl = 0;
                bn_error e;
                bn_error_clear(&e);
                const bn_result r =
                    bn_data_uri_decode(uri.c_str(), doc->max_data_uri_bytes, nullptr, 0, &dd, &dl, &e);
                if (r != BN_OK)
                    fail(r, where + "/uri: " + e.msg);
                std::unique_ptr<uint8_t, void (*)(void *)> hold(dd, std::free);
                if (dl < static_cast<unsigned long long>(bl))
                    fail(BN_ERR_INVALID, where + ": data: URI holds " + num(dl) + " bytes, byteLength is " + num(bl));
                bytes.assign(dd, dd + bl);
            } else {
                if (!base_dir_given)
                    fail(BN_ERR_INVALID, where + ": external URI \"" + uri + "\" but no base folder was given");
                char path[4096];
                bn_error e;
                bn_error_clear(&e);
                const bn_result r =
                    bn_uri_resolve(doc->base_dir.c_str(), uri.c_str(), doc->allow_outside_uris, path, sizeof path, &e);
                if (r != BN_OK)
                    fail(r, where + "/uri: " + e.msg);
                FileId id;
                read_file(path, doc->max_file_bytes, &bytes, &id, where);
                inputs->push_back(id);
                if (bytes.size() < static_cast<unsigned long long>(bl))
                    fail(BN_ERR_INVALID, where + ": " + path + " has " + num(bytes.size()) + " bytes, byteLength is " +
                                             num(bl));
                bytes.resize(static_cast<size_t>(bl));
            }
            if (bytes.empty())
                fail(BN_ERR_INVALID, where + ": byteLength is 0");
            const std::string token = "bn-resource-b" + num(i);
            P.buffer_uri.push_back(uri);
            buf_token.push_back(token);
            buf_len.push_back(static_cast<unsigned long long>(bl));
            add_resource(ctx, token, uri.empty() ? "(GLB BIN chunk)" : uri, std::move(bytes));
            b["uri"] = token;
        }
    }
    P.n_buffers = buf_token.size();

    /* bufferViews: within their buffers (tinygltf does not check) */
    if (const json *views = member(root, "bufferViews")) {
        if (!views->is_array())
            fail(BN_ERR_INVALID, pre + "/bufferViews is not an array");
        for (size_t i = 0; i < views->size(); i++) {
            const json &v = (*views)[i];
            const std::string where = pre + "/bufferViews/" + num(i);
            if (!v.is_object())
                fail(BN_ERR_INVALID, where + " is not an object");
            long long b = -1, off = 0, len = -1;
            int_member(v, "buffer", 0, INT_MAX, &b, where);
            int_member(v, "byteOffset", 0, LLONG_MAX, &off, where);
            int_member(v, "byteLength", 1, LLONG_MAX, &len, where);
            if (b < 0 || size_t(b) >= buf_len.size())
                fail(BN_ERR_INVALID, where + ": buffer " + num(b) + " out of range");
            if (len < 0)
                fail(BN_ERR_INVALID, where + ": byteLength missing");
            if (static_cast<unsigned long long>(off) + static_cast<unsigned long long>(len) > buf_len[size_t(b)])
                fail(BN_ERR_INVALID, where + ": byteOffset + byteLength (" + num(off) + " + " + num(len) +
                                         ") exceeds buffer " + num(b) + " (" + num(size_t(buf_len[size_t(b)])) +
                                         " bytes)");
        }
        P.n_views = views->size();
    }

    /* images */
    if (json *imgs = root.contains("images") ? &root["images"] : nullptr) {
        if (!imgs->is_array())
            fail(BN_ERR_INVALID, pre + "/images is not an array");
        ctx->image_skip.assign(imgs->size(), 0);
        image_path->assign(imgs->size(), std::string());
        image_missing->assign(imgs->size(), 0);
        for (size_t i = 0; i < imgs->size(); i++) {
            json &im = (*imgs)[i];
            const std::string where = pre + "/images/" + num(i);
            if (!im.is_object())
                fail(BN_ERR_INVALID, where + " is not an object");
            std::string mime, data_mime, uri;
            if (const json *m = member(im, "mimeType"))
                if (m->is_string())
                    mime = m->get<std::string>();
            long long bv = -1;
            if (int_member(im, "bufferView", 0, INT_MAX, &bv, where) && size_t(bv) >= P.n_views)
                fail(BN_ERR_INVALID, where + ": bufferView " + num(bv) + " out of range");
            if (const json *u = member(im, "uri")) {
                if (!u->is_string() || u->get<std::string>().empty())
                    fail(BN_ERR_INVALID, where + "/uri is not a non-empty string");
                uri = u->get<std::string>();
                std::vector<unsigned char> bytes;
                if (bn_uri_is_data(uri.c_str())) {
                    uint8_t *dd = nullptr;
                    size_t dl = 0;
                    char dmime[128];
                    bn_error e;
                    bn_error_clear(&e);
                    const bn_result r = bn_data_uri_decode(uri.c_str(), doc->max_data_uri_bytes, dmime, sizeof dmime,
                                                           &dd, &dl, &e);
                    if (r != BN_OK)
                        fail(r, where + "/uri: " + e.msg);
                    std::unique_ptr<uint8_t, void (*)(void *)> hold(dd, std::free);
                    bytes.assign(dd, dd + dl);
                    data_mime = dmime;
                } else {
                    if (!base_dir_given)
                        fail(BN_ERR_INVALID, where + ": external URI \"" + uri + "\" but no base folder was given");
                    char path[4096];
                    bn_error e;
                    bn_error_clear(&e);
                    const bn_result r = bn_uri_resolve(doc->base_dir.c_str(), uri.c_str(), doc->allow_outside_uris,
                                                       path, sizeof path, &e);
                    if (r != BN_OK)
                        fail(r, where + "/uri: " + e.msg);
                    (*image_path)[i] = path;
                    if (!skip_images) {
                        try {
                            FileId id;
                            read_file(path, doc->max_file_bytes, &bytes, &id, "image " + num(i));
                            inputs->push_back(id);
                        } catch (const Fail &f) {
                            if (f.code != BN_ERR_IO)
                                throw;
                            doc->warning(f.msg + "; image kept undecoded");
                            (*image_missing)[i] = 1;
                            bytes.clear();
                        }
                    } else {
                        FileId id;
                        if (file_id(path, &id))
                            inputs->push_back(id);
                        else
                            (*image_missing)[i] = 1;
                    }
                }
                if (bytes.empty()) {
                    /* tinygltf refuses an empty resource: hand it one byte
                     * that the hook ignores. */
                    bytes.assign(1, 0);
                    ctx->image_skip[i] = 1;
                }
                const std::string token = "bn-resource-i" + num(i);
                add_resource(ctx, token, uri, std::move(bytes));
                im["uri"] = token;
            }
            P.image_uri.push_back(uri);
            P.image_mime.push_back(mime);
            P.image_data_mime.push_back(data_mime);
        }
        P.n_images = imgs->size();
    }

    /* Draco primitives */
    if (const json *meshes = member(root, "meshes")) {
        if (meshes->is_array()) {
            for (size_t mi = 0; mi < meshes->size(); mi++) {
                const json *prims = member((*meshes)[mi], "primitives");
                if (!prims || !prims->is_array())
                    continue;
                for (size_t pi = 0; pi < prims->size(); pi++) {
                    const json &pr = (*prims)[pi];
                    const json *ex = member(pr, "extensions");
                    if (ex && member(*ex, kDraco))
                        check_draco(root, pr, mi, pi, buf_token, *ctx, doc);
                }
            }
        }
    }

    P.text = root.dump();
    if (P.text.size() >= size_t(UINT_MAX))
        fail(BN_ERR_UNSUPPORTED, pre + "JSON too large for tinygltf (4 GiB)");
    return P;
}

std::string untoken(std::string s, const LoadCtx &ctx)
{
    for (const auto &tu : ctx.token_uri) {
        size_t pos = 0;
        while ((pos = s.find(tu.first, pos)) != std::string::npos) {
            s.replace(pos, tu.first.size(), tu.second);
            pos += tu.second.size();
        }
    }
    return s;
}

std::vector<std::string> split_lines(const std::string &s)
{
    std::vector<std::string> out;
    std::string cur;
    std::istringstream is(s);
    while (std::getline(is, cur))
        if (!cur.empty())
            out.push_back(cur);
    return out;
}

// >>load: checks after tinygltf

void check_ref(int v, size_t n, bool optional, const std::string &where)
{
    if (optional && v == -1)
        return;
    if (v < 0 || size_t(v) >= n)
        fail(BN_ERR_INVALID, where + ": index " + num(v) + " out of range (" + num(n) + ")");
}

int node_light(const tinygltf::Node &n)
{
    auto it = n.extensions.find("KHR_lights_punctual");
    if (it == n.extensions.end() || !it->second.IsObject())
        return -1;
    const tinygltf::Value &l = it->second.Get("light");
    return l.IsInt() ? l.GetNumberAsInt() : -2;
}

void check_references(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    const std::string pre = doc->name + ": ";
    for (size_t i = 0; i < m.bufferViews.size(); i++) {
        const tinygltf::BufferView &v = m.bufferViews[i];
        const std::string w = pre + "/bufferViews/" + num(i);
        check_ref(v.buffer, m.buffers.size(), false, w + "/buffer");
        size_t end;
        if (!bn_size_add(v.byteOffset, v.byteLength, &end) || end > m.buffers[size_t(v.buffer)].data.size())
            fail(BN_ERR_INVALID, w + ": exceeds its buffer");
    }
    for (size_t i = 0; i < m.accessors.size(); i++) {
        const tinygltf::Accessor &a = m.accessors[i];
        const std::string w = pre + "/accessors/" + num(i);
        check_ref(a.bufferView, m.bufferViews.size(), true, w + "/bufferView");
        if (a.sparse.isSparse) {
            check_ref(a.sparse.indices.bufferView, m.bufferViews.size(), false, w + "/sparse/indices/bufferView");
            check_ref(a.sparse.values.bufferView, m.bufferViews.size(), false, w + "/sparse/values/bufferView");
        }
        if (!component_size(a.componentType))
            fail(BN_ERR_INVALID, w + "/componentType: " + num(a.componentType) + " is not a glTF 2.0 type");
    }
    for (size_t i = 0; i < m.images.size(); i++)
        check_ref(m.images[i].bufferView, m.bufferViews.size(), true, pre + "/images/" + num(i) + "/bufferView");
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            const tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
            const std::string w = pre + prim_ptr(mi, pi);
            check_ref(p.indices, m.accessors.size(), true, w + "/indices");
            check_ref(p.material, m.materials.size(), true, w + "/material");
            for (const auto &at : p.attributes)
                check_ref(at.second, m.accessors.size(), false, w + "/attributes/" + ptr_token(at.first));
            for (size_t t = 0; t < p.targets.size(); t++)
                for (const auto &at : p.targets[t])
                    check_ref(at.second, m.accessors.size(), false,
                              w + "/targets/" + num(t) + "/" + ptr_token(at.first));
        }
    }
    std::vector<int> parent(m.nodes.size(), -1);
    for (size_t i = 0; i < m.nodes.size(); i++) {
        const tinygltf::Node &n = m.nodes[i];
        const std::string w = pre + "/nodes/" + num(i);
        check_ref(n.mesh, m.meshes.size(), true, w + "/mesh");
        check_ref(n.camera, m.cameras.size(), true, w + "/camera");
        check_ref(n.skin, m.skins.size(), true, w + "/skin");
        check_ref(node_light(n), m.lights.size(), true, w + "/extensions/KHR_lights_punctual/light");
        if (!n.matrix.empty() && n.matrix.size() != 16)
            fail(BN_ERR_INVALID, w + "/matrix: must have 16 numbers");
        if ((!n.translation.empty() && n.translation.size() != 3) || (!n.rotation.empty() && n.rotation.size() != 4) ||
            (!n.scale.empty() && n.scale.size() != 3))
            fail(BN_ERR_INVALID, w + ": translation/rotation/scale has the wrong length");
        for (size_t c = 0; c < n.children.size(); c++) {
            const int ch = n.children[c];
            check_ref(ch, m.nodes.size(), false, w + "/children/" + num(c));
            if (parent[size_t(ch)] != -1 || size_t(ch) == i)
                fail(BN_ERR_INVALID, w + "/children/" + num(c) + ": node " + num(ch) + " has more than one parent");
            parent[size_t(ch)] = int(i);
        }
    }
    /* With one parent each, a cycle is a chain of parents that comes back to
     * itself: walk up from each node, marking the path, until a root or a
     * node already known to be fine (linear time). */
    std::vector<char> state(m.nodes.size(), 0); /* 0 unseen, 1 on the current path, 2 fine */
    std::vector<size_t> path;
    for (size_t i = 0; i < m.nodes.size(); i++) {
        path.clear();
        int n = int(i);
        while (n != -1 && state[size_t(n)] == 0) {
            state[size_t(n)] = 1;
            path.push_back(size_t(n));
            n = parent[size_t(n)];
        }
        if (n != -1 && state[size_t(n)] == 1)
            fail(BN_ERR_INVALID, pre + "/nodes/" + num(n) + ": the node hierarchy has a cycle");
        for (size_t k : path)
            state[k] = 2;
    }
    for (size_t i = 0; i < m.scenes.size(); i++)
        for (size_t k = 0; k < m.scenes[i].nodes.size(); k++)
            check_ref(m.scenes[i].nodes[k], m.nodes.size(), false, pre + "/scenes/" + num(i) + "/nodes/" + num(k));
    check_ref(m.defaultScene, m.scenes.size(), true, pre + "/scene");
    for (size_t i = 0; i < m.textures.size(); i++) {
        check_ref(m.textures[i].source, m.images.size(), true, pre + "/textures/" + num(i) + "/source");
        check_ref(m.textures[i].sampler, m.samplers.size(), true, pre + "/textures/" + num(i) + "/sampler");
    }
    for (size_t i = 0; i < m.materials.size(); i++) {
        const tinygltf::Material &mt = m.materials[i];
        const std::string w = pre + "/materials/" + num(i);
        const size_t nt = m.textures.size();
        check_ref(mt.pbrMetallicRoughness.baseColorTexture.index, nt, true,
                  w + "/pbrMetallicRoughness/baseColorTexture/index");
        check_ref(mt.pbrMetallicRoughness.metallicRoughnessTexture.index, nt, true,
                  w + "/pbrMetallicRoughness/metallicRoughnessTexture/index");
        check_ref(mt.normalTexture.index, nt, true, w + "/normalTexture/index");
        check_ref(mt.occlusionTexture.index, nt, true, w + "/occlusionTexture/index");
        check_ref(mt.emissiveTexture.index, nt, true, w + "/emissiveTexture/index");
    }
    for (size_t i = 0; i < m.animations.size(); i++) {
        const tinygltf::Animation &an = m.animations[i];
        const std::string w = pre + "/animations/" + num(i);
        for (size_t c = 0; c < an.channels.size(); c++) {
            check_ref(an.channels[c].sampler, an.samplers.size(), false, w + "/channels/" + num(c) + "/sampler");
            check_ref(an.channels[c].target_node, m.nodes.size(), true, w + "/channels/" + num(c) + "/target/node");
        }
        for (size_t s = 0; s < an.samplers.size(); s++) {
            check_ref(an.samplers[s].input, m.accessors.size(), false, w + "/samplers/" + num(s) + "/input");
            check_ref(an.samplers[s].output, m.accessors.size(), false, w + "/samplers/" + num(s) + "/output");
        }
    }
    for (size_t i = 0; i < m.skins.size(); i++) {
        const tinygltf::Skin &s = m.skins[i];
        const std::string w = pre + "/skins/" + num(i);
        check_ref(s.inverseBindMatrices, m.accessors.size(), true, w + "/inverseBindMatrices");
        check_ref(s.skeleton, m.nodes.size(), true, w + "/skeleton");
        for (size_t j = 0; j < s.joints.size(); j++)
            check_ref(s.joints[j], m.nodes.size(), false, w + "/joints/" + num(j));
    }
}

/* tinygltf ignores ParseDracoExtension's result: confirm that every Draco
 * primitive's accessors were repointed at decoded data, then repair what it
 * wrote (targets swapped; Draco's byte offset and stride copied although the
 * decoded data is tightly packed from offset 0). */
void finish_draco(bn_gltf_doc *doc)
{
    tinygltf::Model &m = doc->model;
    doc->was_draco.assign(m.meshes.size(), std::vector<char>());
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        doc->was_draco[mi].assign(m.meshes[mi].primitives.size(), 0);
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
            auto ext = p.extensions.find(kDraco);
            if (ext == p.extensions.end())
                continue;
            const std::string where = doc->name + ": " + prim_ptr(mi, pi);
            const tinygltf::Value &attrs = ext->second.Get("attributes");
            std::vector<std::pair<int, int>> acc_target; /* accessor, target */
            if (p.indices >= 0)
                acc_target.emplace_back(p.indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            if (attrs.IsObject()) {
                for (const std::string &k : attrs.Keys()) {
                    auto at = p.attributes.find(k);
                    if (at != p.attributes.end())
                        acc_target.emplace_back(at->second, TINYGLTF_TARGET_ARRAY_BUFFER);
                }
            }
            if (acc_target.empty() || (p.indices >= 0 && acc_target.size() < 2))
                fail(BN_ERR_PARSE, where + ": KHR_draco_mesh_compression was not decoded (no attributes)");
            for (const auto &at : acc_target) {
                if (at.first < 0 || size_t(at.first) >= m.accessors.size())
                    fail(BN_ERR_PARSE, where + ": KHR_draco_mesh_compression: accessor out of range");
                tinygltf::Accessor &a = m.accessors[size_t(at.first)];
                if (a.bufferView < 0 || size_t(a.bufferView) < doc->json_buffer_views ||
                    size_t(a.bufferView) >= m.bufferViews.size())
                    fail(BN_ERR_PARSE, where + ": KHR_draco_mesh_compression was not decoded (accessor " +
                                           num(at.first) + " still has no decoded data)");
                tinygltf::BufferView &v = m.bufferViews[size_t(a.bufferView)];
                v.target = at.second;
                v.byteOffset = 0;
                v.byteStride = 0;
                a.byteOffset = 0;
                a.sparse = tinygltf::Accessor().sparse;
            }
            doc->was_draco[mi][pi] = 1;
        }
    }
}

// >>load: C views

const char *cstr(const std::string &s) { return s.c_str(); }
const char *json_or_null(const std::string &s) { return is_null_json_text(s) ? nullptr : s.c_str(); }

bn_gltf_texture_ref tex_ref(int index, int texcoord, double scale)
{
    bn_gltf_texture_ref r;
    r.texture = index;
    r.texcoord = texcoord;
    r.scale = scale;
    return r;
}

void build_views(bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    for (const auto &b : m.buffers) {
        bn_gltf_buffer v;
        v.data = b.data.data();
        v.size = b.data.size();
        v.uri = cstr(b.uri);
        doc->v_buffers.push_back(v);
    }
    for (const auto &bv : m.bufferViews) {
        bn_gltf_buffer_view v;
        v.buffer = bv.buffer;
        v.offset = bv.byteOffset;
        v.length = bv.byteLength;
        v.stride = bv.byteStride;
        v.target = bv.target;
        doc->v_views.push_back(v);
    }
    for (const auto &a : m.accessors) {
        bn_gltf_accessor v;
        std::memset(&v, 0, sizeof v);
        v.buffer_view = a.bufferView;
        v.offset = a.byteOffset;
        v.count = a.count;
        v.component_type = a.componentType;
        v.components = type_components(a.type);
        v.normalized = a.normalized ? 1 : 0;
        v.has_min_max = v.components > 0 && a.minValues.size() == size_t(v.components) &&
                        a.maxValues.size() == size_t(v.components);
        if (v.has_min_max)
            for (int c = 0; c < v.components; c++) {
                v.min[c] = a.minValues[size_t(c)];
                v.max[c] = a.maxValues[size_t(c)];
            }
        v.sparse = a.sparse.isSparse ? 1 : 0;
        v.name = cstr(a.name);
        doc->v_accessors.push_back(v);
    }
    doc->v_prims.resize(m.meshes.size());
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            const tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
            bn_gltf_primitive v;
            v.mode = p.mode;
            v.indices = p.indices;
            auto attr = [&](const char *k) {
                auto it = p.attributes.find(k);
                return it == p.attributes.end() ? -1 : it->second;
            };
            v.position = attr("POSITION");
            v.normal = attr("NORMAL");
            v.tangent = attr("TANGENT");
            v.texcoord0 = attr("TEXCOORD_0");
            v.texcoord1 = attr("TEXCOORD_1");
            v.color0 = attr("COLOR_0");
            v.material = p.material;
            v.was_draco = doc->was_draco[mi][pi];
            doc->v_prims[mi].push_back(v);
        }
    }
    for (size_t mi = 0; mi < m.meshes.size(); mi++) {
        bn_gltf_mesh v;
        v.name = cstr(m.meshes[mi].name);
        v.primitives = doc->v_prims[mi].data();
        v.primitive_count = doc->v_prims[mi].size();
        doc->v_meshes.push_back(v);
    }
    for (const auto &mt : m.materials) {
        bn_gltf_material v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(mt.name);
        const auto &pbr = mt.pbrMetallicRoughness;
        for (int c = 0; c < 4; c++)
            v.base_color[c] = pbr.baseColorFactor.size() == 4 ? pbr.baseColorFactor[size_t(c)] : 1.0;
        v.metallic = pbr.metallicFactor;
        v.roughness = pbr.roughnessFactor;
        v.base_color_texture = tex_ref(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1.0);
        v.metallic_roughness_texture =
            tex_ref(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1.0);
        v.normal_texture = tex_ref(mt.normalTexture.index, mt.normalTexture.texCoord, mt.normalTexture.scale);
        v.occlusion_texture =
            tex_ref(mt.occlusionTexture.index, mt.occlusionTexture.texCoord, mt.occlusionTexture.strength);
        v.emissive_texture = tex_ref(mt.emissiveTexture.index, mt.emissiveTexture.texCoord, 1.0);
        for (int c = 0; c < 3; c++)
            v.emissive[c] = mt.emissiveFactor.size() == 3 ? mt.emissiveFactor[size_t(c)] : 0.0;
        v.emissive_strength = 1.0;
        auto es = mt.extensions.find("KHR_materials_emissive_strength");
        if (es != mt.extensions.end() && es->second.IsObject()) {
            const tinygltf::Value &s = es->second.Get("emissiveStrength");
            if (s.IsNumber())
                v.emissive_strength = s.GetNumberAsDouble();
        }
        v.alpha_mode = mt.alphaMode == "MASK" ? BN_ALPHA_MASK : mt.alphaMode == "BLEND" ? BN_ALPHA_BLEND
                                                                                         : BN_ALPHA_OPAQUE;
        v.alpha_cutoff = mt.alphaCutoff;
        v.double_sided = mt.doubleSided ? 1 : 0;
        v.extensions_json = json_or_null(mt.extensions_json_string);
        doc->v_materials.push_back(v);
    }
    for (const auto &n : m.nodes) {
        bn_gltf_node v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(n.name);
        v.mesh = n.mesh;
        v.camera = n.camera;
        v.light = node_light(n);
        v.skin = n.skin;
        v.children = n.children.data();
        v.child_count = n.children.size();
        v.has_matrix = n.matrix.size() == 16;
        for (int k = 0; k < 16; k++)
            v.matrix[k] = v.has_matrix ? n.matrix[size_t(k)] : (k % 5 == 0 ? 1.0 : 0.0);
        for (int k = 0; k < 3; k++) {
            v.translation[k] = n.translation.size() == 3 ? n.translation[size_t(k)] : 0.0;
            v.scale[k] = n.scale.size() == 3 ? n.scale[size_t(k)] : 1.0;
        }
        for (int k = 0; k < 4; k++)
            v.rotation[k] = n.rotation.size() == 4 ? n.rotation[size_t(k)] : (k == 3 ? 1.0 : 0.0);
        v.extensions_json = json_or_null(n.extensions_json_string);
        doc->v_nodes.push_back(v);
    }
    for (const auto &s : m.scenes) {
        bn_gltf_scene v;
        v.name = cstr(s.name);
        v.nodes = s.nodes.data();
        v.node_count = s.nodes.size();
        doc->v_scenes.push_back(v);
    }
    for (const auto &l : m.lights) {
        bn_gltf_light v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(l.name);
        v.type = l.type == "point" ? BN_LIGHT_POINT : l.type == "spot" ? BN_LIGHT_SPOT
                                                   : l.type == "directional" ? BN_LIGHT_DIRECTIONAL
                                                                             : static_cast<bn_gltf_light_type>(0);
        for (int c = 0; c < 3; c++)
            v.color[c] = l.color.size() == 3 ? l.color[size_t(c)] : 1.0;
        v.intensity = l.intensity;
        v.range = l.range;
        v.inner_cone = l.spot.innerConeAngle;
        v.outer_cone = l.spot.outerConeAngle;
        doc->v_lights.push_back(v);
    }
    for (const auto &c : m.cameras) {
        bn_gltf_camera v;
        std::memset(&v, 0, sizeof v);
        v.name = cstr(c.name);
        v.perspective = c.type != "orthographic";
        if (v.perspective) {
            v.yfov = c.perspective.yfov;
            v.aspect = c.perspective.aspectRatio;
            v.znear = c.perspective.znear;
            v.zfar = c.perspective.zfar;
        } else {
            v.xmag = c.orthographic.xmag;
            v.ymag = c.orthographic.ymag;
            v.znear = c.orthographic.znear;
            v.zfar = c.orthographic.zfar;
        }
        doc->v_cameras.push_back(v);
    }
    for (const auto &im : m.images) {
        bn_gltf_image v;
        v.name = cstr(im.name);
        v.uri = cstr(im.uri);
        v.mime_type = cstr(im.mimeType);
        v.buffer_view = im.bufferView;
        const bool decoded = !im.image.empty();
        v.width = decoded ? im.width : 0;
        v.height = decoded ? im.height : 0;
        v.rgba8 = decoded ? im.image.data() : nullptr;
        doc->v_images.push_back(v);
    }
    for (const auto &s : m.samplers) {
        bn_gltf_sampler v;
        v.mag_filter = s.magFilter < 0 ? 0 : s.magFilter;
        v.min_filter = s.minFilter < 0 ? 0 : s.minFilter;
        v.wrap_s = s.wrapS;
        v.wrap_t = s.wrapT;
        doc->v_samplers.push_back(v);
    }
    for (const auto &t : m.textures) {
        bn_gltf_texture v;
        v.source = t.source;
        v.sampler = t.sampler;
        doc->v_textures.push_back(v);
    }
    doc->v_channels.resize(m.animations.size());
    doc->v_asamplers.resize(m.animations.size());
    for (size_t i = 0; i < m.animations.size(); i++) {
        const tinygltf::Animation &an = m.animations[i];
        for (const auto &c : an.channels) {
            bn_gltf_anim_channel v;
            v.sampler = c.sampler;
            v.node = c.target_node;
            v.path = c.target_path == "translation" ? BN_ANIM_TRANSLATION
                     : c.target_path == "rotation"  ? BN_ANIM_ROTATION
                     : c.target_path == "scale"     ? BN_ANIM_SCALE
                     : c.target_path == "weights"   ? BN_ANIM_WEIGHTS
                                                    : static_cast<bn_gltf_anim_path>(0);
            doc->v_channels[i].push_back(v);
        }
        for (const auto &s : an.samplers) {
            bn_gltf_anim_sampler v;
            v.input = s.input;
            v.output = s.output;
            v.interpolation = s.interpolation == "STEP"          ? BN_INTERP_STEP
                              : s.interpolation == "CUBICSPLINE" ? BN_INTERP_CUBICSPLINE
                                                                 : BN_INTERP_LINEAR;
            doc->v_asamplers[i].push_back(v);
        }
        bn_gltf_animation v;
        v.name = cstr(an.name);
        v.channels = doc->v_channels[i].data();
        v.channel_count = doc->v_channels[i].size();
        v.samplers = doc->v_asamplers[i].data();
        v.sampler_count = doc->v_asamplers[i].size();
        doc->v_animations.push_back(v);
    }
    for (const auto &s : m.extensionsUsed)
        doc->v_used.push_back(s.c_str());
    for (const auto &s : m.extensionsRequired)
        doc->v_required.push_back(s.c_str());

    bn_gltf_view &w = doc->view;
    w.buffers = doc->v_buffers.data();
    w.buffer_count = doc->v_buffers.size();
    w.buffer_views = doc->v_views.data();
    w.buffer_view_count = doc->v_views.size();
    w.accessors = doc->v_accessors.data();
    w.accessor_count = doc->v_accessors.size();
    w.meshes = doc->v_meshes.data();
    w.mesh_count = doc->v_meshes.size();
    w.materials = doc->v_materials.data();
    w.material_count = doc->v_materials.size();
    w.nodes = doc->v_nodes.data();
    w.node_count = doc->v_nodes.size();
    w.scenes = doc->v_scenes.data();
    w.scene_count = doc->v_scenes.size();
    w.lights = doc->v_lights.data();
    w.light_count = doc->v_lights.size();
    w.cameras = doc->v_cameras.data();
    w.camera_count = doc->v_cameras.size();
    w.images = doc->v_images.data();
    w.image_count = doc->v_images.size();
    w.samplers = doc->v_samplers.data();
    w.sampler_count = doc->v_samplers.size();
    w.textures = doc->v_textures.data();
    w.texture_count = doc->v_textures.size();
    w.animations = doc->v_animations.data();
    w.animation_count = doc->v_animations.size();
    w.default_scene = m.defaultScene;
    w.extensions_used = doc->v_used.data();
    w.extensions_used_count = doc->v_used.size();
    w.extensions_required = doc->v_required.data();
    w.extensions_required_count = doc->v_required.size();
    w.generator = cstr(m.asset.generator);
    w.extensions_json = json_or_null(m.extensions_json_string);
    w.base_dir = cstr(doc->base_dir);
    w.is_binary = doc->is_binary ? 1 : 0;
}

struct Options {
    bool allow_outside = false, skip_images = false;
    size_t max_file = kHardMaxBytes, max_data = BN_DATA_URI_MAX;
    void (*warn)(void *, const char *) = nullptr;
    void *warn_user = nullptr;
};

Options options_of(const bn_gltf_load_options *o)
{
    Options r;
    if (!o)
        return r;
    r.allow_outside = o->allow_outside_uris != 0;
    r.skip_images = o->skip_images != 0;
    if (o->max_file_bytes)
        r.max_file = std::min(o->max_file_bytes, kHardMaxBytes);
    if (o->max_data_uri_bytes)
        r.max_data = std::min(o->max_data_uri_bytes, kHardMaxBytes);
    r.warn = o->warn;
    r.warn_user = o->warn_user;
    return r;
}

std::unique_ptr<bn_gltf_doc> load_impl(const uint8_t *data, size_t size, const std::string &name,
                                       const std::string &base_dir, bool base_dir_given, const Options &o,
                                       const FileId *source)
{
    std::unique_ptr<bn_gltf_doc> doc(new bn_gltf_doc());
    doc->name = name;
    doc->base_dir = base_dir;
    doc->allow_outside_uris = o.allow_outside;
    doc->max_file_bytes = o.max_file;
    doc->max_data_uri_bytes = o.max_data;
    doc->warn = o.warn;
    doc->warn_user = o.warn_user;
    if (source)
        doc->inputs.push_back(*source);
    if (size > o.max_file)
        fail(size > kHardMaxBytes ? BN_ERR_UNSUPPORTED : BN_ERR_INVALID,
             name + ": " + num(size) + " bytes, over the limit of " + num(o.max_file));
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    doc->is_binary = glb;

    LoadCtx ctx;
    ctx.doc = doc.get();
    ctx.skip_images = o.skip_images;
    Prepared P = prepare(data, size, glb, doc.get(), base_dir_given, o.skip_images, &ctx, &doc->inputs,
                         &doc->image_path, &doc->image_missing);
    doc->json_buffer_views = P.n_views;

    tinygltf::TinyGLTF loader;
    loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
    tinygltf::FsCallbacks fs;
    fs.FileExists = &fs_exists;
    fs.ExpandFilePath = &fs_expand;
    fs.ReadWholeFile = &fs_read;
    fs.WriteWholeFile = &fs_write;
    fs.user_data = &ctx;
    loader.SetFsCallbacks(fs);
    loader.SetImageLoader(&image_hook, &ctx);
    std::string terr, twarn;
    const bool ok = loader.LoadASCIIFromString(&doc->model, &terr, &twarn, P.text.data(),
                                               static_cast<unsigned int>(P.text.size()), "",
                                               tinygltf::REQUIRE_VERSION);
    for (const std::string &w : split_lines(untoken(twarn, ctx)))
        doc->warning(w);
    if (!ok) {
        std::string msg;
        for (const std::string &l : split_lines(untoken(terr, ctx)))
            msg += (msg.empty() ? "" : "; ") + l;
        fail(BN_ERR_PARSE, name + ": " + (msg.empty() ? "tinygltf could not load the document" : msg));
    }
    for (const std::string &w : split_lines(untoken(terr, ctx)))
        doc->warning(w);

    tinygltf::Model &m = doc->model;
    if (m.buffers.size() < P.n_buffers || m.images.size() != P.n_images || m.bufferViews.size() < P.n_views)
        fail(BN_ERR_INTERNAL, name + ": tinygltf returned an unexpected document");
    for (size_t i = 0; i < P.n_buffers; i++)
        m.buffers[i].uri = P.buffer_uri[i];
    for (size_t i = 0; i < P.n_images; i++) {
        tinygltf::Image &im = m.images[i];
        im.uri = P.image_uri[i];
        if (!P.image_mime[i].empty())
            im.mimeType = P.image_mime[i];
        else if (!P.image_data_mime[i].empty())
            im.mimeType = P.image_data_mime[i];
    }
    finish_draco(doc.get());
    check_references(doc.get());
    for (const std::string &r : m.extensionsRequired)
        if (r == "EXT_meshopt_compression" || r == "KHR_meshopt_compression")
            doc->warning("required extension " + r + " is not decoded: accessor data is compressed");
    build_views(doc.get());
    return doc;
}

} // namespace

// >>C API: load

extern "C" bn_result bn_gltf_load(const char *path, const bn_gltf_load_options *opt, bn_gltf_doc **out,
                                  bn_error *err)
{
    if (out)
        *out = nullptr;
    if (!path || !out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_load: path and out are required");
    return guard(err, [&]() -> bn_result {
        const Options o = options_of(opt);
        std::vector<unsigned char> bytes;
        FileId id;
        read_file(path, o.max_file, &bytes, &id, "bn_gltf_load");
        std::unique_ptr<bn_gltf_doc> doc =
            load_impl(bytes.data(), bytes.size(), path, path_dirname(path), true, o, &id);
        bytes.clear();
        bytes.shrink_to_fit();
        *out = doc.release();
        return BN_OK;
    });
}

extern "C" bn_result bn_gltf_load_memory(const void *data, size_t size, const char *base_dir,
                                         const bn_gltf_load_options *opt, bn_gltf_doc **out, bn_error *err)
{
    if (out)
        *out = nullptr;
    if ((!data && size) || !out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_load_memory: data and out are required");
    return guard(err, [&]() -> bn_result {
        const Options o = options_of(opt);
        const bool given = base_dir && *base_dir;
        std::unique_ptr<bn_gltf_doc> doc =
            load_impl(static_cast<const uint8_t *>(data), size, "<memory>", given ? base_dir : "", given, o, nullptr);
        *out = doc.release();
        return BN_OK;
    });
}

extern "C" void bn_gltf_free(bn_gltf_doc *doc) { delete doc; }

extern "C" const bn_gltf_view *bn_gltf_get_view(const bn_gltf_doc *doc) { return doc ? &doc->view : nullptr; }

extern "C" bn_result bn_gltf_accessor_read_float(const bn_gltf_doc *doc, int accessor, float *out,
                                                 size_t out_capacity, bn_error *err)
{
    if (!doc || (!out && out_capacity))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_accessor_read_float: doc and out are required");
    return guard(err, [&]() -> bn_result {
        read_float_impl(doc, accessor, out, out_capacity);
        return BN_OK;
    });
}

extern "C" bn_result bn_gltf_accessor_read_index(const bn_gltf_doc *doc, int accessor, uint32_t *out,
                                                 size_t out_capacity, bn_error *err)
{
    if (!doc || (!out && out_capacity))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_accessor_read_index: doc and out are required");
    return guard(err, [&]() -> bn_result {
        read_index_impl(doc, accessor, out, out_capacity);
        return BN_OK;
    });
}

namespace {

// >>save: edit conversion

/* nlohmann JSON -> tinygltf::Value with the explicit constructors. tinygltf
 * writes NaN/Inf, null and empty arrays/objects as null (which a reader then
 * drops), so those are refused; integers outside int32 become REAL (exact up
 * to 2^53, beyond which they are refused). */
tinygltf::Value to_value(const json &j, const std::string &where, bool top)
{
    switch (j.type()) {
    case json::value_t::boolean: return tinygltf::Value(j.get<bool>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: {
        const bool uns = j.is_number_unsigned();
        const unsigned long long u = uns ? j.get<unsigned long long>() : 0;
        const long long s = uns ? 0 : j.get<long long>();
        if (uns ? u <= static_cast<unsigned long long>(INT_MAX) : (s >= INT_MIN && s <= INT_MAX))
            return tinygltf::Value(static_cast<int>(uns ? static_cast<long long>(u) : s));
        const long long lim = 1LL << 53; /* doubles hold every integer up to 2^53 exactly */
        if (uns ? u > static_cast<unsigned long long>(lim) : (s > lim || s < -lim))
            fail(BN_ERR_INVALID, where + ": integer beyond 2^53 cannot be written exactly");
        return tinygltf::Value(uns ? static_cast<double>(u) : static_cast<double>(s));
    }
    case json::value_t::number_float: {
        const double d = j.get<double>();
        if (!std::isfinite(d))
            fail(BN_ERR_INVALID, where + ": NaN or infinity");
        return tinygltf::Value(d);
    }
    case json::value_t::string: return tinygltf::Value(j.get<std::string>());
    case json::value_t::array: {
        if (j.empty())
            fail(BN_ERR_INVALID, where + ": empty array (tinygltf would write null)");
        tinygltf::Value::Array a;
        a.reserve(j.size());
        size_t i = 0;
        for (const json &c : j)
            a.push_back(to_value(c, where + "/" + num(i++), false));
        return tinygltf::Value(std::move(a));
    }
    case json::value_t::object: {
        if (j.empty() && !top)
            fail(BN_ERR_INVALID, where + ": empty object (tinygltf would write null)");
        tinygltf::Value::Object o;
        for (auto it = j.begin(); it != j.end(); ++it)
            o.emplace(it.key(), to_value(*it, where + "/" + ptr_token(it.key()), false));
        return tinygltf::Value(std::move(o));
    }
    case json::value_t::null: fail(BN_ERR_INVALID, where + ": null (tinygltf drops it)");
    default: fail(BN_ERR_INVALID, where + ": unsupported JSON value");
    }
}

tinygltf::Value parse_edit_json(const char *text, const std::string &where)
{
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception &e) {
        /* nlohmann refuses NaN/Infinity literals and numbers that overflow a
         * double (1e400: "number overflow", error 406). */
        fail(BN_ERR_INVALID, where + ": invalid JSON: " + e.what());
    }
    if (!j.is_object())
        fail(BN_ERR_INVALID, where + ": the " + kExtName + " value must be a JSON object");
    return to_value(j, where, true);
}

// >>save: model copy, buffers, Draco

struct Span {
    const uint8_t *p;
    size_t n;
};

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

template <class T> std::vector<uint8_t> le_bytes(const T *v, size_t n)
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

std::vector<uint8_t> le_u16(const uint32_t *v, size_t n)
{
    std::vector<uint8_t> out(n * 2);
    for (size_t i = 0; i < n; i++) {
        out[2 * i] = static_cast<uint8_t>(v[i] & 0xFF);
        out[2 * i + 1] = static_cast<uint8_t>((v[i] >> 8) & 0xFF);
    }
    return out;
}

void copy_model(const tinygltf::Model &M, tinygltf::Model *S)
{
    S->accessors = M.accessors;
    S->animations = M.animations;
    S->bufferViews = M.bufferViews;
    S->materials = M.materials;
    S->meshes = M.meshes;
    S->nodes = M.nodes;
    S->textures = M.textures;
    S->skins = M.skins;
    S->samplers = M.samplers;
    S->cameras = M.cameras;
    S->scenes = M.scenes;
    S->lights = M.lights;
    S->defaultScene = M.defaultScene;
    S->extensionsUsed = M.extensionsUsed;
    S->extensionsRequired = M.extensionsRequired;
    S->asset = M.asset;
    S->extras = M.extras;
    S->extensions = M.extensions;
    S->extras_json_string = M.extras_json_string;
    S->extensions_json_string = M.extensions_json_string;
    /* Images without their decoded pixels; buffers are written by the
     * post-pass from SaveCtx::src. */
    for (const tinygltf::Image &src : M.images) {
        tinygltf::Image im;
        im.name = src.name;
        im.width = src.width;
        im.height = src.height;
        im.component = src.component;
        im.bits = src.bits;
        im.pixel_type = src.pixel_type;
        im.bufferView = src.bufferView;
        im.mimeType = src.mimeType;
        im.uri = src.uri;
        im.extras = src.extras;
        im.extensions = src.extensions;
        im.extras_json_string = src.extras_json_string;
        im.extensions_json_string = src.extensions_json_string;
        im.as_is = src.as_is;
        S->images.push_back(std::move(im));
    }
}

void minmax_of(const float *v, size_t count, int nc, std::vector<double> *mn, std::vector<double> *mx)
{
    mn->assign(size_t(nc), 0.0);
    mx->assign(size_t(nc), 0.0);
    for (int c = 0; c < nc; c++) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (size_t i = 0; i < count; i++) {
            const double x = v[i * size_t(nc) + size_t(c)];
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
        (*mn)[size_t(c)] = lo;
        (*mx)[size_t(c)] = hi;
    }
}

/* How many core references each accessor has (attributes, indices, targets,
 * animation samplers, skins). */
std::vector<int> accessor_refs(const tinygltf::Model &S)
{
    std::vector<int> r(S.accessors.size(), 0);
    auto add = [&](int a) {
        if (a >= 0 && size_t(a) < r.size())
            r[size_t(a)]++;
    };
    for (const auto &m : S.meshes)
        for (const auto &p : m.primitives) {
            add(p.indices);
            for (const auto &at : p.attributes)
                add(at.second);
            for (const auto &t : p.targets)
                for (const auto &at : t)
                    add(at.second);
        }
    for (const auto &an : S.animations)
        for (const auto &s : an.samplers) {
            add(s.input);
            add(s.output);
        }
    for (const auto &s : S.skins)
        add(s.inverseBindMatrices);
    return r;
}

const char *const kDracoAttrs[4] = {"POSITION", "NORMAL", "TEXCOORD_0", "TANGENT"};
const int kDracoComps[4] = {3, 3, 2, 4};

/* Can this primitive be Draco-encoded? Then its key: the accessors it uses
 * (primitives with the same key share one encoding and one set of accessors,
 * e.g. the 98 spheres of MetalRoughSpheres that reuse one sphere). */
bool draco_key(const tinygltf::Primitive &p, std::string *key)
{
    if (p.mode != TINYGLTF_MODE_TRIANGLES || !p.targets.empty() || !p.attributes.count("POSITION"))
        return false;
    for (const auto &at : p.attributes)
        if (std::find_if(std::begin(kDracoAttrs), std::end(kDracoAttrs),
                         [&](const char *n) { return at.first == n; }) == std::end(kDracoAttrs))
            return false;
    *key = num(p.indices);
    for (const char *n : kDracoAttrs) {
        auto it = p.attributes.find(n);
        *key += "," + num(it == p.attributes.end() ? -1 : it->second);
    }
    return true;
}

struct DracoDone {
    std::map<std::string, int> attributes;
    int indices;
    tinygltf::Value ext;
};

void draco_encode_all(SaveCtx *ctx, bool fallback)
{
    const bn_gltf_doc *doc = ctx->doc;
    tinygltf::Model &S = ctx->S;
    std::vector<int> refs = accessor_refs(S);
    /* references to each accessor from primitives of each key: an accessor
     * is changed in place only when nothing else uses it */
    std::map<std::string, std::map<int, int>> key_refs;
    for (const auto &m : S.meshes)
        for (const auto &p : m.primitives) {
            std::string key;
            if (!draco_key(p, &key))
                continue;
            if (p.indices >= 0)
                key_refs[key][p.indices]++;
            for (const auto &at : p.attributes)
                key_refs[key][at.second]++;
        }
    std::map<std::string, DracoDone> done;
    for (size_t mi = 0; mi < S.meshes.size(); mi++) {
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            const std::string where = prim_ptr(mi, pi);
            std::string key;
            if (!draco_key(p, &key)) {
                if (p.mode == TINYGLTF_MODE_TRIANGLES)
                    doc->warning("save: " + where + " not Draco-encoded (it has no POSITION, attributes other than "
                                                    "POSITION, NORMAL, TEXCOORD_0, TANGENT, or morph targets)");
                continue;
            }
            auto hit = done.find(key);
            if (hit != done.end()) {
                for (const auto &at : hit->second.attributes)
                    p.attributes[at.first] = at.second;
                p.indices = hit->second.indices;
                p.extensions[kDraco] = hit->second.ext;
                continue;
            }
            const std::map<int, int> &mine = key_refs[key];
            auto in_place = [&](int acc) {
                auto it = mine.find(acc);
                return acc >= 0 && it != mine.end() && refs[size_t(acc)] == it->second;
            };
            int accs[4];
            std::vector<float> data[4];
            size_t nv = 0;
            bool ok = true;
            for (int k = 0; k < 4 && ok; k++) {
                auto it = p.attributes.find(kDracoAttrs[k]);
                accs[k] = it == p.attributes.end() ? -1 : it->second;
                if (accs[k] < 0)
                    continue;
                const tinygltf::Accessor &acc = doc->model.accessors[size_t(accs[k])];
                if (type_components(acc.type) != kDracoComps[k] || acc.type == TINYGLTF_TYPE_MAT2) {
                    ok = false;
                    break;
                }
                data[k] = read_floats(doc, accs[k]);
                if (k == 0)
                    nv = acc.count;
                else if (acc.count != nv)
                    ok = false;
                for (float f : data[k])
                    if (!std::isfinite(f))
                        ok = false;
            }
            if (!ok || nv == 0) {
                doc->warning("save: " + where + " not Draco-encoded (attribute types or counts do not fit)");
                continue;
            }
            std::vector<uint32_t> idx;
            if (p.indices >= 0) {
                idx.resize(doc->model.accessors[size_t(p.indices)].count);
                read_index_impl(doc, p.indices, idx.data(), idx.size());
            } else {
                idx.resize(nv);
                for (size_t i = 0; i < nv; i++)
                    idx[i] = static_cast<uint32_t>(i);
            }
            if (idx.size() < 3 || idx.size() % 3 != 0) {
                doc->warning("save: " + where + " not Draco-encoded (no whole triangles)");
                continue;
            }
            for (uint32_t v : idx)
                if (v >= nv)
                    fail(BN_ERR_INVALID, doc->name + ": " + where + ": index " + num(size_t(v)) + " out of range (" +
                                             num(nv) + " vertices)");
            DracoInput in;
            in.num_points = nv;
            in.position = data[0].data();
            in.normal = accs[1] >= 0 ? data[1].data() : nullptr;
            in.texcoord = accs[2] >= 0 ? data[2].data() : nullptr;
            in.tangent = accs[3] >= 0 ? data[3].data() : nullptr;
            in.num_faces = idx.size() / 3;
            in.indices = idx.data();
            DracoOutput out;
            const std::string why = bn_gltf_internal::draco_encode_mesh(in, &out);
            if (!why.empty())
                fail(BN_ERR_UNSUPPORTED, doc->name + ": " + where + ": Draco encoding failed: " + why);

            const int enc_view = ctx->add_view(std::move(out.bytes), 0);
            DracoDone rec;
            tinygltf::Value::Object dattrs;
            const int ids[4] = {out.id_position, out.id_normal, out.id_texcoord, out.id_tangent};
            const std::vector<float> *dec[4] = {&out.position, &out.normal, &out.texcoord, &out.tangent};
            for (int k = 0; k < 4; k++) {
                if (accs[k] < 0)
                    continue;
                dattrs[kDracoAttrs[k]] = tinygltf::Value(ids[k]);
                const tinygltf::Accessor orig = S.accessors[size_t(accs[k])];
                /* POSITION needs min/max (glTF 2.0); others keep them if they had them */
                const bool minmax = !orig.minValues.empty() || k == 0;
                int ai = accs[k];
                if (!in_place(ai)) {
                    S.accessors.push_back(orig);
                    ai = int(S.accessors.size() - 1);
                    refs.push_back(0);
                }
                tinygltf::Accessor &acc = S.accessors[size_t(ai)];
                acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
                acc.normalized = false;
                acc.count = out.num_points;
                acc.byteOffset = 0;
                acc.sparse = tinygltf::Accessor().sparse;
                acc.minValues.clear();
                acc.maxValues.clear();
                if (minmax)
                    minmax_of(dec[k]->data(), out.num_points, kDracoComps[k], &acc.minValues, &acc.maxValues);
                acc.bufferView = fallback ? ctx->add_view(le_bytes(dec[k]->data(), dec[k]->size()),
                                                          TINYGLTF_TARGET_ARRAY_BUFFER)
                                          : -1;
                p.attributes[kDracoAttrs[k]] = ai;
                rec.attributes[kDracoAttrs[k]] = ai;
            }
            /* indices: 16-bit when every index fits below 65535 (the largest
             * value of a type is reserved as a primitive restart index) */
            const bool u16 = out.num_points < 65535;
            int ii = p.indices;
            if (!in_place(ii)) {
                tinygltf::Accessor na;
                if (ii >= 0)
                    na = S.accessors[size_t(ii)];
                S.accessors.push_back(na);
                ii = int(S.accessors.size() - 1);
                refs.push_back(0);
            }
            tinygltf::Accessor &ia = S.accessors[size_t(ii)];
            const bool had_minmax = !ia.minValues.empty();
            ia.componentType = u16 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
            ia.type = TINYGLTF_TYPE_SCALAR;
            ia.normalized = false;
            ia.count = out.indices.size();
            ia.byteOffset = 0;
            ia.sparse = tinygltf::Accessor().sparse;
            ia.minValues.clear();
            ia.maxValues.clear();
            if (had_minmax && !out.indices.empty()) {
                const auto mm = std::minmax_element(out.indices.begin(), out.indices.end());
                ia.minValues.push_back(*mm.first);
                ia.maxValues.push_back(*mm.second);
            }
            if (fallback) {
                std::vector<uint8_t> ib = u16 ? le_u16(out.indices.data(), out.indices.size())
                                              : le_bytes(out.indices.data(), out.indices.size());
                ia.bufferView = ctx->add_view(std::move(ib), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            } else {
                ia.bufferView = -1;
            }
            p.indices = ii;
            rec.indices = ii;
            tinygltf::Value::Object ext;
            ext["bufferView"] = tinygltf::Value(enc_view);
            ext["attributes"] = tinygltf::Value(std::move(dattrs));
            rec.ext = tinygltf::Value(std::move(ext));
            p.extensions[kDraco] = rec.ext;
            done.emplace(key, std::move(rec));
            ctx->draco_encoded++;
            if (!fallback)
                ctx->draco_required = true;
        }
    }
}

// >>save: post-pass on the serialized JSON

bool keep_uri_writer(const std::string *, const std::string *, const tinygltf::Image *image, bool, std::string *out_uri,
                     void *)
{
    /* Never let tinygltf re-encode or write an image: the uri is kept. */
    *out_uri = image->uri;
    return true;
}

/* Put back an object's raw "extensions"/"extras" (lost partly in tinygltf's
 * Value); keys in `skip` keep what tinygltf wrote (our own edits). */
void restore_raw(json *obj, const std::string &ext_raw, const std::string &extras_raw,
                 const std::set<std::string> &skip)
{
    const bool has_ext = !is_null_json_text(ext_raw), has_extras = !is_null_json_text(extras_raw);
    if (!has_ext && !has_extras)
        return;
    if (obj->is_null())
        *obj = json::object();
    if (!obj->is_object())
        return;
    if (has_ext) {
        const json raw = json::parse(ext_raw);
        if (raw.is_object()) {
            json ext = obj->contains("extensions") && (*obj)["extensions"].is_object() ? (*obj)["extensions"]
                                                                                        : json::object();
            for (auto it = raw.begin(); it != raw.end(); ++it)
                if (!skip.count(it.key()))
                    ext[it.key()] = *it;
            if (ext.empty())
                obj->erase("extensions");
            else
                (*obj)["extensions"] = ext;
        }
    }
    if (has_extras)
        (*obj)["extras"] = json::parse(extras_raw);
}

json *array_item(json &J, const char *key, size_t i)
{
    if (!J.contains(key) || !J[key].is_array() || i >= J[key].size())
        return nullptr;
    return &J[key][i];
}

template <class T> void restore_array(json &J, const char *key, const std::vector<T> &items, size_t n)
{
    for (size_t i = 0; i < std::min(n, items.size()); i++)
        if (json *o = array_item(J, key, i))
            restore_raw(o, items[i].extensions_json_string, items[i].extras_json_string, {});
}

void restore_all(json &J, const SaveCtx &ctx)
{
    const tinygltf::Model &M = ctx.doc->model;
    const std::set<std::string> burnish = {kExtName}, none;
    restore_raw(&J, M.extensions_json_string, M.extras_json_string, ctx.edited_root ? burnish : none);
    if (J.contains("asset"))
        restore_raw(&J["asset"], M.asset.extensions_json_string, M.asset.extras_json_string, none);
    restore_array(J, "accessors", M.accessors, M.accessors.size());
    restore_array(J, "images", M.images, M.images.size());
    restore_array(J, "textures", M.textures, M.textures.size());
    restore_array(J, "samplers", M.samplers, M.samplers.size());
    restore_array(J, "scenes", M.scenes, M.scenes.size());
    restore_array(J, "cameras", M.cameras, M.cameras.size());
    restore_array(J, "animations", M.animations, M.animations.size());
    restore_array(J, "skins", M.skins, M.skins.size());
    for (size_t i = 0; i < M.bufferViews.size(); i++)
        if (json *o = array_item(J, "bufferViews", i))
            restore_raw(o, std::string(), M.bufferViews[i].extras_json_string, none);
    for (size_t i = 0; i < M.materials.size(); i++) {
        json *o = array_item(J, "materials", i);
        if (!o)
            continue;
        const tinygltf::Material &mt = M.materials[i];
        restore_raw(o, mt.extensions_json_string, mt.extras_json_string, ctx.edited_mat[i] ? burnish : none);
        auto sub = [&](const char *k, const std::string &e, const std::string &x) {
            if (is_null_json_text(e) && is_null_json_text(x))
                return;
            restore_raw(&(*o)[k], e, x, none);
        };
        const auto &pbr = mt.pbrMetallicRoughness;
        sub("pbrMetallicRoughness", pbr.extensions_json_string, pbr.extras_json_string);
        if (o->contains("pbrMetallicRoughness")) {
            json &pj = (*o)["pbrMetallicRoughness"];
            if (pj.contains("baseColorTexture"))
                restore_raw(&pj["baseColorTexture"], pbr.baseColorTexture.extensions_json_string,
                            pbr.baseColorTexture.extras_json_string, none);
            if (pj.contains("metallicRoughnessTexture"))
                restore_raw(&pj["metallicRoughnessTexture"], pbr.metallicRoughnessTexture.extensions_json_string,
                            pbr.metallicRoughnessTexture.extras_json_string, none);
        }
        if (o->contains("normalTexture"))
            restore_raw(&(*o)["normalTexture"], mt.normalTexture.extensions_json_string,
                        mt.normalTexture.extras_json_string, none);
        if (o->contains("occlusionTexture"))
            restore_raw(&(*o)["occlusionTexture"], mt.occlusionTexture.extensions_json_string,
                        mt.occlusionTexture.extras_json_string, none);
        if (o->contains("emissiveTexture"))
            restore_raw(&(*o)["emissiveTexture"], mt.emissiveTexture.extensions_json_string,
                        mt.emissiveTexture.extras_json_string, none);
    }
    for (size_t i = 0; i < M.nodes.size(); i++)
        if (json *o = array_item(J, "nodes", i))
            restore_raw(o, M.nodes[i].extensions_json_string, M.nodes[i].extras_json_string,
                        ctx.edited_node[i] ? burnish : none);
    const std::set<std::string> draco = {kDraco};
    for (size_t mi = 0; mi < M.meshes.size(); mi++) {
        json *mo = array_item(J, "meshes", mi);
        if (!mo)
            continue;
        restore_raw(mo, M.meshes[mi].extensions_json_string, M.meshes[mi].extras_json_string, none);
        for (size_t pi = 0; pi < M.meshes[mi].primitives.size(); pi++) {
            if (!mo->contains("primitives") || pi >= (*mo)["primitives"].size())
                continue;
            const tinygltf::Primitive &p = M.meshes[mi].primitives[pi];
            restore_raw(&(*mo)["primitives"][pi], p.extensions_json_string, p.extras_json_string, draco);
        }
    }
    /* tinygltf writes an empty scene as null, which is not valid glTF. */
    if (J.contains("scenes") && J["scenes"].is_array())
        for (json &s : J["scenes"])
            if (s.is_null())
                s = json::object();
    /* tinygltf casts integer min/max through int: write them from the model. */
    for (size_t i = 0; i < ctx.S.accessors.size(); i++) {
        const tinygltf::Accessor &a = ctx.S.accessors[i];
        json *o = array_item(J, "accessors", i);
        if (!o || a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            continue;
        if (!a.minValues.empty()) {
            json mn = json::array(), mx = json::array();
            for (double v : a.minValues)
                mn.push_back(static_cast<long long>(std::llround(v)));
            for (double v : a.maxValues)
                mx.push_back(static_cast<long long>(std::llround(v)));
            (*o)["min"] = mn;
            (*o)["max"] = mx;
        }
    }
}

bool has_key_deep(const json &j, const char *key)
{
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            if (it.key() == key || has_key_deep(*it, key))
                return true;
    } else if (j.is_array()) {
        for (const json &c : j)
            if (has_key_deep(c, key))
                return true;
    }
    return false;
}

/* Does any extension or extras (except a primitive's Draco object) name a
 * bufferView? Then bufferViews keep their indices. */
bool extensions_reference_views(const json &j, bool in_prim)
{
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (it.key() == "extensions" && it->is_object()) {
                for (auto e = it->begin(); e != it->end(); ++e) {
                    if (in_prim && e.key() == kDraco)
                        continue;
                    if (has_key_deep(*e, "bufferView"))
                        return true;
                }
            } else if (it.key() == "extras") {
                if (has_key_deep(*it, "bufferView"))
                    return true;
            } else if (extensions_reference_views(*it, it.key() == "primitives")) {
                return true;
            }
        }
    } else if (j.is_array()) {
        for (const json &c : j)
            if (extensions_reference_views(c, in_prim))
                return true;
    }
    return false;
}

void set_list(json &J, const char *key, const std::vector<std::string> &v)
{
    if (v.empty())
        J.erase(key);
    else
        J[key] = v;
}

void fix_extension_lists(json &J, SaveCtx *ctx)
{
    std::vector<std::string> used, req;
    auto add = [](std::vector<std::string> &v, const std::string &s) {
        if (std::find(v.begin(), v.end(), s) == v.end())
            v.push_back(s);
    };
    if (J.contains("extensionsUsed") && J["extensionsUsed"].is_array())
        for (const json &s : J["extensionsUsed"])
            if (s.is_string())
                add(used, s.get<std::string>());
    if (J.contains("extensionsRequired") && J["extensionsRequired"].is_array())
        for (const json &s : J["extensionsRequired"])
            if (s.is_string())
                add(req, s.get<std::string>());
    auto has_ext = [](const json &o, const char *name) {
        return o.is_object() && o.contains("extensions") && o["extensions"].is_object() &&
               o["extensions"].contains(name);
    };
    bool burnish = ctx->any_burnish || has_ext(J, kExtName);
    for (const char *arr : {"materials", "nodes"})
        if (J.contains(arr) && J[arr].is_array())
            for (const json &o : J[arr])
                burnish = burnish || has_ext(o, kExtName);
    bool draco = false;
    if (J.contains("meshes") && J["meshes"].is_array())
        for (const json &m : J["meshes"])
            if (m.contains("primitives") && m["primitives"].is_array())
                for (const json &p : m["primitives"])
                    draco = draco || has_ext(p, kDraco);
    auto drop = [](std::vector<std::string> &v, const std::string &s) { v.erase(std::remove(v.begin(), v.end(), s), v.end()); };
    if (burnish)
        add(used, kExtName);
    drop(req, kExtName);
    drop(used, kDraco);
    drop(req, kDraco);
    if (draco) {
        add(used, kDraco);
        if (ctx->draco_required)
            add(req, kDraco);
    }
    for (const std::string &r : req) /* extensionsRequired must be a subset */
        add(used, r);
    set_list(J, "extensionsUsed", used);
    set_list(J, "extensionsRequired", req);
}

/* Compact and merge: every bufferView kept goes into one buffer, each at an
 * offset with the same remainder mod 4 as before (so every alignment rule
 * that held still holds); views no core object uses are dropped unless an
 * extension might reference bufferViews by index. */
std::vector<uint8_t> merge_views(json &J, const SaveCtx &ctx)
{
    const tinygltf::Model &S = ctx.S;
    const size_t n = S.bufferViews.size();
    std::vector<char> used(n, 0);
    auto mark = [&](const json &o, const char *k) {
        if (o.is_object() && o.contains(k) && o[k].is_number_integer()) {
            const long long v = o[k].get<long long>();
            if (v >= 0 && size_t(v) < n)
                used[size_t(v)] = 1;
        }
    };
    const bool keep_all = extensions_reference_views(J, false);
    if (keep_all)
        std::fill(used.begin(), used.end(), 1);
    if (J.contains("accessors"))
        for (const json &a : J["accessors"]) {
            mark(a, "bufferView");
            if (a.contains("sparse")) {
                if (a["sparse"].contains("indices"))
                    mark(a["sparse"]["indices"], "bufferView");
                if (a["sparse"].contains("values"))
                    mark(a["sparse"]["values"], "bufferView");
            }
        }
    if (J.contains("images"))
        for (const json &im : J["images"])
            mark(im, "bufferView");
    if (J.contains("meshes"))
        for (const json &m : J["meshes"])
            if (m.contains("primitives"))
                for (const json &p : m["primitives"])
                    if (p.contains("extensions") && p["extensions"].contains(kDraco))
                        mark(p["extensions"][kDraco], "bufferView");
    std::vector<long long> remap(n, -1);
    std::vector<uint8_t> bin;
    json views = json::array();
    for (size_t i = 0; i < n; i++) {
        if (!used[i])
            continue;
        const tinygltf::BufferView &v = S.bufferViews[i];
        if (v.buffer < 0 || size_t(v.buffer) >= ctx.src.size())
            fail(BN_ERR_INTERNAL, "bufferView " + num(i) + " has no buffer");
        const Span &s = ctx.src[size_t(v.buffer)];
        size_t end;
        if (!bn_size_add(v.byteOffset, v.byteLength, &end) || end > s.n)
            fail(BN_ERR_INVALID, ctx.doc->name + ": /bufferViews/" + num(i) + " exceeds its buffer");
        while (bin.size() % 4 != v.byteOffset % 4)
            bin.push_back(0);
        const size_t off = bin.size();
        bin.insert(bin.end(), s.p + v.byteOffset, s.p + end);
        json jv = (J.contains("bufferViews") && i < J["bufferViews"].size()) ? J["bufferViews"][i] : json::object();
        jv["buffer"] = 0;
        jv["byteLength"] = v.byteLength;
        if (off)
            jv["byteOffset"] = off;
        else
            jv.erase("byteOffset");
        remap[i] = static_cast<long long>(views.size());
        views.push_back(jv);
    }
    auto fix = [&](json &o, const char *k) {
        if (o.is_object() && o.contains(k) && o[k].is_number_integer()) {
            const long long v = o[k].get<long long>();
            if (v >= 0 && size_t(v) < n)
                o[k] = remap[size_t(v)];
        }
    };
    if (J.contains("accessors"))
        for (json &a : J["accessors"]) {
            fix(a, "bufferView");
            if (a.contains("sparse")) {
                if (a["sparse"].contains("indices"))
                    fix(a["sparse"]["indices"], "bufferView");
                if (a["sparse"].contains("values"))
                    fix(a["sparse"]["values"], "bufferView");
            }
        }
    if (J.contains("images"))
        for (json &im : J["images"])
            fix(im, "bufferView");
    if (J.contains("meshes"))
        for (json &m : J["meshes"])
            if (m.contains("primitives"))
                for (json &p : m["primitives"])
                    if (p.contains("extensions") && p["extensions"].contains(kDraco))
                        fix(p["extensions"][kDraco], "bufferView");
    if (views.empty())
        J.erase("bufferViews");
    else
        J["bufferViews"] = views;
    return bin;
}

std::string sniff_mime(const std::vector<uint8_t> &b, const std::string &declared, const std::string &uri)
{
    static const uint8_t png[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
    static const uint8_t ktx2[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    if (b.size() >= 8 && std::memcmp(b.data(), png, 8) == 0)
        return "image/png";
    if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF)
        return "image/jpeg";
    if (b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0)
        return "image/webp";
    if (b.size() >= 12 && std::memcmp(b.data(), ktx2, 12) == 0)
        return "image/ktx2";
    if (b.size() >= 4 && std::memcmp(b.data(), kExrMagic, 4) == 0)
        return "image/x-exr";
    if (!declared.empty())
        return declared;
    if (ends_with_nocase(uri, ".png"))
        return "image/png";
    if (ends_with_nocase(uri, ".jpg") || ends_with_nocase(uri, ".jpeg"))
        return "image/jpeg";
    return "application/octet-stream";
}

void mkdirs_under(const std::string &base, const std::string &rel_dir)
{
    std::string cur = base;
    size_t pos = 0;
    while (pos < rel_dir.size()) {
        size_t slash = rel_dir.find('/', pos);
        if (slash == std::string::npos)
            slash = rel_dir.size();
        const std::string seg = rel_dir.substr(pos, slash - pos);
        pos = slash + 1;
        if (seg.empty() || seg == ".")
            continue;
        cur += "/" + seg;
        if (mkdir(cur.c_str(), 0777) != 0 && errno != EEXIST)
            fail(BN_ERR_IO, cur + ": cannot create the folder: " + std::strerror(errno));
    }
}

std::string decoded_rel(const std::string &uri)
{
    char out[4096];
    bn_error e;
    bn_error_clear(&e);
    if (bn_uri_resolve("", uri.c_str(), 0, out, sizeof out, &e) != BN_OK)
        return std::string();
    return out;
}

struct Copy {
    std::string from, rel; /* source file; destination relative to the output folder */
};

void write_atomic(const std::string &path, const void *data, size_t len)
{
    bn_error e;
    bn_error_clear(&e);
    const bn_result r = bn_atomic_write(path.c_str(), data, len, &e);
    if (r != BN_OK)
        fail(r, e.msg);
}

bn_result save_impl(const bn_gltf_doc *doc, const bn_gltf_edit *edit, const std::string &path)
{
    static const bn_gltf_edit no_edit = bn_gltf_edit();
    if (!edit)
        edit = &no_edit;
    const bool glb = ends_with_nocase(path, ".glb");
    if (!glb && !ends_with_nocase(path, ".gltf"))
        fail(BN_ERR_INVALID_ARG, path + ": the output name must end in .gltf or .glb");
    const std::string out_dir = path_dirname(path);
    const std::string file = path_basename(path);
    const std::string stem = file.substr(0, file.size() - (glb ? 4 : 5));
    if (stem.empty())
        fail(BN_ERR_INVALID_ARG, path + ": empty file name");
    const tinygltf::Model &M = doc->model;

    auto is_input = [&](const std::string &p) {
        FileId id;
        if (!file_id(p, &id))
            return false;
        for (const FileId &in : doc->inputs)
            if (in == id)
                return true;
        return false;
    };
    if (is_input(path))
        fail(BN_ERR_INVALID, path + ": is the document's input (or one of its resources); refusing to overwrite it");
    for (size_t i = 0; i < M.buffers.size(); i++)
        if (!is_null_json_text(M.buffers[i].extensions_json_string))
            fail(BN_ERR_UNSUPPORTED, doc->name + ": /buffers/" + num(i) +
                                         " has extensions; buffers are merged on save, which would break them");
    for (size_t i = 0; i < M.bufferViews.size(); i++)
        if (!is_null_json_text(M.bufferViews[i].extensions_json_string))
            fail(BN_ERR_UNSUPPORTED, doc->name + ": /bufferViews/" + num(i) +
                                         " has extensions (e.g. EXT_meshopt_compression), which tinygltf cannot write");

    SaveCtx ctx;
    ctx.doc = doc;
    copy_model(M, &ctx.S);
    tinygltf::Model &S = ctx.S;
    for (const tinygltf::Buffer &b : M.buffers)
        ctx.src.push_back(Span{b.data.data(), b.data.size()});
    ctx.edited_mat.assign(M.materials.size(), 0);
    ctx.edited_node.assign(M.nodes.size(), 0);

    /* 1. the edit, validated before anything is written */
    if (edit->root_extension_json) {
        S.extensions[kExtName] = parse_edit_json(edit->root_extension_json, "edit: root " + std::string(kExtName));
        ctx.edited_root = ctx.any_burnish = true;
    }
    if (edit->material_extension_json)
        for (size_t i = 0; i < M.materials.size(); i++)
            if (const char *t = edit->material_extension_json[i]) {
                S.materials[i].extensions[kExtName] =
                    parse_edit_json(t, "edit: /materials/" + num(i) + "/extensions/" + kExtName);
                ctx.edited_mat[i] = 1;
                ctx.any_burnish = true;
            }
    if (edit->node_extension_json)
        for (size_t i = 0; i < M.nodes.size(); i++)
            if (const char *t = edit->node_extension_json[i]) {
                S.nodes[i].extensions[kExtName] =
                    parse_edit_json(t, "edit: /nodes/" + num(i) + "/extensions/" + kExtName);
                ctx.edited_node[i] = 1;
                ctx.any_burnish = true;
            }
    if (edit->base_color)
        for (size_t i = 0; i < M.materials.size(); i++) {
            if (edit->base_color_set && !edit->base_color_set[i])
                continue;
            std::vector<double> c(edit->base_color[i], edit->base_color[i] + 4);
            for (double x : c)
                if (!std::isfinite(x) || x < 0.0 || x > 1.0)
                    fail(BN_ERR_INVALID, "edit: base colour of material " + num(i) + " is not finite in [0, 1]");
            S.materials[i].pbrMetallicRoughness.baseColorFactor = c;
        }
    if (edit->generator) {
        if (!valid_utf8(edit->generator))
            fail(BN_ERR_INVALID, "edit: generator is not valid UTF-8");
        S.asset.generator = edit->generator;
    }
    if (edit->new_accessor_count && !edit->new_accessors)
        fail(BN_ERR_INVALID_ARG, "edit: new_accessors is NULL");

    /* 2. sparse accessors are written dense (bn_gltf.h RESTRICTIONS) */
    for (size_t i = 0; i < S.accessors.size(); i++) {
        tinygltf::Accessor &a = S.accessors[i];
        if (!a.sparse.isSparse)
            continue;
        a.bufferView = ctx.add_view(read_raw(doc, int(i)), 0);
        a.byteOffset = 0;
        a.sparse = tinygltf::Accessor().sparse;
    }
    /* 3. Draco-decoded primitives are written from their decoded data, with
     * min/max of that data (the file's min/max describe the data before
     * quantization; the glTF-Validator checks them against the data) */
    std::set<int> decoded_acc;
    for (size_t mi = 0; mi < S.meshes.size(); mi++)
        for (size_t pi = 0; pi < S.meshes[mi].primitives.size(); pi++) {
            tinygltf::Primitive &p = S.meshes[mi].primitives[pi];
            p.extensions.erase(kDraco);
            if (!doc->was_draco[mi][pi])
                continue;
            if (p.indices >= 0)
                decoded_acc.insert(p.indices);
            for (const auto &at : p.attributes)
                decoded_acc.insert(at.second);
        }
    for (int ai : decoded_acc) {
        tinygltf::Accessor &a = S.accessors[size_t(ai)];
        if (a.minValues.empty() && a.maxValues.empty())
            continue;
        const size_t nc = size_t(type_components(a.type));
        a.minValues.assign(nc, std::numeric_limits<double>::infinity());
        a.maxValues.assign(nc, -std::numeric_limits<double>::infinity());
        for_each_value(doc, ai, [&](size_t, int c, double x) {
            a.minValues[size_t(c)] = std::min(a.minValues[size_t(c)], x);
            a.maxValues[size_t(c)] = std::max(a.maxValues[size_t(c)], x);
        });
        if (a.count == 0) {
            a.minValues.clear();
            a.maxValues.clear();
        }
    }
    /* 4. new float accessors: indices accessor_count + i */
    for (size_t k = 0; k < edit->new_accessor_count; k++) {
        const bn_gltf_new_accessor &na = edit->new_accessors[k];
        const std::string where = "edit: new accessor " + num(k);
        if (na.components < 1 || na.components > 4 || na.count == 0 || !na.data)
            fail(BN_ERR_INVALID_ARG, where + ": needs data, count >= 1 and 1..4 components");
        size_t n;
        if (!bn_size_mul(na.count, size_t(na.components), &n) || n > kHardMaxBytes / 4)
            fail(BN_ERR_OVERFLOW, where + ": too large");
        for (size_t j = 0; j < n; j++)
            if (!std::isfinite(na.data[j]))
                fail(BN_ERR_INVALID, where + ": value " + num(j) + " is NaN or infinite");
        if (na.name && !valid_utf8(na.name))
            fail(BN_ERR_INVALID, where + ": name is not valid UTF-8");
        tinygltf::Accessor a;
        a.bufferView = ctx.add_view(le_bytes(na.data, n), 0);
        a.byteOffset = 0;
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.count = na.count;
        a.type = type_for_components(na.components);
        a.normalized = false;
        if (na.name)
            a.name = na.name;
        minmax_of(na.data, na.count, na.components, &a.minValues, &a.maxValues);
        S.accessors.push_back(a);
    }
    /* 5. optional Draco encoding */
    if (edit->draco)
        draco_encode_all(&ctx, edit->draco_fallback != 0);

    /* 6. images: GLB embeds them; .gltf copies external files next to it */
    std::vector<Copy> copies;
    std::set<std::string> taken = {stem + ".bin"};
    for (size_t i = 0; i < S.images.size(); i++) {
        tinygltf::Image &im = S.images[i];
        if (im.uri.empty())
            continue;
        const bool data_uri = bn_uri_is_data(im.uri.c_str()) != 0;
        if (glb) {
            std::vector<uint8_t> bytes;
            if (data_uri) {
                uint8_t *dd = nullptr;
                size_t dl = 0;
                char dmime[128];
                bn_error e;
                bn_error_clear(&e);
                const bn_result r =
                    bn_data_uri_decode(im.uri.c_str(), doc->max_data_uri_bytes, dmime, sizeof dmime, &dd, &dl, &e);
                if (r != BN_OK)
                    fail(r, doc->name + ": /images/" + num(i) + "/uri: " + e.msg);
                std::unique_ptr<uint8_t, void (*)(void *)> hold(dd, std::free);
                bytes.assign(dd, dd + dl);
                if (im.mimeType.empty())
                    im.mimeType = dmime;
            } else {
                if (doc->image_path[i].empty())
                    fail(BN_ERR_INVALID, doc->name + ": /images/" + num(i) + ": no source file to embed");
                read_file(doc->image_path[i], doc->max_file_bytes, &bytes, nullptr, "image " + num(i));
            }
            if (bytes.empty())
                fail(BN_ERR_INVALID, doc->name + ": /images/" + num(i) + ": empty image data");
            im.mimeType = sniff_mime(bytes, im.mimeType, im.uri);
            im.bufferView = ctx.add_view(std::move(bytes), 0);
            im.uri.clear();
        } else if (!data_uri) {
            const std::string &from = doc->image_path[i];
            if (from.empty())
                continue;
            std::string rel = decoded_rel(im.uri);
            if (rel.empty()) {
                /* escapes the output folder (allowed at load): copy by name */
                std::string base = path_basename(from), cand = base;
                for (int k = 1; taken.count(cand); k++)
                    cand = std::to_string(k) + "-" + base;
                rel = cand;
                im.uri = pct_encode(cand);
            }
            if (taken.count(rel) && rel != stem + ".bin")
                continue; /* the same file referenced twice */
            if (rel == stem + ".bin")
                fail(BN_ERR_INVALID, path + ": an image uses the name of the output's .bin file");
            taken.insert(rel);
            if (doc->image_missing[i]) {
                doc->warning("save: image " + num(i) + " (" + from + ") could not be read; its uri is kept");
                continue;
            }
            copies.push_back(Copy{from, rel});
        }
    }

    /* 7. tinygltf serializes; our post-pass fixes what it loses */
    S.buffers.clear();
    tinygltf::TinyGLTF writer;
    writer.SetImageWriter(&keep_uri_writer, nullptr);
    std::ostringstream os;
    if (!writer.WriteGltfSceneToStream(&S, os, false, false))
        fail(BN_ERR_INTERNAL, path + ": tinygltf could not serialize the document");
    json J = json::parse(os.str());
    restore_all(J, ctx);
    fix_extension_lists(J, &ctx);
    std::vector<uint8_t> bin = merge_views(J, ctx);
    const std::string bin_name = stem + ".bin";
    if (bin.empty()) {
        J.erase("buffers");
    } else {
        json b = json::object();
        b["byteLength"] = bin.size();
        if (!glb)
            b["uri"] = pct_encode(bin_name);
        J["buffers"] = json::array({b});
    }

    /* 8. write: .bin and images first, the document last */
    if (glb) {
        std::string text = J.dump();
        while (text.size() % 4)
            text += ' ';
        const size_t binpad = (4 - bin.size() % 4) % 4;
        const uint64_t total = 12u + 8u + text.size() + (bin.empty() ? 0u : 8u + bin.size() + binpad);
        if (total > 0xFFFFFFFFull)
            fail(BN_ERR_UNSUPPORTED, path + ": a GLB holds at most 4 GiB");
        std::string out;
        out.reserve(static_cast<size_t>(total));
        out += "glTF";
        wr32(&out, 2);
        wr32(&out, static_cast<uint32_t>(total));
        wr32(&out, static_cast<uint32_t>(text.size()));
        wr32(&out, 0x4E4F534Au);
        out += text;
        if (!bin.empty()) {
            wr32(&out, static_cast<uint32_t>(bin.size() + binpad));
            wr32(&out, 0x004E4942u);
            out.append(reinterpret_cast<const char *>(bin.data()), bin.size());
            out.append(binpad, '\0');
        }
        write_atomic(path, out.data(), out.size());
        return BN_OK;
    }
    const std::string bin_path = out_dir + "/" + bin_name;
    if (!bin.empty() && is_input(bin_path))
        fail(BN_ERR_INVALID, bin_path + ": is one of the document's inputs; refusing to overwrite it");
    for (const Copy &c : copies) {
        const std::string to = out_dir + "/" + c.rel;
        FileId a, b;
        if (file_id(to, &b) && file_id(c.from, &a) && a == b)
            continue;
        if (is_input(to))
            fail(BN_ERR_INVALID, to + ": is one of the document's inputs; refusing to overwrite it");
    }
    const std::string text = J.dump(2) + "\n";
    if (!bin.empty())
        write_atomic(bin_path, bin.data(), bin.size());
    for (const Copy &c : copies) {
        const std::string to = out_dir + "/" + c.rel;
        FileId a, b;
        if (file_id(to, &b) && file_id(c.from, &a) && a == b)
            continue; /* saving next to the input: the image is already there */
        std::vector<unsigned char> bytes;
        read_file(c.from, doc->max_file_bytes, &bytes, nullptr, "image");
        const std::string sub = path_dirname(c.rel);
        if (sub != ".")
            mkdirs_under(out_dir, sub);
        write_atomic(to, bytes.data(), bytes.size());
    }
    write_atomic(path, text.data(), text.size());
    return BN_OK;
}

} // namespace

// >>C API: save

extern "C" bn_result bn_gltf_save(const bn_gltf_doc *doc, const bn_gltf_edit *edit, const char *path, bn_error *err)
{
    if (!doc || !path || !*path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_save: doc and path are required");
    return guard(err, [&]() -> bn_result { return save_impl(doc, edit, path); });
}
