// BURNISH_metals for glTF-Transform 4: the root, material and node objects of the
// extension (spec/BURNISH_metals/README.md) as properties of a glTF-Transform Document.
//
// What the graph holds, so that other transforms keep it right:
// - accessors (the VPL position/normal/flux, a fresnel `lut`) are Accessor references:
//   prune keeps them, dedup/reorder/meshopt renumber them and the written index follows;
//   quantize never sees them (it only quantizes mesh primitives), so they stay FLOAT;
// - probe images (`resources`) are binary data held by BurnishResource: written as the
//   same relative sidecar name to .gltf, as a bufferView to .glb;
// - every member this file does not model is kept as it was read (`rest`).
// Probe indices (node `probe`, `instanceProbes`) and resource indices (probe `radiance`,
// `specular.resource`) point into arrays that only this extension writes, in the order it
// read them, so they need no remapping.
import { BufferUtils, Extension, ExtensionProperty, PropertyType, RefList } from '@gltf-transform/core';

export const BURNISH_METALS = 'BURNISH_metals';
/** Usage of the extension's accessors when the writer groups accessors into bufferViews. */
const VPL_USAGE = 'BURNISH_METALS_VPL';
const LUT_USAGE = 'BURNISH_METALS_LUT';
const EXR_MIME = 'image/x-exr';

const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);
const clone = (v) => (v === undefined ? undefined : JSON.parse(JSON.stringify(v)));
/** The members of `def` other than `known`, or null when there are none. */
function restOf(def, known) {
  const rest = {};
  let any = false;
  for (const k of Object.keys(def)) if (!known.includes(k)) { rest[k] = clone(def[k]); any = true; }
  return any ? rest : null;
}
function where(ptr) { return `${BURNISH_METALS}: ${ptr}`; }
function accessorAt(context, index, ptr) {
  if (!Number.isInteger(index) || index < 0 || index >= context.accessors.length)
    throw new Error(`${where(ptr)}: accessor index ${JSON.stringify(index)} is not one of the ${context.accessors.length} accessors`);
  return context.accessors[index];
}

/** The root object: version, generator, probes, bake, resources and virtualLights. */
export class BurnishMetalsRoot extends ExtensionProperty {
  static EXTENSION_NAME = BURNISH_METALS;
  init() {
    this.extensionName = BURNISH_METALS;
    this.propertyType = 'BurnishMetalsRoot';
    this.parentTypes = [PropertyType.ROOT];
  }
  getDefaults() {
    return Object.assign(super.getDefaults(), {
      version: '1.0', generator: null, probes: null, bake: null, rest: null,
      resources: new RefList(), virtualLights: null,
    });
  }
  getVersion() { return this.get('version'); }
  setVersion(v) { return this.set('version', v); }
  getGenerator() { return this.get('generator'); }
  setGenerator(v) { return this.set('generator', v); }
  /** The probes as JSON objects (their `radiance`/`specular.resource` index `listResources()`). */
  getProbes() { return this.get('probes'); }
  setProbes(v) { return this.set('probes', v); }
  getBake() { return this.get('bake'); }
  setBake(v) { return this.set('bake', v); }
  /** Members of the root object this class does not model (extensions, extras, future 1.x members). */
  getRest() { return this.get('rest'); }
  setRest(v) { return this.set('rest', v); }
  listResources() { return this.listRefs('resources'); }
  addResource(r) { return this.addRef('resources', r); }
  removeResource(r) { return this.removeRef('resources', r); }
  getVirtualLights() { return this.getRef('virtualLights'); }
  setVirtualLights(v) { return this.setRef('virtualLights', v); }
}

/** One probe image chain: an OpenEXR file's bytes, and how it was stored. */
export class BurnishResource extends ExtensionProperty {
  static EXTENSION_NAME = BURNISH_METALS;
  init() {
    this.extensionName = BURNISH_METALS;
    this.propertyType = 'BurnishResource';
    this.parentTypes = ['BurnishMetalsRoot'];
  }
  getDefaults() {
    return Object.assign(super.getDefaults(), { data: null, uri: null, mimeType: EXR_MIME, rest: null });
  }
  /** The file's bytes (Uint8Array), or null when they were not loaded (see installBurnishIO). */
  getData() { return this.get('data'); }
  setData(v) { return this.set('data', v); }
  /** The uri it was read from (kept as the sidecar name of a .gltf output), or null. */
  getURI() { return this.get('uri'); }
  setURI(v) { return this.set('uri', v); }
  getMimeType() { return this.get('mimeType'); }
  setMimeType(v) { return this.set('mimeType', v); }
  getRest() { return this.get('rest'); }
  setRest(v) { return this.set('rest', v); }
}

