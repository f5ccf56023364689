/* bn_atomic.h: atomic file output (write a temp file next to the target, then
 * rename over it), so a failed or interrupted write never leaves a partial
 * file at the target path. Temp names are "<target>.tmp-<pid>-<n>".
 *
 * Every temp file still open is listed in a process-wide registry that a
 * signal handler can clean up with bn_atomic_abort_all() (async-signal-safe:
 * it only calls unlink()).
 */
#ifndef BN_ATOMIC_H
#define BN_ATOMIC_H

#include <stdio.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bn_atomic_file {
    FILE *f;
    char path[4096];
    char tmp[4200];
    int slot;
} bn_atomic_file;

/* Open a temp file for `path` in binary write mode. */
bn_result bn_atomic_open(bn_atomic_file *af, const char *path, bn_error *err);

/* Flush, fsync, close and rename over the target. On failure the temp file is
 * removed and the target is untouched. */
bn_result bn_atomic_commit(bn_atomic_file *af, bn_error *err);

/* Close and remove the temp file (target untouched). Safe to call twice. */
void bn_atomic_abort(bn_atomic_file *af);

/* Write a whole buffer atomically. */
bn_result bn_atomic_write(const char *path, const void *data, size_t len, bn_error *err);

/* Remove every temp file still open (for SIGINT/SIGTERM handlers). */
void bn_atomic_abort_all(void);

/* Register an extra temp path made by another library (e.g. OpenEXR's own
 * temp file) so that bn_atomic_abort_all() removes it too; returns a slot or -1. */
int bn_atomic_register(const char *tmp_path);
void bn_atomic_unregister(int slot);

#ifdef __cplusplus
}
#endif
#endif
