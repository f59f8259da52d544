#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drillstring/models/fe_linalg.h"

static int imin(int a, int b) { return a < b ? a : b; }
static int imax(int a, int b) { return a > b ? a : b; }

/* ---- band ---------------------------------------------------------------------- */

void band_matvec(int n, int bw, const double *a, const double *x, double *y)
{
    int i, j;
    for (i = 0; i < n; i++) {
        const double *row = a + (size_t)i * (size_t)(2 * bw + 1) + bw - i;
        double s = 0.0;
        for (j = imax(0, i - bw); j <= imin(n - 1, i + bw); j++) s += row[j] * x[j];
        y[i] = s;
    }
}

int band_lu(int n, int bw, double *a)
{
    int i, j, k;
    for (k = 0; k < n; k++) {
        double pivot = BAND_AT(a, bw, k, k);
        int last = imin(n - 1, k + bw);
        if (pivot == 0.0 || !isfinite(pivot)) return 1;
        for (i = k + 1; i <= last; i++) {
            double l = BAND_AT(a, bw, i, k) / pivot;
            BAND_AT(a, bw, i, k) = l;
            if (l != 0.0)
                for (j = k + 1; j <= last; j++) BAND_AT(a, bw, i, j) -= l * BAND_AT(a, bw, k, j);
        }
    }
    return 0;
}

void band_lu_solve(int n, int bw, const double *lu, double *b)
{
    int i, j, w = 2 * bw + 1;
    for (i = 0; i < n; i++) {
        const double *row = lu + (size_t)i * (size_t)w + bw - i; /* row[j] = (i, j) */
        double s = b[i];
        for (j = imax(0, i - bw); j < i; j++) s -= row[j] * b[j];
        b[i] = s;
    }
    for (i = n - 1; i >= 0; i--) {
        const double *row = lu + (size_t)i * (size_t)w + bw - i;
        int last = imin(n - 1, i + bw);
        double s = b[i];
        for (j = i + 1; j <= last; j++) s -= row[j] * b[j];
        b[i] = s / row[i];
    }
}

/* ---- block-diagonal band ------------------------------------------------------------- */

void blocks_layout(BlockLayout *l)
{
    int b;
    l->total = 0;
    for (b = 0; b < l->count; b++) {
        l->start[b] = l->total;
        l->total += (size_t)l->size[b] * (size_t)(2 * l->bw[b] + 1);
    }
}

double *blocks_at(const BlockLayout *l, double *a, int i, int j)
{
    int b;
    for (b = 0; b < l->count; b++) {
        int o = l->offset[b];
        if (i >= o && i < o + l->size[b]) {
            if (j < o || j >= o + l->size[b] || j - i > l->bw[b] || i - j > l->bw[b]) return NULL;
            return &BAND_AT(a + l->start[b], l->bw[b], i - o, j - o);
        }
    }
    return NULL;
}

static int all_zero(const double *x, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (x[i] != 0.0) return 0;
    return 1;
}

void blocks_matvec(const BlockLayout *l, const double *a, const double *x, double *y)
{
    int b;
    for (b = 0; b < l->count; b++) {
        int o = l->offset[b], n = l->size[b];
        if (all_zero(x + o, n)) memset(y + o, 0, (size_t)n * sizeof *y);
        else
            band_matvec(n, l->bw[b], a + l->start[b], x + o, y + o);
    }
}

int blocks_lu(const BlockLayout *l, double *a)
{
    int b;
    for (b = 0; b < l->count; b++)
        if (band_lu(l->size[b], l->bw[b], a + l->start[b])) return 1;
    return 0;
}

void blocks_lu_solve(const BlockLayout *l, const double *lu, double *x)
{
    int b;
    for (b = 0; b < l->count; b++) {
        int o = l->offset[b], n = l->size[b];
        if (!all_zero(x + o, n)) band_lu_solve(n, l->bw[b], lu + l->start[b], x + o);
    }
}

/* ---- dense --------------------------------------------------------------------- */

int dense_lu(int n, double *a, int *pivot)
{
    int i, j, k;
    for (k = 0; k < n; k++) {
        int p = k;
        double big = fabs(a[k * n + k]);
        for (i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > big) big = fabs(a[i * n + k]), p = i;
        if (big == 0.0 || !isfinite(big)) return 1;
        pivot[k] = p;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
        for (i = k + 1; i < n; i++) {
            double l = a[i * n + k] / a[k * n + k];
            a[i * n + k] = l;
            if (l != 0.0)
                for (j = k + 1; j < n; j++) a[i * n + j] -= l * a[k * n + j];
        }
    }
    return 0;
}

