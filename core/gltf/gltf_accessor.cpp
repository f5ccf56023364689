/* gltf_accessor.cpp: accessor reading (gltf_accessor.hpp) and its C API,
 * bn_gltf_accessor_read_float and bn_gltf_accessor_read_index. */
#include <algorithm>
#include <cstring>

#include "bn/bn_checked.h"
#include "gltf_accessor.hpp"
#include "gltf_doc.hpp"

namespace bn_gltf_internal {

namespace {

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

size_t checked_count(const bn_gltf_doc *doc, int index, size_t cap, bool index_mode)
{
    const tinygltf::Accessor &a = accessor_at(doc, index);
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

} // namespace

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

const tinygltf::Accessor &accessor_at(const bn_gltf_doc *doc, int index)
{
    const tinygltf::Model &m = doc->model;
    if (index < 0 || size_t(index) >= m.accessors.size())
        fail(BN_ERR_INVALID_ARG, doc->name + ": accessor " + num(index) + " out of range (" +
                                     num(m.accessors.size()) + " accessors)");
    return m.accessors[size_t(index)];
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

namespace {

/* A bn_gltf_accessor_read_* call: arguments checked, then read inside guard. */
template <class T>
bn_result read_api(const char *fn, const bn_gltf_doc *doc, int accessor, T *out, size_t out_capacity, bn_error *err,
                   void (*read)(const bn_gltf_doc *, int, T *, size_t))
{
    if (!doc || (!out && out_capacity))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: doc and out are required", fn);
    return guard(err, [&]() -> bn_result {
        read(doc, accessor, out, out_capacity);
        return BN_OK;
    });
}

} // namespace

} // namespace bn_gltf_internal

using namespace bn_gltf_internal;

extern "C" bn_result bn_gltf_accessor_read_float(const bn_gltf_doc *doc, int accessor, float *out,
                                                 size_t out_capacity, bn_error *err)
{
    return read_api("bn_gltf_accessor_read_float", doc, accessor, out, out_capacity, err, read_float_impl);
}

extern "C" bn_result bn_gltf_accessor_read_index(const bn_gltf_doc *doc, int accessor, uint32_t *out,
                                                 size_t out_capacity, bn_error *err)
{
    return read_api("bn_gltf_accessor_read_index", doc, accessor, out, out_capacity, err, read_index_impl);
}
