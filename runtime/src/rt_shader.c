/* rt_shader.c: shader sources (#include, #line, #define injection) and
 * compile/link with logs mapped to file names. The layout of a loaded source
 * is described in rt_shader.h. */
#include "rt_shader.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- a growable string ---- */

typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom;
} sbuf;

static void sb_put(sbuf *b, const char *s, size_t len)
{
    if (b->oom)
        return;
    if (b->n + len + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + len + 1)
            cap *= 2;
        char *p = realloc(b->p, cap);
        if (!p) {
            b->oom = 1;
            return;
        }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, len);
    b->n += len;
    b->p[b->n] = '\0';
}

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    char tmp[512];
    va_list ap;
    va_start(ap, fmt);
    int len = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (len < 0 || (size_t)len >= sizeof tmp) {
        b->oom = 1; /* only short directives are formatted here */
        return;
    }
    sb_put(b, tmp, (size_t)len);
}

/* ---- reading files ---- */

static bn_result read_file(const char *dir, const char *name, char **out, bn_error *err)
{
    *out = NULL;
    char path[4096 + 256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return bn_error_set(err, BN_ERR_IO, "%s: cannot open (shader directory %s)", name, dir);
    char *buf = malloc(RT_SHADER_MAX_FILE_BYTES + 1);
    if (!buf) {
        fclose(f);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", name);
    }
    size_t n = fread(buf, 1, RT_SHADER_MAX_FILE_BYTES + 1, f);
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return bn_error_set(err, BN_ERR_IO, "%s: read error", path);
    }
    if (n > RT_SHADER_MAX_FILE_BYTES) {
        free(buf);
        return bn_error_set(err, BN_ERR_INVALID, "%s: larger than %d bytes", name, RT_SHADER_MAX_FILE_BYTES);
    }
    if (memchr(buf, '\0', n)) {
        free(buf);
        return bn_error_set(err, BN_ERR_INVALID, "%s: contains a NUL byte", name);
    }
    buf[n] = '\0';
    *out = buf;
    return BN_OK;
}

/* ---- lexing helpers ---- */

/* Update the block-comment state across one line [s, e). */
static int comment_state_after(const char *s, const char *e, int in_block)
{
    for (const char *p = s; p < e; p++) {
        if (in_block) {
            if (p[0] == '*' && p + 1 < e && p[1] == '/') {
                in_block = 0;
                p++;
            }
        } else if (p[0] == '/' && p + 1 < e && p[1] == '/') {
            break;
        } else if (p[0] == '/' && p + 1 < e && p[1] == '*') {
            in_block = 1;
            p++;
        }
    }
    return in_block;
}

/* If [s, e) is a preprocessor directive "# word ...", return a pointer to
 * word and its length; else NULL. */
static const char *directive(const char *s, const char *e, size_t *word_len)
{
    const char *p = s;
    while (p < e && (*p == ' ' || *p == '\t'))
        p++;
    if (p >= e || *p != '#')
        return NULL;
    p++;
    while (p < e && (*p == ' ' || *p == '\t'))
        p++;
    const char *w = p;
    while (p < e && (isalnum((unsigned char)*p) || *p == '_'))
        p++;
    *word_len = (size_t)(p - w);
    return *word_len ? w : NULL;
}

static int is_blank_or_comment_line(const char *s, const char *e, int in_block)
{
    if (in_block)
        return 1; /* the line starts in a comment: the caller tracks the end */
    const char *p = s;
    while (p < e && (*p == ' ' || *p == '\t' || *p == '\r'))
        p++;
    return p == e || (p + 1 < e && p[0] == '/' && (p[1] == '/' || p[1] == '*'));
}

static int valid_include_name(const char *s, size_t n)
{
    if (n == 0 || n > 128 || s[0] == '.')
        return 0;
    for (size_t i = 0; i < n; i++)
        if (!(isalnum((unsigned char)s[i]) || s[i] == '_' || s[i] == '-' || s[i] == '.'))
            return 0;
    return 1;
}

/* ---- the loader ---- */

typedef struct loader {
    const char *dir;
    rt_shader_source *src;
    sbuf out;
    int stack[RT_SHADER_MAX_DEPTH]; /* file indices being included */
    int depth;
} loader;

