#!/usr/bin/env node
// make_zdm2_metals.mjs: the real game level Zdm2 (../shared/data/scenes/Zdm2, CC BY 4.0,
// 58,772 triangles, no materials) with three dynamic metal spheres on its floors: a
// mirror-like gold sphere, a glossy copper one and a rough aluminium one (found free of
// walls within 2 units and open to the sky by a ray-cast search over the level).
//
//   node samples/zdm2/make_zdm2_metals.mjs OUT_DIR [zdm2.glb]
//
// Writes OUT_DIR/zdm2_metals.gltf + .bin (generated, not committed: the level is 3.5 MB).
// The level has no materials, so its surfaces get the glTF default (a rough white metal)
// unless the bake is given --default-material (samples/zdm2/README.md).
import path from "node:path";
import { fileURLToPath } from "node:url";
import { readGltf, appender, addSphere, addMaterial, writeGltf } from "../lib/gltf_edit.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const outDir = process.argv[2];
const src = process.argv[3] || path.join(here, "../../../shared/data/scenes/Zdm2/glTF-Binary/zdm2.glb");
if (!outDir) {
    console.error("usage: make_zdm2_metals.mjs OUT_DIR [zdm2.glb]");
    process.exit(1);
}
const { gltf, bin } = readGltf(src);
const app = appender(gltf, bin);
// F0 of the measured metals (burnish metals), as the core fallback
const metals = [
    { name: "gold", f0: [1.0, 0.7284, 0.3646], roughness: 0.05, c: [-9.0, -2.46, 10.0] },
    { name: "copper", f0: [0.9317, 0.6227, 0.5223], roughness: 0.3, c: [3.0, -5.22, -11.0] },
    { name: "aluminium", f0: [0.9073, 0.9159, 0.9223], roughness: 0.6, c: [10.5, -2.42, -14.5] },
];
for (const m of metals) {
    const mat = addMaterial(gltf, m.name, m.f0, 1.0, m.roughness);
    const mesh = addSphere(gltf, app, { c: m.c, r: 1.0, material: mat, name: m.name + "_sphere" });
    gltf.nodes.push({ name: m.name + "_sphere", mesh, extensions: { BURNISH_metals: { dynamic: true } } });
    gltf.scenes[gltf.scene || 0].nodes.push(gltf.nodes.length - 1);
}
gltf.asset.generator = "samples/zdm2/make_zdm2_metals.mjs (from Zdm2 of shared/data, CC BY 4.0)";
console.log(`wrote ${writeGltf(gltf, app, outDir, "zdm2_metals")}`);
