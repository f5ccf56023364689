/* cmd_bench.c: `burnish bench <study>`: dispatch to the benchmarks. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char help[] =
    "usage: burnish bench <study> [options]\n"
    "\n"
    "studies:\n"
    "  fresnel   error of every Fresnel model against the spectral truth of the 16\n"
    "            measured metals, and its CPU cost (see burnish bench fresnel --help)\n"
    "  render    frame time of the metal shading on llvmpipe: core PBR baseline, fitted\n"
    "            Fresnel, box projection, localized search (see burnish bench render --help)\n"
    "  reflection  Thesis II run time against error: classical, box projection, impostor\n"
    "            settings vs the reference renderer (see burnish bench reflection --help)\n"
    "  vpl       Thesis IV in the runtime: VPL visibility tests per pixel against error\n"
    "            (full, unshadowed, Ward, Russian roulette; see burnish bench vpl --help)\n"
    "  glossy    Thesis III run time against error: clusters, prefiltered (unlocalized,\n"
    "            localized), the runtime's choice vs the reference (burnish bench glossy --help)\n";

int bn_cmd_bench(int argc, char **argv)
{
    if (argc < 2) {
        fputs(help, stderr);
        return BN_EXIT_USAGE;
    }
    if (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0) {
        fputs(help, stdout);
        return BN_EXIT_OK;
    }
    if (strcmp(argv[1], "fresnel") == 0)
        return bn_bench_fresnel(argc - 1, argv + 1);
    if (strcmp(argv[1], "render") == 0)
        return bn_bench_render(argc - 1, argv + 1);
    if (strcmp(argv[1], "reflection") == 0)
        return bn_bench_reflection(argc - 1, argv + 1);
    if (strcmp(argv[1], "vpl") == 0)
        return bn_bench_vpl(argc - 1, argv + 1);
    if (strcmp(argv[1], "glossy") == 0)
        return bn_bench_glossy(argc - 1, argv + 1);
    if (strcmp(argv[1], "bake") == 0)
        return bn_bench_bake(argc - 1, argv + 1);
    bn_cli_error("bench", "unknown study \"%s\" (see burnish bench --help)", argv[1]);
    return BN_EXIT_USAGE;
}
