/* cmd_metals.c: `burnish metals`: the measured metals and their fitted Fresnel. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "bn/bn_bench.h"

static const char help[] =
    "usage: burnish metals [--json] [--fresnel-error E] [--data-dir DIR]\n"
    "\n"
    "Lists the 16 measured metals (data/metals/, refractiveindex.info) with the\n"
    "linear-sRGB F0 of their spectral truth (CIE 1931 2 deg, D65), the effective\n"
    "per-channel n, k, the Gulbrandsen edge tint of those, and the cheapest\n"
    "Fresnel model whose max error over mu in [0, 1] is within --fresnel-error.\n"
    "\n"
    "  --json             machine-readable output (every fitted model)\n"
    "  --fresnel-error E  error budget for the model choice (default 0.005)\n"
    "  --data-dir DIR     where metals/ and cie/ are (see burnish --help)\n"
    "  -h, --help\n";

static void json_vec(FILE *f, const char *key, const double v[3], int last)
{
    fprintf(f, "\"%s\": [%.9g, %.9g, %.9g]%s", key, v[0], v[1], v[2], last ? "" : ", ");
}

static void json_model(FILE *f, const bn_fresnel_model *m, const bn_fresnel_error *e)
{
    fprintf(f, "{\"model\": \"%s\", ", bn_fresnel_kind_name(m->kind));
    switch (m->kind) {
    case BN_FRESNEL_F82_TINT: json_vec(f, "f0", m->f0, 0); json_vec(f, "tint", m->tint, 0); break;
    case BN_FRESNEL_LAZANYI: json_vec(f, "f0", m->f0, 0); json_vec(f, "a", m->a, 0); json_vec(f, "alpha", m->alpha, 0); break;
    case BN_FRESNEL_RATIONAL: json_vec(f, "f0", m->f0, 0); json_vec(f, "t", m->t, 0); json_vec(f, "a", m->a, 0); break;
    case BN_FRESNEL_CONDUCTOR: json_vec(f, "n", m->n, 0); json_vec(f, "k", m->k, 0); break;
    case BN_FRESNEL_LUT:
        fprintf(f, "\"size\": %d, ", m->lut_size);
        json_vec(f, "f0", m->f0, 0);
        break;
    default: json_vec(f, "f0", m->f0, 0); break;
    }
    fprintf(f, "\"maxError\": %.6g, \"meanError\": %.6g}", e->max_all, e->mean_all);
}

int bn_cmd_metals(int argc, char **argv)
{
    static const struct option opts[] = {
        {"json", no_argument, 0, 'j'},
        {"fresnel-error", required_argument, 0, 'e'},
        {"data-dir", required_argument, 0, 'd'},
        {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0},
    };
    int json = 0;
    double budget = 0.005;
    const char *data = NULL;
    int c;
    optind = 0; /* glibc: 0 also drops a previous parse's state (bn_cli_parse_only) */
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'j': json = 1; break;
        case 'e':
            if (!bn_cli_parse_double("metals", "--fresnel-error", optarg, 0.0, 1.0, &budget))
                return BN_EXIT_USAGE;
            break;
        case 'd': data = optarg; break;
        case 'h': fputs(help, stdout); return BN_EXIT_OK;
        default: fputs(help, stderr); return BN_EXIT_USAGE;
        }
    }
    if (optind < argc) {
        bn_cli_error("metals", "unexpected argument \"%s\"", argv[optind]);
        return BN_EXIT_USAGE;
    }
    if (bn_cli_parse_only)
        return BN_EXIT_OK;
    const char *dir = bn_cli_data_dir(data);
    if (!dir) {
        bn_cli_error("metals", "no data directory with metals/ found%s%s", data ? ": " : "", data ? data : "");
        return BN_EXIT_INPUT;
    }
    static bn_fresnel_study st;
    bn_error err;
    bn_result r = bn_fresnel_study_run(&st, dir, BN_FRESNEL_DEFAULT_SAMPLES, budget, &err);
    if (r != BN_OK) {
        bn_cli_error("metals", "%s", err.msg);
        return bn_cli_exit_code(r);
    }
    const bn_metal_info *cat = bn_metal_catalog();
    if (json) {
        printf("{\n  \"truth\": \"spectral n,k x CIE 1931 2deg x D65 -> linear sRGB, %d-%d nm\",\n",
               st.rgb.lambda0, st.rgb.lambda0 + st.rgb.count - 1);
        printf("  \"fresnelError\": %.6g,\n  \"metals\": [\n", budget);
        for (int i = 0; i < BN_METAL_COUNT; i++) {
            const bn_metal_study *m = &st.s[i];
            printf("    {\"symbol\": \"%s\", \"name\": \"%s\", \"dataset\": \"%s\", ", cat[i].symbol, cat[i].name,
                   cat[i].dataset);
            json_vec(stdout, "f0", m->truth.f0, 0);
            json_vec(stdout, "ior", m->model[BN_FIT_CONDUCTOR].n, 0);
            json_vec(stdout, "extinction", m->model[BN_FIT_CONDUCTOR].k, 0);
            json_vec(stdout, "edgeTint", m->edge_tint, 0);
            printf("\"fresnel\": ");
            json_model(stdout, &m->budget, &m->budget_error);
            printf(", \"fits\": {");
            for (int f = 0; f < BN_FIT_METHOD_COUNT; f++) {
                printf("%s\"%s\": ", f ? ", " : "", bn_fresnel_fit_method_name((bn_fresnel_fit_method)f));
                json_model(stdout, &m->model[f], &m->error[f]);
            }
            printf("}}%s\n", i + 1 < BN_METAL_COUNT ? "," : "");
        }
        printf("  ]\n}\n");
    } else {
        printf("Measured metals: F0 and fitted Fresnel against the spectral truth (linear sRGB,\n"
               "CIE 1931 2 deg x D65, %d-%d nm); model = cheapest within max error %.4g.\n\n",
               st.rgb.lambda0, st.rgb.lambda0 + st.rgb.count - 1, budget);
        printf("%-3s %-11s %-26s %-24s %-24s %-20s %-9s %s\n", "", "metal", "F0 (r, g, b)", "n (effective)",
               "k (effective)", "edge tint g", "model", "max err  parameters");
        for (int i = 0; i < BN_METAL_COUNT; i++) {
            const bn_metal_study *m = &st.s[i];
            const bn_fresnel_model *cm = &m->model[BN_FIT_CONDUCTOR];
            char par[200];
            bn_fresnel_model_params_str(&m->budget, par, sizeof par);
            printf("%-3s %-11s %.4f %.4f %.4f    %.3f %.3f %.3f      %.3f %.3f %.3f      %.3f %.3f %.3f    %-9s %.5f  %s\n",
                   cat[i].symbol, cat[i].name, m->truth.f0[0], m->truth.f0[1], m->truth.f0[2], cm->n[0], cm->n[1],
                   cm->n[2], cm->k[0], cm->k[1], cm->k[2], m->edge_tint[0], m->edge_tint[1], m->edge_tint[2],
                   bn_fresnel_kind_name(m->budget.kind), m->budget_error.max_all, par);
        }
        printf("\nF0 above 1 is real: the spectral reflectance lies outside the sRGB gamut there\n"
               "(gold's red); the approximations keep it, physical n, k cannot (see docs/fresnel.md).\n");
    }
    bn_fresnel_study_free(&st);
    return BN_EXIT_OK;
}
