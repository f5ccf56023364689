/* gltf_write_samples.c: writes a few files with the glTF shim for the
 * glTF-Validator test (tests/cli/gltf_validate.sh): Box, CornellBox, WaterBottle
 * and MetalRoughSpheresNoTextures with a BURNISH_metals extension (root,
 * material, node) and new accessors, as .gltf and .glb, plain, Draco (a
 * Draco input kept or decoded) and EXT_meshopt_compression, with and without
 * fallbacks. Prints the written
 * paths, one per line. Usage: gltf_write_samples OUT_DIR
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bn/bn_gltf.h"

#define SCENES BN_SHARED_DATA_DIR "/scenes"

static int write_one(const char *src, const char *dir, const char *name, bn_gltf_compression comp, int fallback)
{
    bn_gltf_load_options o = {0};
    o.skip_images = 1;
    bn_gltf_doc *doc = NULL;
    bn_error e = {0};
    if (bn_gltf_load(src, &o, &doc, &e) != BN_OK) {
        fprintf(stderr, "gltf_write_samples: %s\n", e.msg);
        return 0;
    }
    const bn_gltf_view *v = bn_gltf_get_view(doc);
    const char **mats = calloc(v->material_count + 1, sizeof *mats);
    const char **nodes = calloc(v->node_count + 1, sizeof *nodes);
    if (v->material_count)
        mats[0] = "{\"ior\":[0.27105,0.67693,1.31640],\"extinction\":[3.60920,2.62480,2.29210]}";
    if (v->node_count)
        nodes[v->node_count - 1] = "{\"probe\":0}";
    float pos[12] = {0, 1, 0, 1, 2, 0.5f, -1, 0.25f, 3, 2, 2, 2};
    float flux[4] = {0.5f, 1.0f, 0.125f, 2.0f};
    bn_gltf_new_accessor na[2] = {{pos, 4, 3, "vpl_position"}, {flux, 4, 1, "vpl_flux"}};
    char root[256];
    snprintf(root, sizeof root, "{\"version\":\"1.0\",\"virtualLights\":{\"position\":%zu,\"flux\":%zu}}",
             v->accessor_count, v->accessor_count + 1);
    bn_gltf_edit ed = {0};
    ed.root_extension_json = root;
    ed.material_extension_json = mats;
    ed.node_extension_json = nodes;
    ed.new_accessors = na;
    ed.new_accessor_count = 2;
    ed.compression = comp;
    ed.draco_fallback = fallback;
    ed.generator = "burnish gltf_write_samples";
    char sub[1024], out[1200];
    snprintf(sub, sizeof sub, "%s/%s", dir, name);
    mkdir(sub, 0777);
    snprintf(out, sizeof out, "%s/%s", sub, name);
    bn_result r = bn_gltf_save(doc, &ed, out, &e);
    if (r != BN_OK)
        fprintf(stderr, "gltf_write_samples: %s: %s\n", out, e.msg);
    else
        printf("%s\n", out);
    free(mats);
    free(nodes);
    bn_gltf_free(doc);
    return r == BN_OK;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gltf_write_samples OUT_DIR\n");
        return 2;
    }
    char box[1024], cornell[1024], bottle[1024], bottle_draco[1024], spheres[1024];
    snprintf(box, sizeof box, "%s/Box/glTF/Box.gltf", SCENES);
    snprintf(cornell, sizeof cornell, "%s/CornellBox/glTF/CornellBox.gltf", SCENES);
    snprintf(bottle, sizeof bottle, "%s/WaterBottle/glTF/WaterBottle.gltf", SCENES);
    snprintf(bottle_draco, sizeof bottle_draco, "%s/WaterBottle/glTF-Draco/WaterBottle.gltf", SCENES);
    snprintf(spheres, sizeof spheres, "%s/MetalRoughSpheresNoTextures/glTF/MetalRoughSpheresNoTextures.gltf", SCENES);
    FILE *probe = fopen(box, "rb");
    if (!probe) {
        fprintf(stderr, "gltf_write_samples: %s not found\n", box);
        return 77;
    }
    fclose(probe);
    mkdir(argv[1], 0777);
    int ok = 1;
    const bn_gltf_compression K = BN_GLTF_COMPRESS_KEEP, N = BN_GLTF_COMPRESS_NONE, D = BN_GLTF_COMPRESS_DRACO,
                              M = BN_GLTF_COMPRESS_MESHOPT;
    ok &= write_one(box, argv[1], "box.gltf", K, 0);
    ok &= write_one(box, argv[1], "box.glb", K, 0);
    ok &= write_one(box, argv[1], "box-draco-fallback.gltf", D, 1);
    ok &= write_one(box, argv[1], "box-draco.glb", D, 0);
    ok &= write_one(box, argv[1], "box-meshopt.glb", M, 0);
    ok &= write_one(cornell, argv[1], "cornell.gltf", K, 0);
    ok &= write_one(cornell, argv[1], "cornell.glb", K, 0);
    ok &= write_one(cornell, argv[1], "cornell-draco-fallback.glb", D, 1);
    ok &= write_one(cornell, argv[1], "cornell-draco.gltf", D, 0);
    ok &= write_one(cornell, argv[1], "cornell-meshopt-fallback.gltf", M, 1);
    ok &= write_one(bottle_draco, argv[1], "bottle-from-draco.glb", N, 0);
    ok &= write_one(bottle_draco, argv[1], "bottle-draco-kept.glb", K, 0);
    ok &= write_one(bottle_draco, argv[1], "bottle-draco-kept-fallback.gltf", K, 1);
    ok &= write_one(spheres, argv[1], "spheres-draco.glb", D, 0);
    ok &= write_one(spheres, argv[1], "spheres-draco-fallback.gltf", D, 1);
    ok &= write_one(spheres, argv[1], "spheres-meshopt.gltf", M, 0);
    ok &= write_one(bottle, argv[1], "bottle-draco-fallback.gltf", D, 1);
    ok &= write_one(bottle, argv[1], "bottle-meshopt.glb", M, 0);
    return ok ? 0 : 1;
}
