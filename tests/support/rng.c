/* splitmix64 + xorshift64* generator for the tests (see rng.h). The integer and
 * uniform streams are identical on every host; normal deviates come from Box-Muller,
 * so they inherit libm's last-bit rounding of log, sin and cos. */
#include "rng.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

void rng_seed(rng_state *r, uint64_t seed)
{
    uint64_t x = seed;
    r->s = splitmix64(&x);
    if (r->s == 0) r->s = UINT64_C(0x2545F4914F6CDD1D); /* xorshift must not start at 0 */
    r->has_spare = 0;
    r->spare = 0.0;
}

uint64_t rng_u64(rng_state *r)
{
    uint64_t x = r->s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    r->s = x;
    return x * UINT64_C(0x2545F4914F6CDD1D);
}

double rng_uniform(rng_state *r)
{
    return (double)(rng_u64(r) >> 11) * (1.0 / 9007199254740992.0); /* 2^-53 */
}

double rng_range(rng_state *r, double lo, double hi)
{
    return lo + (hi - lo) * rng_uniform(r);
}

double rng_normal(rng_state *r)
{
    double u1, u2, rad;
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    u1 = 1.0 - rng_uniform(r); /* (0, 1]: log stays finite */
    u2 = rng_uniform(r);
    rad = sqrt(-2.0 * log(u1));
    r->spare = rad * sin(6.283185307179586 * u2);
    r->has_spare = 1;
    return rad * cos(6.283185307179586 * u2);
}

int rng_int(rng_state *r, int lo, int hi)
{
    uint64_t span;
    if (hi <= lo) return lo;
    span = (uint64_t)((int64_t)hi - (int64_t)lo) + 1u;
    /* modulo bias is below 2^-58 for spans this small: irrelevant for tests */
    return lo + (int)(rng_u64(r) % span);
}
