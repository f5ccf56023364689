/* gltf_pose.cpp: instance transforms (EXT_mesh_gpu_instancing) and posed
 * primitives (morph targets, linear blend skinning) of bn_gltf.h:
 * bn_gltf_instance_matrix and bn_gltf_pose_primitive. The formulas are in
 * docs/ecosystem.md §7.3. Matrices are 4x4,
 * column-major (glTF's convention): m[col * 4 + row]. */
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bn/bn_checked.h"
#include "gltf_accessor.hpp"
#include "gltf_doc.hpp"

namespace bn_gltf_internal {

/* T * R * S: translation t, unit quaternion q = (x, y, z, w), scale s. */
void trs_matrix(const double t[3], const double q[4], const double s[3], double out[16])
{
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                         2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                         2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; c++) {
        for (int row = 0; row < 3; row++)
            out[c * 4 + row] = r[c * 3 + row] * s[c];
        out[c * 4 + 3] = 0;
    }
    out[12] = t[0];
    out[13] = t[1];
    out[14] = t[2];
    out[15] = 1;
}

namespace {

/* out = a * b (column-major; out may not alias a or b). */
void mat_mul(const double *a, const double *b, double *out)
{
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double s = 0;
            for (int k = 0; k < 4; k++)
                s += a[k * 4 + r] * b[c * 4 + k];
            out[c * 4 + r] = s;
        }
}

/* The normal matrix of m's upper 3x3: its cofactor matrix (= det * inverse
 * transpose), sign-corrected by det so that a mirroring keeps normals
 * pointing out; column-major 3x3. The caller renormalizes. */
void normal_matrix(const double *m, double n[9])
{
    auto a = [&](int row, int col) { return m[col * 4 + row]; };
    double cof[3][3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
            cof[r][c] = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
        }
    const double det = a(0, 0) * cof[0][0] + a(0, 1) * cof[0][1] + a(0, 2) * cof[0][2];
    const double sg = det < 0 ? -1.0 : 1.0;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            n[c * 3 + r] = sg * cof[r][c];
}

