/* bn_atomic.c: temp file + rename output, with a registry for signal
 * cleanup, staged multi-file outputs switched by one rename, and the
 * BN_FAULT test hook (bn_atomic.h; docs/conventions.md "Output files",
 * "Fault injection"). */
#include "bn/bn_atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bn/bn_uri.h"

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

/* ---- fault injection ---- */

enum { F_NONE, F_ENOSPC, F_KILL, F_SIGINT, F_SIGTERM };
static int fault_read, fault_kind, fault_at_stage;
static unsigned long fault_n, fault_count;
static char fault_stage_name[32];

static void fault_init(void)
{
    if (fault_read)
        return;
    fault_read = 1;
    const char *e = getenv("BN_FAULT");
    if (!e || !*e)
        return;
    const char *at = strchr(e, '@');
    if (!at)
        return;
    size_t kl = (size_t)(at - e);
    int kind = F_NONE;
    if (kl == 6 && strncmp(e, "enospc", 6) == 0)
        kind = F_ENOSPC;
    else if (kl == 4 && strncmp(e, "kill", 4) == 0)
        kind = F_KILL;
    else if (kl == 6 && strncmp(e, "sigint", 6) == 0)
        kind = F_SIGINT;
    else if (kl == 7 && strncmp(e, "sigterm", 7) == 0)
        kind = F_SIGTERM;
    if (kind == F_NONE)
        return;
    if (strncmp(at + 1, "stage:", 6) == 0) {
        if (kind != F_SIGINT && kind != F_SIGTERM)
            return;
        snprintf(fault_stage_name, sizeof fault_stage_name, "%s", at + 7);
        fault_at_stage = 1;
    } else {
        char *end;
        unsigned long n = strtoul(at + 1, &end, 10);
        if (*end || n == 0)
            return;
        fault_n = n;
    }
    fault_kind = kind;
}

int bn_fault_step(const char *what)
{
    (void)what;
    fault_init();
    if (fault_kind == F_NONE || fault_at_stage)
        return 0;
    unsigned long n = ++fault_count;
    if (n != fault_n)
        return 0;
    switch (fault_kind) {
    case F_ENOSPC: return ENOSPC;
    case F_KILL: raise(SIGKILL); break;
    case F_SIGINT: raise(SIGINT); break;
    case F_SIGTERM: raise(SIGTERM); break;
    default: break;
    }
    return 0;
}

void bn_fault_stage(const char *stage)
{
    fault_init();
    if (!fault_at_stage || strcmp(stage, fault_stage_name) != 0)
        return;
    raise(fault_kind == F_SIGINT ? SIGINT : SIGTERM);
}

/* After a step that succeeded: the kill and signal faults fire then. */
static int step_before(const char *what)
{
    int e = bn_fault_step(what);
    if (e)
        errno = e;
    return e;
}

/* ---- staging ---- */

typedef struct staged {
    char *tmp, *final;
    int slot;
    int created; /* the commit created final (it did not exist) */
} staged;

static int staging, stage_paused, stage_switched;
static staged *stage;
static size_t stage_n, stage_cap;
static struct {
    unsigned long long dev, ino;
} protect[256];
static size_t protect_n;
static char **finals;
static size_t finals_n;

static void clear_finals(void)
{
    for (size_t i = 0; i < finals_n; i++)
        free(finals[i]);
    free(finals);
    finals = NULL;
    finals_n = 0;
}

static void stage_free(void)
{
    for (size_t i = 0; i < stage_n; i++) {
        free(stage[i].tmp);
        free(stage[i].final);
    }
    free(stage);
    stage = NULL;
    stage_n = stage_cap = 0;
}

void bn_atomic_stage_begin(void)
{
    stage_free();
    clear_finals();
    staging = 1;
    stage_paused = 0;
    stage_switched = 0;
    protect_n = 0;
}

int bn_atomic_staging(void) { return staging && !stage_paused; }

void bn_atomic_stage_pause(int pause) { stage_paused = pause != 0; }

