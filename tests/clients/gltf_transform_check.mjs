#!/usr/bin/env node
// gltf_transform_check.mjs: the checks of gltf_transform_roundtrip.sh that need JavaScript.
//
//   node gltf_transform_check.mjs same BASE OUT [--position-tol M]
//     OUT (a glTF-Transform output of BASE) carries the same BURNISH_metals data: root members,
//     probe images byte for byte, the VPL accessors FLOAT VEC3 and bit-equal, the material
//     objects, the node objects (by node name), and every dynamic node's subtree with the same
//     world-space bounds (within --position-tol metres: quantization moves vertices).
//     Reads both with glTF-Transform and the extension of clients/gltf-transform, and
//     checks the raw JSON of OUT too.
//   node gltf_transform_check.mjs stripped OUT
//     OUT has no BURNISH_metals at all (what glTF-Transform does without the extension).
//   node gltf_transform_check.mjs compare A.png B.png MAX_RMSE MAX_FRACTION LEVEL
//     8-bit PNGs of one size: per-pixel RMSE over the RGB channels (in 8-bit levels) and the
//     fraction of pixels whose largest channel difference exceeds LEVEL; fails when either
//     exceeds its limit. Prints the measured numbers.
import { createRequire } from 'node:module';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { fileURLToPath } from 'node:url';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(path.join(repo, 'package.json'));

function fail(msg) { console.log(`FAIL: ${msg}`); process.exitCode = 1; }

function rawJSON(file) {
  const d = readFileSync(file);
  if (d.subarray(0, 4).toString() === 'glTF') return JSON.parse(d.subarray(20, 20 + d.readUInt32LE(12)).toString());
  return JSON.parse(d.toString());
}

async function openIO() {
  const { NodeIO } = await import(require.resolve('@gltf-transform/core'));
  const { ALL_EXTENSIONS } = await import(require.resolve('@gltf-transform/extensions'));
  const { MeshoptDecoder } = await import(require.resolve('meshoptimizer'));
  const draco3d = require('draco3dgltf');
  const ext = await import(path.join(repo, 'clients', 'gltf-transform', 'index.js'));
  await MeshoptDecoder.ready;
  const io = new NodeIO().registerExtensions([...ALL_EXTENSIONS, ext.BurnishMetals]).registerDependencies({
    'draco3d.decoder': await draco3d.createDecoderModule(),
    'meshopt.decoder': MeshoptDecoder,
  });
  return { io: ext.installBurnishIO(io), ext };
}

const eqJSON = (a, b) => JSON.stringify(a) === JSON.stringify(b);
function sameBytes(a, b) {
  if (!a || !b || a.byteLength !== b.byteLength) return false;
  for (let i = 0; i < a.byteLength; i++) if (a[i] !== b[i]) return false;
  return true;
}

