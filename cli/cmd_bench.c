/* cmd_bench.c: `burnish bench <study>`: dispatch to the studies of the bench
 * library (bn_bench.h), which print through the CLI's streams. */
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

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
    "            localized), the runtime's choice vs the reference (burnish bench glossy --help)\n"
    "  bake      the baker's cost per level and its VPL shadow-ray priority scheme\n"
    "            (see burnish bench bake --help)\n"
    "  all       every study in turn on the project's levels, as `make bench` runs them:\n"
    "            the source tree's tests/bench/run.sh with this binary's build folder;\n"
    "            rewrites the generated tables of docs/*.md and docs/BENCHMARKS.md and the\n"
    "            plots in docs/img/ (needs the source tree, node and ../shared/data)\n";

/* `bench all`: tests/bench/run.sh of the source tree this binary was built
 * from, on the build folder that holds this binary (BUILD/cli/burnish). */
static int bench_all(int argc, char **argv)
{
    if (argc > 1) {
        if (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0) {
            fputs("usage: burnish bench all\n\nRuns every study as `make bench` does (tests/bench/run.sh).\n"
                  "exit codes: 0 done, 1 usage, 5 a study failed or the source tree is missing.\n",
                  stdout);
            return BN_EXIT_OK;
        }
        bn_cli_error("bench all", "unexpected argument \"%s\"", argv[1]);
        return BN_EXIT_USAGE;
    }
    char script[PATH_MAX] = "", exe[PATH_MAX];
#ifdef BN_SOURCE_DATA_DIR
    snprintf(script, sizeof script, "%s/../tests/bench/run.sh", BN_SOURCE_DATA_DIR);
#endif
    if (!script[0] || access(script, R_OK) != 0) {
        bn_cli_error("bench all", "the source tree's tests/bench/run.sh is not there (%s): run `make bench` in a checkout",
                     script[0] ? script : "no source tree known");
        return BN_EXIT_INTERNAL;
    }
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) {
        bn_cli_error("bench all", "cannot find this binary (/proc/self/exe)");
        return BN_EXIT_INTERNAL;
    }
    exe[n] = '\0';
    /* BUILD/cli/burnish -> BUILD */
    for (int up = 0; up < 2; up++) {
        char *slash = strrchr(exe, '/');
        if (!slash) {
            bn_cli_error("bench all", "unexpected binary path %s", exe);
            return BN_EXIT_INTERNAL;
        }
        *slash = '\0';
    }
    char *av[] = {(char *)"bash", script, exe, NULL};
    bn_error err = {0};
    int rc = bn_bench_run_process(av, NULL, &err);
    if (rc != 0) {
        bn_cli_error("bench all", "%s", rc < 0 ? err.msg : "a study failed (its output is above)");
        return BN_EXIT_INTERNAL;
    }
    return BN_EXIT_OK;
}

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
    if (bn_cli_parse_only) { /* the studies parse their own options (bench/): not reached */
        static const char *const studies[] = {"fresnel", "render", "reflection", "vpl", "glossy", "bake", "all"};
        for (size_t k = 0; k < sizeof studies / sizeof studies[0]; k++)
            if (strcmp(argv[1], studies[k]) == 0)
                return BN_EXIT_OK;
    }
    if (strcmp(argv[1], "fresnel") == 0)
        return bn_bench_fresnel(bn_cli_io(), argc - 1, argv + 1);
    if (strcmp(argv[1], "render") == 0)
        return bn_bench_render(bn_cli_io(), argc - 1, argv + 1);
    if (strcmp(argv[1], "reflection") == 0)
        return bn_bench_reflection(bn_cli_io(), argc - 1, argv + 1);
    if (strcmp(argv[1], "vpl") == 0)
        return bn_bench_vpl(bn_cli_io(), argc - 1, argv + 1);
    if (strcmp(argv[1], "glossy") == 0)
        return bn_bench_glossy(bn_cli_io(), argc - 1, argv + 1);
    if (strcmp(argv[1], "bake") == 0)
        return bn_bench_bake(bn_cli_io(), argc - 1, argv + 1);
    if (strcmp(argv[1], "all") == 0)
        return bench_all(argc - 1, argv + 1);
    bn_cli_error("bench", "unknown study \"%s\" (see burnish bench --help)", argv[1]);
    return BN_EXIT_USAGE;
}
