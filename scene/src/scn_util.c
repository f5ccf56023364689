/* scn_util.c: random numbers, randomized Halton points, SplitMix64, CDF
 * lookup, a deterministic parallel-for over pthreads and its cancellation
 * flag, log lines, growing parallel arrays. */
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "bn/bn_checked.h"
#include "scn/scn.h"

/* ---- PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient
 * Statistically Good Algorithms for Random Number Generation") ---- */

uint32_t scn_rng_u32(scn_rng *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ULL + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
}

void scn_rng_seed(scn_rng *r, uint64_t seed, uint64_t stream)
{
    r->state = 0;
    r->inc = (stream << 1u) | 1u;
    scn_rng_u32(r);
    r->state += seed;
    scn_rng_u32(r);
}

float scn_rng_float(scn_rng *r) { return (float)(scn_rng_u32(r) >> 8) * (1.0f / 16777216.0f); }

double scn_rng_double(scn_rng *r)
{
    uint64_t a = scn_rng_u32(r) >> 5, b = scn_rng_u32(r) >> 6;
    return ((double)a * 67108864.0 + (double)b) * (1.0 / 9007199254740992.0);
}

/* ---- randomized Halton ---- */

static const int primes[16] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};

/* A hash-based permutation of digit d in base b for a given (dim, digit
 * position, scramble): keeps 0..b-1 a permutation (Faure-Tezuka style digit
 * scrambling with a seed-dependent random permutation per digit position). */
static uint32_t hash32(uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

static int permute_digit(int d, int b, uint32_t key)
{
    /* the permutation d -> (a d + c) mod b with a coprime to b (b prime: any a != 0) */
    uint32_t h = hash32(key);
    int a = 1 + (int)(h % (uint32_t)(b - 1 > 0 ? b - 1 : 1));
    int c = (int)((h >> 16) % (uint32_t)b);
    return (a * d + c) % b;
}

double scn_halton(uint64_t i, int dim, uint32_t scramble)
{
    int b = primes[dim & 15];
    double inv = 1.0 / b, f = inv, r = 0.0;
    uint32_t pos = 0;
    /* enough digits for double precision; scrambled digits past the index's
     * length are the permutation of 0, which keeps points inside [0, 1) */
    while (f > 1e-16) {
        int d = (int)(i % (uint64_t)b);
        i /= (uint64_t)b;
        d = permute_digit(d, b, scramble ^ (uint32_t)(dim * 0x9E3779B9u) ^ (pos * 0x85EBCA6Bu));
        r += d * f;
        f *= inv;
        pos++;
    }
    return r < 1.0 ? r : 0.99999999999999989;
}

/* ---- cancellation ---- */

static volatile sig_atomic_t cancelled;
void scn_cancel(void) { cancelled = 1; }
int scn_cancelled(void) { return cancelled != 0; }

/* ---- parallel for ---- */

typedef struct pf_job {
    void (*fn)(void *, size_t, int);
    void *user;
    size_t tasks;
    atomic_size_t next;
} pf_job;

typedef struct pf_arg {
    pf_job *job;
    int thread;
} pf_arg;

static void *pf_worker(void *p)
{
    pf_arg *a = p;
    for (;;) {
        if (scn_cancelled())
            break;
        size_t t = atomic_fetch_add(&a->job->next, 1);
        if (t >= a->job->tasks)
            break;
        a->job->fn(a->job->user, t, a->thread);
    }
    return NULL;
}

int scn_thread_count(int requested)
{
    if (requested > 0)
        return requested > 256 ? 256 : requested;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (n > 256 ? 256 : (int)n) : 1;
}

bn_result scn_parallel_for(int threads, size_t tasks, void (*fn)(void *user, size_t task, int thread), void *user)
{
    pf_job job = {fn, user, tasks, 0};
    atomic_init(&job.next, 0);
    if (threads < 1)
        threads = 1;
    if ((size_t)threads > tasks)
        threads = tasks ? (int)tasks : 1;
    pthread_t tid[256];
    pf_arg args[256];
    int started = 0;
    for (int i = 1; i < threads; i++) {
        args[i].job = &job;
        args[i].thread = i;
        if (pthread_create(&tid[i], NULL, pf_worker, &args[i]) != 0)
            break;
        started = i;
    }
    args[0].job = &job;
    args[0].thread = 0;
    pf_worker(&args[0]);
    for (int i = 1; i <= started; i++)
        pthread_join(tid[i], NULL);
    return scn_cancelled() ? BN_ERR_INTERRUPTED : BN_OK;
}

/* ---- SplitMix64, CDF lookup ---- */

uint64_t scn_splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

size_t scn_cdf_pick(const double *cdf, size_t n, double u, double *p, double *u_rest)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (cdf[mid] > u)
            hi = mid;
        else
            lo = mid + 1;
    }
    double a = lo ? cdf[lo - 1] : 0.0, b = cdf[lo];
    *p = b - a;
    if (u_rest) {
        double r = *p > 0 ? (u - a) / *p : 0.0;
        *u_rest = r < 0 ? 0 : (r >= 1 ? 0.99999999999999989 : r);
    }
    return lo;
}

/* ---- logging ---- */

void scn_vlog(scn_log_fn fn, void *user, int verbose, const char *fmt, va_list ap)
{
    if (!fn)
        return;
    char buf[1024];
    vsnprintf(buf, sizeof buf, fmt, ap);
    fn(user, verbose, buf);
}

void scn_log(scn_log_fn fn, void *user, int verbose, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    scn_vlog(fn, user, verbose, fmt, ap);
    va_end(ap);
}

/* ---- growing parallel arrays ---- */

int scn_grow_arrays(size_t count, size_t more, size_t *cap, size_t first_cap, void **const arrays[],
                    const size_t size[], int n)
{
    size_t need;
    if (!bn_size_add(count, more, &need))
        return 0;
    if (need <= *cap)
        return 1;
    size_t nc = *cap ? *cap : first_cap;
    while (nc < need)
        if (!bn_size_mul(nc, 2, &nc))
            return 0;
    int ok = 1;
    for (int i = 0; i < n; i++) {
        void *p = bn_realloc_array(*arrays[i], nc, size[i]);
        if (p)
            *arrays[i] = p;
        else
            ok = 0;
    }
    if (ok)
        *cap = nc;
    return ok;
}
