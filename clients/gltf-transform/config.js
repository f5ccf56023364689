// The glTF-Transform CLI's config module (`gltf-transform <command> ... --config config.js`):
// the CLI replaces its extension list with `extensions`, so the list is the CLI's own
// (ALL_EXTENSIONS: draco, meshopt, quantization, ...) plus BURNISH_metals; onProgramReady
// makes the CLI's io load the extension's sidecar probe images.
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { BurnishMetals, installBurnishIO } from './index.js';

export default {
  extensions: [...ALL_EXTENSIONS, BurnishMetals],
  onProgramReady: ({ io }) => {
    installBurnishIO(io);
  },
};
