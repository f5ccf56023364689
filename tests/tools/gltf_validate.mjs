#!/usr/bin/env node
// gltf_validate.mjs: run the Khronos glTF-Validator (npm gltf-validator, pinned
// in the repository's package.json) on each .gltf/.glb given on the command
// line. External resources are read relative to each asset. Prints one line
// per file with its error and warning counts, then its error messages; exits
// 1 if any file has errors (warnings and infos such as UNSUPPORTED_EXTENSION
// do not fail).
//
//   node tests/tools/gltf_validate.mjs out/a.gltf out/b.glb
import { createRequire } from 'node:module';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(path.join(repoRoot, 'package.json'));
const validator = require('gltf-validator');

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: gltf_validate.mjs FILE.gltf|FILE.glb ...');
  process.exit(2);
}

let failed = 0;
for (const file of files) {
  let report;
  try {
    const bytes = new Uint8Array(await readFile(file));
    const dir = path.dirname(file);
    report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      format: file.toLowerCase().endsWith('.glb') ? 'glb' : 'gltf',
      maxIssues: 0,
      writeTimestamp: false,
      externalResourceFunction: (uri) =>
        readFile(path.resolve(dir, decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
    });
  } catch (e) {
    console.log(`${file}: validator failed: ${e && e.message ? e.message : e}`);
    failed++;
    continue;
  }
  const is = report.issues;
  console.log(`${file}: numErrors ${is.numErrors} numWarnings ${is.numWarnings} numInfos ${is.numInfos} numHints ${is.numHints}`);
  for (const m of is.messages) {
    if (m.severity <= 1)
      console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
  }
  if (is.numErrors > 0) failed++;
}
console.log(`${files.length - failed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
