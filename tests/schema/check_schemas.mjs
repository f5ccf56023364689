#!/usr/bin/env node
// check_schemas.mjs: the BURNISH_metals JSON Schemas and example assets, checked with Ajv 8.
//
//   node tests/schema/check_schemas.mjs
//
// 1. Compiles every schema of spec/BURNISH_metals/schema/ (draft 2020-12, Ajv strict mode), with the
//    vendored core glTF schemas of spec/schema/ resolving every $ref (no network).
// 2. Validates the root, material and node BURNISH_metals objects of every example in
//    spec/BURNISH_metals/examples/ against their schemas.
// 3. Checks that deliberately broken objects are rejected, each for the reason it was broken.
// 4. Runs the Khronos glTF-Validator on every example whose external files exist (0 errors needed);
//    an example whose files are not generated yet is reported as skipped.
//
// Prints one PASS/FAIL/SKIP line per check and a closing "N passed, N failed, N skipped" line; exits
// 1 on any failure. Paths are resolved from this script's location.

import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "..", "..");
const require = createRequire(path.join(root, "package.json"));
const Ajv2020 = (await import(require.resolve("ajv/dist/2020.js"))).default;

const extSchemaDir = path.join(root, "spec", "BURNISH_metals", "schema");
const coreSchemaDir = path.join(root, "spec", "schema");
const exampleDir = path.join(root, "spec", "BURNISH_metals", "examples");
const EXT = "BURNISH_metals";

let passed = 0;
let failed = 0;
let skipped = 0;
function report(ok, what, detail) {
    if (ok) passed++;
    else failed++;
    console.log(`${ok ? "PASS" : "FAIL"} ${what}${detail ? ": " + detail : ""}`);
}
function skip(what, why) {
    skipped++;
    console.log(`SKIP ${what}: ${why}`);
}
function readJson(file) {
    return JSON.parse(fs.readFileSync(file, "utf8"));
}
function rel(file) {
    return path.relative(root, file);
}

// ---- Ajv with the glTF annotation keywords and the one format the schemas use ----
// Strict mode throws on unknown keywords and formats, ignored defaults, type mix-ups and tuple
// mistakes. strictRequired is off: it does not see properties declared in the parent object, so it
// rejects the standard idiom of core glTF (image.schema.json) and of these schemas, "oneOf":
// [{"required": ["uri"]}, {"required": ["bufferView"]}], and the per-model "then"/"else" requires.
const ajv = new Ajv2020({ strict: true, strictRequired: false, allErrors: true });
// Annotations of the glTF schema family (wetzel reads them); no validation meaning.
for (const keyword of ["gltf_detailedDescription", "gltf_sectionDescription", "gltf_uriType"])
    ajv.addKeyword({ keyword, schemaType: "string" });
