#!/usr/bin/env node
// place_in_cornell.mjs MODEL OUT_DIR [NAME]: the Cornell sample level
// (cornell_sphere.gltf) with any glTF asset MODEL (.gltf or .glb, as a pipeline
// wrote it) placed as one more dynamic object, standing on the floor in front
// of the sphere, scaled so that its largest extent is 1.6 (the box is 5.56
// wide). The model is not decoded: its compression, skins, morphs, animations
// and extensions are kept (samples/lib/gltf_place.mjs). Writes
// OUT_DIR/NAME.gltf (default NAME: cornell_placed) and the files it uses.
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { readAsset, placeAsset, sceneBounds } from "../lib/gltf_place.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const [model, outDir, name = "cornell_placed"] = process.argv.slice(2);
if (!model || !outDir) {
    console.error("usage: place_in_cornell.mjs MODEL OUT_DIR [NAME]");
    process.exit(1);
}
const level = readAsset(path.join(here, "cornell_sphere.gltf"));
const m = readAsset(model);
const b = sceneBounds(m.gltf);
if (!b) {
    console.error(`place_in_cornell: ${model}: no mesh with POSITION bounds in its default scene`);
    process.exit(3);
}
const ext = Math.max(b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]);
const s = ext > 0 ? 1.6 / ext : 1;
const foot = [(b.min[0] + b.max[0]) / 2, b.min[1], (b.min[2] + b.max[2]) / 2];
const at = [3.4, 0.001, 1.9];
fs.mkdirSync(outDir, { recursive: true });
for (const buf of level.gltf.buffers) fs.copyFileSync(path.join(level.dir, buf.uri), path.join(outDir, buf.uri));
// the rotation R = 180 degrees about +Y maps (x, y, z) to (-x, y, -z)
const turned = [-foot[0], foot[1], -foot[2]];
const node = placeAsset(level.gltf, m, outDir, "placed_", {
    name: "placed_model", translation: at.map((v, k) => v - s * turned[k]), rotation: [0, 1, 0, 0], scale: [s, s, s],
    extensions: { BURNISH_metals: { dynamic: true } },
});
level.gltf.scenes[level.gltf.scene || 0].nodes.push(node);
level.gltf.extensionsUsed = Array.from(new Set([...(level.gltf.extensionsUsed || []), "BURNISH_metals"]));
level.gltf.asset = { version: "2.0", generator: `samples/cornell/place_in_cornell.mjs (${path.basename(model)})` };
const out = path.join(outDir, name + ".gltf");
fs.writeFileSync(out, JSON.stringify(level.gltf, null, 2) + "\n");
console.log(`wrote ${out}`);