void dense_lu_solve(int n, const double *lu, const int *pivot, double *b)
{
    int i, j;
    for (i = 0; i < n; i++) {
        double t = b[pivot[i]];
        b[pivot[i]] = b[i];
        b[i] = t;
        for (j = 0; j < i; j++) b[i] -= lu[i * n + j] * b[j];
    }
    for (i = n - 1; i >= 0; i--) {
        for (j = i + 1; j < n; j++) b[i] -= lu[i * n + j] * b[j];
        b[i] /= lu[i * n + i];
    }
}

int dense_cholesky(int n, double *a)
{
    int i, j, k;
    for (j = 0; j < n; j++) {
        double d = a[j * n + j];
        for (k = 0; k < j; k++) d -= a[j * n + k] * a[j * n + k];
        if (!(d > 0.0) || !isfinite(d)) return 1;
        d = sqrt(d);
        a[j * n + j] = d;
        for (i = j + 1; i < n; i++) {
            double s = a[i * n + j];
            for (k = 0; k < j; k++) s -= a[i * n + k] * a[j * n + k];
            a[i * n + j] = s / d;
        }
        for (i = 0; i < j; i++) a[i * n + j] = 0.0; /* keep only L */
    }
    return 0;
}

/* ---- symmetric eigenproblem ----------------------------------------------------- */

/* Reduce a to tridiagonal form T = Q^T a Q by Householder reflections; d, e get the
 * diagonal and the sub-diagonal, z (if given) gets Q. */
static void tridiagonalize(int n, double *a, double *d, double *e, double *z, double *v, double *p)
{
    int i, j, k;
    if (z) {
        memset(z, 0, (size_t)n * (size_t)n * sizeof *z);
        for (i = 0; i < n; i++) z[i * n + i] = 1.0;
    }
    for (k = 0; k + 2 < n; k++) {
        int m = n - k - 1; /* size of the trailing block a[k+1.., k+1..] */
        double norm = 0.0, alpha, vv = 0.0, beta, kk = 0.0;
        for (i = 0; i < m; i++) norm += a[(k + 1 + i) * n + k] * a[(k + 1 + i) * n + k];
        norm = sqrt(norm);
        if (norm == 0.0) continue;
        alpha = a[(k + 1) * n + k] > 0 ? -norm : norm;
        for (i = 0; i < m; i++) v[i] = a[(k + 1 + i) * n + k];
        v[0] -= alpha;
        for (i = 0; i < m; i++) vv += v[i] * v[i];
        if (vv == 0.0) continue;
        beta = 2.0 / vv;
        /* p = beta A' v, w = p - (beta v.p / 2) v, A' -= v w^T + w v^T */
        for (i = 0; i < m; i++) {
            double s = 0.0;
            for (j = 0; j < m; j++) s += a[(k + 1 + i) * n + k + 1 + j] * v[j];
            p[i] = beta * s;
        }
        for (i = 0; i < m; i++) kk += v[i] * p[i];
        kk *= 0.5 * beta;
        for (i = 0; i < m; i++) p[i] -= kk * v[i];
        for (i = 0; i < m; i++)
            for (j = 0; j < m; j++) a[(k + 1 + i) * n + k + 1 + j] -= v[i] * p[j] + p[i] * v[j];
        a[(k + 1) * n + k] = a[k * n + k + 1] = alpha;
        for (i = 1; i < m; i++) a[(k + 1 + i) * n + k] = a[k * n + k + 1 + i] = 0.0;
        if (z)
            for (i = 0; i < n; i++) {
                double s = 0.0;
                for (j = 0; j < m; j++) s += z[i * n + k + 1 + j] * v[j];
                s *= beta;
                for (j = 0; j < m; j++) z[i * n + k + 1 + j] -= s * v[j];
            }
    }
    for (i = 0; i < n; i++) d[i] = a[i * n + i];
    for (i = 0; i + 1 < n; i++) e[i] = a[(i + 1) * n + i];
}

/* Implicit symmetric QR steps with Wilkinson shifts on (d, e), rotations
 * accumulated into the columns of z. */
