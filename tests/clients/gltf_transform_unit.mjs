#!/usr/bin/env node
// gltf_transform_unit.mjs: the BURNISH_metals extension of clients/gltf-transform on a small
// hand-made asset that has what the baked sample level lacks: a data: URI probe image, a
// fresnel `lut` accessor, a node's `instanceProbes`, members the extension does not model (root,
// resource, virtualLights, material, fresnel, node), and an unused accessor in front of the
// extension's accessors, so that prune renumbers them. After prune + dedup + quantize, the
// written .gltf and .glb must name the same data at the new indices. Exits 77 without the npm
// packages. Prints one line per check and "N passed, N failed".
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(path.join(repo, 'package.json'));
let core, fns, ext;
try {
  core = await import(require.resolve('@gltf-transform/core'));
  fns = await import(require.resolve('@gltf-transform/functions'));
  ext = await import(path.join(repo, 'clients', 'gltf-transform', 'index.js'));
} catch (e) {
  console.log(`skip: @gltf-transform packages not installed (npm ci): ${e.message}`);
  process.exit(77);
}
const { NodeIO, Logger } = core;
let passed = 0, failed = 0;
const check = (ok, what) => { ok ? passed++ : failed++; console.log(`${ok ? 'ok' : 'FAIL'}: ${what}`); };

// buffer: 0 unused VEC3 (3 floats), 12 triangle POSITION (9 floats), 48 lut (4 x VEC3), 96 VPL
// position/normal/flux (2 x VEC3 each), 168 indices (3 u16, padded)
const f = new Float32Array([9, 9, 9, 0, 0, 0, 1, 0, 0, 0, 1, 0,
  0.9, 0.9, 0.9, 0.95, 0.94, 0.93, 0.97, 0.96, 0.95, 1, 1, 1,
  1.25, 2.5, 3.75, 0.5, 0.25, 0.125,
  0, 1, 0, 0, 0, 1,
  10.5, 5.25, 1.125, 3, 2, 1]);
const idx = new Uint16Array([0, 1, 2, 0]);
const bin = new Uint8Array(f.byteLength + idx.byteLength);
bin.set(new Uint8Array(f.buffer), 0); bin.set(new Uint8Array(idx.buffer), f.byteLength);
const exr = new Uint8Array([0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0, 1, 2, 3, 4, 5]); // magic, then arbitrary bytes
const b64 = (u) => Buffer.from(u).toString('base64');
const view = (o, n, t) => ({ buffer: 0, byteOffset: o, byteLength: n, ...(t ? { target: t } : {}) });
const json = {
  asset: { version: '2.0' },
  extensionsUsed: ['BURNISH_metals'],
  buffers: [{ byteLength: bin.byteLength, uri: `data:application/octet-stream;base64,${b64(bin)}` }],
  bufferViews: [view(0, 12), view(12, 36, 34962), view(48, 48), view(96, 72), view(168, 8, 34963)],
  accessors: [
    { bufferView: 0, componentType: 5126, count: 1, type: 'VEC3' },
    { bufferView: 1, componentType: 5126, count: 3, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] },
    { bufferView: 2, componentType: 5126, count: 4, type: 'VEC3' },
    { bufferView: 3, byteOffset: 0, componentType: 5126, count: 2, type: 'VEC3' },
    { bufferView: 3, byteOffset: 24, componentType: 5126, count: 2, type: 'VEC3' },
    { bufferView: 3, byteOffset: 48, componentType: 5126, count: 2, type: 'VEC3' },
    { bufferView: 4, componentType: 5123, count: 3, type: 'SCALAR' },
  ],
  materials: [{ name: 'gold', extensions: { BURNISH_metals: {
    ior: [0.2, 0.4, 1.4], extinction: [3.5, 2.4, 1.8], metal: 'Au', futureMaterial: [1, 2],
    fresnel: { model: 'lut', f0: [0.9, 0.9, 0.9], lut: 2, futureFresnel: 'x' } } } }],
  meshes: [{ primitives: [{ attributes: { POSITION: 1 }, indices: 6, material: 0 }] }],
  nodes: [{ name: 'obj', mesh: 0, translation: [0, 1, 0],
    extensions: { BURNISH_metals: { dynamic: true, probe: 0, instanceProbes: [0, 0], futureNode: 5 } } }],
  scenes: [{ nodes: [0] }],
  extensions: { BURNISH_metals: {
    version: '1.3', generator: 'hand', futureRoot: { a: 1 }, extras: { note: 'kept' },
    resources: [{ uri: `data:image/x-exr;base64,${b64(exr)}`, mimeType: 'image/x-exr', name: 'r0', futureRes: true }],
    probes: [{ position: [0, 1, 0], size: 1, radiance: 0, far: 10, futureProbe: 1 }],
    virtualLights: { position: 3, normal: 4, flux: 5, clamp: 0.1, paths: 10, bakeCount: 2, futureVpl: 'y' } } },
};