void transform_point(const double *m, const double p[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
}

void transform_normal(const double n9[9], const double v[3], float out[3])
{
    double o[3];
    for (int r = 0; r < 3; r++)
        o[r] = n9[r] * v[0] + n9[3 + r] * v[1] + n9[6 + r] * v[2];
    const double len = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    for (int r = 0; r < 3; r++)
        out[r] = static_cast<float>(len > 0 ? o[r] / len : 0.0);
}

/* An accessor of the primitive, checked: components, count, allowed types. */
struct AccRule {
    int components;
    bool allow_float, allow_norm8_16, allow_int8_16, allow_uint8_16_plain;
};

void check_acc(const bn_gltf_doc *doc, int ai, const AccRule &rule, size_t count, const std::string &where)
{
    const tinygltf::Accessor &a = accessor_at(doc, ai);
    const std::string w = where + " (accessor " + num(ai) + ")";
    if (type_components(a.type) != rule.components || a.type >= TINYGLTF_TYPE_MAT2)
        fail(BN_ERR_INVALID, w + ": must be VEC" + num(rule.components));
    const int ct = a.componentType;
    const bool b16 = ct == BN_GLTF_BYTE || ct == BN_GLTF_UNSIGNED_BYTE || ct == BN_GLTF_SHORT ||
                     ct == BN_GLTF_UNSIGNED_SHORT;
    const bool u16 = ct == BN_GLTF_UNSIGNED_BYTE || ct == BN_GLTF_UNSIGNED_SHORT;
    bool ok = (ct == BN_GLTF_FLOAT && rule.allow_float);
    ok = ok || (b16 && a.normalized && rule.allow_norm8_16);
    ok = ok || (b16 && rule.allow_int8_16);
    ok = ok || (u16 && !a.normalized && rule.allow_uint8_16_plain);
    if (!ok)
        fail(BN_ERR_INVALID, w + ": componentType " + num(ct) + (a.normalized ? " (normalized)" : "") +
                                 " is not allowed here");
    if (count != SIZE_MAX && a.count != count)
        fail(BN_ERR_INVALID, w + ": " + num(a.count) + " elements, POSITION has " + num(count));
}

/* POSITION and morph position deltas (KHR_mesh_quantization widens them to
 * 8/16-bit integers, normalized or not). */
const AccRule kPositionRule = {3, true, true, true, true};
/* NORMAL: float or normalized byte/short (quantization); deltas likewise. */
const AccRule kNormalRule = {3, true, true, false, false};
/* JOINTS_n: unsigned byte/short, not normalized. */
const AccRule kJointsRule = {4, false, false, false, true};
/* WEIGHTS_n: float or normalized unsigned byte/short. */
const AccRule kWeightsRule = {4, true, true, false, false};

std::string attr_ptr(const std::string &prim, const char *name) { return prim + "/attributes/" + name; }

int attribute(const tinygltf::Primitive &p, const std::string &k)
{
    auto it = p.attributes.find(k);
    return it == p.attributes.end() ? -1 : it->second;
}

void pose_impl(const bn_gltf_doc *doc, int node, int mesh_primitive, const double *world, const double *weights,
               size_t weight_count, float *pos_out, float *nrm_out, size_t out_capacity)
{
    const tinygltf::Model &m = doc->model;
    const std::string pre = doc->name + ": ";
    if (node < 0 || size_t(node) >= m.nodes.size())
        fail(BN_ERR_INVALID_ARG, pre + "node " + num(node) + " out of range (" + num(m.nodes.size()) + " nodes)");
    const tinygltf::Node &n = m.nodes[size_t(node)];
    if (n.mesh < 0)
        fail(BN_ERR_INVALID_ARG, pre + "/nodes/" + num(node) + " has no mesh");
    const tinygltf::Mesh &mesh = m.meshes[size_t(n.mesh)];
    if (mesh_primitive < 0 || size_t(mesh_primitive) >= mesh.primitives.size())
        fail(BN_ERR_INVALID_ARG, pre + "primitive " + num(mesh_primitive) + " out of range (mesh " + num(n.mesh) +
                                     " has " + num(mesh.primitives.size()) + ")");
    const tinygltf::Primitive &p = mesh.primitives[size_t(mesh_primitive)];
    const std::string pw = pre + prim_ptr(size_t(n.mesh), size_t(mesh_primitive));
    const int pa = attribute(p, "POSITION");
    if (pa < 0)
        fail(BN_ERR_INVALID, pw + ": no POSITION attribute");
    check_acc(doc, pa, kPositionRule, SIZE_MAX, attr_ptr(pw, "POSITION"));
    const size_t count = m.accessors[size_t(pa)].count;
    size_t need;
    if (!bn_size_mul(count, 3, &need))
        fail(BN_ERR_OVERFLOW, pw + ": POSITION count overflows");
    if (need > out_capacity)
        fail(BN_ERR_INVALID_ARG, pw + ": needs " + num(need) + " floats, out_capacity is " + num(out_capacity));
    const int na = attribute(p, "NORMAL");
    if (nrm_out) {
        if (na < 0)
            fail(BN_ERR_INVALID_ARG, pw + ": normals asked for, the primitive has no NORMAL attribute");
        check_acc(doc, na, kNormalRule, count, attr_ptr(pw, "NORMAL"));
    }

    /* base + sum w_i target_i */
    std::vector<double> P(need), N(nrm_out ? need : 0);
    {
        const std::vector<float> f = read_floats(doc, pa);
        for (size_t k = 0; k < need; k++)
            P[k] = f[k];
    }
    if (nrm_out) {
        const std::vector<float> f = read_floats(doc, na);
        for (size_t k = 0; k < need; k++)
            N[k] = f[k];
    }
    const double *wts = weights;
    size_t wc = weight_count;
    if (!wts) {
        if (!n.weights.empty()) {
            wts = n.weights.data();
            wc = n.weights.size();
        } else if (!mesh.weights.empty()) {
            wts = mesh.weights.data();
            wc = mesh.weights.size();
        } else {
            wc = 0;
        }
    }
    for (size_t t = 0; t < p.targets.size() && t < wc; t++) {
        const double wt = wts[t];
        if (!std::isfinite(wt))
            fail(BN_ERR_INVALID_ARG, pw + ": morph weight " + num(t) + " is not finite");
        if (wt == 0)
            continue;
        const std::string tw = pw + "/targets/" + num(t);
        auto add = [&](const char *k, std::vector<double> &dst) {
            auto it = p.targets[t].find(k);
            if (it == p.targets[t].end())
                return;
            check_acc(doc, it->second, kPositionRule, count, tw + "/" + k);
            const std::vector<float> d = read_floats(doc, it->second);
            for (size_t k2 = 0; k2 < need; k2++)
                dst[k2] += wt * d[k2];
        };
        add("POSITION", P);
        if (nrm_out)
            add("NORMAL", N);
    }

    if (n.skin < 0) {
        const double *W = world + size_t(node) * 16;
        double n9[9];
        normal_matrix(W, n9);
        for (size_t i = 0; i < count; i++) {
            double o[3];
            transform_point(W, &P[3 * i], o);
            for (int c = 0; c < 3; c++)
                pos_out[3 * i + size_t(c)] = static_cast<float>(o[c]);
            if (nrm_out)
                transform_normal(n9, &N[3 * i], nrm_out + 3 * i);
        }
        return;
    }

    /* linear blend skinning: sum_k w_k * world(joint_k) * inverseBind_k */
    const tinygltf::Skin &skin = m.skins[size_t(n.skin)];
    const std::string sw = pre + "/skins/" + num(n.skin);
    const size_t J = skin.joints.size();
    if (J == 0)
        fail(BN_ERR_INVALID, sw + "/joints: empty");
    std::vector<float> ibm;
    if (skin.inverseBindMatrices >= 0) {
        const tinygltf::Accessor &a = accessor_at(doc, skin.inverseBindMatrices);
        if (a.type != TINYGLTF_TYPE_MAT4 || a.componentType != BN_GLTF_FLOAT)
            fail(BN_ERR_INVALID, sw + "/inverseBindMatrices: accessor " + num(skin.inverseBindMatrices) +
                                     " must be a float MAT4");
        if (a.count < J)
            fail(BN_ERR_INVALID, sw + "/inverseBindMatrices: " + num(a.count) + " matrices for " + num(J) + " joints");
        ibm = read_floats(doc, skin.inverseBindMatrices);
    }
    std::vector<double> jm(J * 16);
    for (size_t j = 0; j < J; j++) {
        const int jn = skin.joints[j];
        if (jn < 0 || size_t(jn) >= m.nodes.size())
            fail(BN_ERR_INVALID, sw + "/joints/" + num(j) + ": node out of range");
        double ib[16];
        for (int k = 0; k < 16; k++)
            ib[k] = ibm.empty() ? (k % 5 == 0 ? 1.0 : 0.0) : double(ibm[j * 16 + size_t(k)]);
        mat_mul(world + size_t(jn) * 16, ib, &jm[j * 16]);
    }
    struct Set {
        std::vector<float> joints, weights;
    };
    std::vector<Set> sets;
    for (int k = 0;; k++) {
        const std::string jk = "JOINTS_" + num(k), wk = "WEIGHTS_" + num(k);
        const int ja = attribute(p, jk), wa = attribute(p, wk);
        if (ja < 0 && wa < 0)
            break;
        if (ja < 0 || wa < 0)
            fail(BN_ERR_INVALID, pw + "/attributes: " + (ja < 0 ? wk + " without " + jk : jk + " without " + wk));
        check_acc(doc, ja, kJointsRule, count, attr_ptr(pw, jk.c_str()));
        check_acc(doc, wa, kWeightsRule, count, attr_ptr(pw, wk.c_str()));
        Set s;
        s.joints = read_floats(doc, ja);
        s.weights = read_floats(doc, wa);
        for (size_t i = 0; i < s.joints.size(); i++)
            if (s.joints[i] >= float(J))
                fail(BN_ERR_INVALID, attr_ptr(pw, jk.c_str()) + ": vertex " + num(i / 4) + " names joint " +
                                         num(static_cast<size_t>(s.joints[i])) + ", the skin has " + num(J));
        sets.push_back(std::move(s));
    }
    if (sets.empty())
        fail(BN_ERR_INVALID, pw + ": node " + num(node) + " has a skin, the primitive no JOINTS_0/WEIGHTS_0");
    for (size_t i = 0; i < count; i++) {
        double sum = 0;
        for (const Set &s : sets)
            for (int c = 0; c < 4; c++)
                sum += s.weights[4 * i + size_t(c)];
        double S[16] = {0};
        if (sum > 0) {
            for (const Set &s : sets)
                for (int c = 0; c < 4; c++) {
                    const double w = s.weights[4 * i + size_t(c)] / sum;
                    if (w == 0)
                        continue;
                    const double *M = &jm[size_t(s.joints[4 * i + size_t(c)]) * 16];
                    for (int k = 0; k < 16; k++)
                        S[k] += w * M[k];
                }
        } else {
            /* no weight at all: the first joint slot alone (docs/ecosystem.md §7.3) */
            std::memcpy(S, &jm[size_t(sets[0].joints[4 * i]) * 16], sizeof S);
        }
        double o[3];
        transform_point(S, &P[3 * i], o);
        for (int c = 0; c < 3; c++)
            pos_out[3 * i + size_t(c)] = static_cast<float>(o[c]);
        if (nrm_out) {
            double n9[9];
            normal_matrix(S, n9);
            transform_normal(n9, &N[3 * i], nrm_out + 3 * i);
        }
    }
}

} // namespace

} // namespace bn_gltf_internal

