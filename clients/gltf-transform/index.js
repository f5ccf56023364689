// @burnish/gltf-transform-metals: the BURNISH_metals glTF extension for glTF-Transform 4.
//
//   import { NodeIO } from '@gltf-transform/core';
//   import { BurnishMetals, installBurnishIO } from '@burnish/gltf-transform-metals';
//   const io = installBurnishIO(new NodeIO().registerExtensions([BurnishMetals]));
//
// For the CLI, pass config.js: gltf-transform copy in.gltf out.glb --config <this folder>/config.js
export {
  BURNISH_METALS, BurnishMetals, BurnishMetalsRoot, BurnishResource, BurnishVirtualLights,
  BurnishMetalsMaterial, BurnishMetalsNode,
} from './src/burnish-metals.js';
export { installBurnishIO, readBurnishResources, listBurnishResourceURIs } from './src/io.js';
