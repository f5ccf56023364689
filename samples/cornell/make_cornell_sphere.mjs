#!/usr/bin/env node
// make_cornell_sphere.mjs: the project's sample level, from the shared Cornell box
// (../shared/data/scenes/CornellBox, CC0): adds a dynamic, mirror-like silver sphere
// and groups the tall block's five faces under one dynamic node "tall_box".
//
//   node samples/cornell/make_cornell_sphere.mjs [CornellBox.gltf] [OUT_DIR]
//
// Writes OUT_DIR/cornell_sphere.gltf + cornell_sphere.bin (default: this folder).
// The outputs are committed; this script regenerates them.
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const src = process.argv[2] || path.join(here, "../../../shared/data/scenes/CornellBox/glTF/CornellBox.gltf");
const outDir = process.argv[3] || here;
const gltf = JSON.parse(fs.readFileSync(src, "utf8"));
const bin = fs.readFileSync(path.join(path.dirname(src), gltf.buffers[0].uri));

// ---- a UV sphere: radius r at c, 48 x 24 segments ----
const c = [1.5, 2.4, 3.6], r = 0.6, nu = 48, nv = 24;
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
        // counter-clockwise seen from outside
        if (j > 0) idx.push(a, a + 1, b);
        if (j < nv - 1) idx.push(a + 1, b + 1, b);
    }
const align = (n) => (n + 3) & ~3;
const posBuf = Buffer.from(new Float32Array(pos).buffer);
const nrmBuf = Buffer.from(new Float32Array(nrm).buffer);
const idxBuf = Buffer.from(new Uint16Array(idx).buffer);
let offset = align(bin.length);
const parts = [bin, Buffer.alloc(offset - bin.length)];
const view = (buf, target) => {
    const v = { buffer: 0, byteOffset: offset, byteLength: buf.length, target };
    parts.push(buf, Buffer.alloc(align(buf.length) - buf.length));
    offset += align(buf.length);
    gltf.bufferViews.push(v);
    return gltf.bufferViews.length - 1;
};
const min = [0, 1, 2].map((k) => Math.min(...pos.filter((_, i) => i % 3 === k)));
const max = [0, 1, 2].map((k) => Math.max(...pos.filter((_, i) => i % 3 === k)));
const vp = view(posBuf, 34962), vn = view(nrmBuf, 34962), vi = view(idxBuf, 34963);
gltf.accessors.push({ bufferView: vp, componentType: 5126, count: pos.length / 3, type: "VEC3", min, max });
gltf.accessors.push({ bufferView: vn, componentType: 5126, count: nrm.length / 3, type: "VEC3" });
gltf.accessors.push({ bufferView: vi, componentType: 5123, count: idx.length, type: "SCALAR" });
const A = gltf.accessors.length;
// silver: the baker fits its Fresnel from the measured metal (--metal silver=Ag);
// baseColor is silver's F0 from `burnish metals` (the core fallback)
gltf.materials.push({
    name: "silver",
    pbrMetallicRoughness: { baseColorFactor: [0.9894, 0.984, 0.9778, 1.0], metallicFactor: 1.0, roughnessFactor: 0.05 },
});
gltf.meshes.push({ name: "sphere", primitives: [{ attributes: { POSITION: A - 3, NORMAL: A - 2 }, indices: A - 1,
                                                  material: gltf.materials.length - 1 }] });
gltf.nodes.push({ name: "sphere", mesh: gltf.meshes.length - 1, extensions: { BURNISH_metals: { dynamic: true } } });
const sphereNode = gltf.nodes.length - 1;
// the tall block: its five faces (nodes 0..4) under one dynamic node
const tall = gltf.nodes.map((n, i) => [n, i]).filter(([n]) => n.name.startsWith("tall_box_")).map(([, i]) => i);
gltf.nodes.push({ name: "tall_box", children: tall, extensions: { BURNISH_metals: { dynamic: true } } });
const tallNode = gltf.nodes.length - 1;
gltf.scenes[0].nodes = gltf.scenes[0].nodes.filter((i) => !tall.includes(i)).concat([sphereNode, tallNode]);
gltf.extensionsUsed = Array.from(new Set([...(gltf.extensionsUsed || []), "BURNISH_metals"]));
gltf.buffers = [{ byteLength: offset, uri: "cornell_sphere.bin" }];
gltf.asset = { version: "2.0", generator: "samples/cornell/make_cornell_sphere.mjs (from the CC0 CornellBox of shared/data)" };
fs.mkdirSync(outDir, { recursive: true });
fs.writeFileSync(path.join(outDir, "cornell_sphere.bin"), Buffer.concat(parts));
fs.writeFileSync(path.join(outDir, "cornell_sphere.gltf"), JSON.stringify(gltf, null, 2) + "\n");
console.log(`wrote ${path.join(outDir, "cornell_sphere.gltf")}: ${pos.length / 3} sphere vertices, tall block = node ${tallNode}`);
