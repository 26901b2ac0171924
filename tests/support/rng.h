/* Deterministic pseudo-random numbers for tests: splitmix64 seeding feeding
 * xorshift64*, with uniform and normal doubles. Same seed, same sequence, on every
 * host, so a failing case can always be replayed. Test support only, not the core. */
#ifndef HPFC_TEST_RNG_H
#define HPFC_TEST_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s;         /**< xorshift64* state, never 0 */
    int has_spare;      /**< Box-Muller yields pairs: the second one is kept here */
    double spare;
} rng_state;

/** Seeds the generator; any seed (0 included) gives a valid, distinct stream. */
void rng_seed(rng_state *r, uint64_t seed);
/** Next 64 random bits. */
uint64_t rng_u64(rng_state *r);
/** Uniform double in [0, 1), 53 random bits. */
double rng_uniform(rng_state *r);
/** Uniform double in [lo, hi). */
double rng_range(rng_state *r, double lo, double hi);
/** Standard normal double (mean 0, variance 1). */
double rng_normal(rng_state *r);
/** Uniform integer in [lo, hi] (inclusive); lo when hi <= lo. */
int rng_int(rng_state *r, int lo, int hi);

#endif