static int find_file(const loader *L, const char *name)
{
    for (int i = 0; i < L->src->file_count; i++)
        if (strcmp(L->src->files[i], name) == 0)
            return i;
    return -1;
}

static bn_result add_file(loader *L, const char *name, size_t n, int *index, bn_error *err)
{
    if (L->src->file_count >= RT_SHADER_MAX_FILES)
        return bn_error_set(err, BN_ERR_INVALID, "more than %d shader files included", RT_SHADER_MAX_FILES);
    char *copy = malloc(n + 1);
    if (!copy)
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    memcpy(copy, name, n);
    copy[n] = '\0';
    *index = L->src->file_count;
    L->src->files[L->src->file_count++] = copy;
    return BN_OK;
}

static bn_result emit_defines(loader *L, const char *const *defines, int count, bn_error *err)
{
    for (int d = 0; d < count; d++) {
        const char *s = defines[d];
        if (!s)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "define %d is NULL", d);
        const char *eq = strchr(s, '=');
        size_t nlen = eq ? (size_t)(eq - s) : strlen(s);
        int ok = nlen > 0 && (isalpha((unsigned char)s[0]) || s[0] == '_');
        for (size_t i = 0; ok && i < nlen; i++)
            ok = isalnum((unsigned char)s[i]) || s[i] == '_';
        if (ok && nlen >= 3 && strncmp(s, "GL_", 3) == 0)
            ok = 0; /* reserved (GLSL 4.50, 3.3) */
        for (size_t i = 0; ok && i + 1 < nlen; i++)
            if (s[i] == '_' && s[i + 1] == '_')
                ok = 0; /* reserved */
        if (ok && eq && strpbrk(eq + 1, "\r\n\\"))
            ok = 0;
        if (!ok)
            return bn_error_set(err, BN_ERR_INVALID_ARG, "bad shader define \"%s\"", s);
        sb_put(&L->out, "#define ", 8);
        sb_put(&L->out, s, nlen);
        if (eq) {
            sb_put(&L->out, " ", 1);
            sb_put(&L->out, eq + 1, strlen(eq + 1));
        }
        sb_put(&L->out, "\n", 1);
    }
    return BN_OK;
}

/* The #line number of line `line` of file `index` (see rt_shader.h). */
static long line_number(int index, int line) { return (long)index * RT_SHADER_LINE_STRIDE + line; }

/* Append file `index` (its text in `text`), resolving includes. The entry
 * file (depth 0) also gets the defines after its #version line. */
static bn_result process(loader *L, int index, const char *text, const char *const *defines, int define_count,
                         bn_error *err);

static bn_result include_file(loader *L, int parent, int line, const char *name, size_t n, bn_error *err)
{
    const char *pname = L->src->files[parent];
    if (!valid_include_name(name, n))
        return bn_error_set(err, BN_ERR_INVALID, "%s:%d: #include \"%.*s\": a file name in the shader directory expected",
                            pname, line, (int)n, name);
    char tmp[129];
    memcpy(tmp, name, n);
    tmp[n] = '\0';
    int idx = find_file(L, tmp);
    if (idx >= 0) {
        for (int d = 0; d < L->depth; d++)
            if (L->stack[d] == idx) {
                char chain[BN_ERROR_MSG_MAX] = "";
                size_t used = 0;
                for (int k = d; k < L->depth && used < sizeof chain; k++)
                    used += (size_t)snprintf(chain + used, sizeof chain - used, "%s -> ", L->src->files[L->stack[k]]);
                return bn_error_set(err, BN_ERR_INVALID, "%s:%d: #include cycle: %s%s", pname, line, chain, tmp);
            }
        /* Already included once: keep the line count, skip the text. */
        sb_printf(&L->out, "// #include \"%s\" (already included)\n", tmp);
        return BN_OK;
    }
    if (L->depth >= RT_SHADER_MAX_DEPTH)
        return bn_error_set(err, BN_ERR_INVALID, "%s:%d: #include \"%s\": nested deeper than %d", pname, line, tmp,
                            RT_SHADER_MAX_DEPTH);
    char *text = NULL;
    bn_result r = read_file(L->dir, tmp, &text, err);
    if (r != BN_OK) {
        bn_error_prefix(err, "%s:%d: #include: ", pname, line);
        return r;
    }
    r = add_file(L, name, n, &idx, err);
    if (r == BN_OK) {
        sb_printf(&L->out, "#line %ld %d\n", line_number(idx, 1), idx);
        r = process(L, idx, text, NULL, 0, err);
    }
    free(text);
    if (r == BN_OK)
        sb_printf(&L->out, "#line %ld %d\n", line_number(parent, line + 1), parent);
    return r;
}