/** The virtual point lights: three FLOAT VEC3 accessors and their parameters. */
export class BurnishVirtualLights extends ExtensionProperty {
  static EXTENSION_NAME = BURNISH_METALS;
  init() {
    this.extensionName = BURNISH_METALS;
    this.propertyType = 'BurnishVirtualLights';
    this.parentTypes = ['BurnishMetalsRoot'];
  }
  getDefaults() {
    return Object.assign(super.getDefaults(), {
      position: null, normal: null, flux: null, clamp: null, paths: null, bakeCount: null, rest: null,
    });
  }
  getPosition() { return this.getRef('position'); }
  setPosition(a) { return this.setRef('position', a, { usage: VPL_USAGE }); }
  getNormal() { return this.getRef('normal'); }
  setNormal(a) { return this.setRef('normal', a, { usage: VPL_USAGE }); }
  getFlux() { return this.getRef('flux'); }
  setFlux(a) { return this.setRef('flux', a, { usage: VPL_USAGE }); }
  getClamp() { return this.get('clamp'); }
  setClamp(v) { return this.set('clamp', v); }
  getPaths() { return this.get('paths'); }
  setPaths(v) { return this.set('paths', v); }
  getBakeCount() { return this.get('bakeCount'); }
  setBakeCount(v) { return this.set('bakeCount', v); }
  getRest() { return this.get('rest'); }
  setRest(v) { return this.set('rest', v); }
}

/** A material's metal: n, k, the measured metal and the Fresnel model (its `lut` an Accessor). */
export class BurnishMetalsMaterial extends ExtensionProperty {
  static EXTENSION_NAME = BURNISH_METALS;
  init() {
    this.extensionName = BURNISH_METALS;
    this.propertyType = 'BurnishMetalsMaterial';
    this.parentTypes = [PropertyType.MATERIAL];
  }
  getDefaults() {
    return Object.assign(super.getDefaults(), {
      ior: null, extinction: null, metal: null, fresnel: null, lut: null, rest: null,
    });
  }
  getIOR() { return this.get('ior'); }
  setIOR(v) { return this.set('ior', v); }
  getExtinction() { return this.get('extinction'); }
  setExtinction(v) { return this.set('extinction', v); }
  getMetal() { return this.get('metal'); }
  setMetal(v) { return this.set('metal', v); }
  /** The `fresnel` object without its `lut` member (see getLUT). */
  getFresnel() { return this.get('fresnel'); }
  setFresnel(v) { return this.set('fresnel', v); }
  getLUT() { return this.getRef('lut'); }
  setLUT(a) { return this.setRef('lut', a, { usage: LUT_USAGE }); }
  getRest() { return this.get('rest'); }
  setRest(v) { return this.set('rest', v); }
}

/** A node's object: dynamic, its probe, and one probe per EXT_mesh_gpu_instancing instance. */
export class BurnishMetalsNode extends ExtensionProperty {
  static EXTENSION_NAME = BURNISH_METALS;
  init() {
    this.extensionName = BURNISH_METALS;
    this.propertyType = 'BurnishMetalsNode';
    this.parentTypes = [PropertyType.NODE];
  }
  getDefaults() {
    return Object.assign(super.getDefaults(), { dynamic: null, probe: null, instanceProbes: null, rest: null });
  }
  getDynamic() { return this.get('dynamic'); }
  setDynamic(v) { return this.set('dynamic', v); }
  getProbe() { return this.get('probe'); }
  setProbe(v) { return this.set('probe', v); }
  getInstanceProbes() { return this.get('instanceProbes'); }
  setInstanceProbes(v) { return this.set('instanceProbes', v); }
  getRest() { return this.get('rest'); }
  setRest(v) { return this.set('rest', v); }
}

const ROOT_KNOWN = ['version', 'generator', 'probes', 'bake', 'resources', 'virtualLights'];
const RESOURCE_KNOWN = ['uri', 'bufferView', 'mimeType'];
const VPL_KNOWN = ['position', 'normal', 'flux', 'clamp', 'paths', 'bakeCount'];
const MATERIAL_KNOWN = ['ior', 'extinction', 'metal', 'fresnel'];
const NODE_KNOWN = ['dynamic', 'probe', 'instanceProbes'];

