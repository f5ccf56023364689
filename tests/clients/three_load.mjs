// three_load.mjs FILE.gltf|.glb: load with three.js GLTFLoader (npm three, pinned in
// package.json) under Node, with DRACOLoader (npm draco3d) for compressed meshes; print
// the node/mesh/material counts and whether our extension data reached userData, as JSON.
// Node has no DOM: textures fail to decode (a warning) but the load completes
// (docs/ecosystem.md §4.2). Exit 1 if the load fails.
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath, pathToFileURL } from "node:url";

globalThis.self = globalThis;
if (typeof globalThis.ProgressEvent === "undefined")
    globalThis.ProgressEvent = class ProgressEvent { constructor(type, init = {}) { Object.assign(this, { type }, init); } };

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const require = createRequire(path.join(root, "package.json"));
const THREE = await import(path.join(root, "node_modules/three/build/three.module.js"));
const { GLTFLoader } = await import(path.join(root, "node_modules/three/examples/jsm/loaders/GLTFLoader.js"));
const draco3d = require("draco3d");

const file = process.argv[2];
const dir = path.dirname(path.resolve(file));
const data = fs.readFileSync(file);

// A minimal Draco plug-in: decode with draco3d directly (DRACOLoader needs workers and
// fetch, which Node's runtime here does not give it); registered as the loader's
// dracoLoader so KHR_draco_mesh_compression primitives decode.
const decoderModule = await draco3d.createDecoderModule({});
const dracoLoader = {
    preload() { return this; },
    decodeDracoFile(buffer, callback, attributeIDs, attributeTypes) {
        const d = new decoderModule.Decoder();
        const db = new decoderModule.DecoderBuffer();
        db.Init(new Int8Array(buffer), buffer.byteLength);
        const mesh = new decoderModule.Mesh();
        const st = d.DecodeBufferToMesh(db, mesh);
        if (!st.ok()) throw new Error("Draco: " + st.error_msg());
        const geom = new THREE.BufferGeometry();
        const nf = mesh.num_faces(), np = mesh.num_points();
        const ia = new decoderModule.DracoUInt32Array();
        const idx = new Uint32Array(nf * 3);
        for (let f = 0; f < nf; f++) { d.GetFaceFromMesh(mesh, f, ia); idx.set([ia.GetValue(0), ia.GetValue(1), ia.GetValue(2)], 3 * f); }
        geom.setIndex(new THREE.BufferAttribute(idx, 1));
        for (const [name, id] of Object.entries(attributeIDs)) {
            const att = d.GetAttributeByUniqueId(mesh, id);
            const n = att.num_components();
            const arr = new decoderModule.DracoFloat32Array();
            d.GetAttributeFloatForAllPoints(mesh, att, arr);
            const out = new Float32Array(np * n);
            for (let i = 0; i < np * n; i++) out[i] = arr.GetValue(i);
            geom.setAttribute(name, new THREE.BufferAttribute(out, n));
            decoderModule.destroy(arr);
        }
        decoderModule.destroy(ia); decoderModule.destroy(mesh); decoderModule.destroy(db); decoderModule.destroy(d);
        callback(geom);
    },
};
const loader = new GLTFLoader();
loader.setDRACOLoader(dracoLoader);
// external buffers and images: serve them from the asset's folder
const origFetch = globalThis.fetch;
globalThis.fetch = async (input, opts) => {
    const u = typeof input === "string" ? input : input.url;
    if (u.startsWith("file:")) return new Response(fs.readFileSync(fileURLToPath(u)));
    return origFetch(input, opts);
};
const warnings = [];
const origWarn = console.warn;
console.warn = (...a) => warnings.push(a.join(" "));
const buf = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
loader.parse(file.endsWith(".glb") ? buf : data.toString("utf8"), pathToFileURL(dir).href + "/", (g) => {
    console.warn = origWarn;
    let nodes = 0, meshes = 0;
    const materials = new Set();
    g.scene.traverse((o) => {
        if (o !== g.scene) nodes++;
        if (o.isMesh) { meshes++; (Array.isArray(o.material) ? o.material : [o.material]).forEach((m) => materials.add(m.name || m.uuid)); }
    });
    const ext = g.userData?.gltfExtensions?.BURNISH_metals;
    console.log(JSON.stringify({ nodes, meshObjects: meshes, materials: materials.size, rootExtension: !!ext,
                                 probes: ext?.probes?.length || 0, warnings: warnings.length }));
}, (e) => {
    console.warn = origWarn;
    console.error("three.js GLTFLoader failed: " + (e?.message || e));
    process.exit(1);
});