static bn_result process(loader *L, int index, const char *text, const char *const *defines, int define_count,
                         bn_error *err)
{
    const char *fname = L->src->files[index];
    L->stack[L->depth++] = index;
    int in_block = 0, line = 0, seen_version = 0;
    bn_result r = BN_OK;
    const char *s = text;
    while (*s && r == BN_OK) {
        const char *e = strchr(s, '\n');
        const char *next = e ? e + 1 : s + strlen(s);
        if (!e)
            e = next;
        if (++line >= RT_SHADER_LINE_STRIDE) {
            r = bn_error_set(err, BN_ERR_INVALID, "%s: more than %d lines", fname, RT_SHADER_LINE_STRIDE - 1);
            break;
        }
        size_t wlen = 0;
        const char *w = in_block ? NULL : directive(s, e, &wlen);
        if (w && wlen == 7 && strncmp(w, "version", 7) == 0) {
            if (index != 0) {
                r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: #version in an included file", fname, line);
                break;
            }
            sb_put(&L->out, s, (size_t)(e - s));
            sb_put(&L->out, "\n", 1);
            r = emit_defines(L, defines, define_count, err);
            sb_printf(&L->out, "#line %d 0\n", line + 1);
            seen_version = 1;
        } else if (w && wlen == 7 && strncmp(w, "include", 7) == 0) {
            const char *q = w + 7;
            while (q < e && (*q == ' ' || *q == '\t'))
                q++;
            const char *q2 = q < e && *q == '"' ? memchr(q + 1, '"', (size_t)(e - q - 1)) : NULL;
            if (!q2) {
                r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: #include \"file\" expected", fname, line);
                break;
            }
            if (index == 0 && !seen_version) {
                r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: #include before #version", fname, line);
                break;
            }
            r = include_file(L, index, line, q + 1, (size_t)(q2 - q - 1), err);
        } else {
            if (index == 0 && !seen_version && !is_blank_or_comment_line(s, e, in_block)) {
                r = bn_error_set(err, BN_ERR_INVALID, "%s:%d: the entry file must start with #version", fname, line);
                break;
            }
            sb_put(&L->out, s, (size_t)(e - s));
            sb_put(&L->out, "\n", 1);
        }
        in_block = comment_state_after(s, e, in_block);
        s = next;
    }
    if (r == BN_OK && index == 0 && !seen_version)
        r = bn_error_set(err, BN_ERR_INVALID, "%s: no #version line", fname);
    if (r == BN_OK && L->out.oom)
        r = bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "%s: out of memory", fname);
    L->depth--;
    return r;
}

void rt_shader_source_free(rt_shader_source *src)
{
    if (!src)
        return;
    free(src->text);
    for (int i = 0; i < src->file_count; i++)
        free(src->files[i]);
    memset(src, 0, sizeof *src);
}

bn_result rt_shader_load(const char *dir, const char *name, const char *const *defines, int define_count,
                         rt_shader_source *out, bn_error *err)
{
    if (!out)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "rt_shader_load: out is NULL");
    memset(out, 0, sizeof *out);
    if (!dir || !name || define_count < 0 || (define_count > 0 && !defines))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "rt_shader_load: bad arguments");
    if (!valid_include_name(name, strlen(name)))
        return bn_error_set(err, BN_ERR_INVALID_ARG, "%s: a file name in the shader directory expected", name);
    loader L = {dir, out, {0}, {0}, 0};
    char *text = NULL;
    int idx = 0;
    bn_result r = read_file(dir, name, &text, err);
    if (r == BN_OK)
        r = add_file(&L, name, strlen(name), &idx, err);
    if (r == BN_OK)
        r = process(&L, idx, text, defines, define_count, err);
    free(text);
    if (r != BN_OK) {
        free(L.out.p);
        rt_shader_source_free(out);
        return r;
    }
    out->text = L.out.p;
    out->length = L.out.n;
    return BN_OK;
}

/* ---- logs ---- */

