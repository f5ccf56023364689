/* bn_draco_enc.h: internal (C++) interface between the glTF shim and its
 * Draco encoder translation unit (bn_draco_enc.cpp). Not installed, not C.
 */
#ifndef BN_DRACO_ENC_H
#define BN_DRACO_ENC_H

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bn_gltf_internal {

/* Quantization used by the encoder, in bits (documented with the reason in
 * bn_draco_enc.cpp). A decoded position differs from its input by at most
 * half a quantization step, range / (2 * (2^14 - 1)) per component, where
 * range is the largest extent of the positions over the three axes. */
enum { kDracoPositionBits = 14, kDracoNormalBits = 10, kDracoTexcoordBits = 12 };

/* One indexed triangle mesh, float attributes, num_points vertices. */
struct DracoInput {
    size_t num_points = 0;
    const float *position = nullptr; /* 3 per point, required */
    const float *normal = nullptr;   /* 3 per point or null */
    const float *texcoord = nullptr; /* 2 per point or null (TEXCOORD_0) */
    const float *tangent = nullptr;  /* 4 per point or null */
    size_t num_faces = 0;
    const uint32_t *indices = nullptr; /* 3 per face, each < num_points */
};

/* The encoded bytes plus the mesh exactly as a Draco decoder returns it
 * (vertex count and order may differ from the input). */
struct DracoOutput {
    std::vector<uint8_t> bytes;
    int id_position = -1, id_normal = -1, id_texcoord = -1, id_tangent = -1; /* Draco unique ids */
    size_t num_points = 0;
    std::vector<float> position, normal, texcoord, tangent;
    std::vector<uint32_t> indices; /* 3 per decoded face */
};

/* Encode, then decode the encoded bytes again. Returns "" on success, else a
 * one-line reason. Throws std::bad_alloc on memory exhaustion. */
std::string draco_encode_mesh(const DracoInput &in, DracoOutput *out);

} // namespace bn_gltf_internal

#endif
