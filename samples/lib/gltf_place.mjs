// gltf_place.mjs: place one glTF asset (any .gltf or .glb, as pipelines write
// them: several buffers, data: URIs, Draco, meshopt, quantized, skins, morphs,
// animations, instancing, lights, image extensions) inside another as a new
// node. Every index of the placed asset is offset, in core glTF and in the
// extension objects that hold indices (listed in EXT_INDEX below); its buffers
// and images are copied next to the output, renamed with a prefix so that
// nothing collides. The placed asset's default scene becomes the children of
// the new node. Nothing is decoded or re-encoded: the placed meshes keep their
// compression.
import fs from "node:fs";
import path from "node:path";

// {gltf, bin, dir}: the JSON, the GLB BIN chunk (or null) and the folder.
export function readAsset(file) {
    const data = fs.readFileSync(file);
    const dir = path.dirname(file);
    if (data.subarray(0, 4).toString("latin1") !== "glTF")
        return { gltf: JSON.parse(data.toString("utf8")), bin: null, dir };
    const jsonLen = data.readUInt32LE(12);
    const gltf = JSON.parse(data.subarray(20, 20 + jsonLen).toString("utf8"));
    const rest = 20 + jsonLen;
    const bin = rest + 8 <= data.length ? data.subarray(rest + 8, rest + 8 + data.readUInt32LE(rest)) : null;
    return { gltf, bin, dir };
}

const COMPONENT_MAX = { 5120: 127, 5121: 255, 5122: 32767, 5123: 65535 };
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

function mul(a, b) { // column-major 4x4
    const r = new Array(16).fill(0);
    for (let c = 0; c < 4; c++)
        for (let rr = 0; rr < 4; rr++)
            for (let k = 0; k < 4; k++) r[c * 4 + rr] += a[k * 4 + rr] * b[c * 4 + k];
    return r;
}

function localMatrix(n) {
    if (n.matrix) return n.matrix;
    const [tx, ty, tz] = n.translation || [0, 0, 0];
    const [x, y, z, w] = n.rotation || [0, 0, 0, 1];
    const [sx, sy, sz] = n.scale || [1, 1, 1];
    return [
        (1 - 2 * (y * y + z * z)) * sx, 2 * (x * y + z * w) * sx, 2 * (x * z - y * w) * sx, 0,
        2 * (x * y - z * w) * sy, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z + x * w) * sy, 0,
        2 * (x * z + y * w) * sz, 2 * (y * z - x * w) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
        tx, ty, tz, 1,
    ];
}

function accessorRange(g, i) {
    const a = g.accessors && g.accessors[i];
    if (!a || !a.min || !a.max) return null;
    const d = a.normalized ? COMPONENT_MAX[a.componentType] || 1 : 1;
    const f = (v) => (a.normalized ? Math.max(v / d, a.componentType === 5120 || a.componentType === 5122 ? -1 : 0) : v);
    return { min: a.min.map(f), max: a.max.map(f) };
}

