/* bn_validate.h: check a glTF asset against the BURNISH_metals spec
 * (spec/BURNISH_metals/README.md, "Validation rules"), plus enough of core
 * glTF that a runtime can trust what passes: indices, buffer and accessor
 * bounds, the node hierarchy, URIs.
 *
 * Every issue is collected (the check never stops at the first); each has a
 * stable id (bn_diag.h), a severity and a JSON pointer. The validator reads
 * the JSON itself (bn_json) and the GLB container, loads buffers (files
 * relative to the asset, data: URIs, the GLB BIN chunk) and probe images
 * (bn_exr); it does not decode core images or Draco data.
 */
#ifndef BN_VALIDATE_H
#define BN_VALIDATE_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_diag.h"
#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bn_validate_options {
    int max_issues;          /* 0 = unlimited; more are counted but not kept */
    int allow_outside_uris;  /* accept URIs that leave the asset's folder */
    size_t max_file_bytes;   /* 0 = 1 GiB: the asset and each external file */
    int errors_only;         /* 1: keep only errors in the report (the others are counted) */
    int core_only;           /* 1: leave out every issue inside a BURNISH_metals object (its pointer
                                has /extensions/BURNISH_metals) and rules 5, 6, 7 (how the extension
                                is declared): a runtime's fallback covers them */
    /* The memory budget (bn_budget.h; 0 = BN_MAX_MEMORY_DEFAULT): the sizes the
     * asset declares, added up as the loaders do (MEMORY_BUDGET when over). */
    uint64_t max_memory;
} bn_validate_options;

typedef struct bn_validate_info {
    char generator[128];
    char version[16];        /* the extension's version, "" if absent */
    int extension_used;      /* BURNISH_metals in extensionsUsed */
    size_t nodes, meshes, materials, metal_materials, probes, resources, virtual_lights, buffers;
    int is_glb;
} bn_validate_info;

typedef struct bn_validate_report {
    bn_diag *issues;         /* kept issues in the order found */
    size_t count, cap;
    size_t total;            /* all issues, kept or not */
    int truncated;
    size_t num[4];           /* by severity (all issues) */
    int unreadable;          /* IO_ERROR, JSON_SYNTAX or GLB_CONTAINER: the file could not be parsed */
    bn_validate_info info;
} bn_validate_report;

/* Validate a file. Returns BN_OK when validation ran (look at the report),
 * BN_ERR_OUT_OF_MEMORY otherwise. */
bn_result bn_validate_file(const char *path, const bn_validate_options *opt, bn_validate_report *out);

/* Validate bytes (.gltf JSON or .glb). base_dir resolves relative URIs
 * (NULL: external URIs are reported unreadable). `name` is for messages. */
bn_result bn_validate_memory(const void *data, size_t size, const char *name, const char *base_dir,
                             const bn_validate_options *opt, bn_validate_report *out);

void bn_validate_report_free(bn_validate_report *r);

/* The validator as the gate of every load (the baker's, the reference's and
 * the runtime's: docs/conventions.md §4), so that a file is loaded only if
 * `burnish validate` finds no error in it. BN_OK when it has none; else the
 * first error as "PATH: message (POINTER, CODE; `burnish validate PATH` lists
 * every issue)", with BN_ERR_PARSE when the file could not be parsed
 * (IO_ERROR, JSON_SYNTAX, GLB_CONTAINER), BN_ERR_OUT_OF_MEMORY, or
 * BN_ERR_INVALID. */
bn_result bn_validate_gate(const char *path, const bn_validate_options *opt, bn_error *err);

/* The report as JSON shaped like the Khronos glTF-Validator's
 * ({uri, validatorVersion, issues: {numErrors, numWarnings, numInfos,
 * numHints, messages: [{code, severity, pointer, message}], truncated}, info}). */
bn_result bn_validate_report_json(const bn_validate_report *r, const char *uri, char **out, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
