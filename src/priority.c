/* Task-priority recursion with N kept as an orthonormal basis Z of its range
 * (priority.h). One level, f = n - k free directions:
 *
 *   C = A Z'                        m x f: the task in free coordinates, M = A N = C Z
 *   wide (m <= f):  C  = [L 0] G'   Householder LQ, L m x m lower triangular
 *   tall (m > f):   C' = [L 0] P'   so C = P_1 L', P_1 the first f columns of P
 *   T = L (wide) or L' (tall), p x p, p = min(m, f), has M's non-zero singular values,
 *                                   found by one-sided Jacobi on the rows of T'
 *   pinv(M) r = Z' E pinv(T) t      E = G[:, 0..p) (wide) or I (tall), t = r (wide) or
 *                                   P_1' r (tall), r = b - A qdd
 *
 * When all p are kept (the usual case) pinv(T) t = T^-1 t is a triangular solve, the
 * Jacobi rotations are not needed and the free basis after the level is Z' G[:, p..f).
 * A level that may keep fewer rows or be damped (level 2) carries the rotations along
 * in the pass that finds its values: T = Y S J, the kept directions are Z' E J_i' for
 * the kept i and the free ones Z' E J_i' for the others and Z' G[:, p..f). Every update
 * is an orthogonal transformation, so no Gram-Schmidt, re-projection or completion of
 * round-off rows is ever needed, and level 3 costs O(n f).
 *
 * Vectors are stored at their full compile-time width, zero-padded, and the short
 * kernels are unrolled over it: at these sizes loop control would cost more than
 * the arithmetic it skips. */
#include "priority.h"

#include "finite.h"
#include "jacobi.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#define NJ HPFC_MAX_DOF             /* joint-space width */
#define NL HPFC_MAT_MAX             /* width of local (task or free) coordinates */
#define KW ((NJ + 3) & ~3)          /* padded width of a row of T' */

static inline double dot_w(const double *a, const double *b, const int w)
{
    double s = 0.0;
    int j;
    HPFC_UNROLL
    for (j = 0; j < w; ++j) s += a[j] * b[j];
    return s;
}

static inline void axpy_j(double *y, double a, const double *x)
{
    int j;
    HPFC_UNROLL
    for (j = 0; j < NJ; ++j) y[j] += a * x[j];
}

/* x <- (I - beta v v') x over the first lw entries (v is zero beyond them) */
static inline void reflect_w(double *x, const double *v, double beta, const int lw)
{
    const double g = beta * dot_w(v, x, lw);
    int j;
    HPFC_UNROLL
    for (j = 0; j < lw; ++j) x[j] -= g * v[j];
}

/* out (zero-padded to NJ) = Z' z for a vector z of free coordinates (f entries,
 * zero-padded to NL), Z the free basis of ns */
static void to_joint(const hpfc_nullspace *ns, const double *z, double *out)
{
    const int f = ns->n - ns->k;
    int i;
    if (ns->form == HPFC_NS_IDENTITY) {
        HPFC_UNROLL
        for (i = 0; i < NJ; ++i) out[i] = z[i]; /* z is zero beyond n */
    } else {
        HPFC_UNROLL
        for (i = 0; i < NJ; ++i) out[i] = 0.0;
        for (i = 0; i < f; ++i) axpy_j(out, z[i], ns->Z[i]);
    }
}

hpfc_status hpfc_nullspace_init(hpfc_nullspace *ns, int n)
{
    if (ns == NULL) return HPFC_E_NULL;
    if (n < 1 || n > HPFC_MAX_DOF) return HPFC_E_DIM;
    ns->n = n;
    ns->k = 0;
    ns->form = HPFC_NS_IDENTITY;
    return HPFC_OK;
}

void hpfc_nullspace_project(const hpfc_nullspace *ns, const double *x, double *y)
{
    double c[NJ], z[NJ];
    int i;
    const int n = ns->n, f = n - ns->k;
    for (i = 0; i < NJ; ++i) c[i] = i < n ? x[i] : 0.0;
    if (ns->form == HPFC_NS_BASIS) {
        /* y = Z' (Z x) */
        for (i = 0; i < NJ; ++i) z[i] = 0.0;
        for (i = 0; i < f; ++i) axpy_j(z, dot_w(ns->Z[i], c, NJ), ns->Z[i]);
        for (i = 0; i < n; ++i) y[i] = z[i];
    } else {
        for (i = 0; i < n; ++i) y[i] = c[i];
    }
}

