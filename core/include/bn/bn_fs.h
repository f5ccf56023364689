/* bn_fs.h: opening the files an asset names without trusting the file system.
 *
 * Every input file is opened with O_NONBLOCK | O_NOCTTY | O_CLOEXEC (a FIFO
 * or a terminal never blocks the open), then fstat'ed on the opened
 * descriptor: anything but a regular file (a FIFO, a device such as
 * /dev/zero, a directory, a socket) is refused, and the size fstat gives is
 * checked against the caller's limit before a byte is read. Reads use that
 * descriptor only, so nothing can swap the file between the check and the
 * read. When a folder is given (and outside files are not allowed), the real
 * path of the file (symlinks resolved) must lie inside the real path of the
 * folder, and the file at that real path must be the opened one (same device
 * and inode). docs/conventions.md "Input files" states the rule.
 */
#ifndef BN_FS_H
#define BN_FS_H

#include <stddef.h>
#include <stdint.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bn_input_file {
    int fd;
    uint64_t size;
    uint64_t dev, ino;
} bn_input_file;

/* Open path for reading under the rules above. folder: NULL (no containment
 * check) or the asset's folder; allow_outside: 1 skips the containment check
 * (the file must still be a regular file). max_bytes: 0 = no size limit.
 * Errors: BN_ERR_IO (cannot open or stat: missing, no permission),
 * BN_ERR_INVALID (not a regular file, outside the folder, over max_bytes). f->fd is -1 on failure. */
bn_result bn_input_open(const char *path, const char *folder, int allow_outside, uint64_t max_bytes,
                        bn_input_file *f, bn_error *err);

/* Read exactly f->size bytes from the start (pread): BN_ERR_IO on a short
 * read (the file shrank) or an error. buf holds f->size bytes. */
bn_result bn_input_read(const bn_input_file *f, const char *path, void *buf, bn_error *err);

void bn_input_close(bn_input_file *f);

/* Open, check and read a whole input file into *data (malloc'd, NUL
 * terminated one byte past *len; caller frees). */
bn_result bn_input_slurp(const char *path, const char *folder, int allow_outside, uint64_t max_bytes, uint8_t **data,
                         size_t *len, bn_input_file *id, bn_error *err);

/* 1 if path names an existing file whose real path is inside the real path
 * of folder (both resolved); 0 otherwise. */
int bn_path_inside(const char *path, const char *folder);

#ifdef __cplusplus
}
#endif
#endif