function base64(bytes) {
  if (typeof globalThis.Buffer === 'function') return globalThis.Buffer.from(bytes).toString('base64');
  let s = '';
  for (let i = 0; i < bytes.length; i++) s += String.fromCharCode(bytes[i]);
  return globalThis.btoa(s);
}

/** The extension: register it with `io.registerExtensions([BurnishMetals])` (see ../index.js). */
export class BurnishMetals extends Extension {
  static EXTENSION_NAME = BURNISH_METALS;
  extensionName = BURNISH_METALS;
  prewriteTypes = [PropertyType.ACCESSOR, PropertyType.BUFFER];

  createRoot() { return new BurnishMetalsRoot(this.document.getGraph()); }
  createResource() { return new BurnishResource(this.document.getGraph()); }
  createVirtualLights() { return new BurnishVirtualLights(this.document.getGraph()); }
  createMaterial() { return new BurnishMetalsMaterial(this.document.getGraph()); }
  createNode() { return new BurnishMetalsNode(this.document.getGraph()); }

  read(context) {
    const json = context.jsonDoc.json;
    const rootDef = json.extensions && json.extensions[BURNISH_METALS];
    if (isObject(rootDef)) this._readRoot(context, rootDef);
    (json.materials || []).forEach((def, i) => {
      const ext = def.extensions && def.extensions[BURNISH_METALS];
      if (!isObject(ext)) return;
      const ptr = `/materials/${i}/extensions/${BURNISH_METALS}`;
      const m = this.createMaterial();
      if (ext.ior !== undefined) m.setIOR(clone(ext.ior));
      if (ext.extinction !== undefined) m.setExtinction(clone(ext.extinction));
      if (ext.metal !== undefined) m.setMetal(ext.metal);
      if (isObject(ext.fresnel)) {
        const f = clone(ext.fresnel);
        if (f.lut !== undefined) { m.setLUT(accessorAt(context, f.lut, `${ptr}/fresnel/lut`)); delete f.lut; }
        m.setFresnel(f);
      } else if (ext.fresnel !== undefined) {
        m.setRest(Object.assign(m.getRest() || {}, { fresnel: clone(ext.fresnel) }));
      }
      const rest = restOf(ext, MATERIAL_KNOWN);
      if (rest) m.setRest(Object.assign(m.getRest() || {}, rest));
      context.materials[i].setExtension(BURNISH_METALS, m);
    });
    (json.nodes || []).forEach((def, i) => {
      const ext = def.extensions && def.extensions[BURNISH_METALS];
      if (!isObject(ext)) return;
      const n = this.createNode();
      if (ext.dynamic !== undefined) n.setDynamic(ext.dynamic);
      if (ext.probe !== undefined) n.setProbe(ext.probe);
      if (ext.instanceProbes !== undefined) n.setInstanceProbes(clone(ext.instanceProbes));
      n.setRest(restOf(ext, NODE_KNOWN));
      context.nodes[i].setExtension(BURNISH_METALS, n);
    });
    return this;
  }

