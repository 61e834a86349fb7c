/* Small dense linear algebra of the reduced models: N x N matrices (N = JM_COORDINATE_COUNT, the
 * TMJ's coordinates) as N * N doubles in row order, given by a pointer to the first element,
 * and 3-vectors. Header only (static inline), so that the model code inlines it. */
#ifndef JAW_LINEAR_H
#define JAW_LINEAR_H

#include <math.h>
#include "jaw_generated.h"

#define JM_N JM_COORDINATE_COUNT

#if JM_N != 2 && JM_N != 3
#error "the reduced jaw models have two or three coordinates"
#endif

/* The inverse of A (explicit: the 2 x 2 formula, or the adjugate over the determinant). */
static inline void jm_invert(const double *A, double *inverse)
{
#if JM_N == 2
    double r = 1.0 / (A[0] * A[3] - A[1] * A[2]);
    inverse[0] = A[3] * r;
    inverse[1] = -A[1] * r;
    inverse[2] = -A[2] * r;
    inverse[3] = A[0] * r;
#else
    double c0 = A[4] * A[8] - A[5] * A[7], c1 = A[5] * A[6] - A[3] * A[8], c2 = A[3] * A[7] - A[4] * A[6];
    double r = 1.0 / (A[0] * c0 + A[1] * c1 + A[2] * c2);
    inverse[0] = c0 * r;
    inverse[1] = (A[2] * A[7] - A[1] * A[8]) * r;
    inverse[2] = (A[1] * A[5] - A[2] * A[4]) * r;
    inverse[3] = c1 * r;
    inverse[4] = (A[0] * A[8] - A[2] * A[6]) * r;
    inverse[5] = (A[2] * A[3] - A[0] * A[5]) * r;
    inverse[6] = c2 * r;
    inverse[7] = (A[1] * A[6] - A[0] * A[7]) * r;
    inverse[8] = (A[0] * A[4] - A[1] * A[3]) * r;
#endif
}

/* y = A x */
static inline void jm_multiply(const double *A, const double *x, double *y)
{
    int i, j;
    for (i = 0; i < JM_N; i++) {
        y[i] = A[i * JM_N] * x[0];
        for (j = 1; j < JM_N; j++) y[i] += A[i * JM_N + j] * x[j];
    }
}

/* x = A^-1 b */
static inline void jm_solve(const double *A, const double *b, double *x)
{
    double inverse[JM_N * JM_N];
    jm_invert(A, inverse);
    jm_multiply(inverse, b, x);
}

static inline void jm_cross(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static inline double jm_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Scales v to unit length (a zero vector stays zero). */
static inline void jm_unit(double v[3])
{
    double length = sqrt(jm_dot(v, v));
    int i;
    if (length > 0.0) {
        for (i = 0; i < 3; i++) v[i] /= length;
    }
}

#endif
