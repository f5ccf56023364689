/* bn_test_io.h: whole-file reads for tests. */
#ifndef BN_TEST_IO_H
#define BN_TEST_IO_H

#include <stdio.h>
#include <stdlib.h>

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

#endif