async function same(base, out, tol) {
  const { io, ext } = await openIO();
  const { getBounds } = await import(require.resolve('@gltf-transform/core'));
  const A = await io.read(base);
  const B = await io.read(out);
  const ra = A.getRoot().getExtension(ext.BURNISH_METALS);
  const rb = B.getRoot().getExtension(ext.BURNISH_METALS);
  if (!ra) return fail(`${base}: no BURNISH_metals root object`);
  if (!rb) return fail(`${out}: no BURNISH_metals root object`);
  for (const k of ['getVersion', 'getGenerator', 'getProbes', 'getBake', 'getRest'])
    if (!eqJSON(ra[k](), rb[k]())) fail(`${out}: root ${k.slice(3)} differs: ${JSON.stringify(rb[k]())} vs ${JSON.stringify(ra[k]())}`);
  const resA = ra.listResources(), resB = rb.listResources();
  if (resA.length !== resB.length) fail(`${out}: ${resB.length} resources, expected ${resA.length}`);
  resA.forEach((r, i) => {
    if (!resB[i] || !sameBytes(r.getData(), resB[i].getData())) fail(`${out}: resource ${i} bytes differ or are missing`);
    else if (resB[i].getMimeType() !== 'image/x-exr') fail(`${out}: resource ${i} mimeType ${resB[i].getMimeType()}`);
  });
  const va = ra.getVirtualLights(), vb = rb.getVirtualLights();
  if (!!va !== !!vb) fail(`${out}: virtualLights ${vb ? 'added' : 'lost'}`);
  let vplCount = 0;
  if (va && vb) {
    for (const k of ['getClamp', 'getPaths', 'getBakeCount', 'getRest'])
      if (!eqJSON(va[k](), vb[k]())) fail(`${out}: virtualLights ${k.slice(3)} differs`);
    for (const k of ['getPosition', 'getNormal', 'getFlux']) {
      const a = va[k](), b = vb[k]();
      if (!b) { fail(`${out}: VPL ${k.slice(3)} accessor lost`); continue; }
      if (b.getComponentType() !== 5126 || b.getType() !== 'VEC3' || b.getNormalized())
        fail(`${out}: VPL ${k.slice(3)} is ${b.getType()} ${b.getComponentType()}${b.getNormalized() ? ' normalized' : ''}, not FLOAT VEC3`);
      if (!sameBytes(new Uint8Array(a.getArray().buffer, a.getArray().byteOffset, a.getArray().byteLength),
        new Uint8Array(b.getArray().buffer, b.getArray().byteOffset, b.getArray().byteLength)))
        fail(`${out}: VPL ${k.slice(3)} values are not bit-equal`);
      vplCount = b.getCount();
    }
  }
  // the raw JSON: indices in range and the accessors they name FLOAT VEC3
  const j = rawJSON(out);
  if (!(j.extensionsUsed || []).includes('BURNISH_metals')) fail(`${out}: BURNISH_metals not in extensionsUsed`);
  if ((j.extensionsRequired || []).includes('BURNISH_metals')) fail(`${out}: BURNISH_metals in extensionsRequired`);
  const e = j.extensions && j.extensions.BURNISH_metals;
  const v = e && e.virtualLights;
  if (v) for (const k of ['position', 'normal', 'flux']) {
    const acc = (j.accessors || [])[v[k]];
    if (!acc || acc.componentType !== 5126 || acc.type !== 'VEC3' || acc.normalized || acc.count !== vplCount)
      fail(`${out}: /extensions/BURNISH_metals/virtualLights/${k} = ${v[k]} names ${JSON.stringify(acc)}`);
  }
  for (const [i, r] of (e && e.resources || []).entries()) {
    if (j.buffers && r.bufferView !== undefined && !(j.bufferViews || [])[r.bufferView]) fail(`${out}: resource ${i} bufferView ${r.bufferView} out of range`);
    if (out.endsWith('.glb') && r.uri !== undefined) fail(`${out}: resource ${i} is a sidecar (${r.uri}), a .glb embeds it`);
    if (out.endsWith('.gltf') && r.uri === undefined) fail(`${out}: resource ${i} is not a sidecar file`);
  }
  // materials (a transform may rename or merge them: compare the multisets of their objects)
  const mats = (D) => D.getRoot().listMaterials().map((m) => m.getExtension(ext.BURNISH_METALS))
    .filter(Boolean).map((m) => JSON.stringify([m.getIOR(), m.getExtinction(), m.getMetal(), m.getFresnel(), m.getRest(), !!m.getLUT()])).sort();
  if (!eqJSON([...new Set(mats(A))], [...new Set(mats(B))])) fail(`${out}: material objects differ: ${mats(B)} vs ${mats(A)}`);
  // nodes, by name; a dynamic node keeps its subtree's world bounds
  const byName = (D) => new Map(D.getRoot().listNodes().filter((n) => n.getExtension(ext.BURNISH_METALS)).map((n) => [n.getName(), n]));
  const na = byName(A), nb = byName(B);
  let worst = 0;
  for (const [name, n] of na) {
    const m = nb.get(name);
    if (!m) { fail(`${out}: node "${name}" lost its BURNISH_metals object`); continue; }
    const x = n.getExtension(ext.BURNISH_METALS), y = m.getExtension(ext.BURNISH_METALS);
    for (const k of ['getDynamic', 'getProbe', 'getInstanceProbes', 'getRest'])
      if (!eqJSON(x[k](), y[k]())) fail(`${out}: node "${name}" ${k.slice(3)} differs`);
    if (x.getDynamic()) {
      const ba = getBounds(n), bb = getBounds(m);
      const d = Math.max(...[0, 1, 2].map((c) => Math.max(Math.abs(ba.min[c] - bb.min[c]), Math.abs(ba.max[c] - bb.max[c]))));
      worst = Math.max(worst, Number.isFinite(d) ? d : Infinity);
      if (!(d <= tol)) fail(`${out}: dynamic node "${name}": subtree bounds moved by ${d} m (> ${tol}): ${JSON.stringify(bb)} vs ${JSON.stringify(ba)}`);
    }
  }
  console.log(`${process.exitCode ? 'FAIL' : 'ok'}: ${path.basename(out)}: BURNISH_metals kept (${resB.length} probe images, ${vplCount} VPLs bit-equal, ` +
    `${na.size} nodes, dynamic bounds within ${worst.toExponential(2)} m)`);
}