const io = ext.installBurnishIO(new NodeIO().setLogger(new Logger(Logger.Verbosity.ERROR)).registerExtensions([ext.BurnishMetals]));
const doc = await io.readJSON({ json, resources: {} });
await doc.transform(fns.prune(), fns.dedup(), fns.quantize());
const floats = (j, res, i) => {
  const a = j.accessors[i], v = j.bufferViews[a.bufferView];
  const data = res.buffer;
  return Array.from(new Float32Array(data.buffer.slice(data.byteOffset + (v.byteOffset || 0) + (a.byteOffset || 0),
    data.byteOffset + (v.byteOffset || 0) + (a.byteOffset || 0) + a.count * 12)));
};
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
const want = (o, n) => Array.from(f.slice(o, o + n));

for (const format of ['GLTF', 'GLB']) {
  const { json: j, resources } = await io.writeJSON(doc, { format, basename: 'unit' });
  const res = { buffer: Object.values(resources).find((r) => r.byteLength >= 72) };
  const e = j.extensions && j.extensions.BURNISH_metals;
  check(!!e && (j.extensionsUsed || []).includes('BURNISH_metals'), `${format}: root object and extensionsUsed written`);
  check(j.accessors.length === json.accessors.length - 1, `${format}: prune removed the unused accessor (${j.accessors.length} accessors)`);
  const v = e.virtualLights;
  check(same(floats(j, res, v.position), want(24, 6)) && same(floats(j, res, v.normal), want(30, 6)) && same(floats(j, res, v.flux), want(36, 6)),
    `${format}: virtualLights ${v.position}/${v.normal}/${v.flux} name the VPL data`);
  check(['position', 'normal', 'flux'].every((k) => j.accessors[v[k]].componentType === 5126 && !j.accessors[v[k]].normalized && j.accessors[v[k]].min),
    `${format}: the VPL accessors stay FLOAT after quantize, with min/max`);
  const m = j.materials[0].extensions.BURNISH_metals;
  check(same(floats(j, res, m.fresnel.lut), want(12, 12)), `${format}: fresnel.lut ${m.fresnel.lut} names the lut`);
  check(m.futureMaterial && m.fresnel.futureFresnel === 'x' && m.metal === 'Au', `${format}: unknown material and fresnel members kept`);
  const n = j.nodes.find((x) => x.name === 'obj').extensions.BURNISH_metals;
  check(same(n, { dynamic: true, probe: 0, instanceProbes: [0, 0], futureNode: 5 }), `${format}: node object ${JSON.stringify(n)}`);
  check(e.version === '1.3' && same(e.futureRoot, { a: 1 }) && same(e.extras, { note: 'kept' }) && e.probes[0].futureProbe === 1 && v.futureVpl === 'y',
    `${format}: unknown root, probe and virtualLights members kept`);
  const r = e.resources[0];
  check(r.name === 'r0' && r.futureRes === true && r.mimeType === 'image/x-exr', `${format}: resource members kept`);
  if (format === 'GLTF') {
    check(r.uri === `data:image/x-exr;base64,${b64(exr)}`, 'GLTF: the data: URI probe image stays a data: URI');
  } else {
    const bv = j.bufferViews[r.bufferView];
    const glb = resources['@glb.bin'];
    check(r.uri === undefined && bv && bv.byteLength === exr.byteLength &&
      same(Array.from(glb.subarray(bv.byteOffset, bv.byteOffset + bv.byteLength)), Array.from(exr)),
      `GLB: the probe image is bufferView ${r.bufferView}, byte for byte`);
  }
}
// an out-of-range accessor index is an error naming the JSON pointer
const bad = JSON.parse(JSON.stringify(json));
bad.extensions.BURNISH_metals.virtualLights.flux = 99;
let msg = '';
try { await io.readJSON({ json: bad, resources: {} }); } catch (e) { msg = e.message; }
check(msg.includes('/extensions/BURNISH_metals/virtualLights/flux'), `a bad accessor index is refused: "${msg}"`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