/* N = Z' Z, one free direction at a time (exactly symmetric). */
hpfc_status hpfc_nullspace_matrix(const hpfc_nullspace *ns, hpfc_mat *N)
{
    double e[NL], col[NJ];
    int i, j, l;
    hpfc_status st;
    if (ns == NULL || N == NULL) return HPFC_E_NULL;
    if (ns->form == HPFC_NS_IDENTITY) return hpfc_mat_identity(N, ns->n);
    st = hpfc_mat_zero(N, ns->n, ns->n);
    if (st != HPFC_OK) return st;
    for (l = 0; l < ns->n - ns->k; ++l) {
        for (i = 0; i < NL; ++i) e[i] = i == l ? 1.0 : 0.0;
        to_joint(ns, e, col);
        for (i = 0; i < ns->n; ++i)
            for (j = 0; j < ns->n; ++j) N->a[i][j] += col[i] * col[j];
    }
    return HPFC_OK;
}

/* Householder LQ of the p x len matrix X (p <= len <= NL, zero beyond len), in place:
 * X = [L 0] H', H = H_0 .. H_{p-1}, H_i = I - beta_i v_i v_i'. Each column of L is moved
 * into the Jacobi rows K as soon as it is final (K = L' when wide, K = L when tall, so
 * that K = T' either way) and cleared in X, so row i is zero before entry i when its
 * turn comes and X[i] ends as v_i. A row negligible from its diagonal on (squared norm
 * <= JACOBI_ZERO2) gets beta_i = 0 (the identity) and L_ii = 0. K's rows are zero beyond
 * entry p.
 * When wide, the rows are pivoted (the largest remaining norm first, with r permuted
 * alike: P X = [L 0] H', t = P r): the triangle is then graded and the Jacobi sweeps
 * on L' need fewer rotations. rn holds the rows' squared norms on entry (the caller's,
 * formed with ||C||_F), downdated here for the pivot choice only. */
static inline void lq_w(double X[][NL], int p, int wide, jacobi_row *K,
                        double *beta, double *r, double *rn, const int w)
{
    int i, j, l;
    for (i = 0; i < p; ++i) {
        HPFC_UNROLL
        for (j = 0; j < KW; ++j) K[i][j] = 0.0;
    }
    for (i = 0; i < p; ++i) {
        double v[NL], d = 0.0, s2;
        if (wide && i < p - 1) {
            int best = i;
            for (j = i + 1; j < p; ++j)
                if (rn[j] > rn[best]) best = j;
            if (best != i) {
                double x;
                HPFC_UNROLL
                for (l = 0; l < w; ++l) {
                    x = X[i][l];
                    X[i][l] = X[best][l];
                    X[best][l] = x;
                }
                for (l = 0; l < i; ++l) { /* L's finished columns, K = L' */
                    x = K[l][i];
                    K[l][i] = K[l][best];
                    K[l][best] = x;
                }
                x = r[i];
                r[i] = r[best];
                r[best] = x;
                rn[best] = rn[i];
            }
        }
        HPFC_UNROLL
        for (l = 0; l < w; ++l) v[l] = X[i][l];
        s2 = dot_w(v, v, w); /* exactly, not the downdated pivot norm */
        beta[i] = 0.0;
        if (s2 > JACOBI_ZERO2) {
            const double sigma = sqrt(s2), x0 = v[i];
            d = x0 >= 0.0 ? -sigma : sigma;
            v[i] = x0 - d;
            X[i][i] = v[i];
            beta[i] = 1.0 / (sigma * (sigma + fabs(x0)));
            for (j = i + 1; j < p; ++j) reflect_w(X[j], v, beta[i], w);
        }
        K[i][i] = d;
        for (j = i + 1; j < p; ++j) {
            const double x = X[j][i];
            if (wide) K[i][j] = x;
            else K[j][i] = x;
            X[j][i] = 0.0;
            rn[j] -= x * x; /* downdated: only chooses the next pivot */
        }
    }
}

/* lq at a compile-time width: X's rows have w = f (wide) or m (tall) used entries, so a
 * level with four or fewer of them (level 2 under a 3-row level 1) skips the zero tail. */
static void lq(double X[][NL], int p, int wide, jacobi_row *K, double *beta,
               double *r, double *rn, int w)
{
    if (w <= 4) lq_w(X, p, wide, K, beta, r, rn, 4);
    else lq_w(X, p, wide, K, beta, r, rn, NL);
}

/* A level wanted whole needs its values only to learn that it keeps every row. During
 * its sweeps Gershgorin's discs of the rows' Gram matrix K K' (diagonal nrm, off-diagonal
 * the rows' dot products) bound every s^2 within [min(nrm_i - R_i), max(nrm_i + R_i)],
 * R_i = sum |<K_i, K_j>|: once the lower bound exceeds the rule's threshold the answer is
 * known, and the remaining sweeps, which only refine values nobody reads, are skipped.
 * slack covers the rotations' backward error and the dots' round-off (both below 1e-12
 * ||T||_F^2 for at most HPFC_SVD_MAX_SWEEPS sweeps of 7 rows); the thresholds carry the
 * 1e-6 margin of the condition bound, so a yes is never one the values would deny. */
