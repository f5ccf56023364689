/* make_fastmath_tables.c: computes the tables and polynomial coefficients of
 * core/include/bn/bn_fastmath.h (the float log2/exp2 of the Lazanyi float
 * form) and prints them as the C block that header embeds between its
 * "BEGIN generated" / "END generated" lines. A developer tool, not run by
 * ctest: run it after changing a design constant below and paste its output.
 *
 *   build/<dir>/tests/tools/make_fastmath_tables > block.txt
 *
 * Design (see bn_fastmath.h for how the tables are used):
 *   exp2: 2^(k/64) = 2^(k >> 6) T[k & 63], T[j] = 2^(j/64) rounded to float;
 *         2^(f/64) for f in [-1/2, 1/2] by 1 + f (c1 + f c2), minimax in the
 *         relative error (Remez exchange below, long double).
 *   log2: m in [OFF, 2 OFF), OFF = 1/sqrt(2) rounded to float, s = (m - 1)/(m + 1),
 *         log2 m = s (S1 + z (S2 + z (S3 + z S4))), z = s^2, minimax in the
 *         relative error over the range of z (the series of atanh: no table).
 * Prints, as comments, the minimax error of each polynomial in exact
 * arithmetic and with its coefficients rounded to float (measured on a dense
 * grid in long double); tests/unit/unit_fresnel.c measures the float functions.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define OFF 0x3f3504f3u /* 1/sqrt(2) rounded to float */
#define NEXP 64

typedef long double ld;

static float bitsf(uint32_t u)
{
    float x;
    memcpy(&x, &u, 4);
    return x;
}

/* ---- Remez exchange for  min max_x |w(x) (g(x) - sum_k c_k phi_k(x))| ---- */
typedef struct problem {
    ld (*g)(ld x);
    ld (*w)(ld x);
    ld (*phi)(int k, ld x);
    int n; /* number of coefficients */
    ld a, b;
} problem;

static ld err_at(const problem *p, const ld *c, ld x)
{
    ld s = 0;
    for (int k = 0; k < p->n; k++)
        s += c[k] * p->phi(k, x);
    return p->w(x) * (p->g(x) - s);
}

/* Gaussian elimination with partial pivoting, m x m (m <= 8). */
static int solve(int m, ld A[8][9])
{
    for (int col = 0; col < m; col++) {
        int piv = col;
        for (int r = col + 1; r < m; r++)
            if (fabsl(A[r][col]) > fabsl(A[piv][col]))
                piv = r;
        if (A[piv][col] == 0)
            return -1;
        for (int j = 0; j <= m; j++) {
            ld t = A[col][j];
            A[col][j] = A[piv][j];
            A[piv][j] = t;
        }
        for (int r = 0; r < m; r++) {
            if (r == col)
                continue;
            ld f = A[r][col] / A[col][col];
            for (int j = col; j <= m; j++)
                A[r][j] -= f * A[col][j];
        }
    }
    for (int r = 0; r < m; r++)
        A[r][m] /= A[r][r];
    return 0;
}

enum { GRID = 20000 };

/* Max |error| on a dense grid. */
static ld max_err(const problem *p, const ld *c)
{
    ld mx = 0;
    for (int i = 0; i <= GRID; i++) {
        ld x = p->a + (p->b - p->a) * i / GRID;
        ld e = fabsl(err_at(p, c, x));
        if (e > mx)
            mx = e;
    }
    return mx;
}

static void remez(const problem *p, ld *c)
{
    int m = p->n + 1; /* reference points */
    ld xs[8];
    for (int i = 0; i < m; i++) /* Chebyshev-like start, shifted off the centre */
        xs[i] = (p->a + p->b) / 2 - (p->b - p->a) / 2 * cosl(3.14159265358979323846L * (i + 0.37L) / m);
    static ld gx[GRID + 1], ge[GRID + 1];
    for (int it = 0; it < 40; it++) {
        ld A[8][9];
        for (int i = 0; i < m; i++) {
            for (int k = 0; k < p->n; k++)
                A[i][k] = p->phi(k, xs[i]);
            A[i][p->n] = ((i & 1) ? -1.0L : 1.0L) / p->w(xs[i]);
            A[i][m] = p->g(xs[i]);
        }
        if (solve(m, A) != 0)
            break;
        for (int k = 0; k < p->n; k++)
            c[k] = A[k][m];
        /* new reference: the extremum of |error| in each run of one sign */
        for (int i = 0; i <= GRID; i++) {
            gx[i] = p->a + (p->b - p->a) * i / GRID;
            ge[i] = err_at(p, c, gx[i]);
        }
        ld cand[64];
        int nc = 0, best = 0;
        for (int i = 1; i <= GRID + 1; i++) {
            if (i == GRID + 1 || (ge[i] > 0) != (ge[best] > 0)) {
                if (nc < 64)
                    cand[nc++] = gx[best];
                best = i;
            } else if (fabsl(ge[i]) > fabsl(ge[best])) {
                best = i;
            }
        }
        while (nc > m) { /* drop the smaller end */
            if (fabsl(err_at(p, c, cand[0])) < fabsl(err_at(p, c, cand[nc - 1])))
                memmove(cand, cand + 1, (size_t)(nc - 1) * sizeof cand[0]);
            nc--;
        }
        if (nc < m)
            break;
        memcpy(xs, cand, (size_t)m * sizeof xs[0]);
    }
}

