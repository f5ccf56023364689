/* gltf_accessor.hpp: reading accessor data (glTF 2.0 "Accessors"), for the
 * C API (bn_gltf_accessor_read_*) and for the save (Draco encoding, sparse
 * accessors written dense, min/max of decoded data). */
#ifndef BN_GLTF_ACCESSOR_HPP
#define BN_GLTF_ACCESSOR_HPP

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bn/bn_checked.h"
#include "gltf_doc.hpp"

namespace bn_gltf_internal {

/* Element layout of an accessor: matrix columns of 1- and 2-byte components
 * start on 4-byte boundaries (glTF 2.0 "Data Alignment"). */
struct Layout {
    int ct = 0, csize = 0, ncomp = 0, rows = 0, cols = 0;
    size_t col_stride = 0, elem_size = 0;
};

Layout layout_of(const tinygltf::Accessor &a, const std::string &where);

/* One component of type ct at p (little-endian), as a double. */
double read_component(const uint8_t *p, int ct);

/* The bytes [off, off + need) of bufferView bv, checked against the view and
 * its buffer with overflow-checked arithmetic. */
const uint8_t *view_bytes(const tinygltf::Model &m, int bv, size_t off, size_t need, const std::string &where);

/* Accessor index of doc, checked (BN_ERR_INVALID_ARG when out of range). */
const tinygltf::Accessor &accessor_at(const bn_gltf_doc *doc, int index);

/* Calls put(i, c, value) for every component c of every element i, sparse
 * substitution applied; values are the raw numbers (not normalized). */
template <class Put> inline void for_each_value(const bn_gltf_doc *doc, int index, Put &&put)
{
    const tinygltf::Model &m = doc->model;
    const std::string where = doc->name + ": /accessors/" + num(index);
    const tinygltf::Accessor &a = accessor_at(doc, index);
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

/* Into out[0 .. count * components): floats (normalized integers mapped to
 * [0, 1] or [-1, 1]), resp. indices of a SCALAR unsigned accessor. */
void read_float_impl(const bn_gltf_doc *doc, int index, float *out, size_t cap);
void read_index_impl(const bn_gltf_doc *doc, int index, uint32_t *out, size_t cap);

/* The whole accessor as floats. */
std::vector<float> read_floats(const bn_gltf_doc *doc, int index);

/* Raw, tightly packed elements (matrix column padding kept), sparse applied:
 * used to write a sparse accessor densely with its own component type. */
std::vector<uint8_t> read_raw(const bn_gltf_doc *doc, int index);

} // namespace bn_gltf_internal

#endif