  _readRoot(context, def) {
    const json = context.jsonDoc.json;
    const logger = this.document.getLogger();
    const root = this.createRoot();
    if (def.version !== undefined) root.setVersion(def.version);
    if (def.generator !== undefined) root.setGenerator(def.generator);
    if (def.probes !== undefined) root.setProbes(clone(def.probes));
    if (def.bake !== undefined) root.setBake(clone(def.bake));
    root.setRest(restOf(def, ROOT_KNOWN));
    const rptr = `/extensions/${BURNISH_METALS}`;
    if (def.resources !== undefined && !Array.isArray(def.resources))
      throw new Error(`${where(rptr + '/resources')}: not an array`);
    (def.resources || []).forEach((rdef, i) => {
      const ptr = `${rptr}/resources/${i}`;
      if (!isObject(rdef)) throw new Error(`${where(ptr)}: not an object`);
      const r = this.createResource();
      if (rdef.mimeType !== undefined) r.setMimeType(rdef.mimeType);
      r.setRest(restOf(rdef, RESOURCE_KNOWN));
      if (rdef.bufferView !== undefined) {
        const bv = rdef.bufferView;
        if (!Number.isInteger(bv) || bv < 0 || bv >= context.bufferViews.length || !context.bufferViews[bv])
          throw new Error(`${where(ptr + '/bufferView')}: bufferView ${JSON.stringify(bv)} is not one of the ${(json.bufferViews || []).length} bufferViews`);
        r.setData(context.bufferViews[bv].slice());
      } else if (typeof rdef.uri === 'string') {
        r.setURI(rdef.uri);
        if (rdef.uri.startsWith('data:')) {
          r.setData(BufferUtils.createBufferFromDataURI(rdef.uri));
        } else if (context.jsonDoc.resources[rdef.uri]) {
          r.setData(context.jsonDoc.resources[rdef.uri]);
        } else {
          logger.warn(`${where(ptr)}: "${rdef.uri}" was not loaded (installBurnishIO(io) loads it); ` +
            'it is written back as the same uri, so the output must stay beside that file.');
        }
      } else {
        throw new Error(`${where(ptr)}: neither uri nor bufferView`);
      }
      root.addResource(r);
    });
    if (def.virtualLights !== undefined) {
      const v = def.virtualLights;
      const ptr = `${rptr}/virtualLights`;
      if (!isObject(v)) throw new Error(`${where(ptr)}: not an object`);
      const vl = this.createVirtualLights();
      if (v.position !== undefined) vl.setPosition(accessorAt(context, v.position, ptr + '/position'));
      if (v.normal !== undefined) vl.setNormal(accessorAt(context, v.normal, ptr + '/normal'));
      if (v.flux !== undefined) vl.setFlux(accessorAt(context, v.flux, ptr + '/flux'));
      if (v.clamp !== undefined) vl.setClamp(v.clamp);
      if (v.paths !== undefined) vl.setPaths(v.paths);
      if (v.bakeCount !== undefined) vl.setBakeCount(v.bakeCount);
      vl.setRest(restOf(v, VPL_KNOWN));
      root.setVirtualLights(vl);
    }
    this.document.getRoot().setExtension(BURNISH_METALS, root);
  }

  _rootProperty() {
    const root = this.document.getRoot().getExtension(BURNISH_METALS);
    return root instanceof BurnishMetalsRoot ? root : null;
  }

  prewrite(context, propertyType) {
    const root = this._rootProperty();
    if (propertyType === PropertyType.ACCESSOR) {
      // The VPL and lut accessors go in bufferViews of their own (no vertex target), never
      // interleaved with vertex attributes.
      const vl = root && root.getVirtualLights();
      if (vl) for (const a of [vl.getPosition(), vl.getNormal(), vl.getFlux()]) if (a) context.addAccessorToUsageGroup(a, VPL_USAGE);
      for (const p of this.properties) if (p instanceof BurnishMetalsMaterial && p.getLUT()) context.addAccessorToUsageGroup(p.getLUT(), LUT_USAGE);
      return this;
    }
    if (propertyType === PropertyType.BUFFER && root && context.options.format === 'GLB') {
      // .glb: every probe image becomes a bufferView of the one buffer.
      let buffer = this.document.getRoot().listBuffers()[0];
      if (!buffer) buffer = this.document.createBuffer();
      const list = context.otherBufferViews.get(buffer) || [];
      this._glbViews = new Map();
      for (const r of root.listResources()) {
        if (!r.getData()) continue;
        const view = BufferUtils.pad(r.getData());
        this._glbViews.set(r, view);
        list.push(view);
      }
      context.otherBufferViews.set(buffer, list);
    }
    return this;
  }

  write(context) {
    const json = context.jsonDoc.json;
    const root = this._rootProperty();
    if (root) json.extensions = Object.assign(json.extensions || {}, { [BURNISH_METALS]: this._writeRoot(context, root) });
    for (const material of this.document.getRoot().listMaterials()) {
      const m = material.getExtension(BURNISH_METALS);
      if (!(m instanceof BurnishMetalsMaterial)) continue;
      const def = {};
      if (m.getIOR() !== null) def.ior = clone(m.getIOR());
      if (m.getExtinction() !== null) def.extinction = clone(m.getExtinction());
      if (m.getMetal() !== null) def.metal = m.getMetal();
      if (m.getFresnel() !== null || m.getLUT()) {
        def.fresnel = clone(m.getFresnel()) || {};
        if (m.getLUT()) def.fresnel.lut = this._accessorIndex(context, m.getLUT(), true);
      }
      Object.assign(def, clone(m.getRest()) || {});
      const mdef = json.materials[context.materialIndexMap.get(material)];
      mdef.extensions = Object.assign(mdef.extensions || {}, { [BURNISH_METALS]: def });
    }
    for (const node of this.document.getRoot().listNodes()) {
      const n = node.getExtension(BURNISH_METALS);
      if (!(n instanceof BurnishMetalsNode)) continue;
      const def = {};
      if (n.getDynamic() !== null) def.dynamic = n.getDynamic();
      if (n.getProbe() !== null) def.probe = n.getProbe();
      if (n.getInstanceProbes() !== null) def.instanceProbes = clone(n.getInstanceProbes());
      Object.assign(def, clone(n.getRest()) || {});
      const ndef = json.nodes[context.nodeIndexMap.get(node)];
      ndef.extensions = Object.assign(ndef.extensions || {}, { [BURNISH_METALS]: def });
    }
    return this;
  }

