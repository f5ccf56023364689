/* cmd_validate.c: `burnish validate FILE... [--json] [--max-issues N]`. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_validate.h"
#include "cli.h"

static const char help[] =
    "usage: burnish validate FILE... [--json] [--max-issues N] [--allow-outside-uris]\n"
    "                        [--max-memory SIZE]\n"
    "\n"
    "Checks glTF assets (.gltf or .glb) against the BURNISH_metals spec\n"
    "(spec/BURNISH_metals/README.md, \"Validation rules\") and enough of core glTF\n"
    "that a runtime can trust what passes. Every issue is reported, each with its\n"
    "code, severity and JSON pointer.\n"
    "\n"
    "  --json              a JSON report per file, shaped like the Khronos\n"
    "                      glTF-Validator's (an array when there are several files)\n"
    "  --max-issues N      keep at most N issues per file (0 = all; counts stay exact)\n"
    "  --allow-outside-uris  allow URIs that resolve outside the asset's folder\n"
    "                        (absolute, ../, symlinks); still only regular files\n"
    BN_CLI_MAX_MEMORY_HELP
    "  -h, --help\n"
    "\n"
    "exit codes: 0 valid (warnings allowed), 1 usage, 2 a file cannot be read or\n"
    "parsed, 3 a file has errors (the worst over all files).\n";

int bn_cmd_validate(int argc, char **argv)
{
    static const struct option opts[] = {
        {"json", no_argument, 0, 'j'},
        {"max-issues", required_argument, 0, 'm'},
        {"allow-outside-uris", no_argument, 0, 'a'},
        {"max-memory", required_argument, 0, 'M'},
        {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0},
    };
    int json = 0, max_issues = 0, outside = 0, c;
    uint64_t max_memory = 0;
    optind = 0; /* glibc: 0 also drops a previous parse's state (bn_cli_parse_only) */
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'j': json = 1; break;
        case 'm':
            if (!bn_cli_parse_int("validate", "--max-issues", optarg, 0, 1000000000, &max_issues))
                return BN_EXIT_USAGE;
            break;
        case 'a': outside = 1; break;
        case 'M':
            if (!bn_cli_parse_memory("validate", optarg, &max_memory))
                return BN_EXIT_USAGE;
            break;
        case 'h': fputs(help, stdout); return BN_EXIT_OK;
        default: fputs(help, stderr); return BN_EXIT_USAGE;
        }
    }
    if (optind >= argc) {
        bn_cli_error("validate", "no file given (see burnish validate --help)");
        return BN_EXIT_USAGE;
    }
    if (bn_cli_parse_only)
        return BN_EXIT_OK;
    bn_validate_options opt = {.max_issues = max_issues, .allow_outside_uris = outside, .max_memory = max_memory};
    int worst = BN_EXIT_OK, files = argc - optind;
    if (json && files > 1)
        printf("[\n");
    for (int f = optind; f < argc; f++) {
        bn_validate_report rep;
        if (bn_validate_file(argv[f], &opt, &rep) != BN_OK) {
            bn_cli_error("validate", "%s: out of memory", argv[f]);
            return BN_EXIT_INTERNAL;
        }
        int code = rep.unreadable ? BN_EXIT_INPUT : (rep.num[BN_SEV_ERROR] ? BN_EXIT_INVALID : BN_EXIT_OK);
        /* the worst outcome over the files: an unreadable file (2) before errors (3) */
        if (code == BN_EXIT_INPUT || (code == BN_EXIT_INVALID && worst != BN_EXIT_INPUT))
            worst = code;
        if (json) {
            char *text;
            bn_error err;
            if (bn_validate_report_json(&rep, argv[f], &text, &err) != BN_OK) {
                bn_cli_error("validate", "%s", err.msg);
                bn_validate_report_free(&rep);
                return BN_EXIT_INTERNAL;
            }
            printf("%s%s\n", text, (files > 1 && f + 1 < argc) ? "," : "");
            free(text);
        } else {
            printf("%s: %zu error%s, %zu warning%s, %zu info%s%s\n", argv[f], rep.num[BN_SEV_ERROR],
                   rep.num[BN_SEV_ERROR] == 1 ? "" : "s", rep.num[BN_SEV_WARNING], rep.num[BN_SEV_WARNING] == 1 ? "" : "s",
                   rep.num[BN_SEV_INFO], rep.num[BN_SEV_INFO] == 1 ? "" : "s",
                   rep.truncated ? " (list truncated by --max-issues)" : "");
            for (size_t i = 0; i < rep.count; i++) {
                const bn_diag *d = &rep.issues[i];
                printf("  %-7s %-24s %-40s %s\n", bn_severity_name(bn_diag_severity(d->id)), bn_diag_code(d->id),
                       d->pointer[0] ? d->pointer : "/", d->message);
            }
        }
        bn_validate_report_free(&rep);
    }
    if (json && files > 1)
        printf("]\n");
    return worst;
}
