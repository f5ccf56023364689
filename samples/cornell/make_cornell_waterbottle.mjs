#!/usr/bin/env node
// make_cornell_waterbottle.mjs OUT_DIR: the Cornell box (CC0) with Microsoft's textured
// WaterBottle (CC0, ../shared/data/scenes/WaterBottle) scaled 8x standing on the floor,
// marked dynamic. The bottle's metallic texture says metal for its body and dielectric for
// its label and cap (the spec's metallic mixing rule keeps core shading there).
// Writes OUT_DIR/cornell_waterbottle.gltf + .bin + the bottle's PNG textures (generated,
// not committed: the textures are 8.8 MB).
import path from "node:path";
import { fileURLToPath } from "node:url";
import { readGltf, appender, mergeAsset, writeGltf } from "../lib/gltf_edit.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const outDir = process.argv[2];
if (!outDir) {
    console.error("usage: make_cornell_waterbottle.mjs OUT_DIR");
    process.exit(1);
}
const shared = path.join(here, "../../../shared/data/scenes");
const { gltf, bin } = readGltf(path.join(shared, "CornellBox/glTF/CornellBox.gltf"));
const app = appender(gltf, bin);
const wbFile = path.join(shared, "WaterBottle/glTF/WaterBottle.gltf");
const wb = readGltf(wbFile);
// the bottle is 0.26 tall, centred at its origin: 8x makes it 2.08, its base on the floor
const node = mergeAsset(gltf, app, wb.gltf, wb.bin, path.dirname(wbFile), outDir, "water_bottle",
    { translation: [1.5, 8 * 0.13022034, 3.6], scale: [8, 8, 8], extensions: { BURNISH_metals: { dynamic: true } } });
gltf.scenes[0].nodes.push(node);
gltf.asset = { version: "2.0", generator: "samples/cornell/make_cornell_waterbottle.mjs (CornellBox and WaterBottle, CC0)" };
console.log(`wrote ${writeGltf(gltf, app, outDir, "cornell_waterbottle")}`);
