// hpfc-bench: hpfc_step against the Eigen implementations of conv.hpp in one process:
// the same qdd_c on every state of every class (to 1e-9), then the time per step of each,
// interleaved call by call, and heap allocations per step. docs/timing.md.
#include "impl.hpp"

#include <Eigen/Core> // the version macros only

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <new>
#include <vector>

extern "C" {
#include "timing_states.h"
}

// ---------------------------------------------------------------- heap counting
// The link wraps malloc and friends (-Wl,--wrap=...): Eigen allocates through
// std::malloc, and operator new is routed there too, so every allocation made by the
// code of this program (library included) is counted.
static unsigned long g_allocs;

extern "C" {
void *__real_malloc(size_t n);
void *__real_calloc(size_t k, size_t n);
void *__real_realloc(void *p, size_t n);
int __real_posix_memalign(void **p, size_t a, size_t n);
void *__real_aligned_alloc(size_t a, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t k, size_t n);
void *__wrap_realloc(void *p, size_t n);
int __wrap_posix_memalign(void **p, size_t a, size_t n);
void *__wrap_aligned_alloc(size_t a, size_t n);

void *__wrap_malloc(size_t n)
{
    ++g_allocs;
    return __real_malloc(n);
}
void *__wrap_calloc(size_t k, size_t n)
{
    ++g_allocs;
    return __real_calloc(k, n);
}
void *__wrap_realloc(void *p, size_t n)
{
    ++g_allocs;
    return __real_realloc(p, n);
}
int __wrap_posix_memalign(void **p, size_t a, size_t n)
{
    ++g_allocs;
    return __real_posix_memalign(p, a, n);
}
void *__wrap_aligned_alloc(size_t a, size_t n)
{
    ++g_allocs;
    return __real_aligned_alloc(a, n);
}
}

void *operator new(size_t n)
{
    void *p = std::malloc(n ? n : 1);
    if (p == nullptr) throw std::bad_alloc();
    return p;
}
void *operator new[](size_t n) { return operator new(n); }
void operator delete(void *p) noexcept { std::free(p); }
void operator delete[](void *p) noexcept { std::free(p); }
void operator delete(void *p, size_t) noexcept { std::free(p); }
void operator delete[](void *p, size_t) noexcept { std::free(p); }

// ---------------------------------------------------------------- the implementations
extern "C" {
void *bench_new_hpfc(const hpfc_chain *chain, const hpfc_params *p);
void bench_reset_hpfc(void *c);
void bench_free_hpfc(void *c);
__attribute__((noinline)) hpfc_status bench_step_hpfc(void *c, const hpfc_input *in, double *qdd);

void *bench_new_hpfc(const hpfc_chain *chain, const hpfc_params *p)
{
    hpfc_ctrl *c = new hpfc_ctrl;
    if (hpfc_init(c, chain, p, nullptr) != HPFC_OK) {
        delete c;
        return nullptr;
    }
    return c;
}
void bench_reset_hpfc(void *c) { (void)hpfc_reset(static_cast<hpfc_ctrl *>(c)); }
void bench_free_hpfc(void *c) { delete static_cast<hpfc_ctrl *>(c); }
// Out of line and unmangled like the Eigen ones, so callgrind toggles all alike.
hpfc_status bench_step_hpfc(void *c, const hpfc_input *in, double *qdd)
{
    hpfc_output o;
    const hpfc_status st = hpfc_step(static_cast<hpfc_ctrl *>(c), in, &o);
    std::memcpy(qdd, o.qdd_c, sizeof o.qdd_c);
    return st;
}
}

struct Impl {
    const char *key, *label;
    void *(*make)(const hpfc_chain *, const hpfc_params *);
    void (*reset)(void *);
    void (*destroy)(void *);
    hpfc_status (*step)(void *, const hpfc_input *, double *);
};

#define IMPL(K, L) {#K, L, bench_new_##K, bench_reset_##K, bench_free_##K, bench_step_##K}
static const Impl impls[] = {
    IMPL(hpfc, "hpfc_step (C99, this library)"),
    IMPL(dyn, "Eigen MatrixXd"),
    IMPL(fix, "Eigen fixed-size, exact sizes"),
    IMPL(pad, "Eigen fixed-size, paper's 4x7/6x7"),
};
static const int n_impls = static_cast<int>(sizeof impls / sizeof impls[0]);