function stripped(out) {
  const j = rawJSON(out);
  const where = [];
  if ((j.extensionsUsed || []).includes('BURNISH_metals')) where.push('extensionsUsed');
  if (j.extensions && j.extensions.BURNISH_metals) where.push('/extensions');
  for (const k of ['materials', 'nodes']) (j[k] || []).forEach((o, i) => { if (o.extensions && o.extensions.BURNISH_metals) where.push(`/${k}/${i}`); });
  if (where.length) return fail(`${out}: BURNISH_metals still at ${where.join(', ')}`);
  const orphans = (j.accessors || []).filter((a) => /BURNISH_metals/.test(a.name || '')).length;
  console.log(`ok: ${path.basename(out)}: no BURNISH_metals left (${orphans} orphan VPL accessors)`);
}

// A PNG decoder for 8-bit greyscale/RGB/RGBA, non-interlaced (what burnish render writes).
function readPNG(file) {
  const d = readFileSync(file);
  let off = 8, w = 0, h = 0, ct = 0;
  const idat = [];
  while (off < d.length) {
    const len = d.readUInt32BE(off), type = d.toString('latin1', off + 4, off + 8);
    const body = d.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      w = body.readUInt32BE(0); h = body.readUInt32BE(4); ct = body[9];
      if (body[8] !== 8 || body[12] !== 0 || ![0, 2, 6].includes(ct)) throw new Error(`${file}: unsupported PNG (depth ${body[8]}, colour ${ct}, interlace ${body[12]})`);
    } else if (type === 'IDAT') idat.push(body);
    off += 12 + len;
  }
  const ch = ct === 0 ? 1 : ct === 2 ? 3 : 4;
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = w * ch, px = Buffer.alloc(h * stride);
  for (let y = 0; y < h; y++) {
    const f = raw[y * (stride + 1)];
    for (let x = 0; x < stride; x++) {
      const v = raw[y * (stride + 1) + 1 + x];
      const a = x >= ch ? px[y * stride + x - ch] : 0;
      const b = y > 0 ? px[(y - 1) * stride + x] : 0;
      const c = x >= ch && y > 0 ? px[(y - 1) * stride + x - ch] : 0;
      let p;
      if (f === 0) p = 0; else if (f === 1) p = a; else if (f === 2) p = b; else if (f === 3) p = (a + b) >> 1;
      else { const q = a + b - c, pa = Math.abs(q - a), pb = Math.abs(q - b), pc = Math.abs(q - c); p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      px[y * stride + x] = (v + p) & 255;
    }
  }
  return { w, h, ch, px };
}

function compare(fa, fb, maxRmse, maxFrac, level) {
  const a = readPNG(fa), b = readPNG(fb);
  if (a.w !== b.w || a.h !== b.h || a.ch !== b.ch) return fail(`${fb}: ${b.w}x${b.h}x${b.ch}, expected ${a.w}x${a.h}x${a.ch}`);
  let sum = 0, n = 0, over = 0, max = 0;
  const rgb = Math.min(a.ch, 3);
  for (let i = 0; i < a.w * a.h; i++) {
    let m = 0;
    for (let c = 0; c < rgb; c++) {
      const d = a.px[i * a.ch + c] - b.px[i * b.ch + c];
      sum += d * d; n++; m = Math.max(m, Math.abs(d));
    }
    if (m > level) over++;
    max = Math.max(max, m);
  }
  const rmse = Math.sqrt(sum / n), frac = over / (a.w * a.h);
  const ok = rmse <= maxRmse && frac <= maxFrac;
  console.log(`${ok ? 'ok' : 'FAIL'}: render ${path.basename(path.dirname(fb))}/${path.basename(fb)} vs ${path.basename(fa)}: ` +
    `RMSE ${rmse.toFixed(3)} levels (limit ${maxRmse}), ${(100 * frac).toFixed(3)}% of pixels differ by > ${level} (limit ${(100 * maxFrac).toFixed(3)}%), largest difference ${max}`);
  if (!ok) process.exitCode = 1;
}

const [cmd, ...args] = process.argv.slice(2);
try {
  if (cmd === 'same') {
    const t = args.indexOf('--position-tol');
    await same(args[0], args[1], t >= 0 ? Number(args[t + 1]) : 0);
  } else if (cmd === 'stripped') stripped(args[0]);
  else if (cmd === 'compare') compare(args[0], args[1], Number(args[2]), Number(args[3]), Number(args[4]));
  else { console.error('usage: gltf_transform_check.mjs same|stripped|compare ...'); process.exit(2); }
} catch (e) {
  fail(`${cmd} ${args.join(' ')}: ${e && e.stack ? e.stack : e}`);
}
