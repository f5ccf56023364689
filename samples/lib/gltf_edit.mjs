// gltf_edit.mjs: small helpers the sample scripts share: read a .gltf or .glb,
// append buffer data, add a UV sphere with a material, write .gltf + .bin.
import fs from "node:fs";
import path from "node:path";

const align4 = (n) => (n + 3) & ~3;

// {gltf, bin}: the JSON and the bytes of buffer 0 (the GLB BIN chunk or the .bin).
export function readGltf(file) {
    const data = fs.readFileSync(file);
    if (data.subarray(0, 4).toString("latin1") === "glTF") {
        const jsonLen = data.readUInt32LE(12);
        const gltf = JSON.parse(data.subarray(20, 20 + jsonLen).toString("utf8"));
        const rest = 20 + jsonLen;
        const bin = rest + 8 <= data.length ? data.subarray(rest + 8, rest + 8 + data.readUInt32LE(rest)) : Buffer.alloc(0);
        return { gltf, bin };
    }
    const gltf = JSON.parse(data.toString("utf8"));
    const bin = fs.readFileSync(path.join(path.dirname(file), gltf.buffers[0].uri));
    return { gltf, bin };
}

// An appender of buffer views to buffer 0 (keeps 4-byte alignment).
export function appender(gltf, bin) {
    const parts = [bin, Buffer.alloc(align4(bin.length) - bin.length)];
    let offset = align4(bin.length);
    return {
        view(buf, target) {
            gltf.bufferViews = gltf.bufferViews || [];
            gltf.bufferViews.push({ buffer: 0, byteOffset: offset, byteLength: buf.length, target });
            parts.push(buf, Buffer.alloc(align4(buf.length) - buf.length));
            offset += align4(buf.length);
            return gltf.bufferViews.length - 1;
        },
        bytes() { return Buffer.concat(parts); },
        length() { return offset; },
    };
}

// A UV sphere (counter-clockwise outside) of radius r at centre c; returns the mesh index.
export function addSphere(gltf, app, { c, r, nu = 48, nv = 24, material, name }) {
    const pos = [], nrm = [], idx = [];
    for (let j = 0; j <= nv; j++) {
        const th = Math.PI * j / nv;
        for (let i = 0; i <= nu; i++) {
            const ph = 2 * Math.PI * i / nu;
            const n = [Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)];
            nrm.push(...n);
            pos.push(c[0] + r * n[0], c[1] + r * n[1], c[2] + r * n[2]);
        }
    }
    for (let j = 0; j < nv; j++)
        for (let i = 0; i < nu; i++) {
            const a = j * (nu + 1) + i, b = a + nu + 1;
            if (j > 0) idx.push(a, a + 1, b);
            if (j < nv - 1) idx.push(a + 1, b + 1, b);
        }
    const min = [0, 1, 2].map((k) => Math.min(...pos.filter((_, i) => i % 3 === k)));
    const max = [0, 1, 2].map((k) => Math.max(...pos.filter((_, i) => i % 3 === k)));
    return addMesh(gltf, app, name, material, pos, nrm, idx, min, max);
}

export function addMaterial(gltf, name, baseColor, metallic, roughness) {
    gltf.materials = gltf.materials || [];
    gltf.materials.push({ name, pbrMetallicRoughness: { baseColorFactor: [...baseColor, 1.0], metallicFactor: metallic,
                                                         roughnessFactor: roughness } });
    return gltf.materials.length - 1;
}

// Write dir/name.gltf + dir/name.bin.
export function writeGltf(gltf, app, dir, name) {
    gltf.buffers = [{ byteLength: app.length(), uri: name + ".bin" }];
    for (const k of Object.keys(gltf)) if (Array.isArray(gltf[k]) && gltf[k].length === 0) delete gltf[k]; // glTF: minItems 1
    gltf.extensionsUsed = Array.from(new Set([...(gltf.extensionsUsed || []), "BURNISH_metals"]));
    fs.mkdirSync(dir, { recursive: true });
    fs.writeFileSync(path.join(dir, name + ".bin"), app.bytes());
    fs.writeFileSync(path.join(dir, name + ".gltf"), JSON.stringify(gltf, null, 2) + "\n");
    return path.join(dir, name + ".gltf");
}