static long long now_ns()
{
    timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

static hpfc_chain chain_of(const timing_class &c)
{
    hpfc_chain ch;
    (void)timing_chain(&c, &ch);
    return ch;
}

// |a - b|_inf relative to max(1, |a|_inf).
static double rel_diff(const double *a, const double *b, int n)
{
    double d = 0.0, m = 1.0;
    for (int j = 0; j < n; ++j) {
        d = std::max(d, std::fabs(a[j] - b[j]));
        m = std::max(m, std::fabs(a[j]));
    }
    return d / m;
}

// Every state of every class through fresh controllers of every implementation.
static int agreement(const timing_class *cls, int n, double tol)
{
    double worst_all = 0.0;
    int bad = 0;
    std::printf("qdd_c of each Eigen variant vs hpfc_step on every state, "
                "|d|_inf / max(1, |qdd|_inf):\n%-22s %6s", "class", "states");
    for (int k = 1; k < n_impls; ++k) std::printf(" %12s", impls[k].key);
    std::printf(" %9s\n", "statuses");
    for (int c = 0; c < n; ++c) {
        const hpfc_chain ch = chain_of(cls[c]);
        void *ctl[8];
        double worst[8] = {0.0}, q[8][HPFC_MAX_DOF];
        int mism = 0;
        for (int k = 0; k < n_impls; ++k) {
            ctl[k] = impls[k].make(&ch, &cls[c].p);
            if (ctl[k] == nullptr) return -1;
        }
        for (int i = 0; i < cls[c].count; ++i) {
            hpfc_status st[8];
            for (int k = 0; k < n_impls; ++k) st[k] = impls[k].step(ctl[k], &cls[c].in[i], q[k]);
            for (int k = 1; k < n_impls; ++k) {
                if (st[k] != st[0]) ++mism;
                worst[k] = std::max(worst[k], rel_diff(q[0], q[k], ch.n));
            }
        }
        std::printf("%-22s %6d", cls[c].name, cls[c].count);
        for (int k = 1; k < n_impls; ++k) {
            std::printf(" %12.3g", worst[k]);
            if (!(worst[k] <= tol)) ++bad;
            worst_all = std::max(worst_all, worst[k]);
        }
        std::printf(" %9s\n", mism ? "DIFFER" : "same");
        if (mism) ++bad;
        for (int k = 0; k < n_impls; ++k) impls[k].destroy(ctl[k]);
    }
    std::printf("worst difference %.3g (tolerance %.0e): %s\n", worst_all, tol,
                bad ? "FAILED" : "ok");
    return bad;
}

struct Series {
    std::vector<long long> ns;
    unsigned long allocs = 0;
    double median() const
    {
        std::vector<long long> s(ns);
        std::sort(s.begin(), s.end());
        return static_cast<double>(s[s.size() / 2]);
    }
    double pct(double p) const
    {
        std::vector<long long> s(ns);
        std::sort(s.begin(), s.end());
        size_t k = static_cast<size_t>(std::ceil(p * static_cast<double>(s.size())));
        return static_cast<double>(s[k > 0 ? k - 1 : 0]);
    }
};

// The recorded run, calls steps per implementation, all interleaved call by call (the
// order rotating) so that they share the machine's state; every controller is reset
// when the states wrap around.
static int timing(const timing_class &run, int calls, Series *ser)
{
    const hpfc_chain ch = chain_of(run);
    void *ctl[8];
    double q[HPFC_MAX_DOF], acc = 0.0;
    for (int k = 0; k < n_impls; ++k) {
        ctl[k] = impls[k].make(&ch, &run.p);
        if (ctl[k] == nullptr) return -1;
        ser[k].ns.resize(static_cast<size_t>(calls));
    }
    for (int k = 0, i = 0; k < calls; ++k, ++i) {
        if (i == run.count) {
            i = 0;
            for (int m = 0; m < n_impls; ++m) impls[m].reset(ctl[m]);
        }
        for (int r = 0; r < n_impls; ++r) {
            const int m = (k + r) % n_impls;
            const unsigned long a0 = g_allocs;
            const long long t0 = now_ns();
            (void)impls[m].step(ctl[m], &run.in[i], q);
            const long long t1 = now_ns();
            ser[m].ns[static_cast<size_t>(k)] = t1 - t0;
            ser[m].allocs += g_allocs - a0;
            acc += q[0];
        }
    }
    for (int k = 0; k < n_impls; ++k) impls[k].destroy(ctl[k]);
    return acc == 12345.678 ? 1 : 0; // uses the results, so no step is optimised away
}

// One implementation alone over the run, for callgrind --toggle-collect=bench_step_KEY.
static int run_one(const timing_class &run, const char *key, int steps)
{
    const hpfc_chain ch = chain_of(run);
    double q[HPFC_MAX_DOF];
    int m = -1;
    for (int k = 0; k < n_impls; ++k)
        if (std::strcmp(impls[k].key, key) == 0) m = k;
    if (m < 0) return 2;
    void *c = impls[m].make(&ch, &run.p);
    if (c == nullptr) return 2;
    for (int k = 0, i = 0; k < steps; ++k, ++i) {
        if (i == run.count) {
            i = 0;
            impls[m].reset(c);
        }
        (void)impls[m].step(c, &run.in[i], q);
    }
    impls[m].destroy(c);
    return 0;
}

int main(int argc, char **argv)
{
    static timing_class cls[32];
    hpfc_input *run_in = nullptr;
    int nrun = 0;
    if (argc < 2) {
        std::fprintf(stderr, "usage: hpfc-bench STATES [CALLS [MIN_RATIO_DYN MIN_RATIO_FIX]]\n"
                             "       hpfc-bench STATES --one hpfc|dyn|fix|pad STEPS\n"
                             "       hpfc-bench record STATES [STEPS]\n");
        return 2;
    }
    if (argc >= 3 && std::strcmp(argv[1], "record") == 0)
        return timing_record(argv[2], argc > 3 ? std::atoi(argv[3]) : 2500) == 0 ? 0 : 2;
    if (timing_load(argv[1], &run_in, &nrun) != 0) return 2;
    const bool one = argc == 5 && std::strcmp(argv[2], "--one") == 0;
    const int n = timing_classes(run_in, nrun, cls, 32, one ? "run" : nullptr);
    std::free(run_in);
    if (n < 1) return 2;
    if (one) return run_one(cls[0], argv[3], std::atoi(argv[4]));

    const int calls = argc > 2 ? std::atoi(argv[2]) : 100000;
    const double min_dyn = argc > 3 ? std::atof(argv[3]) : 5.0;
    const double min_fix = argc > 4 ? std::atof(argv[4]) : 4.0;
    int fail = 0;

    std::printf("Eigen %d.%d.%d, JacobiSVD pseudoinverses, explicit projectors; kinematics by "
                "hpfc_kin_eval in all of them\n\n",
                EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
    if (agreement(cls, n, 1e-9) != 0) fail = 1;

    const int r = timing_find(cls, n, "run");
    Series ser[8];
    if (r < 0 || timing(cls[r], calls, ser) < 0) return 2;
    const double mh = ser[0].median();
    std::printf("\ntime per step on the recorded run (%d states), %d calls each, interleaved; "
                "ns by clock_gettime\n", cls[r].count, calls);
    std::printf("%-36s %7s %7s %7s %9s %12s\n", "implementation", "min", "median", "p99",
                "vs hpfc", "allocs/step");
    for (int k = 0; k < n_impls; ++k)
        std::printf("%-36s %7.0f %7.0f %7.0f %8.2fx %12.2f\n", impls[k].label, ser[k].pct(0.0),
                    ser[k].median(), ser[k].pct(0.99), ser[k].median() / mh,
                    static_cast<double>(ser[k].allocs) / calls);
    // The targets are checked against the faster of the two fixed-size variants.
    const int kf = ser[2].median() <= ser[3].median() ? 2 : 3;
    const double rd = ser[1].median() / mh, rf = ser[kf].median() / mh;
    std::printf("hpfc vs Eigen MatrixXd: %.2fx (target >= %.1f): %s\n", rd, min_dyn,
                rd >= min_dyn ? "ok" : "BELOW TARGET");
    std::printf("hpfc vs the faster Eigen fixed-size variant (%s): %.2fx (target >= %.1f): %s\n",
                impls[kf].label, rf, min_fix, rf >= min_fix ? "ok" : "BELOW TARGET");
    if (rd < min_dyn || rf < min_fix) fail = 1;
    if (ser[0].allocs != 0 || ser[2].allocs != 0 || ser[3].allocs != 0) {
        std::printf("a step that should not allocate did: FAILED\n");
        fail = 1;
    }
    timing_classes_free(cls, n);
    return fail;
}