// The world-space bounds of the asset's default scene (POSITION min/max through
// the node transforms; instance translations widen them). A skinned mesh
// ignores its node's transform (glTF), and its POSITION values may be in any
// frame (gltfpack moves the dequantization into the inverse bind matrices):
// it is bounded by its joints' world positions instead, the skeleton's
// extent, when the skin has two joints or more.
export function sceneBounds(g) {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const scene = (g.scenes || [])[g.scene || 0];
    const worlds = new Map();
    const skinned = [];
    const visit = (ni, parent, depth) => {
        const n = g.nodes[ni];
        if (!n || depth > 256) return;
        const w = mul(parent, localMatrix(n));
        worlds.set(ni, w);
        const skin = n.skin !== undefined && g.skins && g.skins[n.skin];
        if (skin && skin.joints && skin.joints.length >= 2) {
            skinned.push(skin);
        } else if (n.mesh !== undefined && g.meshes[n.mesh]) {
            const m = n.skin !== undefined ? IDENTITY : w; /* a skin with one joint: its mesh's own frame */
            const inst = n.extensions && n.extensions.EXT_mesh_gpu_instancing;
            const t = inst && inst.attributes && inst.attributes.TRANSLATION !== undefined
                ? accessorRange(g, inst.attributes.TRANSLATION) : null;
            for (const p of g.meshes[n.mesh].primitives || []) {
                const r = accessorRange(g, p.attributes && p.attributes.POSITION);
                if (!r) continue;
                for (let c = 0; c < 8; c++) {
                    const v = [c & 1 ? r.max[0] : r.min[0], c & 2 ? r.max[1] : r.min[1], c & 4 ? r.max[2] : r.min[2]];
                    for (const off of t ? [t.min, t.max] : [[0, 0, 0]]) {
                        const x = v.map((e, k) => e + off[k]);
                        for (let k = 0; k < 3; k++) {
                            const y = m[k] * x[0] + m[4 + k] * x[1] + m[8 + k] * x[2] + m[12 + k];
                            lo[k] = Math.min(lo[k], y); hi[k] = Math.max(hi[k], y);
                        }
                    }
                }
            }
        }
        for (const c of n.children || []) visit(c, w, depth + 1);
    };
    for (const r of (scene && scene.nodes) || []) visit(r, IDENTITY, 0);
    for (const skin of skinned)
        for (const j of skin.joints) {
            const w = worlds.get(j);
            if (!w) continue;
            for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], w[12 + k]); hi[k] = Math.max(hi[k], w[12 + k]); }
        }
    return lo[0] <= hi[0] ? { min: lo, max: hi } : null;
}

// Index-bearing members of the extensions this script knows (path inside the
// object's "extensions", and the array the index points into).
const EXT_INDEX = {
    primitive: [["KHR_draco_mesh_compression", "bufferView", "bufferViews"]],
    bufferView: [["EXT_meshopt_compression", "buffer", "buffers"]],
    texture: [["KHR_texture_basisu", "source", "images"], ["EXT_texture_webp", "source", "images"],
              ["EXT_texture_avif", "source", "images"], ["MSFT_texture_dds", "source", "images"]],
    node: [["KHR_lights_punctual", "light", "lights"]],
};

function remapExt(obj, kind, off) {
    const ext = obj && obj.extensions;
    if (!ext) return;
    for (const [name, key, arr] of EXT_INDEX[kind] || [])
        if (ext[name] && typeof ext[name][key] === "number") ext[name][key] += off[arr];
}

// Every textureInfo inside a material (core and extension members: any
// object member named *Texture with an "index").
function remapTextures(v, off, depth = 0) {
    if (!v || typeof v !== "object" || depth > 16) return;
    for (const [k, x] of Object.entries(v)) {
        if (/Texture$/.test(k) && x && typeof x.index === "number") x.index += off.textures;
        else if (typeof x === "object") remapTextures(x, off, depth + 1);
    }
}

