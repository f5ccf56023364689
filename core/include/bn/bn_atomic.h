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

/* ---- one output of several files, switched in one step ----
 * (docs/conventions.md "Output files"). Between bn_atomic_stage_begin() and
 * bn_atomic_stage_commit() or bn_atomic_stage_abort(), bn_atomic_commit (and
 * so bn_atomic_write and bn_exr's writers) writes and fsyncs its temp file
 * but does not rename it: the temp is staged. bn_atomic_stage_commit renames
 * every staged file but the main one into place (a final name that already
 * holds the same bytes is kept, and the temp removed), fsyncs the folders,
 * then renames the main file (the switch: the file that names the others)
 * and fsyncs its folder. A failure or a cancel before the switch removes
 * the staged temps and the files the commit had created, so whatever was at
 * the final names before is as it was. */
void bn_atomic_stage_begin(void);
/* 1 while staging (and not paused). */
int bn_atomic_staging(void);
/* pause = 1: bn_atomic_commit renames at once again (a temp a writer reads
 * back); 0 resumes staging. */
void bn_atomic_stage_pause(int pause);
/* Stage an existing file (written, fsynced) to be renamed to final. */
bn_result bn_atomic_stage_add(const char *tmp, const char *final, bn_error *err);
/* A file no staged rename may replace (device and inode of an input). */
void bn_atomic_stage_protect(unsigned long long dev, unsigned long long ino);
/* The switch (above). cancelled (may be NULL) is asked just before the main
 * rename: when it returns non-zero the commit rolls back and returns
 * BN_ERR_INTERRUPTED. */
bn_result bn_atomic_stage_commit(const char *main_path, int (*cancelled)(void), bn_error *err);
/* 1 if both files can be read and hold the same bytes. */
int bn_atomic_same_bytes(const char *a, const char *b);
/* Remove every staged temp and end staging. */
void bn_atomic_stage_abort(void);
/* 1 once the last commit's main rename happened (the new output is in place). */
int bn_atomic_stage_switched(void);
/* The final names of the last successful commit (count, then each). */
size_t bn_atomic_stage_count(void);
const char *bn_atomic_stage_final(size_t i);

/* ---- fault injection (a test hook: docs/conventions.md "Fault injection") ----
 * BN_FAULT in the environment, read once:
 *   enospc@N   the N-th step fails with ENOSPC (it is not performed)
 *   kill@N     SIGKILL just before the N-th step (so right after step N-1:
 *              every state between two steps is reached by some N)
 *   sigint@N, sigterm@N   the signal is raised just before the N-th step
 *   sigint@stage:NAME, sigterm@stage:NAME   raised when stage NAME starts
 * A step is one write into an output temp file, one fsync (of a file or a
 * folder), one rename, or one removal of an old output file, counted from 1
 * over the process. Called before each step; returns 0, or the errno the
 * step must fail with. */
int bn_fault_step(const char *what);
/* The stage hook: raises the signal BN_FAULT names for this stage. */
void bn_fault_stage(const char *stage);

#ifdef __cplusplus
}
#endif
#endif