/* Parse a decimal number at *p (advancing it); -1 when there is none. */
static long parse_num(const char **p)
{
    const char *s = *p;
    if (!isdigit((unsigned char)*s))
        return -1;
    long v = 0;
    while (isdigit((unsigned char)*s) && v < 100000000)
        v = v * 10 + (*s++ - '0');
    *p = s;
    return v;
}

size_t rt_shader_map_log(const rt_shader_source *src, const char *log, char *out, size_t cap)
{
    sbuf b = {0};
    const char *s = log ? log : "";
    while (*s) {
        const char *e = strchr(s, '\n');
        const char *next = e ? e + 1 : s + strlen(s);
        if (!e)
            e = next;
        /* Optional "ERROR: " / "WARNING: " prefix, then N:L or N(L). */
        const char *p = s;
        while (p < e && isalpha((unsigned char)*p))
            p++;
        if (!(p > s && p + 1 < e && p[0] == ':' && p[1] == ' '))
            p = s;
        else
            p += 2;
        const char *num = p;
        long n = parse_num(&p), line = -1;
        char sep = p < e ? *p : '\0';
        const char *rest = p;
        if (n >= 0 && (sep == ':' || sep == '(') && p + 1 < e) {
            rest = p + 1;
            line = parse_num(&rest);
        }
        /* the file from the line number when it carries one, else the source string */
        long file = line >= RT_SHADER_LINE_STRIDE ? line / RT_SHADER_LINE_STRIDE : n;
        if (line >= 0 && file < src->file_count) {
            char lbuf[32];
            snprintf(lbuf, sizeof lbuf, "%c%ld", sep, line % RT_SHADER_LINE_STRIDE);
            sb_put(&b, s, (size_t)(num - s));
            sb_put(&b, src->files[file], strlen(src->files[file]));
            sb_put(&b, lbuf, strlen(lbuf));
            sb_put(&b, rest, (size_t)(e - rest));
        } else {
            sb_put(&b, s, (size_t)(e - s));
        }
        if (*e == '\n')
            sb_put(&b, "\n", 1);
        s = next;
    }
    size_t need = b.n;
    if (out && cap) {
        size_t k = need < cap - 1 ? need : cap - 1;
        if (k)
            memcpy(out, b.p, k);
        out[k] = '\0';
    }
    free(b.p);
    return need;
}

/* The first log line that reports an error (else the first line), into err. */
static void first_error_line(const char *mapped, char *line, size_t cap)
{
    const char *pick = NULL, *s = mapped;
    while (*s && !pick) {
        const char *e = strchr(s, '\n');
        if (!e)
            e = s + strlen(s);
        for (const char *p = s; p + 5 <= e; p++)
            if (strncmp(p, "error", 5) == 0 || strncmp(p, "ERROR", 5) == 0) {
                pick = s;
                break;
            }
        s = *e ? e + 1 : e;
    }
    if (!pick)
        pick = mapped;
    size_t n = strcspn(pick, "\n");
    if (n >= cap)
        n = cap - 1;
    memcpy(line, pick, n);
    line[n] = '\0';
}

static const char *stage_name(GLenum stage)
{
    switch (stage) {
    case GL_VERTEX_SHADER: return "vertex";
    case GL_FRAGMENT_SHADER: return "fragment";
    case GL_COMPUTE_SHADER: return "compute";
    case GL_GEOMETRY_SHADER: return "geometry";
    default: return "shader";
    }
}