/* ---- exp2: 2^(f/64) - 1 = c1 f + c2 f^2, relative error ---- */
static ld exp_g(ld f) { return exp2l(f / 64) - 1; }
static ld exp_w(ld f) { return 1 / exp2l(f / 64); }
static ld pow_phi(int k, ld x) { return k == 0 ? x : (k == 1 ? x * x : (k == 2 ? x * x * x : x * x * x * x)); }

/* ---- log2: log2((1 + s)/(1 - s)) / s = S1 + S2 z + S3 z^2 + S4 z^3, z = s^2, relative error ---- */
static ld log_g(ld z)
{
    ld s = sqrtl(z);
    return z == 0 ? 2 / logl(2) : (log1pl(s) - log1pl(-s)) / (logl(2) * s);
}
static ld log_w(ld z) { return 1 / log_g(z); }
static ld mono_phi(int k, ld x) { return k == 0 ? 1 : powl(x, k); }

int main(void)
{
    printf("/* BEGIN generated by tests/tools/make_fastmath_tables.c */\n");

    /* exp2 */
    ld ce[2];
    problem pe = {exp_g, exp_w, pow_phi, 2, -0.5L, 0.5L};
    remez(&pe, ce);
    ld cef[2] = {(float)ce[0], (float)ce[1]};
    printf("/* exp2: 2^(f/64) = 1 + f (E1 + f E2), f in [-1/2, 1/2]: minimax relative error\n"
           " * %.3Lg (exact coefficients), %.3Lg (float coefficients) */\n",
           max_err(&pe, ce), max_err(&pe, cef));
    printf("#define BN__EXP2_E1 %af\n#define BN__EXP2_E2 %af\n", (double)(float)ce[0], (double)(float)ce[1]);
    printf("/* T[j] = 2^(j/64) rounded to float */\nstatic const float bn__exp2_tab[%d] = {\n", NEXP);
    for (int j = 0; j < NEXP; j++)
        printf("%s%af%s", j % 4 == 0 ? "    " : "", (double)(float)exp2l((ld)j / NEXP), j % 4 == 3 ? ",\n" : ", ");
    printf("};\n");

    /* log2 */
    ld mlo = bitsf(OFF), mhi = 2 * mlo; /* m in [mlo, mhi) */
    ld slo = (mlo - 1) / (mlo + 1), shi = (mhi - 1) / (mhi + 1);
    ld zmax = slo * slo > shi * shi ? slo * slo : shi * shi;
    ld cl[4];
    problem pl = {log_g, log_w, mono_phi, 4, 0, zmax};
    remez(&pl, cl);
    ld clf[4] = {(float)(cl[0] * 64) / 64, (float)(cl[1] * 64) / 64, (float)(cl[2] * 64) / 64, (float)(cl[3] * 64) / 64};
    printf("/* log2: log2 m = s (S1 + z (S2 + z (S3 + z S4))), s = (m - 1)/(m + 1) in [%.8Lf, %.8Lf],\n"
           " * z = s^2: minimax relative error %.3Lg (exact coefficients), %.3Lg (float coefficients);\n"
           " * the 64 of the x64 forms is in the coefficients (a power of two: no rounding) */\n",
           slo, shi, max_err(&pl, cl), max_err(&pl, clf));
    printf("#define BN__LOG2_OFF 0x%08xu\n", OFF);
    for (int k = 0; k < 4; k++)
        printf("#define BN__LOG2_S%d %af\n", k + 1, (double)(float)(cl[k] * 64));
    printf("/* END generated */\n");
    return 0;
}
