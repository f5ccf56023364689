/* bn_json.c: strict JSON reader, builder and writer. */
#include "bn/bn_json.h"

#include <errno.h>
#include <float.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bn/bn_checked.h"

/* ---- numbers ---- */

int bn_parse_double_c(const char *s, size_t n, double *out, int *overflow)
{
    char tmp[128];
    if (overflow)
        *overflow = 0;
    if (n == 0 || n >= sizeof tmp)
        return 0;
    memcpy(tmp, s, n);
    tmp[n] = '\0';
    const char *dp = localeconv()->decimal_point;
    if (dp && dp[0] && dp[0] != '.') {
        char *dot = strchr(tmp, '.');
        if (dot)
            *dot = dp[0];
    }
    errno = 0;
    char *e;
    double v = strtod(tmp, &e);
    if (*e != '\0')
        return 0;
    if (errno == ERANGE && fabs(v) > 1.0 && overflow)
        *overflow = 1;
    *out = v;
    return 1;
}

/* ---- reader ---- */

typedef struct parser {
    const char *p, *end, *start;
    const char *name;
    int line;
    const char *line_start;
    bn_error *err;
    bn_result fail;
} parser;

static int col_of(const parser *ps, const char *at) { return (int)(at - ps->line_start) + 1; }

static bn_json *fail_at(parser *ps, const char *at, bn_result code, const char *msg)
{
    if (ps->fail == BN_OK) {
        ps->fail = code;
        bn_error_set(ps->err, code, "%s:%d:%d: %s", ps->name ? ps->name : "json", ps->line, col_of(ps, at), msg);
    }
    return NULL;
}

static void skip_ws(parser *ps)
{
    while (ps->p < ps->end) {
        char c = *ps->p;
        if (c == '\n') {
            ps->line++;
            ps->p++;
            ps->line_start = ps->p;
        } else if (c == ' ' || c == '\t' || c == '\r') {
            ps->p++;
        } else {
            break;
        }
    }
}

static bn_json *new_value(parser *ps, bn_json_type t)
{
    bn_json *v = calloc(1, sizeof *v);
    if (!v)
        return fail_at(ps, ps->p, BN_ERR_OUT_OF_MEMORY, "out of memory");
    v->type = t;
    v->line = ps->line;
    v->col = col_of(ps, ps->p);
    return v;
}

static int grow(bn_json *v, int with_keys)
{
    if (v->count < v->cap)
        return 1;
    size_t nc = v->cap ? v->cap * 2 : 4;
    bn_json **ni = bn_realloc_array(v->items, nc, sizeof *ni);
    if (!ni)
        return 0;
    v->items = ni;
    if (with_keys) {
        char **nk = bn_realloc_array(v->keys, nc, sizeof *nk);
        if (!nk)
            return 0;
        v->keys = nk;
    }
    v->cap = nc;
    return 1;
}

static int hex4(const char *s, unsigned *out)
{
    unsigned v = 0;
    for (int i = 0; i < 4; i++) {
        char c = s[i];
        v <<= 4;
        if (c >= '0' && c <= '9')
            v |= (unsigned)(c - '0');
        else if (c >= 'a' && c <= 'f')
            v |= (unsigned)(c - 'a' + 10);
        else if (c >= 'A' && c <= 'F')
            v |= (unsigned)(c - 'A' + 10);
        else
            return 0;
    }
    *out = v;
    return 1;
}

