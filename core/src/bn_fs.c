/* bn_fs.c: checked opening of input files (bn_fs.h, docs/conventions.md
 * "Input files"). */
#define _XOPEN_SOURCE 700 /* realpath */
#include "bn/bn_fs.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef O_CLOEXEC
#define O_CLOEXEC 0
#endif

static const char *kind_of(mode_t m)
{
    if (S_ISDIR(m))
        return "a directory";
    if (S_ISFIFO(m))
        return "a FIFO";
    if (S_ISCHR(m))
        return "a character device";
    if (S_ISBLK(m))
        return "a block device";
    if (S_ISSOCK(m))
        return "a socket";
    return "not a regular file";
}

/* Is real (a resolved path) the folder rf or below it? */
static int under(const char *real, const char *rf)
{
    size_t n = strlen(rf);
    if (n == 1 && rf[0] == '/')
        return 1;
    return strncmp(real, rf, n) == 0 && (real[n] == '/' || real[n] == '\0');
}

int bn_path_inside(const char *path, const char *folder)
{
    char *rp = realpath(path, NULL);
    char *rf = realpath(folder && *folder ? folder : ".", NULL);
    int ok = rp && rf && under(rp, rf);
    free(rp);
    free(rf);
    return ok;
}

bn_result bn_input_open(const char *path, const char *folder, int allow_outside, uint64_t max_bytes,
                        bn_input_file *f, bn_error *err)
{
    memset(f, 0, sizeof *f);
    f->fd = -1;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0)
        return bn_error_set(err, BN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return bn_error_set(err, BN_ERR_IO, "%s: cannot stat: %s", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return bn_error_set(err, BN_ERR_INVALID, "%s: is %s; only regular files are read", path, kind_of(st.st_mode));
    }
    if (folder && !allow_outside) {
        /* the real path of the name, and the file there must be the opened one */
        char *rp = realpath(path, NULL);
        char *rf = realpath(*folder ? folder : ".", NULL);
        struct stat rs;
        int inside = rp && rf && under(rp, rf) && stat(rp, &rs) == 0 && rs.st_dev == st.st_dev && rs.st_ino == st.st_ino;
        free(rp);
        free(rf);
        if (!inside) {
            close(fd);
            return bn_error_set(err, BN_ERR_INVALID,
                                "%s: resolves (through symbolic links) outside the asset's folder; "
                                "--allow-outside-uris allows that",
                                path);
        }
    }
    if (st.st_size < 0 || (max_bytes && (uint64_t)st.st_size > max_bytes)) {
        close(fd);
        return bn_error_set(err, BN_ERR_INVALID, "%s: is %lld bytes, over the limit of %llu", path,
                            (long long)st.st_size, (unsigned long long)max_bytes);
    }
    /* reads of a regular file do not block; clear the flag all the same */
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        (void)fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    f->fd = fd;
    f->size = (uint64_t)st.st_size;
    f->dev = (uint64_t)st.st_dev;
    f->ino = (uint64_t)st.st_ino;
    return BN_OK;
}

bn_result bn_input_read(const bn_input_file *f, const char *path, void *buf, bn_error *err)
{
    uint64_t done = 0;
    while (done < f->size) {
        size_t want = f->size - done > ((size_t)1 << 30) ? ((size_t)1 << 30) : (size_t)(f->size - done);
        ssize_t r = pread(f->fd, (unsigned char *)buf + done, want, (off_t)done);
        if (r < 0) {
            if (errno == EINTR)
                continue;
            return bn_error_set(err, BN_ERR_IO, "%s: read error: %s", path, strerror(errno));
        }
        if (r == 0)
            return bn_error_set(err, BN_ERR_IO, "%s: shorter than its size (%llu bytes) while it was read", path,
                                (unsigned long long)f->size);
        done += (uint64_t)r;
    }
    return BN_OK;
}

void bn_input_close(bn_input_file *f)
{
    if (f->fd >= 0)
        close(f->fd);
    f->fd = -1;
}

bn_result bn_input_slurp(const char *path, const char *folder, int allow_outside, uint64_t max_bytes, uint8_t **data,
                         size_t *len, bn_input_file *id, bn_error *err)
{
    *data = NULL;
    *len = 0;
    bn_input_file f;
    bn_result r = bn_input_open(path, folder, allow_outside, max_bytes, &f, err);
    if (r != BN_OK)
        return r;
    if (f.size >= (uint64_t)SIZE_MAX) {
        bn_input_close(&f);
        return bn_error_set(err, BN_ERR_INVALID, "%s: too large", path);
    }
    uint8_t *b = malloc((size_t)f.size + 1);
    if (!b) {
        bn_input_close(&f);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory (%llu bytes)", path,
                            (unsigned long long)f.size);
    }
    r = bn_input_read(&f, path, b, err);
    if (id)
        *id = f;
    bn_input_close(&f);
    if (id)
        id->fd = -1;
    if (r != BN_OK) {
        free(b);
        return r;
    }
    b[f.size] = 0;
    *data = b;
    *len = (size_t)f.size;
    return BN_OK;
}
