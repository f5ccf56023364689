#!/usr/bin/env node
// compare_validators.mjs BURNISH FILE...: run `burnish validate --json` and the
// Khronos glTF-Validator (npm gltf-validator, pinned in package.json) on each
// file and print, per file, both verdicts (errors/warnings/infos) and the
// error and warning codes each reports at pointers the other does not; then
// a summary line with the number of files whose verdicts (valid or not)
// disagree. A developer tool (the corpus comparison in the validator's
// report); exits 0 unless a validator could not run.
//
//   node tests/tools/compare_validators.mjs build/test/cli/burnish ../shared/data/corpus/*/*/*.gl*
import { createRequire } from 'node:module';
import { readFile } from 'node:fs/promises';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(path.join(repoRoot, 'package.json'));
const validator = require('gltf-validator');

const [bin, ...files] = process.argv.slice(2);
if (!bin || files.length === 0) {
  console.error('usage: compare_validators.mjs BURNISH FILE.gltf|FILE.glb ...');
  process.exit(2);
}

async function khronos(file) {
  const bytes = new Uint8Array(await readFile(file));
  const dir = path.dirname(file);
  const r = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    format: file.toLowerCase().endsWith('.glb') ? 'glb' : 'gltf',
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) => readFile(path.resolve(dir, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  return r.issues;
}

function burnish(file) {
  const p = spawnSync(bin, ['validate', '--json', file], { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (p.status !== 0 && p.status !== 3 && p.status !== 2) throw new Error(`burnish exited ${p.status}: ${p.stderr}`);
  return JSON.parse(p.stdout).issues;
}

const fmt = (m) => `${m.code} ${m.pointer || '-'}`;
let disagree = 0, failed = 0;
for (const file of files) {
  let k, b;
  try {
    k = await khronos(file);
    b = burnish(file);
  } catch (e) {
    console.log(`${file}: ${e.message}`);
    failed++;
    continue;
  }
  const verdict = (is) => (is.numErrors ? 'invalid' : 'valid');
  const differs = verdict(k) !== verdict(b);
  if (differs) disagree++;
  console.log(`${differs ? 'DISAGREE' : 'agree   '} ${file}: burnish ${b.numErrors}E ${b.numWarnings}W ${b.numInfos}I | ` +
              `Khronos ${k.numErrors}E ${k.numWarnings}W ${k.numInfos}I`);
  const serious = (is) => is.messages.filter((m) => m.severity <= 1);
  const kp = new Set(serious(k).map((m) => m.pointer || '')), bp = new Set(serious(b).map((m) => m.pointer || ''));
  for (const m of serious(b)) if (!kp.has(m.pointer || '')) console.log(`    burnish only: ${m.severity ? 'W' : 'E'} ${fmt(m)}: ${m.message}`);
  const konly = serious(k).filter((m) => !bp.has(m.pointer || ''));
  const byCode = new Map();
  for (const m of konly) byCode.set(m.code + (m.severity ? ' (W)' : ' (E)'), [...(byCode.get(m.code + (m.severity ? ' (W)' : ' (E)')) || []), m]);
  for (const [code, ms] of byCode)
    console.log(`    Khronos only: ${code} x${ms.length}, e.g. ${ms[0].pointer || '-'}: ${ms[0].message}`);
}
console.log(`${files.length} files: ${files.length - failed - disagree} agree on valid/invalid, ${disagree} disagree, ${failed} not run`);
process.exit(failed ? 1 : 0);
