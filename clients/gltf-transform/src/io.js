// Loading the probe images that BURNISH_metals keeps beside a .gltf.
//
// glTF-Transform's PlatformIO reads the external files of `buffers` and `images` only, and an
// Extension's read() is synchronous with no path, so the sidecar EXRs of
// `extensions.BURNISH_metals.resources[i].uri` are fetched here, between the JSON and the
// Document: installBurnishIO wraps io.readAsJSON (which io.read calls) to add them to the
// JSONDocument's resources under their uri, where BurnishMetals.read finds them.
import { BURNISH_METALS } from './burnish-metals.js';

/** The uris of the extension's external resources in a glTF JSON (data: URIs excluded). */
export function listBurnishResourceURIs(json) {
  const root = json && json.extensions && json.extensions[BURNISH_METALS];
  if (!root || !Array.isArray(root.resources)) return [];
  return root.resources
    .map((r) => (r && typeof r.uri === 'string' && !r.uri.startsWith('data:') ? r.uri : null))
    .filter(Boolean);
}

/** Reads the extension's sidecar files of `jsonDoc` (read from a file in folder `base`) into jsonDoc.resources. */
export async function readBurnishResources(io, jsonDoc, base) {
  for (const uri of listBurnishResourceURIs(jsonDoc.json)) {
    if (jsonDoc.resources[uri]) continue;
    try {
      jsonDoc.resources[uri] = await io.readURI(io.resolve(base, uri), 'view');
    } catch (e) {
      throw new Error(`${BURNISH_METALS}: cannot read the probe image "${uri}" beside the asset: ${e && e.message ? e.message : e}`);
    }
  }
  return jsonDoc;
}

/** Makes `io` (a NodeIO, WebIO or DenoIO) load BURNISH_metals sidecar files on read(); returns io. */
export function installBurnishIO(io) {
  if (io.__burnishMetals) return io;
  const readAsJSON = io.readAsJSON.bind(io);
  io.readAsJSON = async (uri) => readBurnishResources(io, await readAsJSON(uri), io.dirname(uri));
  io.__burnishMetals = true;
  return io;
}