typedef struct {
    double rtol2;   /* rtol^2 (1 + 1e-6) */
    double floor2;  /* (atol / unscale)^2 (1 + 1e-6): atol in T's units */
    double slack;   /* 1e-12 ||T||_F^2 */
} gram_cert;

/* 1 when the discs prove s_min^2 > max(rtol^2 s_max^2, floor2) */
HPFC_INLINE int gram_certain(jacobi_row *K, const double *nrm, int p, const gram_cert *c,
                             const int w)
{
    double R[NJ], lo = DBL_MAX, hi = 0.0;
    int i, j, l;
    for (i = 0; i < p; ++i) R[i] = 0.0;
    for (i = 0; i < p - 1; ++i)
        for (j = i + 1; j < p; ++j) {
            double g = 0.0;
            HPFC_UNROLL
            for (l = 0; l < w; ++l) g += K[i][l] * K[j][l];
            g = fabs(g);
            R[i] += g;
            R[j] += g;
        }
    for (i = 0; i < p; ++i) {
        if (nrm[i] - R[i] < lo) lo = nrm[i] - R[i];
        if (nrm[i] + R[i] > hi) hi = nrm[i] + R[i];
    }
    lo -= c->slack;
    return lo > c->rtol2 * hi && lo > c->floor2;
}

/* Returned by small_svd when cert proved the level's full rank before the sweeps ended */
#define SVD_CERTAIN (-2)

/* The singular values of T = K' (p x p, rows of K zero beyond p): Jacobi sweeps on
 * the rows of K. Rotating the rows of T' rather than of T is Drmac and Veselic's
 * preconditioning (their Gram matrix is one LR step further towards diagonal). With
 * acc, K's rows carry the identity, permuted as they are sorted: at the end K_i =
 * [s_i y_i' | J_i] with T = Y S J, so J_i is T's right singular vector of s_i. With
 * cert (values only), SVD_CERTAIN as soon as gram_certain holds after a sweep from the
 * second on; sv and perm are then not set. */
HPFC_INLINE int small_svd(jacobi_row *K, int p, double zero2, int acc, const gram_cert *cert,
                          double *sv, int *perm, const int w)
{
    double nrm[NJ];
    int i, l, sweeps;
    for (i = 0; i < p; ++i) {
        double s2 = 0.0;
        HPFC_UNROLL
        for (l = 0; l < w; ++l) s2 += K[i][l] * K[i][l];
        nrm[i] = s2;
        if (acc) {
            HPFC_UNROLL
            for (l = 0; l < w; ++l) K[i][w + l] = l == i ? 1.0 : 0.0;
        }
    }
    if (acc) {
        jacobi_sort(K, nrm, p, 2 * w);
        sweeps = jacobi_sweeps(K, nrm, NULL, p, zero2, w, w);
    } else {
        /* jacobi_sweeps' loop, with the discs asked after each sweep from the second on */
        jacobi_sort(K, nrm, p, w);
        for (sweeps = 0; sweeps < HPFC_SVD_MAX_SWEEPS; ++sweeps) {
            if (!jacobi_sweep(K, nrm, NULL, p, zero2, w, 0)) break;
            if (cert != NULL && sweeps >= 1 && gram_certain(K, nrm, p, cert, w))
                return SVD_CERTAIN;
        }
        sweeps = sweeps < HPFC_SVD_MAX_SWEEPS ? sweeps + 1 : -1;
    }
    jacobi_values(K, nrm, p, zero2, w, sv, perm);
    return sweeps;
}

/* small_svd with its row width a compile-time constant, w = p (a row of T' has p
 * entries), so that every row loop unrolls: the values of up to 7 rows (level 1 and
 * its judged rows) and, with the accumulator following at w, the rotations of up to 4
 * (level 2, which a 3-row level 1 leaves at most four free directions). Others at KW.
 * *aw receives where the accumulator starts (0 without acc). */
#define SVD_VALUES(P) \
    case P: return small_svd(K, P, zero2, 0, cert, sv, perm, P)
#define SVD_ACC(P) \
    case P: *aw = P; return small_svd(K, P, zero2, 1, NULL, sv, perm, P)
static int svd_of_rows(jacobi_row *K, int p, double zero2, int acc, const gram_cert *cert,
                       double *sv, int *perm, int *aw)
{
    *aw = 0;
    if (acc) {
        switch (p) {
        SVD_ACC(1);
        SVD_ACC(2);
        SVD_ACC(3);
        SVD_ACC(4);
        default: *aw = KW; return small_svd(K, p, zero2, 1, NULL, sv, perm, KW);
        }
    }
    switch (p) {
    SVD_VALUES(1);
    SVD_VALUES(2);
    SVD_VALUES(3);
    SVD_VALUES(4);
    SVD_VALUES(5);
    SVD_VALUES(6); /* HPFC_MAX_DOF >= 6 */
#if HPFC_MAX_DOF >= 7
    SVD_VALUES(7);
#endif
    default: return small_svd(K, p, zero2, 0, cert, sv, perm, KW);
    }
}
#undef SVD_VALUES
#undef SVD_ACC

