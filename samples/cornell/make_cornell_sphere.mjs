#!/usr/bin/env node
// make_cornell_sphere.mjs: the project's sample level, from the shared Cornell box
// (../shared/data/scenes/CornellBox, CC0): adds a dynamic, mirror-like silver sphere
// and groups the tall block's five faces under one dynamic node "tall_box".
//
//   node samples/cornell/make_cornell_sphere.mjs [CornellBox.gltf] [OUT_DIR]
//
// Writes OUT_DIR/cornell_sphere.gltf + cornell_sphere.bin (default: this folder).
// The outputs are committed; this script regenerates them.
import path from "node:path";
import { fileURLToPath } from "node:url";
import { readGltf, appender, addSphere, addMaterial, writeGltf } from "../lib/gltf_edit.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const src = process.argv[2] || path.join(here, "../../../shared/data/scenes/CornellBox/glTF/CornellBox.gltf");
const outDir = process.argv[3] || here;
const { gltf, bin } = readGltf(src);
const app = appender(gltf, bin);
// silver: the baker fits its Fresnel from the measured metal (--metal silver=Ag);
// baseColor is silver's F0 from `burnish metals` (the core fallback)
const silver = addMaterial(gltf, "silver", [0.9894, 0.984, 0.9778], 1.0, 0.05);
const mesh = addSphere(gltf, app, { c: [1.5, 2.4, 3.6], r: 0.6, material: silver, name: "sphere" });
gltf.nodes.push({ name: "sphere", mesh, extensions: { BURNISH_metals: { dynamic: true } } });
const sphereNode = gltf.nodes.length - 1;
// the tall block: its five faces under one dynamic node
const tall = gltf.nodes.map((n, i) => [n, i]).filter(([n]) => n.name.startsWith("tall_box_")).map(([, i]) => i);
gltf.nodes.push({ name: "tall_box", children: tall, extensions: { BURNISH_metals: { dynamic: true } } });
const tallNode = gltf.nodes.length - 1;
gltf.scenes[0].nodes = gltf.scenes[0].nodes.filter((i) => !tall.includes(i)).concat([sphereNode, tallNode]);
gltf.asset = { version: "2.0", generator: "samples/cornell/make_cornell_sphere.mjs (from the CC0 CornellBox of shared/data)" };
console.log(`wrote ${writeGltf(gltf, app, outDir, "cornell_sphere")}; tall block = node ${tallNode}`);
