/* bn_draco_enc.cpp: Draco mesh encoding for bn_gltf_save (draco::Encoder),
 * with a decode of our own bytes so that the glTF accessors describe the
 * mesh a loader will actually get (KHR_draco_mesh_compression: "Draco
 * compression may change the order and number of vertices").
 *
 * Quantization (bits per component):
 *   POSITION   14  gltfpack's default (-vp 14); at most range / 32766 error
 *                  per component, i.e. 0.03 mm on a 1 m object;
 *   NORMAL     10  the Draco Unity plugin's default (gltfpack uses 8); about
 *                  0.1 degree after Draco's octahedral mapping;
 *   TEXCOORD_0 12  gltfpack's default (-vt 12); range / 8190 per component;
 *   TANGENT    not quantized (a GENERIC attribute in Draco; stored as float).
 * Other settings are Draco's defaults (edgebreaker, speed 5).
 */
#include "bn_draco_enc.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

namespace bn_gltf_internal {

namespace {

int add_float_attribute(draco::Mesh *mesh, draco::GeometryAttribute::Type type, int ncomp, const float *data,
                        size_t n)
{
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, static_cast<uint8_t>(ncomp), draco::DT_FLOAT32, false,
            static_cast<int64_t>(sizeof(float)) * ncomp, 0);
    const int att = mesh->AddAttribute(ga, true, static_cast<draco::AttributeValueIndex::ValueType>(n));
    if (att < 0)
        return -1;
    draco::PointAttribute *pa = mesh->attribute(att);
    for (size_t i = 0; i < n; i++)
        pa->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), data + i * size_t(ncomp));
    return static_cast<int>(pa->unique_id());
}

bool read_back(const draco::Mesh &mesh, int unique_id, int ncomp, std::vector<float> *out)
{
    if (unique_id < 0)
        return true;
    const draco::PointAttribute *pa = mesh.GetAttributeByUniqueId(static_cast<uint32_t>(unique_id));
    if (!pa || pa->num_components() != ncomp)
        return false;
    const size_t n = mesh.num_points();
    out->assign(n * size_t(ncomp), 0.0f);
    for (size_t i = 0; i < n; i++) {
        const draco::AttributeValueIndex avi = pa->mapped_index(draco::PointIndex(static_cast<uint32_t>(i)));
        if (!pa->ConvertValue<float>(avi, static_cast<int8_t>(ncomp), out->data() + i * size_t(ncomp)))
            return false;
    }
    return true;
}

} // namespace

std::string draco_encode_mesh(const DracoInput &in, DracoOutput *out)
{
    if (!in.position || in.num_points == 0 || in.num_faces == 0 || !in.indices)
        return "empty mesh";
    if (in.num_points > 0x7fffffffu || in.num_faces > 0x7fffffffu / 3u)
        return "mesh too large for Draco";
    draco::Mesh mesh;
    mesh.set_num_points(static_cast<uint32_t>(in.num_points));
    out->id_position = add_float_attribute(&mesh, draco::GeometryAttribute::POSITION, 3, in.position, in.num_points);
    if (in.normal)
        out->id_normal = add_float_attribute(&mesh, draco::GeometryAttribute::NORMAL, 3, in.normal, in.num_points);
    if (in.texcoord)
        out->id_texcoord =
            add_float_attribute(&mesh, draco::GeometryAttribute::TEX_COORD, 2, in.texcoord, in.num_points);
    if (in.tangent)
        out->id_tangent = add_float_attribute(&mesh, draco::GeometryAttribute::GENERIC, 4, in.tangent, in.num_points);
    if (out->id_position < 0 || (in.normal && out->id_normal < 0) || (in.texcoord && out->id_texcoord < 0) ||
        (in.tangent && out->id_tangent < 0))
        return "cannot add an attribute to the Draco mesh";
    mesh.SetNumFaces(in.num_faces);
    for (size_t f = 0; f < in.num_faces; f++) {
        draco::Mesh::Face face;
        for (int k = 0; k < 3; k++) {
            const uint32_t v = in.indices[3 * f + size_t(k)];
            if (v >= in.num_points)
                return "index out of range";
            face[k] = draco::PointIndex(v);
        }
        mesh.SetFace(draco::FaceIndex(static_cast<uint32_t>(f)), face);
    }

    draco::Encoder enc;
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, kDracoPositionBits);
    enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, kDracoNormalBits);
    enc.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, kDracoTexcoordBits);
    draco::EncoderBuffer eb;
    const draco::Status st = enc.EncodeMeshToBuffer(mesh, &eb);
    if (!st.ok())
        return std::string("Draco encoder: ") + st.error_msg_string();
    const uint8_t *p = reinterpret_cast<const uint8_t *>(eb.data());
    out->bytes.assign(p, p + eb.size());

    /* Decode our own bytes: the accessors must match what a decoder produces. */
    draco::DecoderBuffer db;
    db.Init(eb.data(), eb.size());
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&db);
    if (!res.ok())
        return std::string("Draco decoder (own output): ") + res.status().error_msg_string();
    const std::unique_ptr<draco::Mesh> &dm = res.value();
    if (!dm || dm->num_points() == 0 || dm->num_faces() == 0)
        return "Draco decoder (own output): empty mesh";
    out->num_points = dm->num_points();
    if (!read_back(*dm, out->id_position, 3, &out->position) || !read_back(*dm, out->id_normal, 3, &out->normal) ||
        !read_back(*dm, out->id_texcoord, 2, &out->texcoord) || !read_back(*dm, out->id_tangent, 4, &out->tangent))
        return "Draco decoder (own output): attribute missing";
    out->indices.resize(size_t(dm->num_faces()) * 3u);
    for (uint32_t f = 0; f < dm->num_faces(); f++) {
        const draco::Mesh::Face &face = dm->face(draco::FaceIndex(f));
        for (int k = 0; k < 3; k++)
            out->indices[3u * f + uint32_t(k)] = face[k].value();
    }
    return std::string();
}

} // namespace bn_gltf_internal