/* z <- G z = H_0 .. H_{p-1} z over the first w entries (the rest of z is zero and
 * stays so), z held in a local array (registers) across the reflections */
static inline void apply_g_w(double *z, const double X[][NL], const double *beta, int p,
                             const int w)
{
    double y[NL];
    int i, l;
    HPFC_UNROLL
    for (l = 0; l < NL; ++l) y[l] = l < w ? z[l] : 0.0; /* all set: -Os cannot prove w */
    for (i = p - 1; i >= 0; --i) reflect_w(y, X[i], beta[i], w);
    HPFC_UNROLL
    for (l = 0; l < w; ++l) z[l] = y[l];
}

/* z <- G e_q (zero beyond w): the first reflection of a unit vector needs no dot
 * product, e_q - beta v_q v */
static inline void apply_g_unit_w(double *z, int q, const double X[][NL], const double *beta,
                                  int p, const int w)
{
    double y[NL];
    int i, l;
    const double g = beta[p - 1] * X[p - 1][q];
    HPFC_UNROLL
    for (l = 0; l < NL; ++l) y[l] = l < w ? 0.0 - g * X[p - 1][l] : 0.0;
    y[q] = 1.0 - g * X[p - 1][q]; /* q < w */
    for (i = p - 2; i >= 0; --i) reflect_w(y, X[i], beta[i], w);
    HPFC_UNROLL
    for (l = 0; l < NL; ++l) z[l] = l < w ? y[l] : 0.0;
}

/* G applied to loc[0] and, for the free directions, to e_p .. e_{p+nf-1}, at the
 * level's width f (a constant for the usual sizes, so the loops unroll) */
static void apply_g_all(double (*loc)[NL], int nf, const double X[][NL], const double *beta,
                        int p, int f)
{
    int j;
    if (f <= 4) {
        apply_g_w(loc[0], X, beta, p, 4);
        for (j = 0; j < nf; ++j) apply_g_unit_w(loc[1 + j], p + j, X, beta, p, 4);
    } else {
        apply_g_w(loc[0], X, beta, p, NL);
        for (j = 0; j < nf; ++j) apply_g_unit_w(loc[1 + j], p + j, X, beta, p, NL);
    }
}

/* The second chance of full_rank_certain_w for a wide level (T = L = K'), taken when
 * the Frobenius bounds missed by less than half: with M = W'W and N = T'T,
 * 1 / s_min^2 = lambda_max(M) <= ||M||_F and s_max^2 = lambda_max(N) <= ||N||_F, which
 * overestimate by at most sqrt(p) where the traces ||W||_F^2 and ||T||_F^2 may
 * overestimate p times. So rtol^4 ||N||_F^2 ||M||_F^2 < 1 and (atol / unscale)^4
 * ||M||_F^2 < 1 decide, asked with a 1e-4 margin: the caller checked ||T||_F ||W||_F <=
 * 1e8, so the computed W is within 1e-6 ||W||_F of the exact one and M within 2e-6
 * ||W||_F^2 <= 2e-6 sqrt(p) ||M||_F; N is exact to p eps. inv is the first bound's
 * diagonal of W. W is formed again, in the first bound's order, and held packed by
 * columns (its lower triangle, 28 entries, rows p.. zero): the first bound holds one
 * column only, so that level_add's frame stays within the stack bound, and this frame
 * is small too. T's column i is K's row i, zero beyond p, so every dot product runs to
 * NL and unrolls. Out of line: it runs only on the few levels near the cut-off. */
#define WP(j) ((j) * NL - (j) * ((j) - 1) / 2 - (j)) /* W(i, j), i >= j, at W[WP(j) + i] */
static HPFC_NOINLINE int full_rank_second(const jacobi_row *K, int p, const double *inv,
                                          double unscale, const hpfc_pinv_tol *tol)
{
    double W[NL * (NL + 1) / 2], m2 = 0.0, n2 = 0.0, fl, r2;
    int i, j, l;
    HPFC_UNROLL
    for (j = 0; j < NL; ++j) {
        double *w = W + WP(j);
        HPFC_UNROLL
        for (i = j; i < NL; ++i) {
            double t = 0.0;
            if (i >= p) {
                w[i] = 0.0;
                continue;
            }
            if (i == j) {
                w[i] = inv[i];
                continue;
            }
            HPFC_UNROLL
            for (l = j; l < i; ++l) t += K[l][i] * w[l];
            w[i] = -t * inv[i];
        }
    }
    /* ||M||_F^2 and ||N||_F^2 from the columns' dot products: column j of a lower
     * triangle is zero above row j, so <c_i, c_j> (i <= j) runs over rows j.. */
    HPFC_UNROLL
    for (i = 0; i < NL; ++i) {
        HPFC_UNROLL
        for (j = i; j < NL; ++j) {
            const double *wi = W + WP(i), *wj = W + WP(j);
            double gm = 0.0, gn = 0.0;
            if (j >= p) break;
            HPFC_UNROLL
            for (l = j; l < NL; ++l) {
                gm += wi[l] * wj[l];
                gn += K[i][l] * K[j][l];
            }
            m2 += (i == j ? 1.0 : 2.0) * gm * gm;
            n2 += (i == j ? 1.0 : 2.0) * gn * gn;
        }
    }
    r2 = tol->rtol * tol->rtol;
    if (!(r2 * r2 * n2 * m2 * (1.0 + 1e-4) < 1.0)) return 0;
    fl = tol->atol / unscale;
    fl *= fl;
    return fl * fl * m2 * (1.0 + 1e-4) < 1.0;
}
#undef WP

