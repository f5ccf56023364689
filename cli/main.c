/* main.c: the burnish command: dispatch to subcommands. */
#include <locale.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const char usage[] =
    "usage: burnish <command> [options]\n"
    "\n"
    "burnish makes metals in real-time 3D look like real metals (Lazanyi 2008):\n"
    "measured complex refractive indices, fitted Fresnel, baked localized reflections.\n"
    "\n"
    "commands:\n"
    "  metals          list the 16 measured metals and their fitted Fresnel parameters\n"
    "  bake            bake probes, radiance mips, VPLs and fitted Fresnel into a glTF level\n"
    "  validate        check glTF assets against the BURNISH_metals spec\n"
    "  render          render a frame of a (baked) glTF headless (OSMesa) to PNG or EXR\n"
    "  view            a window on a (baked) glTF: cameras, animations, methods, debug views\n"
    "  reference       path-trace (Embree) the frame `render` draws: the truth runtime images are measured against\n"
    "  bench fresnel   error and cost of every Fresnel model against the spectral truth\n"
    "  bench render    frame time of the metal shading methods on llvmpipe\n"
    "  bench bake      bake time, probe rays/s and the priority scheme of the benchmark levels\n"
    "  bench reflection  Thesis II: classical, box and impostor reflections against the reference\n"
    "  bench glossy    Thesis III: clusters and prefiltered paths against the reference\n"
    "  bench vpl       Thesis IV: VPL visibility tests per pixel against error\n"
    "  bench all       every study above (make bench: tests/bench/run.sh, docs/BENCHMARKS.md)\n"
    "\n"
    "options:\n"
    "  -h, --help      this help; `burnish <command> --help` for a command's options\n"
    "  --version       print the version\n"
    "\n"
    "exit codes (every command):\n"
    "  0  success\n"
    "  1  usage: a bad command line\n"
    "  2  an input cannot be read or parsed\n"
    "  3  an input is invalid\n"
    "  4  an output cannot be written\n"
    "  5  internal error (out of memory)\n"
    "\n"
    "data: measured n, k and CIE tables are read from --data-dir DIR, $BURNISH_DATA_DIR,\n"
    "<prefix>/share/burnish, or the source tree's data/ (in that order).\n";

int main(int argc, char **argv)
{
    setlocale(LC_ALL, "C");
    if (argc < 2) {
        fputs(usage, stderr);
        return BN_EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "help") == 0) {
        fputs(usage, stdout);
        return BN_EXIT_OK;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("burnish %s\n", BN_VERSION_STRING);
        return BN_EXIT_OK;
    }
    if (strcmp(cmd, "metals") == 0)
        return bn_cmd_metals(argc - 1, argv + 1);
    if (strcmp(cmd, "bake") == 0)
        return bn_cmd_bake(argc - 1, argv + 1);
    if (strcmp(cmd, "validate") == 0)
        return bn_cmd_validate(argc - 1, argv + 1);
    if (strcmp(cmd, "render") == 0)
        return bn_cmd_render(argc - 1, argv + 1);
    if (strcmp(cmd, "view") == 0)
        return bn_cmd_view(argc - 1, argv + 1);
    if (strcmp(cmd, "reference") == 0)
        return bn_cmd_reference(argc - 1, argv + 1);
    if (strcmp(cmd, "bench") == 0)
        return bn_cmd_bench(argc - 1, argv + 1);
    bn_cli_error(NULL, "unknown command \"%s\" (see burnish --help)", cmd);
    return BN_EXIT_USAGE;
}
