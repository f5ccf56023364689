#!/usr/bin/env node
// make_cornell_reflection.mjs: the levels of `burnish bench reflection` (Thesis II), from the
// shared Cornell box (../shared/data/scenes/CornellBox, CC0) with both inner blocks static
// (the occluders box projection cannot represent):
//
//   cornell_refl_sphere.gltf   a mirror-like silver sphere (radius 0.6, roughness 0.05)
//   cornell_refl_cube.gltf     a mirror-like silver cube (half edge 0.45, turned 30 deg about Y
//                              and 20 deg about X so that no face is axis-aligned)
//
// Each object is dynamic, its rest position P0 = (2.78, 4.1, 2.0) (above the tall block, where
// the baker puts its probe), and a STEP animation moves it along D = normalize(-1, -0.4, -0.6)
// by 0, 10, 25 and 50 % of the room's half size (2.78) at t = 0, 1, 2, 3 s; at t = 4 s it is
// back at P0 scaled to 2 % (its shaded points then sit at the probe centre).
//
//   node samples/cornell/make_cornell_reflection.mjs [OUT_DIR] [CornellBox.gltf]
//
// Writes OUT_DIR/cornell_refl_{sphere,cube}.gltf + .bin (default: this folder; committed).
import path from "node:path";
import { fileURLToPath } from "node:url";
import { readGltf, appender, addSphere, addMaterial, writeGltf } from "../lib/gltf_edit.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const outDir = process.argv[2] || here;
const src = process.argv[3] || path.join(here, "../../../shared/data/scenes/CornellBox/glTF/CornellBox.gltf");

export const P0 = [2.78, 4.1, 2.0];
export const HALF = 2.78;
export const FRACTIONS = [0, 0.1, 0.25, 0.5];
const d = [-1, -0.4, -0.6];
const dl = Math.hypot(...d);
export const D = d.map((x) => x / dl);

// A cube of half edge h at the origin: 24 vertices, flat normals, counter-clockwise outside.
function addCube(gltf, app, h, material, name) {
    const faces = [
        [[1, 0, 0], [0, 1, 0]], [[-1, 0, 0], [0, 1, 0]], [[0, 1, 0], [0, 0, 1]],
        [[0, -1, 0], [0, 0, 1]], [[0, 0, 1], [1, 0, 0]], [[0, 0, -1], [1, 0, 0]],
    ];
    const pos = [], nrm = [], idx = [];
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    for (const [n, u] of faces) {
        const v = cross(n, u);
        const base = pos.length / 3;
        for (const [su, sv] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
            for (let k = 0; k < 3; k++) pos.push(h * (n[k] + su * u[k] + sv * v[k]));
            nrm.push(...n);
        }
        idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
    }
    const min = [-h, -h, -h], max = [h, h, h];
    gltf.accessors = gltf.accessors || [];
    const vp = app.view(Buffer.from(new Float32Array(pos).buffer), 34962);
    const vn = app.view(Buffer.from(new Float32Array(nrm).buffer), 34962);
    const vi = app.view(Buffer.from(new Uint16Array(idx).buffer), 34963);
    gltf.accessors.push({ bufferView: vp, componentType: 5126, count: pos.length / 3, type: "VEC3", min, max });
    gltf.accessors.push({ bufferView: vn, componentType: 5126, count: nrm.length / 3, type: "VEC3" });
    gltf.accessors.push({ bufferView: vi, componentType: 5123, count: idx.length, type: "SCALAR" });
    const A = gltf.accessors.length;
    gltf.meshes.push({ name, primitives: [{ attributes: { POSITION: A - 3, NORMAL: A - 2 }, indices: A - 1, material }] });
    return gltf.meshes.length - 1;
}

// Quaternion (x, y, z, w) of a rotation by angle a about unit axis n.
const quat = (n, a) => [n[0] * Math.sin(a / 2), n[1] * Math.sin(a / 2), n[2] * Math.sin(a / 2), Math.cos(a / 2)];
const qmul = (a, b) => [
    a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
    a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
    a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
    a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
];

function make(kind) {
    const { gltf, bin } = readGltf(src);
    const app = appender(gltf, bin);
    // silver's F0 (burnish metals) as the core fallback; the baker fits the Fresnel (--metal silver=Ag)
    const silver = addMaterial(gltf, "silver", [0.9894, 0.984, 0.9778], 1.0, 0.05);
    const mesh = kind === "sphere" ? addSphere(gltf, app, { c: [0, 0, 0], r: 0.6, nu: 64, nv: 32, material: silver, name: "sphere" })
                                   : addCube(gltf, app, 0.45, silver, "cube");
    const node = { name: kind, mesh, translation: P0, extensions: { BURNISH_metals: { dynamic: true } } };
    if (kind === "cube") node.rotation = qmul(quat([0, 1, 0], Math.PI / 6), quat([1, 0, 0], Math.PI / 9));
    gltf.nodes.push(node);
    const ni = gltf.nodes.length - 1;
    gltf.scenes[0].nodes.push(ni);
    // the animation: translation keys 0..4 s (STEP), scale keys (STEP): 1 until 4 s, then 2 %
    const times = [0, 1, 2, 3, 4];
    const tr = [...FRACTIONS.map((f) => P0.map((p, k) => p + f * HALF * D[k])), P0].flat();
    const sc = [1, 1, 1, 1, 0.02].flatMap((s) => [s, s, s]);
    const acc = (data, type, extra) => {
        const v = app.view(Buffer.from(new Float32Array(data).buffer));
        gltf.accessors.push({ bufferView: v, componentType: 5126, count: data.length / (type === "SCALAR" ? 1 : 3), type, ...extra });
        return gltf.accessors.length - 1;
    };
    const tin = acc(times, "SCALAR", { min: [0], max: [4] });
    const tout = acc(tr, "VEC3");
    const sout = acc(sc, "VEC3");
    gltf.animations = [{ name: "displacements", samplers: [
        { input: tin, output: tout, interpolation: "STEP" }, { input: tin, output: sout, interpolation: "STEP" }],
        channels: [{ sampler: 0, target: { node: ni, path: "translation" } }, { sampler: 1, target: { node: ni, path: "scale" } }] }];
    gltf.asset = { version: "2.0", generator: "samples/cornell/make_cornell_reflection.mjs (from the CC0 CornellBox of shared/data)" };
    return writeGltf(gltf, app, outDir, `cornell_refl_${kind}`);
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1]))
    for (const k of ["sphere", "cube"]) console.log(`wrote ${make(k)}`);