  /** The written index of `accessor`; with `bounds`, min/max are added (the writer adds them only to POSITION). */
  _accessorIndex(context, accessor, bounds) {
    const index = context.accessorIndexMap.get(accessor);
    if (index === undefined) throw new Error(`${BURNISH_METALS}: an accessor of the extension was not written (it has no buffer?)`);
    const def = context.jsonDoc.json.accessors[index];
    if (bounds && def && def.min === undefined && !accessor.getSparse()) {
      def.min = accessor.getMin([]).map(Math.fround);
      def.max = accessor.getMax([]).map(Math.fround);
    }
    return index;
  }

  _writeRoot(context, root) {
    const glb = context.options.format === 'GLB';
    const def = { version: root.getVersion() };
    if (root.getGenerator() !== null) def.generator = root.getGenerator();
    const resources = root.listResources();
    if (resources.length) {
      const names = this._sidecarNames(context, root);
      def.resources = resources.map((r, i) => {
        const rdef = {};
        const data = r.getData();
        if (glb && data) {
          rdef.bufferView = context.otherBufferViewsIndexMap.get(this._glbViews.get(r));
          // the bufferView holds exactly the file (BufferUtils.pad added zeros past its end)
          context.jsonDoc.json.bufferViews[rdef.bufferView].byteLength = data.byteLength;
        } else if (data && r.getURI() && r.getURI().startsWith('data:')) {
          rdef.uri = `data:${r.getMimeType() || EXR_MIME};base64,${base64(data)}`;
        } else if (data) {
          rdef.uri = names[i];
          context.assignResourceURI(rdef.uri, data, true);
        } else {
          rdef.uri = r.getURI();
          this.document.getLogger().warn(`${where(`/extensions/${BURNISH_METALS}/resources/${i}`)}: no data; "${rdef.uri}" written as it was`);
        }
        if (r.getMimeType() !== null) rdef.mimeType = r.getMimeType();
        Object.assign(rdef, clone(r.getRest()) || {});
        return rdef;
      });
    }
    if (root.getProbes() !== null) def.probes = clone(root.getProbes());
    const vl = root.getVirtualLights();
    if (vl) {
      const v = {};
      if (vl.getPosition()) v.position = this._accessorIndex(context, vl.getPosition(), true);
      if (vl.getNormal()) v.normal = this._accessorIndex(context, vl.getNormal(), true);
      if (vl.getFlux()) v.flux = this._accessorIndex(context, vl.getFlux(), true);
      if (vl.getClamp() !== null) v.clamp = vl.getClamp();
      if (vl.getPaths() !== null) v.paths = vl.getPaths();
      if (vl.getBakeCount() !== null) v.bakeCount = vl.getBakeCount();
      Object.assign(v, clone(vl.getRest()) || {});
      def.virtualLights = v;
    }
    if (root.getBake() !== null) def.bake = clone(root.getBake());
    Object.assign(def, clone(root.getRest()) || {});
    return def;
  }

  /** Sidecar names for a .gltf: the uri each resource was read from, else <basename>.probe<p>.<radiance|specular>.exr. */
  _sidecarNames(context, root) {
    const resources = root.listResources();
    const base = context.options.basename || 'burnish';
    const names = resources.map((r) => (r.getURI() && !r.getURI().startsWith('data:') ? r.getURI() : null));
    (root.getProbes() || []).forEach((p, pi) => {
      if (!isObject(p)) return;
      if (Number.isInteger(p.radiance) && p.radiance < names.length && !names[p.radiance]) names[p.radiance] = `${base}.probe${pi}.radiance.exr`;
      const s = isObject(p.specular) ? p.specular.resource : undefined;
      if (Number.isInteger(s) && s < names.length && !names[s]) names[s] = `${base}.probe${pi}.specular.exr`;
    });
    const used = new Set(names.filter(Boolean));
    return names.map((n, i) => {
      if (n) return n;
      let k = i;
      while (used.has(`${base}.resource${k}.exr`)) k++;
      used.add(n = `${base}.resource${k}.exr`);
      return n;
    });
  }
}