// Place asset b ({gltf, bin, dir} of readAsset) into level a (JSON, whose
// buffers and images are already next to outDir or copied by the caller):
// returns the new node's index. Files of b are copied into outDir as
// PREFIX<name>.
export function placeAsset(a, b, outDir, prefix, node) {
    const g = JSON.parse(JSON.stringify(b.gltf));
    const keys = ["buffers", "bufferViews", "accessors", "meshes", "materials", "textures", "images", "samplers",
                  "nodes", "skins", "animations", "cameras"];
    const off = {};
    for (const k of keys) off[k] = (a[k] || []).length;
    const aLights = a.extensions && a.extensions.KHR_lights_punctual && a.extensions.KHR_lights_punctual.lights;
    off.lights = aLights ? aLights.length : 0;
    fs.mkdirSync(outDir, { recursive: true });
    const copy = (uri) => {
        const name = prefix + path.basename(decodeURIComponent(uri));
        fs.copyFileSync(path.join(b.dir, decodeURIComponent(uri)), path.join(outDir, name));
        return encodeURIComponent(name);
    };
    (g.buffers || []).forEach((buf, i) => {
        if (buf.uri && !buf.uri.startsWith("data:")) buf.uri = copy(buf.uri);
        else if (!buf.uri && i === 0 && b.bin && !(buf.extensions && buf.extensions.EXT_meshopt_compression)) {
            const name = prefix + "bin0.bin";
            fs.writeFileSync(path.join(outDir, name), b.bin.subarray(0, buf.byteLength));
            buf.uri = name;
        }
    });
    for (const im of g.images || []) {
        if (im.uri && !im.uri.startsWith("data:")) im.uri = copy(im.uri);
        if (typeof im.bufferView === "number") im.bufferView += off.bufferViews;
    }
    for (const v of g.bufferViews || []) { v.buffer += off.buffers; remapExt(v, "bufferView", off); }
    for (const acc of g.accessors || []) {
        if (typeof acc.bufferView === "number") acc.bufferView += off.bufferViews;
        if (acc.sparse) { acc.sparse.indices.bufferView += off.bufferViews; acc.sparse.values.bufferView += off.bufferViews; }
    }
    for (const m of g.meshes || [])
        for (const p of m.primitives || []) {
            for (const k of Object.keys(p.attributes || {})) p.attributes[k] += off.accessors;
            if (typeof p.indices === "number") p.indices += off.accessors;
            if (typeof p.material === "number") p.material += off.materials;
            for (const t of p.targets || []) for (const k of Object.keys(t)) t[k] += off.accessors;
            remapExt(p, "primitive", off);
        }
    for (const m of g.materials || []) remapTextures(m, off);
    for (const t of g.textures || []) {
        if (typeof t.source === "number") t.source += off.images;
        if (typeof t.sampler === "number") t.sampler += off.samplers;
        remapExt(t, "texture", off);
    }
    for (const n of g.nodes || []) {
        for (const k of ["mesh", "camera", "skin"]) if (typeof n[k] === "number") n[k] += off[k === "mesh" ? "meshes" : k + "s"];
        if (n.children) n.children = n.children.map((c) => c + off.nodes);
        const inst = n.extensions && n.extensions.EXT_mesh_gpu_instancing;
        if (inst) for (const k of Object.keys(inst.attributes || {})) inst.attributes[k] += off.accessors;
        remapExt(n, "node", off);
    }
    for (const s of g.skins || []) {
        s.joints = s.joints.map((j) => j + off.nodes);
        if (typeof s.inverseBindMatrices === "number") s.inverseBindMatrices += off.accessors;
        if (typeof s.skeleton === "number") s.skeleton += off.nodes;
    }
    for (const an of g.animations || []) {
        for (const c of an.channels || []) if (c.target && typeof c.target.node === "number") c.target.node += off.nodes;
        for (const s of an.samplers || []) { s.input += off.accessors; s.output += off.accessors; }
    }
    for (const k of keys) if (g[k] && g[k].length) a[k] = (a[k] || []).concat(g[k]);
    const lights = g.extensions && g.extensions.KHR_lights_punctual && g.extensions.KHR_lights_punctual.lights;
    if (lights) {
        a.extensions = a.extensions || {};
        a.extensions.KHR_lights_punctual = a.extensions.KHR_lights_punctual || { lights: [] };
        a.extensions.KHR_lights_punctual.lights.push(...lights);
    }
    for (const k of ["extensionsUsed", "extensionsRequired"])
        if (g[k]) a[k] = Array.from(new Set([...(a[k] || []), ...g[k]]));
    const scene = (g.scenes || [])[g.scene || 0];
    const roots = ((scene && scene.nodes) || []).map((i) => i + off.nodes);
    a.nodes = a.nodes || [];
    a.nodes.push({ ...node, children: roots });
    return a.nodes.length - 1;
}
