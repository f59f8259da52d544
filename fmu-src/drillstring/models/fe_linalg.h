/* Small dense and banded linear algebra for the finite-element model (no LAPACK).
 *
 * Band matrices of order n and half bandwidth bw are stored row by row with the
 * 2 bw + 1 diagonals side by side: entry (i, j), |i - j| <= bw, at
 * a[i * (2 bw + 1) + j - i + bw].  Dense matrices are row-major. */
#ifndef FE_LINALG_H
#define FE_LINALG_H

#define BAND_AT(a, bw, i, j) ((a)[(size_t)(i) * (size_t)(2 * (bw) + 1) + (size_t)((j) - (i) + (bw))])

/* y = A x (band) */
void band_matvec(int n, int bw, const double *a, const double *x, double *y);
/* LU factorization in place without pivoting (the FE matrices have a positive
 * definite symmetric part); returns 1 on a zero or non-finite pivot */
int band_lu(int n, int bw, double *a);
/* solve LU x = b in place (b becomes x) */
void band_lu_solve(int n, int bw, const double *lu, double *b);

/* Block-diagonal matrices of band blocks: block b covers the rows and columns
 * offset[b] .. offset[b] + size[b] - 1 with half bandwidth bw[b], stored as a band
 * matrix from a + start[b].  The operations skip a block whose input is all zero
 * (its output is then exactly zero), so an unexcited block costs nothing. */
#define MAX_BLOCKS 3
typedef struct {
    int count, offset[MAX_BLOCKS], size[MAX_BLOCKS], bw[MAX_BLOCKS];
    size_t start[MAX_BLOCKS], total;
} BlockLayout;

/* fill start[] and total from count, offset, size, bw */
void blocks_layout(BlockLayout *l);
/* the entry (i, j), or NULL if it lies outside the blocks' bands */
double *blocks_at(const BlockLayout *l, double *a, int i, int j);
void blocks_matvec(const BlockLayout *l, const double *a, const double *x, double *y);
int blocks_lu(const BlockLayout *l, double *a);
void blocks_lu_solve(const BlockLayout *l, const double *lu, double *b);

/* LU with partial pivoting in place; returns 1 if singular */
int dense_lu(int n, double *a, int *pivot);
void dense_lu_solve(int n, const double *lu, const int *pivot, double *b);

/* Cholesky a = L L^T in place (lower triangle holds L); returns 1 if a is not
 * positive definite */
int dense_cholesky(int n, double *a);

/* Eigenvalues (ascending) and, if z is not NULL, orthonormal eigenvectors (the
 * columns of z, n x n) of the symmetric matrix a, which is destroyed.
 * Householder tridiagonalization and the implicit QL/QR iteration with Wilkinson
 * shifts.  Returns 1 if the iteration does not converge. */
int symmetric_eigen(int n, double *a, double *w, double *z);

/* Generalized symmetric problem K x = w M x with M positive definite: eigenvalues
 * ascending in w, and if phi is not NULL the M-orthonormal eigenvectors (columns
 * of phi).  k and m are destroyed.  Returns 1 if M is not positive definite,
 * 2 if the iteration fails, 3 out of memory. */
int generalized_eigen(int n, double *k, double *m, double *w, double *phi);

#endif
