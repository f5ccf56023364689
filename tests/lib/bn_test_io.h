/* bn_test_io.h: whole-file reads for tests. */
#ifndef BN_TEST_IO_H
#define BN_TEST_IO_H

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The bytes of the file at path, NUL-terminated (one byte more than *len, so
 * text can be read as a string), or NULL when it cannot be opened or read.
 * *len is the byte count, 0 on failure; an empty file gives a buffer with
 * *len 0. The caller frees the buffer. */
static inline void *bn_test_read_file(const char *path, size_t *len)
{
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = n >= 0 ? malloc((size_t)n + 1) : NULL;
    if (b && n > 0 && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (b) {
        b[n] = 0;
        *len = (size_t)n;
    }
    return b;
}

/* fn(user, name, bytes, len) for every file of dir whose name does not start
 * with '.', the bytes in an allocation of exactly len (a read past them is
 * caught). Returns the count of files passed to fn, or -1 when dir cannot
 * be opened; *unreadable (may be NULL) counts the files that could not be read. */
typedef void (*bn_test_file_fn)(void *user, const char *name, const unsigned char *bytes, size_t len);
static inline int bn_test_for_each_file(const char *dir, bn_test_file_fn fn, void *user, int *unreadable)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int files = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        size_t n = 0;
        unsigned char *buf = bn_test_read_file(path, &n), *exact = buf ? malloc(n ? n : 1) : NULL;
        if (!exact) {
            if (unreadable)
                ++*unreadable;
            free(buf);
            continue;
        }
        memcpy(exact, buf, n);
        free(buf);
        fn(user, e->d_name, exact, n);
        free(exact);
        files++;
    }
    closedir(d);
    return files;
}

#endif