// RFC 3986 URI-reference, by its character set: unreserved, reserved and percent escapes only (no
// spaces, no raw non-ASCII). Whether the reference stays in the asset's folder is a semantic rule
// of the validator (URI_ESCAPES), not of the schema.
ajv.addFormat("uri-reference", /^(?:[A-Za-z0-9\-._~!$&'()*+,;=:@/?#[\]]|%[0-9A-Fa-f]{2})*$/);

// Core schemas. glTFProperty and glTFChildOfRootProperty are 2020-12 with $id; glTFid, extension
// and extras are the draft-04 copies (no $id; spec/schema/README.md says why): register those
// under their file names and skip the meta-schema check for them only.
for (const file of fs.readdirSync(coreSchemaDir).filter((f) => f.endsWith(".schema.json")).sort()) {
    const schema = readJson(path.join(coreSchemaDir, file));
    const is2020 = schema.$schema === "https://json-schema.org/draft/2020-12/schema";
    try {
        if (is2020) ajv.addSchema(schema);
        else ajv.addSchema(schema, file, undefined, false);
        if (is2020 && schema.$id !== file) throw new Error(`$id ${schema.$id} is not the file name`);
        report(true, `core schema ${rel(path.join(coreSchemaDir, file))} registered`);
    } catch (e) {
        report(false, `core schema ${rel(path.join(coreSchemaDir, file))}`, e.message);
    }
}

const extFiles = fs.readdirSync(extSchemaDir).filter((f) => f.endsWith(".schema.json")).sort();
for (const file of extFiles) {
    const schema = readJson(path.join(extSchemaDir, file));
    const problems = [];
    if (schema.$schema !== "https://json-schema.org/draft/2020-12/schema") problems.push("$schema is not 2020-12");
    if (schema.$id !== file) problems.push(`$id ${schema.$id} is not the file name`);
    try {
        ajv.addSchema(schema);
    } catch (e) {
        problems.push(e.message);
    }
    report(problems.length === 0, `schema ${rel(path.join(extSchemaDir, file))} added`, problems.join("; "));
}
const validators = {};
for (const file of extFiles) {
    try {
        validators[file] = ajv.getSchema(file);
        if (!validators[file]) throw new Error("not found after adding");
        report(true, `schema ${file} compiles (strict)`);
    } catch (e) {
        report(false, `schema ${file} compiles (strict)`, e.message);
    }
}

// Every object schema declares a description per property, and extensions/extras.
for (const file of extFiles) {
    const schema = readJson(path.join(extSchemaDir, file));
    const missing = [];
    for (const [name, prop] of Object.entries(schema.properties || {})) {
        const inherited = ["name", "extensions", "extras"].includes(name);
        if (!inherited && !prop.description) missing.push(`${name} has no description`);
    }
    for (const name of ["extensions", "extras"]) if (!schema.properties?.[name]) missing.push(`${name} not declared`);
    report(missing.length === 0, `schema ${file} documents its properties`, missing.join("; "));
}

function errorsOf(validate) {
    return (validate.errors || []).map((e) => `${e.instancePath || "/"} ${e.message}`).join("; ");
}
// expectValid = false: the object must be rejected (the invalid_* examples).
function check(schemaFile, data, what, expectValid = true) {
    const validate = validators[schemaFile];
    if (!validate) return report(false, what, `no validator for ${schemaFile}`);
    const ok = validate(data);
    if (expectValid) report(ok, what, ok ? "" : errorsOf(validate));
    else report(!ok, `${what} is rejected`, ok ? "accepted" : "");
}

// ---- the examples ----
const exampleFiles = fs.readdirSync(exampleDir).filter((f) => f.endsWith(".gltf")).sort();
if (exampleFiles.length === 0) report(false, "examples", `no .gltf in ${rel(exampleDir)}`);
const used = { root: 0, material: 0, node: 0 };
for (const file of exampleFiles) {
    const where = rel(path.join(exampleDir, file));
    let gltf;
    try {
        gltf = readJson(path.join(exampleDir, file));
    } catch (e) {
        report(false, `${where} parses`, e.message);
        continue;
    }
    // invalid_*.gltf carry planted errors (examples/expected.txt): their planted
    // schema violations must be rejected; the objects without one still validate.
    const invalid = file.startsWith("invalid_");
    const usedList = gltf.extensionsUsed || [];
    const required = gltf.extensionsRequired || [];
    if (!invalid)
        report(usedList.includes(EXT) && !required.includes(EXT), `${where} lists ${EXT} in extensionsUsed only`);
    const planted = invalid ? new Set(["/extensions", "/materials/1", "/materials/2"]) : new Set();
    if (gltf.extensions?.[EXT]) {
        used.root++;
        check("glTF.BURNISH_metals.schema.json", gltf.extensions[EXT], `${where} /extensions/${EXT}`, !planted.has("/extensions"));
    }
    (gltf.materials || []).forEach((m, i) => {
        if (!m.extensions?.[EXT]) return;
        used.material++;
        check("material.BURNISH_metals.schema.json", m.extensions[EXT], `${where} /materials/${i}/extensions/${EXT}`,
            !planted.has(`/materials/${i}`));
    });
    (gltf.nodes || []).forEach((n, i) => {
        if (!n.extensions?.[EXT]) return;
        used.node++;
        check("node.BURNISH_metals.schema.json", n.extensions[EXT], `${where} /nodes/${i}/extensions/${EXT}`);
    });
}
report(used.root > 0 && used.material > 0 && used.node > 0, "examples attach the extension at root, material and node",
    `root ${used.root}, material ${used.material}, node ${used.node}`);

// ---- deliberately broken objects: each must be rejected, by the keyword named ----
const goodRoot = {
    version: "1.0",
    resources: [{ uri: "a.probe0.radiance.exr", mimeType: "image/x-exr" }],
    probes: [{ position: [0, 1, 0], size: 8, radiance: 0, far: 100 }],
    virtualLights: { position: 0, normal: 1, flux: 2, clamp: 0.1, paths: 1000 },
};
const goodMaterial = {
    ior: [0.2, 1.0, 1.3],
    extinction: [3.4, 2.6, 2.4],
    fresnel: { model: "schlick", f0: [0.93, 0.62, 0.52] },
};
const clone = (o) => JSON.parse(JSON.stringify(o));
const edit = (o, fn) => {
    const c = clone(o);
    fn(c);
    return c;
};
const rootSchema = "glTF.BURNISH_metals.schema.json";
const matSchema = "material.BURNISH_metals.schema.json";
const nodeSchema = "node.BURNISH_metals.schema.json";
const broken = [
    // [what, schema, data, expected keyword, expected instancePath (prefix)]
    ["root without version", rootSchema, edit(goodRoot, (r) => delete r.version), "required", ""],
    ["root version 2.0 (other major)", rootSchema, edit(goodRoot, (r) => (r.version = "2.0")), "pattern", "/version"],
    ["root version as a number", rootSchema, edit(goodRoot, (r) => (r.version = 1)), "type", "/version"],
    ["empty resources array", rootSchema, edit(goodRoot, (r) => (r.resources = [])), "minItems", "/resources"],
    ["probes without resources", rootSchema, edit(goodRoot, (r) => delete r.resources), "dependentRequired", ""],
    ["resource with uri and bufferView", rootSchema, edit(goodRoot, (r) => (r.resources[0].bufferView = 3)), "oneOf", "/resources/0"],
    ["resource with neither uri nor bufferView", rootSchema, edit(goodRoot, (r) => delete r.resources[0].uri), "oneOf", "/resources/0"],
    ["resource mimeType image/png", rootSchema, edit(goodRoot, (r) => (r.resources[0].mimeType = "image/png")), "const", "/resources/0/mimeType"],
    ["resource uri with a space", rootSchema, edit(goodRoot, (r) => (r.resources[0].uri = "a b.exr")), "format", "/resources/0/uri"],
    ["probe size 0", rootSchema, edit(goodRoot, (r) => (r.probes[0].size = 0)), "minimum", "/probes/0/size"],
    ["probe size 12 (not a power of two)", rootSchema, edit(goodRoot, (r) => (r.probes[0].size = 12)), "enum", "/probes/0/size"],
    ["probe size 16384 (too large)", rootSchema, edit(goodRoot, (r) => (r.probes[0].size = 16384)), "maximum", "/probes/0/size"],
    ["probe far 0", rootSchema, edit(goodRoot, (r) => (r.probes[0].far = 0)), "exclusiveMinimum", "/probes/0/far"],
    ["probe position of 2 numbers", rootSchema, edit(goodRoot, (r) => (r.probes[0].position = [0, 1])), "minItems", "/probes/0/position"],
    ["probe without radiance", rootSchema, edit(goodRoot, (r) => delete r.probes[0].radiance), "required", "/probes/0"],
    ["probe radiance index -1", rootSchema, edit(goodRoot, (r) => (r.probes[0].radiance = -1)), "minimum", "/probes/0/radiance"],
    ["specular roughness above 1", rootSchema,
        edit(goodRoot, (r) => (r.probes[0].specular = { resource: 0, size: 8, roughness: [0, 0.5, 1.5] })), "maximum", "/probes/0/specular/roughness/2"],
    ["specular roughness empty", rootSchema,
        edit(goodRoot, (r) => (r.probes[0].specular = { resource: 0, size: 8, roughness: [] })), "minItems", "/probes/0/specular/roughness"],
    ["influence without max", rootSchema, edit(goodRoot, (r) => (r.probes[0].influence = { min: [0, 0, 0] })), "required", "/probes/0/influence"],
    ["virtualLights clamp -0.1", rootSchema, edit(goodRoot, (r) => (r.virtualLights.clamp = -0.1)), "exclusiveMinimum", "/virtualLights/clamp"],
    ["virtualLights clamp 0", rootSchema, edit(goodRoot, (r) => (r.virtualLights.clamp = 0)), "exclusiveMinimum", "/virtualLights/clamp"],
    ["virtualLights paths 0", rootSchema, edit(goodRoot, (r) => (r.virtualLights.paths = 0)), "minimum", "/virtualLights/paths"],
    ["virtualLights paths 2.5", rootSchema, edit(goodRoot, (r) => (r.virtualLights.paths = 2.5)), "type", "/virtualLights/paths"],
    ["virtualLights without flux", rootSchema, edit(goodRoot, (r) => delete r.virtualLights.flux), "required", "/virtualLights"],
    ["bake as a string", rootSchema, edit(goodRoot, (r) => (r.bake = "fast")), "type", "/bake"],
    ["material model \"fresnel\" (not in the enum)", matSchema, edit(goodMaterial, (m) => (m.fresnel.model = "fresnel")), "enum", "/fresnel/model"],
    ["material without fresnel", matSchema, edit(goodMaterial, (m) => delete m.fresnel), "required", ""],
    ["material ior 0", matSchema, edit(goodMaterial, (m) => (m.ior[1] = 0)), "exclusiveMinimum", "/ior/1"],
    ["material extinction -1", matSchema, edit(goodMaterial, (m) => (m.extinction[0] = -1)), "minimum", "/extinction/0"],
    ["material ior of 4 numbers", matSchema, edit(goodMaterial, (m) => m.ior.push(1)), "maxItems", "/ior"],
    ["model lut without lut", matSchema, edit(goodMaterial, (m) => (m.fresnel.model = "lut")), "required", "/fresnel"],
    ["model lazanyi without alpha", matSchema, edit(goodMaterial, (m) => Object.assign(m.fresnel, { model: "lazanyi", a: [0.1, 0.1, 0.1] })), "required", "/fresnel"],
    ["model rational without t", matSchema, edit(goodMaterial, (m) => Object.assign(m.fresnel, { model: "rational", a: [0.1, 0.1, 0.1] })), "required", "/fresnel"],
    ["model f82tint without tint", matSchema, edit(goodMaterial, (m) => (m.fresnel.model = "f82tint")), "required", "/fresnel"],
    ["model schlick without f0", matSchema, edit(goodMaterial, (m) => delete m.fresnel.f0), "required", "/fresnel"],
    ["lazanyi alpha 0", matSchema,
        edit(goodMaterial, (m) => Object.assign(m.fresnel, { model: "lazanyi", a: [0.1, 0.1, 0.1], alpha: [6, 0, 6] })), "exclusiveMinimum", "/fresnel/alpha/1"],
    ["f0 negative", matSchema, edit(goodMaterial, (m) => (m.fresnel.f0[2] = -0.01)), "minimum", "/fresnel/f0/2"],
    ["maxError negative", matSchema, edit(goodMaterial, (m) => (m.fresnel.maxError = -1)), "minimum", "/fresnel/maxError"],
    ["metal as a number", matSchema, edit(goodMaterial, (m) => (m.metal = 79)), "type", "/metal"],
    ["node dynamic \"yes\"", nodeSchema, { dynamic: "yes" }, "type", "/dynamic"],
    ["node probe 1.5", nodeSchema, { probe: 1.5 }, "type", "/probe"],
];
// The good objects themselves, and the conductor model without f0, must pass.
check(rootSchema, goodRoot, "reference root object is valid");
check(matSchema, goodMaterial, "reference material object is valid");
check(matSchema, edit(goodMaterial, (m) => (m.fresnel = { model: "conductor" })), "conductor model needs no f0");
check(matSchema, edit(goodMaterial, (m) => (m.metal = "Xx")), "unknown metal symbol passes the schema (a validator warning)");
check(rootSchema, edit(goodRoot, (r) => (r.futureMember = 1)), "unknown members pass the schema (forward compatibility)");
for (const [what, schemaFile, data, keyword, at] of broken) {
    const validate = validators[schemaFile];
    if (!validate) {
        report(false, `rejects ${what}`, `no validator for ${schemaFile}`);
        continue;
    }
    const ok = validate(data);
    const errs = validate.errors || [];
    const hit = errs.some((e) => e.keyword === keyword && e.instancePath === at);
    report(!ok && hit, `rejects ${what}`, ok ? "accepted" : hit ? "" : `no ${keyword} error at "${at}" (got: ${errorsOf(validate)})`);
}

// ---- the Khronos glTF-Validator on the examples (core glTF validity) ----
let validator = null;
try {
    validator = require("gltf-validator");
} catch (e) {
    skip("glTF-Validator", `gltf-validator not installed (${e.message})`);
}
if (validator) {
    for (const file of exampleFiles) {
        const where = rel(path.join(exampleDir, file));
        const gltf = readJson(path.join(exampleDir, file));
        const external = (gltf.buffers || []).concat(gltf.images || [])
            .map((b) => b.uri).filter((u) => u && !u.startsWith("data:"));
        const missing = external.filter((u) => !fs.existsSync(path.join(exampleDir, decodeURIComponent(u))));
        if (missing.length) {
            skip(`${where} glTF-Validator`, `not generated yet: ${missing.join(", ")} (see examples/README.md)`);
            continue;
        }
        const result = await validator.validateBytes(new Uint8Array(fs.readFileSync(path.join(exampleDir, file))), {
            uri: file,
            format: "gltf",
            maxIssues: 0,
            writeTimestamp: false,
            externalResourceFunction: (uri) =>
                new Promise((resolve, reject) => {
                    fs.readFile(path.join(exampleDir, decodeURIComponent(uri)), (err, data) =>
                        err ? reject(err.toString()) : resolve(new Uint8Array(data)));
                }),
        });
        const errs = result.issues.messages.filter((m) => m.severity === 0);
        report(result.issues.numErrors === 0, `${where} glTF-Validator ${result.validatorVersion}: ${result.issues.numErrors} errors, ` +
            `${result.issues.numWarnings} warnings, ${result.issues.numInfos} infos`,
            errs.map((m) => `${m.code} ${m.pointer || ""}`).join("; "));
    }
}

console.log(`${passed} passed, ${failed} failed, ${skipped} skipped`);
process.exit(failed ? 1 : 0);
