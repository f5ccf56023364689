/* bn_atomic.c: temp file + rename output, with a registry for signal cleanup. */
#include "bn/bn_atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { SLOTS = 64 };

/* Paths of open temp files; an entry is live when its first byte is non-zero.
 * Written only outside signal handlers; read by bn_atomic_abort_all(). */
static char registry[SLOTS][4200];
static volatile sig_atomic_t live[SLOTS];
static unsigned counter;

int bn_atomic_register(const char *tmp_path)
{
    for (int i = 0; i < SLOTS; i++) {
        if (!live[i]) {
            snprintf(registry[i], sizeof registry[i], "%s", tmp_path);
            live[i] = 1;
            return i;
        }
    }
    return -1;
}

void bn_atomic_unregister(int slot)
{
    if (slot >= 0 && slot < SLOTS)
        live[slot] = 0;
}

void bn_atomic_abort_all(void)
{
    for (int i = 0; i < SLOTS; i++)
        if (live[i])
            unlink(registry[i]);
}

bn_result bn_atomic_open(bn_atomic_file *af, const char *path, bn_error *err)
{
    memset(af, 0, sizeof *af);
    af->slot = -1;
    if (strlen(path) >= sizeof af->path)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: path too long", path);
    snprintf(af->path, sizeof af->path, "%s", path);
    snprintf(af->tmp, sizeof af->tmp, "%s.tmp-%ld-%u", path, (long)getpid(), counter++);
    int fd = open(af->tmp, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0)
        return bn_error_set(err, BN_ERR_IO, "%s: cannot create a temporary file: %s", path, strerror(errno));
    af->slot = bn_atomic_register(af->tmp);
    af->f = fdopen(fd, "wb");
    if (!af->f) {
        close(fd);
        unlink(af->tmp);
        bn_atomic_unregister(af->slot);
        return bn_error_set(err, BN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    }
    return BN_OK;
}

bn_result bn_atomic_commit(bn_atomic_file *af, bn_error *err)
{
    if (!af->f)
        return bn_error_set(err, BN_ERR_IO, "%s: not open", af->path);
    int bad = fflush(af->f) != 0 || ferror(af->f);
    if (!bad)
        bad = fsync(fileno(af->f)) != 0;
    int saved = errno;
    bad |= fclose(af->f) != 0;
    af->f = NULL;
    if (bad) {
        unlink(af->tmp);
        bn_atomic_unregister(af->slot);
        return bn_error_set(err, BN_ERR_IO, "%s: write failed: %s", af->path, strerror(saved));
    }
    if (rename(af->tmp, af->path) != 0) {
        saved = errno;
        unlink(af->tmp);
        bn_atomic_unregister(af->slot);
        return bn_error_set(err, BN_ERR_IO, "%s: cannot rename the temporary file into place: %s", af->path,
                            strerror(saved));
    }
    bn_atomic_unregister(af->slot);
    af->slot = -1;
    return BN_OK;
}

void bn_atomic_abort(bn_atomic_file *af)
{
    if (af->f) {
        fclose(af->f);
        af->f = NULL;
    }
    if (af->slot >= 0) {
        unlink(af->tmp);
        bn_atomic_unregister(af->slot);
        af->slot = -1;
    }
}

bn_result bn_atomic_write(const char *path, const void *data, size_t len, bn_error *err)
{
    bn_atomic_file af;
    bn_result r = bn_atomic_open(&af, path, err);
    if (r != BN_OK)
        return r;
    if (len && fwrite(data, 1, len, af.f) != len) {
        bn_atomic_abort(&af);
        return bn_error_set(err, BN_ERR_IO, "%s: write failed", path);
    }
    return bn_atomic_commit(&af, err);
}