// Merge asset `b` (its JSON and buffer-0 bytes) into `a` (with appender `app`): every
// index of b is offset; b's root nodes become children of a new node `name` with
// transform `node` (translation/rotation/scale). External images are copied from
// b's folder to outDir. Returns the new node's index.
export function mergeAsset(a, app, b, bBin, bDir, outDir, name, node) {
    const off = (k) => (a[k] || []).length;
    const o = { bufferViews: off("bufferViews"), accessors: off("accessors"), meshes: off("meshes"),
                materials: off("materials"), textures: off("textures"), images: off("images"),
                samplers: off("samplers"), nodes: off("nodes") };
    const views = (b.bufferViews || []).map((v) => {
        const buf = bBin.subarray(v.byteOffset || 0, (v.byteOffset || 0) + v.byteLength);
        const i = app.view(Buffer.from(buf), v.target);
        if (v.byteStride) a.bufferViews[i].byteStride = v.byteStride;
        return i;
    });
    const tex = (t) => (t ? { ...t, index: t.index + o.textures } : t);
    for (const acc of b.accessors || []) a.accessors.push({ ...acc, bufferView: views[acc.bufferView] });
    for (const m of b.meshes || []) a.meshes.push({ ...m, primitives: m.primitives.map((p) => ({ ...p,
        attributes: Object.fromEntries(Object.entries(p.attributes).map(([k, v]) => [k, v + o.accessors])),
        ...(p.indices !== undefined ? { indices: p.indices + o.accessors } : {}),
        ...(p.material !== undefined ? { material: p.material + o.materials } : {}) })) });
    for (const m of b.materials || []) {
        const pbr = m.pbrMetallicRoughness || {};
        a.materials = a.materials || [];
        a.materials.push({ ...m, pbrMetallicRoughness: { ...pbr, baseColorTexture: tex(pbr.baseColorTexture),
            metallicRoughnessTexture: tex(pbr.metallicRoughnessTexture) }, normalTexture: tex(m.normalTexture),
            occlusionTexture: tex(m.occlusionTexture), emissiveTexture: tex(m.emissiveTexture) });
        const last = a.materials[a.materials.length - 1];
        for (const k of ["normalTexture", "occlusionTexture", "emissiveTexture"]) if (!last[k]) delete last[k];
        for (const k of ["baseColorTexture", "metallicRoughnessTexture"]) if (!last.pbrMetallicRoughness[k]) delete last.pbrMetallicRoughness[k];
    }
    a.textures = a.textures || []; a.images = a.images || []; a.samplers = a.samplers || [];
    for (const t of b.textures || []) a.textures.push({ ...t, source: t.source + o.images,
        ...(t.sampler !== undefined ? { sampler: t.sampler + o.samplers } : {}) });
    for (const s of b.samplers || []) a.samplers.push({ ...s });
    fs.mkdirSync(outDir, { recursive: true });
    for (const im of b.images || []) {
        if (im.uri && !im.uri.startsWith("data:")) fs.copyFileSync(path.join(bDir, decodeURIComponent(im.uri)), path.join(outDir, path.basename(im.uri)));
        a.images.push(im.uri ? { ...im, uri: path.basename(im.uri) } : { ...im, bufferView: views[im.bufferView] });
    }
    for (const n of b.nodes || []) a.nodes.push({ ...n, ...(n.mesh !== undefined ? { mesh: n.mesh + o.meshes } : {}),
        ...(n.children ? { children: n.children.map((c) => c + o.nodes) } : {}) });
    const roots = b.scenes[b.scene || 0].nodes.map((i) => i + o.nodes);
    a.nodes.push({ name, children: roots, ...node });
    return a.nodes.length - 1;
}

// A mesh of one indexed triangle primitive (float positions and normals,
// 16-bit indices) appended through `app`; its index.
export function addMesh(gltf, app, name, material, pos, nrm, idx, min, max) {
    gltf.accessors = gltf.accessors || [];
    const vp = app.view(Buffer.from(new Float32Array(pos).buffer), 34962);
    const vn = app.view(Buffer.from(new Float32Array(nrm).buffer), 34962);
    const vi = app.view(Buffer.from(new Uint16Array(idx).buffer), 34963);
    gltf.accessors.push({ bufferView: vp, componentType: 5126, count: pos.length / 3, type: "VEC3", min, max });
    gltf.accessors.push({ bufferView: vn, componentType: 5126, count: nrm.length / 3, type: "VEC3" });
    gltf.accessors.push({ bufferView: vi, componentType: 5123, count: idx.length, type: "SCALAR" });
    const A = gltf.accessors.length;
    gltf.meshes = gltf.meshes || [];
    gltf.meshes.push({ name, primitives: [{ attributes: { POSITION: A - 3, NORMAL: A - 2 }, indices: A - 1, material }] });
    return gltf.meshes.length - 1;
}