/* 1 when the exact rule is certain to keep all p singular values of the level's
 * triangle T = K' without computing them. T is lower triangular when wide (K = L') and
 * upper when tall (K = L); T' has the same singular values, so W below inverts whichever
 * of the two is lower, whose entry (i, l) is K[l][i] (wide) or K[i][l] (tall). With
 * s_min >= 1 / ||W||_F and s_max <= ||T||_F = sqrt(fc), every s_i > max(rtol s_max,
 * atol / unscale) follows from rtol ||T||_F ||W||_F < 1 and atol ||W||_F < unscale.
 * Both are asked with a 1e-6 margin, and only where ||T||_F ||W||_F <= 1e8: there the
 * computed W is within 2 p eps 1e8 < 1e-6 of the exact one (triangular inversion,
 * Higham ch. 8), so a yes is never wrong. An overflow, a zero pivot or a NaN gives no:
 * then the singular values decide, as always. W is formed a column at a time (column j
 * needs only its own entries above), so one column is held. tol has been checked valid.
 * A level this misses by less than half may be settled by full_rank_second (above). */
HPFC_INLINE int full_rank_certain_w(const jacobi_row *K, int p, double fc, double unscale,
                                    const hpfc_pinv_tol *tol, const int tall)
{
    double inv[NL], col[NL], wf = 0.0, kf;
    int i, j, l;
    for (i = 0; i < p; ++i) {
        const double d = K[i][i];
        if (!(fabs(d) > 0.0)) return 0;
        inv[i] = 1.0 / d;
    }
    for (j = 0; j < p; ++j) {
        col[j] = inv[j];
        wf += inv[j] * inv[j];
        for (i = j + 1; i < p; ++i) {
            double t = 0.0;
            for (l = j; l < i; ++l) t += (tall ? K[i][l] : K[l][i]) * col[l];
            col[i] = -t * inv[i];
            wf += col[i] * col[i];
        }
    }
    wf = sqrt(wf);
    kf = sqrt(fc) * wf;
    if (!(kf <= 1e8)) return 0;
    if (tol->rtol * kf * (1.0 + 1e-6) < 1.0 && tol->atol * wf * (1.0 + 1e-6) < unscale)
        return 1;
    /* Missed by less than half: the tighter bounds may still settle it, where they cost
     * less than the sweeps they save (under five rows two sweeps and the discs cost
     * about half the bound's 700 instructions; at seven, ten times as much). */
    if (!tall && p >= 5 && tol->rtol * kf < 1.5 && tol->atol * wf < 1.5 * unscale)
        return full_rank_second(K, p, inv, unscale, tol);
    return 0;
}

static int full_rank_certain(const jacobi_row *K, int p, double fc, double unscale,
                             const hpfc_pinv_tol *tol, int tall)
{
    return tall ? full_rank_certain_w(K, p, fc, unscale, tol, 1)
                : full_rank_certain_w(K, p, fc, unscale, tol, 0);
}

/* M's singular values s[0..p), descending, from the p rows of K = T' (destroyed; sv,
 * perm: the caller's scratch), by the value-only sweeps or, with acc, by the sweeps that
 * carry the rotations along (*aw: where they start). Returns the sweeps, or -1 if the
 * bound was reached (s then holds the best effort). */
static int level_sv(jacobi_row *K, int p, double fc, double unscale, int acc,
                    const gram_cert *cert, double *s, double *sv, int *perm, int *aw)
{
    int i;
    const int sweeps = svd_of_rows(K, p, jacobi_zero2(fc), acc, cert, sv, perm, aw);
    if (sweeps == SVD_CERTAIN) return sweeps;
    for (i = 0; i < p; ++i) s[i] = sv[perm[i]] * unscale;
    return sweeps;
}