using namespace bn_gltf_internal;

extern "C" bn_result bn_gltf_instance_matrix(const bn_gltf_doc *doc, int node, size_t instance, double out[16],
                                             bn_error *err)
{
    if (!doc || !out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_instance_matrix: doc and out are required");
    return guard(err, [&]() -> bn_result {
        if (node < 0 || size_t(node) >= doc->v_nodes.size())
            fail(BN_ERR_INVALID_ARG, doc->name + ": node " + num(node) + " out of range");
        const bn_gltf_node &v = doc->v_nodes[size_t(node)];
        if (instance >= v.instance_count)
            fail(BN_ERR_INVALID_ARG, doc->name + ": /nodes/" + num(node) + ": instance " + num(instance) +
                                         " out of range (" + num(v.instance_count) + " instances)");
        const bn_gltf_doc::Instances &in = doc->instances[size_t(node)];
        double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
        for (int c = 0; c < 3; c++) {
            if (!in.t.empty())
                t[c] = in.t[3 * instance + size_t(c)];
            if (!in.s.empty())
                s[c] = in.s[3 * instance + size_t(c)];
        }
        if (!in.r.empty()) {
            double len = 0;
            for (int c = 0; c < 4; c++) {
                q[c] = in.r[4 * instance + size_t(c)];
                len += q[c] * q[c];
            }
            /* quantized rotations are unit only to within their step */
            len = std::sqrt(len);
            if (!(len > 0))
                fail(BN_ERR_INVALID, doc->name + ": /nodes/" + num(node) +
                                         "/extensions/EXT_mesh_gpu_instancing/attributes/ROTATION: instance " +
                                         num(instance) + " has a zero quaternion");
            for (int c = 0; c < 4; c++)
                q[c] /= len;
        }
        trs_matrix(t, q, s, out);
        return BN_OK;
    });
}

extern "C" bn_result bn_gltf_pose_primitive(const bn_gltf_doc *doc, int node, int mesh_primitive, const double *world,
                                            const double *weights, size_t weight_count, float *pos_out,
                                            float *nrm_out, size_t out_capacity, bn_error *err)
{
    if (!doc || !world || !pos_out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_pose_primitive: doc, world and pos_out are required");
    return guard(err, [&]() -> bn_result {
        pose_impl(doc, node, mesh_primitive, world, weights, weight_count, pos_out, nrm_out, out_capacity);
        return BN_OK;
    });
}

/* ---- the load's geometry checks and the world-space bound ------------------
 * (docs/conventions.md §4: what every consumer would refuse is refused once,
 * here, so that the validator, which loads the file, reports it too.) */

namespace bn_gltf_internal {

namespace {

/* Every FLOAT component of the accessor finite (an accessor without a
 * bufferView is zeros: only its sparse values are read). */
void check_finite(const bn_gltf_doc *doc, int index)
{
    const tinygltf::Accessor &a = accessor_at(doc, index);
    if (a.componentType != BN_GLTF_FLOAT || a.count == 0)
        return;
    if (a.bufferView < 0 && !a.sparse.isSparse)
        return;
    size_t bad = SIZE_MAX;
    for_each_value(doc, index, [&](size_t i, int, double x) {
        if (bad == SIZE_MAX && !std::isfinite(x))
            bad = i;
    });
    if (bad != SIZE_MAX)
        fail(BN_ERR_INVALID, doc->name + ": /accessors/" + num(index) + ": element " + num(bad) +
                                 " is NaN or infinite");
}

/* The indices of a primitive below its vertex count. */
void check_indices(const bn_gltf_doc *doc, const tinygltf::Primitive &p, const std::string &where)
{
    const int pos = attribute(p, "POSITION");
    if (p.indices < 0 || pos < 0)
        return;
    const tinygltf::Accessor &ia = accessor_at(doc, p.indices);
    const size_t nv = accessor_at(doc, pos).count;
    if (ia.type != TINYGLTF_TYPE_SCALAR ||
        (ia.componentType != BN_GLTF_UNSIGNED_BYTE && ia.componentType != BN_GLTF_UNSIGNED_SHORT &&
         ia.componentType != BN_GLTF_UNSIGNED_INT) ||
        ia.normalized)
        fail(BN_ERR_INVALID, where + "/indices: accessor " + num(p.indices) +
                                 " must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    if (ia.bufferView < 0 && !ia.sparse.isSparse) {
        if (ia.count > 0 && nv == 0)
            fail(BN_ERR_INVALID, where + "/indices: index 0 of 0 vertices");
        return;
    }
    double worst = -1;
    size_t at = 0;
    for_each_value(doc, p.indices, [&](size_t i, int, double x) {
        if (x >= double(nv) && x > worst) {
            worst = x;
            at = i;
        }
    });
    if (worst >= 0)
        fail(BN_ERR_INVALID, where + "/indices: element " + num(at) + " is " + num(static_cast<long long>(worst)) +
                                 ", past the " + num(nv) + " vertices of POSITION");
}

/* Every attribute of a primitive with POSITION's count. */
void check_attribute_counts(const bn_gltf_doc *doc, const tinygltf::Primitive &p, const std::string &where)
{
    const int pos = attribute(p, "POSITION");
    if (pos < 0)
        return;
    const size_t nv = accessor_at(doc, pos).count;
    for (const auto &at : p.attributes)
        if (accessor_at(doc, at.second).count != nv)
            fail(BN_ERR_INVALID, where + "/attributes/" + ptr_token(at.first) + ": accessor " + num(at.second) + " has " +
                                     num(accessor_at(doc, at.second).count) + " elements, POSITION has " + num(nv));
    for (size_t t = 0; t < p.targets.size(); t++)
        for (const auto &at : p.targets[t])
            if (accessor_at(doc, at.second).count != nv)
                fail(BN_ERR_INVALID, where + "/targets/" + num(t) + "/" + ptr_token(at.first) + ": accessor " +
                                         num(at.second) + " has " + num(accessor_at(doc, at.second).count) +
                                         " elements, POSITION has " + num(nv));
}

bool within(double x) { return std::isfinite(x) && std::fabs(x) <= BN_GLTF_MAX_COORD; }

std::string vec_text(const double *p)
{
    char b[96];
    std::snprintf(b, sizeof b, "(%g, %g, %g)", p[0], p[1], p[2]);
    return b;
}

/* World matrices of every node (the rest pose: a node outside every scene
 * is placed by its parents too), without recursion: parents first. */
std::vector<double> rest_world(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    const size_t nn = m.nodes.size();
    std::vector<int> parent(nn, -1);
    for (size_t i = 0; i < nn; i++)
        for (int c : m.nodes[i].children)
            parent[size_t(c)] = int(i);
    std::vector<double> world(nn * 16);
    std::vector<size_t> stack;
    for (size_t i = 0; i < nn; i++) {
        if (parent[i] != -1)
            continue;
        stack.push_back(i);
        while (!stack.empty()) {
            const size_t n = stack.back();
            stack.pop_back();
            const double *local = doc->v_nodes[n].local;
            if (parent[n] == -1)
                std::memcpy(&world[n * 16], local, 16 * sizeof *local);
            else
                mat_mul(&world[size_t(parent[n]) * 16], local, &world[n * 16]);
            for (int c : m.nodes[n].children)
                stack.push_back(size_t(c));
        }
    }
    return world;
}

void check_bounds_impl(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    const std::string pre = doc->name + ": ";
    const std::vector<double> world = rest_world(doc);
    const std::string lim = " exceeds the world-space limit of +-" + num(static_cast<long long>(BN_GLTF_MAX_COORD)) +
                            " (BN_GLTF_MAX_COORD)";
    for (size_t i = 0; i < m.nodes.size(); i++) {
        const double *W = &world[i * 16];
        for (int k = 0; k < 16; k++)
            if (!std::isfinite(W[k]))
                fail(BN_ERR_INVALID, pre + "/nodes/" + num(i) + ": the world matrix is not finite (the transforms"
                                           " of the node and its parents overflow)");
        if (!within(W[12]) || !within(W[13]) || !within(W[14]))
            fail(BN_ERR_INVALID, pre + "/nodes/" + num(i) + ": the world-space origin " + vec_text(W + 12) + lim);
    }
    for (size_t i = 0; i < m.nodes.size(); i++) {
        const tinygltf::Node &n = m.nodes[i];
        if (n.mesh < 0)
            continue;
        const bn_gltf_node &v = doc->v_nodes[i];
        const tinygltf::Mesh &mesh = m.meshes[size_t(n.mesh)];
        for (size_t pi = 0; pi < mesh.primitives.size(); pi++) {
            const int pos = attribute(mesh.primitives[pi], "POSITION");
            if (pos < 0)
                continue;
            const size_t nv = accessor_at(doc, pos).count;
            size_t cap;
            if (!bn_size_mul(nv, 3, &cap))
                fail(BN_ERR_OVERFLOW, pre + "/accessors/" + num(pos) + ": count overflows");
            std::vector<float> P(cap ? cap : 1);
            pose_impl(doc, int(i), int(pi), world.data(), nullptr, 0, P.data(), nullptr, cap);
            double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
            for (size_t k = 0; k < nv; k++) {
                double p[3] = {P[3 * k], P[3 * k + 1], P[3 * k + 2]};
                if (!within(p[0]) || !within(p[1]) || !within(p[2]))
                    fail(BN_ERR_INVALID, pre + "/nodes/" + num(i) + ": vertex " + num(k) + " of mesh " + num(n.mesh) +
                                             " primitive " + num(pi) + " lies at " + vec_text(p) + lim);
                for (int c = 0; c < 3; c++) {
                    lo[c] = k ? std::min(lo[c], p[c]) : p[c];
                    hi[c] = k ? std::max(hi[c], p[c]) : p[c];
                }
            }
            if (!v.instance_count || !nv)
                continue;
            /* instance j: world * TRS_j * W^-1 applied to the posed box's corners
             * (W^-1 exists when the node's matrix is invertible; else the
             * instance matrices are applied to the local positions' box) */
            const std::vector<float> L = read_floats(doc, pos);
            double llo[3], lhi[3];
            for (int c = 0; c < 3; c++) {
                llo[c] = L[size_t(c)];
                lhi[c] = llo[c];
            }
            for (size_t k = 0; k < nv; k++)
                for (int c = 0; c < 3; c++) {
                    llo[c] = std::min(llo[c], double(L[3 * k + size_t(c)]));
                    lhi[c] = std::max(lhi[c], double(L[3 * k + size_t(c)]));
                }
            const double *W = &world[i * 16];
            for (size_t j = 0; j < v.instance_count; j++) {
                double T[16], WT[16];
                bn_error e;
                if (bn_gltf_instance_matrix(doc, int(i), j, T, &e) != BN_OK)
                    fail(e.code, e.msg);
                mat_mul(W, T, WT);
                for (int corner = 0; corner < 8; corner++) {
                    const double c3[3] = {corner & 1 ? lhi[0] : llo[0], corner & 2 ? lhi[1] : llo[1],
                                          corner & 4 ? lhi[2] : llo[2]};
                    double o[3];
                    transform_point(WT, c3, o);
                    if (!within(o[0]) || !within(o[1]) || !within(o[2]))
                        fail(BN_ERR_INVALID, pre + "/nodes/" + num(i) + "/extensions/EXT_mesh_gpu_instancing: instance " +
                                                 num(j) + " places mesh " + num(n.mesh) + " at " + vec_text(o) + lim);
                }
            }
        }
    }
    /* animated translations and scales: each keyframe value within the limit */
    for (size_t ai = 0; ai < m.animations.size(); ai++) {
        const tinygltf::Animation &an = m.animations[ai];
        for (size_t c = 0; c < an.channels.size(); c++) {
            const std::string &path = an.channels[c].target_path;
            if (path != "translation" && path != "scale")
                continue;
            const int out = an.samplers[size_t(an.channels[c].sampler)].output;
            const tinygltf::Accessor &a = accessor_at(doc, out);
            if (a.componentType != BN_GLTF_FLOAT || (a.bufferView < 0 && !a.sparse.isSparse))
                continue;
            for_each_value(doc, out, [&](size_t k, int, double x) {
                if (!within(x))
                    fail(BN_ERR_INVALID, pre + "/animations/" + num(ai) + "/samplers/" +
                                             num(an.channels[c].sampler) + "/output: keyframe " + num(k) + " of " +
                                             path + lim);
            });
        }
    }
}

} // namespace

void check_geometry(const bn_gltf_doc *doc)
{
    const tinygltf::Model &m = doc->model;
    for (size_t i = 0; i < m.accessors.size(); i++)
        check_finite(doc, int(i));
    for (size_t mi = 0; mi < m.meshes.size(); mi++)
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
            const std::string w = doc->name + ": " + prim_ptr(mi, pi);
            check_attribute_counts(doc, m.meshes[mi].primitives[pi], w);
            check_indices(doc, m.meshes[mi].primitives[pi], w);
        }
}

} // namespace bn_gltf_internal

extern "C" bn_result bn_gltf_check_bounds(const bn_gltf_doc *doc, bn_error *err)
{
    if (!doc)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "bn_gltf_check_bounds: doc is required");
    return guard(err, [&]() -> bn_result {
        check_bounds_impl(doc);
        return BN_OK;
    });
}