bn_result rt_shader_compile(const bn_gl *gl, GLenum stage, const rt_shader_source *src, GLuint *shader, char *log,
                            size_t log_cap, bn_error *err)
{
    if (!shader)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "rt_shader_compile: shader is NULL");
    *shader = 0;
    if (!gl || !src || !src->text || src->file_count < 1)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "rt_shader_compile: bad arguments");
    if (log && log_cap)
        log[0] = '\0';
    const char *name = src->files[0];
    GLuint sh = gl->CreateShader(stage);
    if (!sh)
        return bn_error_set(err, BN_ERR_INTERNAL, "%s: glCreateShader(%s) failed", name, stage_name(stage));
    const GLchar *text = src->text;
    GLint len = (GLint)src->length;
    gl->ShaderSource(sh, 1, &text, &len);
    gl->CompileShader(sh);
    GLint ok = 0, log_len = 0;
    gl->GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    gl->GetShaderiv(sh, GL_INFO_LOG_LENGTH, &log_len);
    char *raw = NULL, *mapped = NULL;
    if (log_len > 1 && (raw = malloc((size_t)log_len + 1)) != NULL) {
        gl->GetShaderInfoLog(sh, log_len, NULL, raw);
        raw[log_len] = '\0';
        size_t need = rt_shader_map_log(src, raw, NULL, 0);
        if ((mapped = malloc(need + 1)) != NULL)
            rt_shader_map_log(src, raw, mapped, need + 1);
    }
    if (log && log_cap && mapped)
        snprintf(log, log_cap, "%s", mapped);
    bn_result r = BN_OK;
    if (!ok) {
        char line[BN_ERROR_MSG_MAX];
        first_error_line(mapped ? mapped : (raw ? raw : "(no log)"), line, sizeof line);
        r = bn_error_set(err, BN_ERR_PARSE, "%s: %s compile: %s", name, stage_name(stage), line);
        gl->DeleteShader(sh);
        sh = 0;
    }
    free(raw);
    free(mapped);
    *shader = sh;
    return r;
}

bn_result rt_program_create(bn_rt_context *ctx, const rt_program_desc *desc, GLuint *program, bn_error *err)
{
    if (!program)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "rt_program_create: program is NULL");
    *program = 0;
    if (!ctx || !desc || !desc->vert || !desc->frag)
        return bn_error_set(err, BN_ERR_INVALID_ARG, "rt_program_create: bad arguments");
    const bn_gl *gl = bn_rt_gl(ctx);
    const char *dir = bn_rt_shader_dir(ctx);
    const char *files[2] = {desc->vert, desc->frag};
    const GLenum stages[2] = {GL_VERTEX_SHADER, GL_FRAGMENT_SHADER};
    GLuint sh[2] = {0, 0};
    bn_result r = BN_OK;
    for (int i = 0; i < 2 && r == BN_OK; i++) {
        rt_shader_source src;
        r = rt_shader_load(dir, files[i], desc->defines, desc->define_count, &src, err);
        if (r == BN_OK)
            r = rt_shader_compile(gl, stages[i], &src, &sh[i], desc->log, desc->log_cap, err);
        rt_shader_source_free(&src);
    }
    GLuint prog = 0;
    if (r == BN_OK) {
        prog = gl->CreateProgram();
        gl->AttachShader(prog, sh[0]);
        gl->AttachShader(prog, sh[1]);
        gl->LinkProgram(prog);
        gl->DetachShader(prog, sh[0]);
        gl->DetachShader(prog, sh[1]);
        GLint ok = 0, log_len = 0;
        gl->GetProgramiv(prog, GL_LINK_STATUS, &ok);
        if (!ok) {
            char text[BN_ERROR_MSG_MAX] = "(no log)";
            gl->GetProgramiv(prog, GL_INFO_LOG_LENGTH, &log_len);
            if (log_len > 1)
                gl->GetProgramInfoLog(prog, (GLsizei)sizeof text, NULL, text);
            if (desc->log && desc->log_cap)
                snprintf(desc->log, desc->log_cap, "%s", text);
            char line[BN_ERROR_MSG_MAX];
            first_error_line(text, line, sizeof line);
            r = bn_error_set(err, BN_ERR_INVALID, "%s + %s: link: %s", desc->vert, desc->frag, line);
            gl->DeleteProgram(prog);
            prog = 0;
        } else if (desc->label) {
            /* a label of GL_MAX_LABEL_LENGTH characters or more is GL_INVALID_VALUE
             * (a draw with many defines has one): cut it to what GL takes */
            GLint max_len = 0;
            gl->GetIntegerv(GL_MAX_LABEL_LENGTH, &max_len);
            size_t len = strlen(desc->label);
            if (max_len > 0 && len >= (size_t)max_len)
                len = (size_t)max_len - 1;
            gl->ObjectLabel(GL_PROGRAM, prog, (GLsizei)len, desc->label);
        }
    }
    for (int i = 0; i < 2; i++)
        if (sh[i])
            gl->DeleteShader(sh[i]);
    if (r == BN_OK)
        r = rt_gl_check(gl, desc->frag, err);
    if (r != BN_OK && prog) {
        gl->DeleteProgram(prog);
        prog = 0;
    }
    *program = prog;
    return r;
}