int hpfc_level_values(const hpfc_level_factor *fac, double s[HPFC_MAT_MAX])
{
    jacobi_row K[NJ];
    double sv[NJ];
    int perm[NJ];
    int i, l, p, aw;
    if (s == NULL) return -1;
    for (i = 0; i < HPFC_MAT_MAX; ++i) s[i] = 0.0;
    if (fac == NULL || fac->p < 0 || fac->p > NJ) return -1;
    p = fac->p;
    if (p == 0) return 0;
    for (i = 0; i < p; ++i)
        for (l = 0; l < KW; ++l) K[i][l] = l < p ? fac->K[i][l] : 0.0;
    /* the level's own sweeps on the same rows: the same values to the last bit */
    if (level_sv(K, p, fac->fc, fac->unscale, fac->acc != 0, NULL, s, sv, perm, &aw) < 0) {
        for (i = 0; i < HPFC_MAT_MAX; ++i) s[i] = 0.0;
        return -1;
    }
    return p;
}

/* hpfc_task_add and hpfc_level_add; values: always compute the singular values;
 * only_whole: a level that loses rank is left out (HPFC_LEVEL_WHOLE) */
static hpfc_status level_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                             const hpfc_pinv_tol *tol, const hpfc_level_damping *damp,
                             double *qdd, hpfc_svd *svd_ws, int *rank, int values,
                             int only_whole, hpfc_level_factor *fac)
{
    double X[NL][NL];               /* C or C', then the reflections; at the end the new
                                       free basis in joint space */
    jacobi_row K[NJ];               /* rows of the Jacobi problem, K = T' before the sweeps */
    double loc[NJ + 1][NL];         /* dq and the new free directions, free coordinates */
    double beta[NL], r[NL], sv[NJ], qp[NJ], dq[NJ];
    double rn[NL];                  /* squared norms of X's rows: the pivot choice (wide) */
    const double *qv;
    double fc, scale, unscale, lam2 = 0.0;
    hpfc_pinv_tol sure;             /* the fast path's bound: above atol and damp->eps */
    int perm[NJ];
    int i, j, l, m, n, k, f, p, wide, kept, nf, valid, acc, aw = 0;

    if (rank) *rank = 0;
    if (fac) fac->p = 0;
    if (ns == NULL || A == NULL || b == NULL || tol == NULL || qdd == NULL || svd_ws == NULL)
        return HPFC_E_NULL;
    m = A->rows;
    n = ns->n;
    k = ns->k;
    if (n < 1 || n > HPFC_MAX_DOF || k < 0 || k > n) return HPFC_E_DIM;
    if (A->cols != n || m < 1 || m > HPFC_MAT_MAX) return HPFC_E_DIM;
    f = n - k;

    svd_ws->m = m;
    svd_ws->n = n;
    svd_ws->k = 0;
    svd_ws->sweeps = 0;
    svd_ws->U.rows = svd_ws->U.cols = 0;
    svd_ws->V.rows = svd_ws->V.cols = 0;
    for (i = 0; i < HPFC_MAT_MAX; ++i) svd_ws->s[i] = 0.0;
    if (f == 0) /* nothing left: rank 0 */
        return hpfc_mat_is_finite(A) ? HPFC_OK : HPFC_E_NONFINITE;

    if (n == NJ) {
        qv = qdd;
    } else {
        for (j = 0; j < NJ; ++j) qp[j] = j < n ? qdd[j] : 0.0;
        qv = qp;
    }

    /* r = b - A qdd, and C = A Z' as the rows of X (wide) or as its columns (tall), a row
     * of A at a time at width NJ (zero-padded when n < NJ). Every entry of A reaches C
     * (0 * NaN is NaN), so a NaN or Inf in A shows in ||C||_F. */
    wide = m <= f;
    p = wide ? m : f;
    if (!wide)
        for (i = 0; i < p; ++i) {
            HPFC_UNROLL
            for (l = 0; l < NL; ++l) X[i][l] = 0.0;
        }
    for (i = 0; i < m; ++i) {
        double ct[NL], ap[NJ];
        double *c = wide ? X[i] : ct;   /* a wide level's row of C is a row of X */
        const double *ar = A->a[i];
        if (n < NJ) {
            for (j = 0; j < NJ; ++j) ap[j] = j < n ? A->a[i][j] : 0.0;
            ar = ap;
        }
        r[i] = b[i] - dot_w(ar, qv, NJ);
        if (ns->form == HPFC_NS_BASIS) {
            HPFC_UNROLL
            for (l = 0; l < NL; ++l) c[l] = l < f ? dot_w(ar, ns->Z[l], NJ) : 0.0;
        } else {
            HPFC_UNROLL
            for (l = 0; l < NL; ++l) c[l] = l < NJ ? ar[l] : 0.0;
        }
        if (!wide)
            for (l = 0; l < f; ++l) X[l][i] = c[l];
    }
    fc = 0.0;
    for (i = 0; i < p; ++i) {
        rn[i] = dot_w(X[i], X[i], NL);
        fc += rn[i];
    }
    /* An exact power-of-two scaling (no rounding) when the entries are far from 1, so
     * that squared norms neither overflow nor underflow whatever the units of A. */
    scale = unscale = 1.0;
    if (!(fc >= 0x1p-60 && fc <= 0x1p60)) {
        /* far from 1 (squares possibly over- or underflowed), zero, or NaN (a NaN or
         * Inf in A) */
        double amax = 0.0;
        int e;
        if (!hpfc_mat_is_finite(A)) return HPFC_E_NONFINITE;
        for (i = 0; i < p; ++i)
            for (l = 0; l < NL; ++l)
                if (fabs(X[i][l]) > amax) amax = fabs(X[i][l]);
        if (!hpfc_is_finite(amax)) return HPFC_E_NONFINITE; /* C itself overflowed */
        if (amax == 0.0) amax = 1.0;                    /* C = 0: nothing to scale */
        (void)frexp(amax, &e);
        unscale = ldexp(1.0, e);
        scale = 1.0 / unscale;
        fc = 0.0;
        for (i = 0; i < p; ++i) {
            for (l = 0; l < NL; ++l) X[i][l] *= scale;
            rn[i] = dot_w(X[i], X[i], NL);
            fc += rn[i];
        }
    }
    lq(X, p, wide, K, beta, r, rn, wide ? f : m);

    /* t = r (wide) or the first p entries of P' r (tall), kept in r */
    if (!wide) {
        for (i = m; i < NL; ++i) r[i] = 0.0;
        for (i = 0; i < p; ++i) reflect_w(r, X[i], beta[i], NL);
    }

    /* The full-rank result (the usual case), while K is still T': loc[0] = pinv(T) t =
     * T^-1 t, T[i][j] = K[j][i] (forward substitution when T = L, wide; backward when
     * T = L', tall); with G applied (wide) once the rank is known, and loc[1 + j] = G e_{p+j}. */
    HPFC_UNROLL
    for (l = 0; l < NL; ++l) loc[0][l] = 0.0;
    {
        double *u = loc[0];
        if (wide) {
            for (i = 0; i < p; ++i) {
                double s = r[i];
                for (j = 0; j < i; ++j) s -= K[j][i] * u[j];
                u[i] = s / K[i][i];
            }
        } else {
            for (i = p - 1; i >= 0; --i) {
                double s = r[i];
                for (j = i + 1; j < p; ++j) s -= K[j][i] * u[j];
                u[i] = s / K[i][i];
            }
        }
        if (scale != 1.0)
            for (i = 0; i < p; ++i) u[i] *= scale;
    }
    valid = tol->rtol >= 0.0 && tol->rtol <= DBL_MAX && tol->atol >= 0.0 && tol->atol <= DBL_MAX;
    if (damp != NULL && !(damp->lambda_max > 0.0)) damp = NULL;
    /* A level that may keep fewer rows than it has or be damped needs the rotations when
     * its values decide: they are carried along in the one pass that finds the values.
     * A level wanted whole (undamped) is used only at full rank, by its triangle. */
    acc = !only_whole || damp != NULL;
    if (fac) {
        fac->p = p;
        fac->fc = fc;
        fac->unscale = unscale;
        fac->acc = acc;
        for (i = 0; i < p; ++i) { /* whole rows: K's are zero beyond p */
            HPFC_UNROLL
            for (l = 0; l < HPFC_MAT_MAX; ++l) fac->K[i][l] = K[i][l];
        }
    }
    sure = *tol;
    if (damp != NULL && damp->eps > sure.atol) sure.atol = damp->eps;
    kept = 0;
    /* A tall level wanted whole has lost rank whatever its values: they say how much. */
    if (!values && valid && (wide || !only_whole) &&
        full_rank_certain((const jacobi_row *)K, p, fc, unscale, &sure, !wide)) {
        kept = p; /* the usual case: no singular values needed */
    } else {
        /* the singular values of T (= those of M that can be non-zero); a level wanted
         * whole stops its sweeps once its full rank is certain */
        gram_cert cert;
        const int certify = only_whole && !acc && !values && valid;
        int sweeps;
        if (certify) {
            const double fl = tol->atol / unscale;
            cert.rtol2 = tol->rtol * tol->rtol * (1.0 + 1e-6);
            cert.floor2 = fl * fl * (1.0 + 1e-6);
            cert.slack = 1e-12 * fc;
        }
        sweeps = level_sv(K, p, fc, unscale, acc, certify ? &cert : NULL, svd_ws->s, sv, perm,
                          &aw);
        if (sweeps == SVD_CERTAIN) {
            kept = p; /* svd_ws->k stays 0: the values were not finished */
        } else {
            svd_ws->sweeps = sweeps < 0 ? HPFC_SVD_MAX_SWEEPS : sweeps;
            svd_ws->k = p;
            if (sweeps < 0) return HPFC_E_NO_CONVERGENCE;
            /* the truncation rule of hpfc_svd_rank: s_i > max(rtol s_0, atol) */
            if (valid) {
                double thr = tol->rtol * svd_ws->s[0];
                if (thr < tol->atol) thr = tol->atol;
                while (kept < p && svd_ws->s[kept] > thr) ++kept;
            }
            if (damp != NULL && kept > 0 && svd_ws->s[kept - 1] < damp->eps) {
                const double q = svd_ws->s[kept - 1] / damp->eps;
                lam2 = damp->lambda_max * damp->lambda_max * (1.0 - q * q) * scale * scale;
            }
        }
    }
    if (only_whole && kept < m) {
        if (rank) *rank = kept;
        return HPFC_OK; /* the caller stops: no partial solution to compute */
    }
    if (kept == 0) return HPFC_OK;
    nf = f - kept;
    if (kept == p && wide) {
        apply_g_all(loc, nf, (const double(*)[NL])X, beta, p, f);
    }
    if (kept < p || lam2 > 0.0) {
        /* Rank-deficient or damped (so acc: the sweeps above carried the rotations): T =
         * Y S J, K_i = [s_i y_i' | J_i]. pinv(T) t = sum over kept i of J_i (K_i . t) /
         * (s_i^2 + lambda^2) (lambda = 0 undamped); the free directions are E J_i' for
         * the other i and G e_q for q >= p (wide). */
        for (j = 0; j <= nf; ++j) {
            HPFC_UNROLL
            for (l = 0; l < NL; ++l) loc[j][l] = 0.0;
        }
        for (i = 0; i < kept; ++i) {
            const double *ki = K[perm[i]];
            double c = 0.0;
            for (l = 0; l < p; ++l) c += ki[l] * r[l];
            c *= scale / (sv[perm[i]] * sv[perm[i]] + lam2);
            for (l = 0; l < p; ++l) loc[0][l] += ki[aw + l] * c;
        }
        for (j = 0; j < nf; ++j) {
            const int q = kept + j;
            if (q < p)
                for (l = 0; l < p; ++l) loc[1 + j][l] = K[perm[q]][aw + l];
            else
                loc[1 + j][q] = 1.0;
        }
        if (wide)
            for (j = 0; j <= nf; ++j) apply_g_w(loc[j], (const double(*)[NL])X, beta, p, NL);
    }

    /* to the joint space: dq = Z' loc[0], Z_new = rows Z' loc[1 + j] (formed in X, whose
     * reflections are no longer needed) */
    to_joint(ns, loc[0], dq);
    if (ns->form == HPFC_NS_IDENTITY) {
        for (j = 0; j < nf; ++j) {
            HPFC_UNROLL
            for (l = 0; l < NJ; ++l) ns->Z[j][l] = loc[1 + j][l]; /* zero beyond n */
        }
        ns->form = HPFC_NS_BASIS;
    } else {
        for (j = 0; j < nf; ++j) to_joint(ns, loc[1 + j], X[j]);
        for (j = 0; j < nf; ++j) {
            HPFC_UNROLL
            for (l = 0; l < NJ; ++l) ns->Z[j][l] = X[j][l];
        }
    }

    if (n == NJ) {
        HPFC_UNROLL
        for (j = 0; j < NJ; ++j) qdd[j] += dq[j];
    } else {
        for (j = 0; j < n; ++j) qdd[j] += dq[j];
    }
    ns->k = k + kept;
    if (rank) *rank = kept;
    return HPFC_OK;
}

hpfc_status hpfc_task_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                          const hpfc_pinv_tol *tol, double *qdd, const hpfc_mat *M_ws,
                          hpfc_svd *svd_ws, int *rank)
{
    if (rank) *rank = 0;
    if (M_ws == NULL) return HPFC_E_NULL;
    return level_add(ns, A, b, tol, NULL, qdd, svd_ws, rank, 1, 0, NULL);
}

hpfc_status hpfc_level_add(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                           const hpfc_pinv_tol *tol, double *qdd, hpfc_svd *svd_ws,
                           int *rank, hpfc_level_factor *fac, unsigned flags)
{
    return hpfc_level_add_damped(ns, A, b, tol, NULL, qdd, svd_ws, rank, fac, flags);
}

hpfc_status hpfc_level_add_damped(hpfc_nullspace *ns, const hpfc_mat *A, const double *b,
                                  const hpfc_pinv_tol *tol, const hpfc_level_damping *damp,
                                  double *qdd, hpfc_svd *svd_ws, int *rank,
                                  hpfc_level_factor *fac, unsigned flags)
{
    return level_add(ns, A, b, tol, damp, qdd, svd_ws, rank, 0, (flags & HPFC_LEVEL_WHOLE) != 0,
                     fac);
}