static size_t put_utf8(char *o, unsigned cp)
{
    if (cp < 0x80) {
        o[0] = (char)cp;
        return 1;
    }
    if (cp < 0x800) {
        o[0] = (char)(0xC0 | (cp >> 6));
        o[1] = (char)(0x80 | (cp & 0x3F));
        return 2;
    }
    if (cp < 0x10000) {
        o[0] = (char)(0xE0 | (cp >> 12));
        o[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
        o[2] = (char)(0x80 | (cp & 0x3F));
        return 3;
    }
    o[0] = (char)(0xF0 | (cp >> 18));
    o[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
    o[2] = (char)(0x80 | ((cp >> 6) & 0x3F));
    o[3] = (char)(0x80 | (cp & 0x3F));
    return 4;
}

/* Length of a valid UTF-8 sequence at s (max n bytes), or 0. */
static size_t utf8_len(const unsigned char *s, size_t n)
{
    unsigned c = s[0];
    size_t len;
    unsigned cp;
    if (c < 0x80)
        return 1;
    if (c >= 0xC2 && c <= 0xDF) { len = 2; cp = c & 0x1F; }
    else if (c >= 0xE0 && c <= 0xEF) { len = 3; cp = c & 0x0F; }
    else if (c >= 0xF0 && c <= 0xF4) { len = 4; cp = c & 0x07; }
    else return 0;
    if (len > n)
        return 0;
    for (size_t i = 1; i < len; i++) {
        if ((s[i] & 0xC0) != 0x80)
            return 0;
        cp = (cp << 6) | (s[i] & 0x3F);
    }
    if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
        return 0;
    return len;
}

/* Parse a string at ps->p (which is '"'); returns a malloc'd buffer. */
static char *parse_string_raw(parser *ps, size_t *out_len)
{
    const char *q = ps->p + 1;
    /* the decoded string is never longer than the source */
    const char *scan = q;
    while (scan < ps->end && *scan != '"') {
        if (*scan == '\\')
            scan++;
        scan++;
    }
    if (scan >= ps->end) {
        fail_at(ps, ps->p, BN_ERR_PARSE, "unterminated string");
        return NULL;
    }
    size_t cap = (size_t)(scan - q) + 1;
    char *o = malloc(cap);
    if (!o) {
        fail_at(ps, ps->p, BN_ERR_OUT_OF_MEMORY, "out of memory");
        return NULL;
    }
    size_t n = 0;
    while (q < ps->end && *q != '"') {
        unsigned char c = (unsigned char)*q;
        if (c < 0x20) {
            free(o);
            fail_at(ps, q, BN_ERR_PARSE, "control character in string");
            return NULL;
        }
        if (c == '\\') {
            q++;
            if (q >= ps->end)
                break;
            char e = *q;
            switch (e) {
            case '"': o[n++] = '"'; q++; break;
            case '\\': o[n++] = '\\'; q++; break;
            case '/': o[n++] = '/'; q++; break;
            case 'b': o[n++] = '\b'; q++; break;
            case 'f': o[n++] = '\f'; q++; break;
            case 'n': o[n++] = '\n'; q++; break;
            case 'r': o[n++] = '\r'; q++; break;
            case 't': o[n++] = '\t'; q++; break;
            case 'u': {
                unsigned cp;
                if (ps->end - q < 5 || !hex4(q + 1, &cp)) {
                    free(o);
                    fail_at(ps, q - 1, BN_ERR_PARSE, "bad \\u escape");
                    return NULL;
                }
                q += 5;
                if (cp >= 0xD800 && cp <= 0xDBFF) {
                    unsigned lo;
                    if (ps->end - q < 6 || q[0] != '\\' || q[1] != 'u' || !hex4(q + 2, &lo) || lo < 0xDC00 || lo > 0xDFFF) {
                        free(o);
                        fail_at(ps, q, BN_ERR_PARSE, "unpaired UTF-16 surrogate");
                        return NULL;
                    }
                    q += 6;
                    cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
                    free(o);
                    fail_at(ps, q - 6, BN_ERR_PARSE, "unpaired UTF-16 surrogate");
                    return NULL;
                }
                /* a \u escape is 6 source bytes (12 for a pair); UTF-8 needs at most 4 */
                n += put_utf8(o + n, cp);
                break;
            }
            default:
                free(o);
                fail_at(ps, q - 1, BN_ERR_PARSE, "bad escape in string");
                return NULL;
            }
        } else {
            size_t l = utf8_len((const unsigned char *)q, (size_t)(ps->end - q));
            if (!l) {
                free(o);
                fail_at(ps, q, BN_ERR_PARSE, "invalid UTF-8 in string");
                return NULL;
            }
            memcpy(o + n, q, l);
            n += l;
            q += l;
        }
    }
    if (q >= ps->end) {
        free(o);
        fail_at(ps, ps->p, BN_ERR_PARSE, "unterminated string");
        return NULL;
    }
    o[n] = '\0';
    *out_len = n;
    ps->p = q + 1;
    return o;
}

static bn_json *parse_value(parser *ps, int depth);

static bn_json *parse_number(parser *ps)
{
    const char *s = ps->p, *q = s;
    if (q < ps->end && *q == '-')
        q++;
    if (q >= ps->end || !(*q >= '0' && *q <= '9'))
        return fail_at(ps, s, BN_ERR_PARSE, "invalid number");
    if (*q == '0') {
        q++;
    } else {
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    int integer = 1;
    if (q < ps->end && *q == '.') {
        integer = 0;
        q++;
        if (q >= ps->end || !(*q >= '0' && *q <= '9'))
            return fail_at(ps, s, BN_ERR_PARSE, "invalid number");
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    if (q < ps->end && (*q == 'e' || *q == 'E')) {
        integer = 0;
        q++;
        if (q < ps->end && (*q == '+' || *q == '-'))
            q++;
        if (q >= ps->end || !(*q >= '0' && *q <= '9'))
            return fail_at(ps, s, BN_ERR_PARSE, "invalid number");
        while (q < ps->end && *q >= '0' && *q <= '9')
            q++;
    }
    bn_json *v = new_value(ps, BN_JSON_NUMBER);
    if (!v)
        return NULL;
    int overflow = 0;
    if ((size_t)(q - s) >= 128) {
        /* very long literal: parse a bounded copy of its leading digits is not exact;
         * treat as an overflow only when it has an exponent/too many digits */
        v->number = s[0] == '-' ? -HUGE_VAL : HUGE_VAL;
        overflow = 1;
    } else if (!bn_parse_double_c(s, (size_t)(q - s), &v->number, &overflow)) {
        free(v);
        return fail_at(ps, s, BN_ERR_PARSE, "invalid number");
    }
    v->non_finite = overflow || !isfinite(v->number);
    v->is_integer = integer;
    ps->p = q;
    return v;
}

static int match_word(parser *ps, const char *w)
{
    size_t n = strlen(w);
    if ((size_t)(ps->end - ps->p) >= n && memcmp(ps->p, w, n) == 0) {
        ps->p += n;
        return 1;
    }
    return 0;
}

typedef struct member_ref {
    const char *key;
    size_t index;
} member_ref;

/* qsort order of members by name, then position (the first of equal names first). */
static int cmp_member(const void *a, const void *b)
{
    const member_ref *x = a, *y = b;
    int c = strcmp(x->key, y->key);
    return c ? c : (x->index < y->index ? -1 : x->index > y->index);
}

/* Flag every member whose name an earlier member of the object has
 * (docs/conventions.md §4: a duplicate name is an error for every command).
 * Small objects compare pairwise; large ones sort (n log n). */
static int mark_duplicates(bn_json *obj)
{
    size_t n = obj->count;
    if (n <= 16) {
        for (size_t i = 1; i < n; i++)
            for (size_t j = 0; j < i; j++)
                if (strcmp(obj->keys[i], obj->keys[j]) == 0) {
                    obj->items[i]->duplicate = 1;
                    break;
                }
        return 1;
    }
    member_ref *ix = malloc(n * sizeof *ix);
    if (!ix)
        return 0;
    for (size_t i = 0; i < n; i++) {
        ix[i].key = obj->keys[i];
        ix[i].index = i;
    }
    qsort(ix, n, sizeof *ix, cmp_member);
    for (size_t k = 1; k < n; k++)
        if (strcmp(ix[k].key, ix[k - 1].key) == 0)
            obj->items[ix[k].index]->duplicate = 1;
    free(ix);
    return 1;
}

static bn_json *parse_container(parser *ps, int depth, int is_object)
{
    bn_json *v = new_value(ps, is_object ? BN_JSON_OBJECT : BN_JSON_ARRAY);
    if (!v)
        return NULL;
    ps->p++; /* [ or { */
    skip_ws(ps);
    char close = is_object ? '}' : ']';
    if (ps->p < ps->end && *ps->p == close) {
        ps->p++;
        return v;
    }
    for (;;) {
        skip_ws(ps);
        char *key = NULL;
        if (is_object) {
            if (ps->p >= ps->end || *ps->p != '"') {
                bn_json_free(v);
                return fail_at(ps, ps->p, BN_ERR_PARSE, "expected a member name (string)");
            }
            size_t kl;
            const char *key_at = ps->p;
            key = parse_string_raw(ps, &kl);
            if (!key) {
                bn_json_free(v);
                return NULL;
            }
            if (strlen(key) != kl) {
                free(key);
                bn_json_free(v);
                return fail_at(ps, key_at, BN_ERR_PARSE, "a member name holds U+0000");
            }
            skip_ws(ps);
            if (ps->p >= ps->end || *ps->p != ':') {
                free(key);
                bn_json_free(v);
                return fail_at(ps, ps->p, BN_ERR_PARSE, "expected ':'");
            }
            ps->p++;
            skip_ws(ps);
        }
        bn_json *item = parse_value(ps, depth + 1);
        if (!item) {
            free(key);
            bn_json_free(v);
            return NULL;
        }
        if (!grow(v, is_object)) {
            free(key);
            bn_json_free(item);
            bn_json_free(v);
            return fail_at(ps, ps->p, BN_ERR_OUT_OF_MEMORY, "out of memory");
        }
        item->parent = v;
        if (is_object)
            v->keys[v->count] = key;
        v->items[v->count++] = item;
        skip_ws(ps);
        if (ps->p < ps->end && *ps->p == ',') {
            ps->p++;
            continue;
        }
        if (ps->p < ps->end && *ps->p == close) {
            ps->p++;
            if (is_object && !mark_duplicates(v)) {
                bn_json_free(v);
                return fail_at(ps, ps->p, BN_ERR_OUT_OF_MEMORY, "out of memory");
            }
            return v;
        }
        bn_json_free(v);
        return fail_at(ps, ps->p, BN_ERR_PARSE, is_object ? "expected ',' or '}'" : "expected ',' or ']'");
    }
}

static bn_json *parse_value(parser *ps, int depth)
{
    if (depth > BN_JSON_MAX_DEPTH)
        return fail_at(ps, ps->p, BN_ERR_PARSE, "nesting too deep");
    skip_ws(ps);
    if (ps->p >= ps->end)
        return fail_at(ps, ps->p, BN_ERR_PARSE, "unexpected end of input");
    char c = *ps->p;
    if (c == '{' || c == '[')
        return parse_container(ps, depth, c == '{');
    if (c == '"') {
        bn_json *v = new_value(ps, BN_JSON_STRING);
        if (!v)
            return NULL;
        v->string = parse_string_raw(ps, &v->string_len);
        if (!v->string) {
            free(v);
            return NULL;
        }
        return v;
    }
    if (c == '-' || (c >= '0' && c <= '9'))
        return parse_number(ps);
    bn_json *v;
    if (c == 't' || c == 'f' || c == 'n') {
        if (!(v = new_value(ps, BN_JSON_BOOL)))
            return NULL;
        if (match_word(ps, "true")) {
            v->boolean = 1;
            return v;
        }
        if (match_word(ps, "false"))
            return v;
        if (match_word(ps, "null")) {
            v->type = BN_JSON_NULL;
            return v;
        }
        free(v);
    }
    return fail_at(ps, ps->p, BN_ERR_PARSE, "unexpected character");
}

bn_result bn_json_parse(const char *text, size_t len, const char *name, bn_json **out, bn_error *err)
{
    *out = NULL;
    parser ps = {text, text + len, text, name, 1, text, err, BN_OK};
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB && (unsigned char)text[2] == 0xBF) {
        fail_at(&ps, text, BN_ERR_PARSE, "byte order mark (glTF JSON must be UTF-8 without one)");
        return ps.fail;
    }
    bn_json *v = parse_value(&ps, 0);
    if (!v)
        return ps.fail ? ps.fail : BN_ERR_PARSE;
    skip_ws(&ps);
    if (ps.p != ps.end) {
        bn_json_free(v);
        fail_at(&ps, ps.p, BN_ERR_PARSE, "text after the JSON value");
        return ps.fail;
    }
    *out = v;
    return BN_OK;
}

void bn_json_free(bn_json *v)
{
    if (!v)
        return;
    for (size_t i = 0; i < v->count; i++) {
        bn_json_free(v->items[i]);
        if (v->keys)
            free(v->keys[i]);
    }
    free(v->items);
    free(v->keys);
    free(v->string);
    free(v);
}

/* ---- access ---- */

const bn_json *bn_json_get(const bn_json *obj, const char *key)
{
    if (!obj || obj->type != BN_JSON_OBJECT)
        return NULL;
    for (size_t i = 0; i < obj->count; i++)
        if (strcmp(obj->keys[i], key) == 0)
            return obj->items[i];
    return NULL;
}

const bn_json *bn_json_at(const bn_json *arr, size_t i)
{
    if (!arr || (arr->type != BN_JSON_ARRAY && arr->type != BN_JSON_OBJECT) || i >= arr->count)
        return NULL;
    return arr->items[i];
}

size_t bn_json_count(const bn_json *v)
{
    return (v && (v->type == BN_JSON_ARRAY || v->type == BN_JSON_OBJECT)) ? v->count : 0;
}

const char *bn_json_key(const bn_json *obj, size_t i)
{
    return (obj && obj->type == BN_JSON_OBJECT && i < obj->count) ? obj->keys[i] : NULL;
}

int bn_json_is(const bn_json *v, bn_json_type t) { return v && v->type == t; }

double bn_json_number_or(const bn_json *v, double def)
{
    return (v && v->type == BN_JSON_NUMBER) ? v->number : def;
}

const char *bn_json_string(const bn_json *v) { return (v && v->type == BN_JSON_STRING) ? v->string : NULL; }

void bn_json_pointer(const bn_json *v, char *out, size_t cap)
{
    /* collect the path from v up to the root, then print it root first */
    const bn_json *chain[BN_JSON_MAX_DEPTH + 2];
    int n = 0;
    for (const bn_json *p = v; p && p->parent && n < BN_JSON_MAX_DEPTH + 1; p = p->parent)
        chain[n++] = p;
    size_t w = 0;
    if (cap)
        out[0] = '\0';
    for (int i = n - 1; i >= 0; i--) {
        const bn_json *c = chain[i], *par = c->parent;
        size_t idx = 0;
        while (idx < par->count && par->items[idx] != c)
            idx++;
        char seg[256];
        if (par->type == BN_JSON_ARRAY) {
            snprintf(seg, sizeof seg, "%zu", idx);
        } else {
            const char *k = par->keys[idx];
            size_t s = 0;
            for (; *k && s + 3 < sizeof seg; k++) {
                if (*k == '~') { seg[s++] = '~'; seg[s++] = '0'; }
                else if (*k == '/') { seg[s++] = '~'; seg[s++] = '1'; }
                else seg[s++] = *k;
            }
            seg[s] = '\0';
        }
        int r = snprintf(out + w, cap > w ? cap - w : 0, "/%s", seg);
        if (r < 0 || w + (size_t)r >= cap)
            return;
        w += (size_t)r;
    }
}

/* ---- builders ---- */

bn_json *bn_json_new(bn_json_type t)
{
    bn_json *v = calloc(1, sizeof *v);
    if (v)
        v->type = t;
    return v;
}

bn_json *bn_json_new_number(double x)
{
    bn_json *v = bn_json_new(BN_JSON_NUMBER);
    if (v) {
        v->number = x;
        v->non_finite = !isfinite(x);
        v->is_integer = isfinite(x) && x == floor(x) && fabs(x) <= 9007199254740992.0;
    }
    return v;
}

bn_json *bn_json_new_string(const char *s)
{
    bn_json *v = bn_json_new(BN_JSON_STRING);
    if (!v)
        return NULL;
    size_t n = strlen(s);
    v->string = malloc(n + 1);
    if (!v->string) {
        free(v);
        return NULL;
    }
    memcpy(v->string, s, n + 1);
    v->string_len = n;
    return v;
}

bn_json *bn_json_new_bool(int b)
{
    bn_json *v = bn_json_new(BN_JSON_BOOL);
    if (v)
        v->boolean = b != 0;
    return v;
}

int bn_json_set(bn_json *obj, const char *key, bn_json *val)
{
    if (!obj || obj->type != BN_JSON_OBJECT || !val) {
        bn_json_free(val);
        return 0;
    }
    size_t kl = strlen(key);
    char *k = malloc(kl + 1);
    if (!k || !grow(obj, 1)) {
        free(k);
        bn_json_free(val);
        return 0;
    }
    memcpy(k, key, kl + 1);
    val->parent = obj;
    obj->keys[obj->count] = k;
    obj->items[obj->count++] = val;
    return 1;
}

int bn_json_push(bn_json *arr, bn_json *val)
{
    if (!arr || arr->type != BN_JSON_ARRAY || !val || !grow(arr, 0)) {
        bn_json_free(val);
        return 0;
    }
    val->parent = arr;
    arr->items[arr->count++] = val;
    return 1;
}

bn_json *bn_json_new_numbers(const double *x, size_t n)
{
    bn_json *a = bn_json_new(BN_JSON_ARRAY);
    for (size_t i = 0; a && i < n; i++)
        if (!bn_json_push(a, bn_json_new_number(x[i]))) {
            bn_json_free(a);
            return NULL;
        }
    return a;
}

bn_json *bn_json_clone(const bn_json *v)
{
    if (!v)
        return NULL;
    bn_json *c = bn_json_new(v->type);
    if (!c)
        return NULL;
    c->line = v->line;
    c->col = v->col;
    c->boolean = v->boolean;
    c->number = v->number;
    c->is_integer = v->is_integer;
    c->non_finite = v->non_finite;
    if (v->type == BN_JSON_STRING) {
        c->string = malloc(v->string_len + 1);
        if (!c->string) {
            free(c);
            return NULL;
        }
        memcpy(c->string, v->string, v->string_len + 1);
        c->string_len = v->string_len;
    }
    for (size_t i = 0; i < v->count; i++) {
        bn_json *item = bn_json_clone(v->items[i]);
        int ok = v->type == BN_JSON_OBJECT ? bn_json_set(c, v->keys[i], item) : bn_json_push(c, item);
        if (!ok) {
            bn_json_free(c);
            return NULL;
        }
    }
    return c;
}

/* ---- writer ---- */

typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom;
} sbuf;

static void sb_put(sbuf *b, const char *s, size_t n)
{
    if (b->oom)
        return;
    if (b->n + n + 1 > b->cap) {
        size_t nc = b->cap ? b->cap : 256;
        while (nc < b->n + n + 1) {
            if (nc > SIZE_MAX / 2) {
                b->oom = 1;
                return;
            }
            nc *= 2;
        }
        char *np = realloc(b->p, nc);
        if (!np) {
            b->oom = 1;
            return;
        }
        b->p = np;
        b->cap = nc;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

static void sb_str(sbuf *b, const char *s) { sb_put(b, s, strlen(s)); }

static void write_string(sbuf *b, const char *s, size_t n)
{
    sb_put(b, "\"", 1);
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        char e[8];
        if (c == '"' || c == '\\') {
            e[0] = '\\';
            e[1] = (char)c;
            sb_put(b, e, 2);
        } else if (c < 0x20) {
            snprintf(e, sizeof e, "\\u%04x", c);
            sb_put(b, e, 6);
        } else {
            sb_put(b, (const char *)&s[i], 1);
        }
    }
    sb_put(b, "\"", 1);
}

static void format_number(double x, char *out, size_t cap)
{
    if (x == floor(x) && fabs(x) <= 9007199254740992.0)
        snprintf(out, cap, "%.0f", x);
    else
        snprintf(out, cap, "%.9g", x);
    const char *dp = localeconv()->decimal_point;
    if (dp && dp[0] && dp[0] != '.')
        for (char *p = out; *p; p++)
            if (*p == dp[0])
                *p = '.';
    if (strcmp(out, "-0") == 0)
        snprintf(out, cap, "0");
}

static int write_value(sbuf *b, const bn_json *v, int indent, int level, bn_error *err)
{
    char tmp[64];
    switch (v->type) {
    case BN_JSON_NULL: sb_str(b, "null"); return 1;
    case BN_JSON_BOOL: sb_str(b, v->boolean ? "true" : "false"); return 1;
    case BN_JSON_NUMBER:
        if (!isfinite(v->number)) {
            char ptr[512];
            bn_json_pointer(v, ptr, sizeof ptr);
            bn_error_set(err, BN_ERR_INVALID, "refusing to write a non-finite number at %s", ptr[0] ? ptr : "/");
            return 0;
        }
        format_number(v->number, tmp, sizeof tmp);
        sb_str(b, tmp);
        return 1;
    case BN_JSON_STRING: write_string(b, v->string, v->string_len); return 1;
    case BN_JSON_ARRAY:
    case BN_JSON_OBJECT: {
        int obj = v->type == BN_JSON_OBJECT;
        sb_str(b, obj ? "{" : "[");
        for (size_t i = 0; i < v->count; i++) {
            if (i)
                sb_str(b, ",");
            if (indent) {
                sb_str(b, "\n");
                for (int s = 0; s < indent * (level + 1); s++)
                    sb_str(b, " ");
            }
            if (obj) {
                write_string(b, v->keys[i], strlen(v->keys[i]));
                sb_str(b, indent ? ": " : ":");
            }
            if (!write_value(b, v->items[i], indent, level + 1, err))
                return 0;
        }
        if (indent && v->count) {
            sb_str(b, "\n");
            for (int s = 0; s < indent * level; s++)
                sb_str(b, " ");
        }
        sb_str(b, obj ? "}" : "]");
        return 1;
    }
    }
    return 1;
}

bn_result bn_json_write(const bn_json *v, int indent, char **out, size_t *len, bn_error *err)
{
    *out = NULL;
    if (len)
        *len = 0;
    sbuf b = {0};
    if (!write_value(&b, v, indent, 0, err)) {
        free(b.p);
        return BN_ERR_INVALID;
    }
    if (b.oom || !b.p) {
        free(b.p);
        return bn_error_set(err, BN_ERR_OUT_OF_MEMORY, "out of memory");
    }
    *out = b.p;
    if (len)
        *len = b.n;
    return BN_OK;
}