static int tridiagonal_qr(int n, double *d, double *e, double *z)
{
    int q = n - 1, iterations = 0, i;
    while (q > 0) {
        int p, k;
        double dd, ee, mu, x, y;
        for (i = 0; i < q; i++)
            if (fabs(e[i]) <= DBL_EPSILON * (fabs(d[i]) + fabs(d[i + 1]))) e[i] = 0.0;
        while (q > 0 && e[q - 1] == 0.0) q--;
        if (q == 0) break;
        p = q - 1;
        while (p > 0 && e[p - 1] != 0.0) p--;
        if (++iterations > 50 * n) return 1;
        dd = 0.5 * (d[q - 1] - d[q]);
        ee = e[q - 1];
        mu = d[q] - ee * ee / (dd + copysign(hypot(dd, ee), dd));
        x = d[p] - mu;
        y = e[p];
        for (k = p; k < q; k++) {
            double r = hypot(x, y), c = 1.0, s = 0.0, a, b, cc;
            if (r > 0.0) c = x / r, s = y / r;
            if (k > p) e[k - 1] = r;
            a = d[k], b = e[k], cc = d[k + 1];
            d[k] = c * c * a + 2.0 * c * s * b + s * s * cc;
            d[k + 1] = s * s * a - 2.0 * c * s * b + c * c * cc;
            e[k] = c * s * (cc - a) + (c * c - s * s) * b;
            if (k + 1 < q) {
                y = s * e[k + 1];
                e[k + 1] *= c;
                x = e[k];
            }
            if (z)
                for (i = 0; i < n; i++) {
                    double zk = z[i * n + k], zk1 = z[i * n + k + 1];
                    z[i * n + k] = c * zk + s * zk1;
                    z[i * n + k + 1] = -s * zk + c * zk1;
                }
        }
    }
    return 0;
}

int symmetric_eigen(int n, double *a, double *w, double *z)
{
    double *work = (double *)malloc((size_t)(3 * n + 1) * sizeof *work);
    int i, j, k, failed;
    if (!work) return 1;
    tridiagonalize(n, a, w, work, z, work + n, work + 2 * n);
    failed = tridiagonal_qr(n, w, work, z);
    free(work);
    if (failed) return 1;
    for (i = 0; i < n; i++) { /* selection sort, ascending */
        k = i;
        for (j = i + 1; j < n; j++)
            if (w[j] < w[k]) k = j;
        if (k == i) continue;
        {
            double t = w[i];
            w[i] = w[k];
            w[k] = t;
        }
        if (z)
            for (j = 0; j < n; j++) {
                double t = z[j * n + i];
                z[j * n + i] = z[j * n + k];
                z[j * n + k] = t;
            }
    }
    return 0;
}

/* solve L x = b (forward), L lower triangular row-major */
static void forward(int n, const double *l, double *b)
{
    int i, j;
    for (i = 0; i < n; i++) {
        double s = b[i];
        for (j = 0; j < i; j++) s -= l[i * n + j] * b[j];
        b[i] = s / l[i * n + i];
    }
}

/* solve L^T x = b (backward) */
static void backward(int n, const double *l, double *b)
{
    int i, j;
    for (i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (j = i + 1; j < n; j++) s -= l[j * n + i] * b[j];
        b[i] = s / l[i * n + i];
    }
}

int generalized_eigen(int n, double *k, double *m, double *w, double *phi)
{
    double *col = (double *)malloc((size_t)n * sizeof *col);
    double *c = (double *)malloc((size_t)n * (size_t)n * sizeof *c);
    int i, j, status = 0;
    if (!col || !c) {
        status = 3;
        goto done;
    }
    if (dense_cholesky(n, m)) {
        status = 1;
        goto done;
    }
    /* W = L^-1 K, kept in k row by row: column j of K -> column j of W */
    for (j = 0; j < n; j++) {
        for (i = 0; i < n; i++) col[i] = k[i * n + j];
        forward(n, m, col);
        for (i = 0; i < n; i++) k[i * n + j] = col[i];
    }
    /* C = L^-1 W^T: column j of C from row j of W */
    for (j = 0; j < n; j++) {
        for (i = 0; i < n; i++) col[i] = k[j * n + i];
        forward(n, m, col);
        for (i = 0; i < n; i++) c[i * n + j] = col[i];
    }
    for (i = 0; i < n; i++)
        for (j = 0; j < i; j++) c[i * n + j] = c[j * n + i] = 0.5 * (c[i * n + j] + c[j * n + i]);
    if (symmetric_eigen(n, c, w, phi)) {
        status = 2;
        goto done;
    }
    if (phi) /* x = L^-T z, column by column */
        for (j = 0; j < n; j++) {
            for (i = 0; i < n; i++) col[i] = phi[i * n + j];
            backward(n, m, col);
            for (i = 0; i < n; i++) phi[i * n + j] = col[i];
        }
done:
    free(col);
    free(c);
    return status;
}