int bn_atomic_stage_switched(void) { return stage_switched; }

size_t bn_atomic_stage_count(void) { return finals_n; }

const char *bn_atomic_stage_final(size_t i) { return i < finals_n ? finals[i] : NULL; }

void bn_atomic_stage_protect(unsigned long long dev, unsigned long long ino)
{
    if (protect_n < sizeof protect / sizeof protect[0]) {
        protect[protect_n].dev = dev;
        protect[protect_n].ino = ino;
        protect_n++;
    }
}

static char *dup_str(const char *s)
{
    size_t l = strlen(s);
    char *d = malloc(l + 1);
    if (d)
        memcpy(d, s, l + 1);
    return d;
}

static bn_result stage_push(const char *tmp, const char *final, int slot, bn_error *err)
{
    if (stage_n == stage_cap) {
        size_t nc = stage_cap ? 2 * stage_cap : 16;
        staged *ns = realloc(stage, nc * sizeof *ns);
        if (!ns)
            return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
        stage = ns;
        stage_cap = nc;
    }
    staged *s = &stage[stage_n];
    memset(s, 0, sizeof *s);
    s->tmp = dup_str(tmp);
    s->final = dup_str(final);
    s->slot = slot;
    if (!s->tmp || !s->final) {
        free(s->tmp);
        free(s->final);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    stage_n++;
    return BN_OK;
}

bn_result bn_atomic_stage_add(const char *tmp, const char *final, bn_error *err)
{
    if (!staging)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: not staging", final);
    int slot = bn_atomic_register(tmp);
    bn_result r = stage_push(tmp, final, slot, err);
    if (r != BN_OK) {
        unlink(tmp);
        bn_atomic_unregister(slot);
    }
    return r;
}

void bn_atomic_stage_abort(void)
{
    for (size_t i = 0; i < stage_n; i++) {
        unlink(stage[i].tmp);
        bn_atomic_unregister(stage[i].slot);
    }
    stage_free();
    staging = 0;
    stage_paused = 0;
}

int bn_atomic_same_bytes(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        char ba[65536], bb[65536];
        size_t na = fread(ba, 1, sizeof ba, fa), nb = fread(bb, 1, sizeof bb, fb);
        if (na != nb || memcmp(ba, bb, na) != 0)
            same = 0;
        else if (na == 0)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

static int fsync_dir(const char *file)
{
    char dir[4096];
    bn_path_dirname(file, dir, sizeof dir);
    int fd = open(dir, O_RDONLY);
    if (fd < 0)
        return -1;
    int e = step_before("fsync") ? -1 : fsync(fd);
    int saved = errno;
    close(fd);
    errno = saved;
    return e;
}

/* Undo what a failed commit did before the switch: the files it created
 * are removed, the temps not yet renamed too. */
static void rollback(void)
{
    for (size_t i = 0; i < stage_n; i++) {
        if (stage[i].created)
            unlink(stage[i].final);
        unlink(stage[i].tmp);
        bn_atomic_unregister(stage[i].slot);
    }
    stage_free();
    staging = 0;
}

static int is_protected(const struct stat *st)
{
    for (size_t i = 0; i < protect_n; i++)
        if (protect[i].dev == (unsigned long long)st->st_dev && protect[i].ino == (unsigned long long)st->st_ino)
            return 1;
    return 0;
}

bn_result bn_atomic_stage_commit(const char *main_path, int (*cancelled)(void), bn_error *err)
{
    stage_switched = 0;
    clear_finals();
    if (!staging)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: not staging", main_path);
    staging = 0;
    size_t main_i = stage_n;
    for (size_t i = 0; i < stage_n; i++)
        if (strcmp(stage[i].final, main_path) == 0)
            main_i = i;
    if (main_i == stage_n) {
        rollback();
        return bn_error_set(err, BN_ERR_INTERNAL, "%s: the main file was not written", main_path);
    }
    finals = calloc(stage_n, sizeof *finals);
    if (!finals) {
        rollback();
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    /* nothing renamed yet: refuse to replace an input */
    for (size_t i = 0; i < stage_n; i++) {
        struct stat st;
        if (stat(stage[i].final, &st) == 0 && is_protected(&st) &&
            (i == main_i || !bn_atomic_same_bytes(stage[i].tmp, stage[i].final))) {
            bn_error_set(err, BN_ERR_INVALID, "%s: is a file the input uses; refusing to replace it", stage[i].final);
            rollback();
            return err ? err->code : BN_ERR_INVALID;
        }
    }
    /* every file but the main one: under its new name */
    for (size_t i = 0; i < stage_n; i++) {
        if (i == main_i)
            continue;
        staged *s = &stage[i];
        struct stat st;
        int exists = stat(s->final, &st) == 0;
        if (exists && S_ISREG(st.st_mode) && bn_atomic_same_bytes(s->tmp, s->final)) {
            unlink(s->tmp); /* already there, byte for byte */
        } else {
            if (step_before("rename") || rename(s->tmp, s->final) != 0) {
                int e = errno;
                bn_error_set(err, BN_ERR_IO, "%s: cannot rename the temporary file into place: %s", s->final,
                             strerror(e));
                rollback();
                return err ? err->code : BN_ERR_IO;
            }
            s->created = !exists;
        }
        bn_atomic_unregister(s->slot);
        s->slot = -1;
    }
    if (stage_n > 1 && fsync_dir(main_path) != 0) {
        int e = errno;
        bn_error_set(err, BN_ERR_IO, "%s: cannot fsync the folder: %s", main_path, strerror(e));
        rollback();
        return err ? err->code : BN_ERR_IO;
    }
    if (cancelled && cancelled()) {
        rollback();
        return bn_error_set(err, BN_ERR_INTERRUPTED, "interrupted");
    }
    /* the switch */
    staged *m = &stage[main_i];
    if (step_before("rename") || rename(m->tmp, m->final) != 0) {
        int e = errno;
        bn_error_set(err, BN_ERR_IO, "%s: cannot rename the temporary file into place: %s", m->final, strerror(e));
        rollback();
        return err ? err->code : BN_ERR_IO;
    }
    bn_atomic_unregister(m->slot);
    m->slot = -1;
    stage_switched = 1;
    for (size_t i = 0; i < stage_n; i++) {
        finals[i] = stage[i].final;
        stage[i].final = NULL;
    }
    finals_n = stage_n;
    stage_free();
    if (fsync_dir(main_path) != 0)
        return bn_error_set(err, BN_ERR_IO, "%s: cannot fsync the folder after the switch: %s", main_path,
                            strerror(errno));
    return BN_OK;
}

/* ---- single files ---- */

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
        bad = step_before("fsync") != 0 || fsync(fileno(af->f)) != 0;
    int saved = errno;
    bad |= fclose(af->f) != 0;
    af->f = NULL;
    if (bad) {
        unlink(af->tmp);
        bn_atomic_unregister(af->slot);
        return bn_error_set(err, BN_ERR_IO, "%s: write failed: %s", af->path, strerror(saved));
    }
    if (bn_atomic_staging()) {
        /* renamed by bn_atomic_stage_commit; the registry keeps it until then */
        bn_result r = stage_push(af->tmp, af->path, af->slot, err);
        if (r != BN_OK) {
            unlink(af->tmp);
            bn_atomic_unregister(af->slot);
        }
        af->slot = -1;
        return r;
    }
    if (step_before("rename") || rename(af->tmp, af->path) != 0) {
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
    int e = step_before("write");
    if (e || (len && fwrite(data, 1, len, af.f) != len)) {
        int saved = e ? e : errno;
        bn_atomic_abort(&af);
        return bn_error_set(err, BN_ERR_IO, "%s: write failed: %s", path, strerror(saved));
    }
    return bn_atomic_commit(&af, err);
}
