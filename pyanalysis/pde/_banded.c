/*
 * Banded LU factorisation with partial pivoting, and its solve, for one
 * right-hand side: LAPACK's dgbtf2 and dgbtrs, in LAPACK's band storage, with
 * their inner BLAS calls written out.
 *
 * The PDE's stage matrices have 2 or 3 diagonals either side, so LAPACK
 * spends most of its time calling BLAS once a column (a rank-1 update of at
 * most 3 x 6 entries, a swap, a scaling).  The loops below do the same
 * operations in the same order without the calls, two to four times as fast
 * (docs/performance.md).
 *
 * Storage (LAPACK's): ab is column-major, ldab = 2 kl + ku + 1 rows by n
 * columns; A[i, j] sits at row kl + ku + i - j of column j, and the top kl
 * rows take the fill-in of the row interchanges.  Pivots are 1-based, as
 * LAPACK returns them, so that the factors of either are the other's.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>

#define AB(row, col) ab[(Py_ssize_t)(col) * ldab + (row)]

static int min_int(int a, int b) { return a < b ? a : b; }
static int max_int(int a, int b) { return a > b ? a : b; }

/* dgbtf2: returns LAPACK's info (0, or j + 1 for the first zero pivot U[j, j]).
 * Inlined with the widths as constants, as the solve is (below). */
static inline __attribute__((always_inline)) int
factorise_band(double *ab, int ldab, int n, const int kl, const int ku, int *pivots)
{
    const int kv = ku + kl;
    int info = 0;

    /* the fill-in rows of the first columns start at zero */
    for (int j = ku + 1; j < min_int(kv, n); ++j)
        for (int i = kv - j; i < kl; ++i)
            AB(i, j) = 0.0;

    int ju = 0;  /* the last column that the interchanges so far reach */
    for (int j = 0; j < n; ++j) {
        if (j + kv < n)
            for (int i = 0; i < kl; ++i)
                AB(i, j + kv) = 0.0;

        const int km = min_int(kl, n - 1 - j);
        int jp = 0;  /* the largest |entry| on or below the diagonal, first of equals */
        double largest = fabs(AB(kv, j));
        for (int i = 1; i <= km; ++i)
            if (fabs(AB(kv + i, j)) > largest) {
                largest = fabs(AB(kv + i, j));
                jp = i;
            }
        pivots[j] = j + jp + 1;

        if (AB(kv + jp, j) == 0.0) {
            if (info == 0)
                info = j + 1;
            continue;
        }
        ju = max_int(ju, min_int(j + ku + jp, n - 1));
        if (jp != 0)
            for (int c = 0; c <= ju - j; ++c) {
                const double t = AB(kv + jp - c, j + c);
                AB(kv + jp - c, j + c) = AB(kv - c, j + c);
                AB(kv - c, j + c) = t;
            }
        if (km > 0) {
            const double inverse = 1.0 / AB(kv, j);
            for (int i = 1; i <= km; ++i)
                AB(kv + i, j) *= inverse;
            for (int c = 1; c <= ju - j; ++c) {
                const double above = AB(kv - c, j + c);
                for (int i = 1; i <= km; ++i)
                    AB(kv + i - c, j + c) -= AB(kv + i, j) * above;
            }
        }
    }
    return info;
}

static int factorise(double *ab, int ldab, int n, int kl, int ku, int *pivots)
{
    if (kl == 2 && ku == 2)
        return factorise_band(ab, ldab, n, 2, 2, pivots);
    if (kl == 3 && ku == 3)
        return factorise_band(ab, ldab, n, 3, 3, pivots);
    return factorise_band(ab, ldab, n, kl, ku, pivots);
}

/* dgbtrs, no transpose, one right-hand side b, overwritten by the solution.
 * Inlined with the band's widths as constants (below), so that the inner
 * loops have fixed lengths.  The BLAS calls' skips of a zero multiplier are
 * left out: they change no result. */
static inline __attribute__((always_inline)) void
solve_band(const double *ab, int ldab, int n, const int kl, const int ku, const int *pivots,
           double *b)
{
    const int kd = ku + kl;

    /* L: the interchanges and multipliers in the order they were made */
    for (int j = 0; j < n - 1; ++j) {
        const int l = pivots[j] - 1;
        const double bj = b[l];
        b[l] = b[j];
        b[j] = bj;
        if (j + kl < n)
            for (int i = 1; i <= kl; ++i)
                b[j + i] -= AB(kd + i, j) * bj;
        else
            for (int i = 1; i < n - j; ++i)
                b[j + i] -= AB(kd + i, j) * bj;
    }
    /* U: upper triangular with kl + ku superdiagonals (dtbsv) */
    for (int j = n - 1; j >= 0; --j) {
        const double t = b[j] / AB(kd, j);
        b[j] = t;
        if (j >= kd)
            for (int i = 1; i <= kd; ++i)
                b[j - i] -= t * AB(kd - i, j);
        else
            for (int i = 1; i <= j; ++i)
                b[j - i] -= t * AB(kd - i, j);
    }
}

static void solve(const double *ab, int ldab, int n, int kl, int ku, const int *pivots,
                  double *b)
{
    if (kl == 2 && ku == 2)
        solve_band(ab, ldab, n, 2, 2, pivots, b);  /* the state's stages */
    else if (kl == 3 && ku == 3)
        solve_band(ab, ldab, n, 3, 3, pivots, b);  /* the linear maps' */
    else
        solve_band(ab, ldab, n, kl, ku, pivots, b);
}

/* Checks that the buffers hold ldab x n doubles and n pivots; sets ldab and n. */
static int shapes(const Py_buffer *ab, const Py_buffer *pivots, int kl, int ku,
                  int *ldab, int *n)
{
    if (kl < 0 || ku < 0) {
        PyErr_Format(PyExc_ValueError, "kl = %d and ku = %d must be >= 0", kl, ku);
        return -1;
    }
    *ldab = 2 * kl + ku + 1;
    if (pivots->len % (Py_ssize_t)sizeof(int) != 0 || pivots->len / (Py_ssize_t)sizeof(int) > INT_MAX) {
        PyErr_SetString(PyExc_ValueError, "pivots must be 32-bit integers");
        return -1;
    }
    *n = (int)(pivots->len / (Py_ssize_t)sizeof(int));
    if (ab->len != (Py_ssize_t)sizeof(double) * *ldab * *n) {
        PyErr_Format(PyExc_ValueError, "ab must hold 2 kl + ku + 1 = %d rows of %d doubles",
                     *ldab, *n);
        return -1;
    }
    return 0;
}

static PyObject *py_factorise(PyObject *self, PyObject *args)
{
    Py_buffer ab, pivots;
    int kl, ku, ldab, n;
    (void)self;
    if (!PyArg_ParseTuple(args, "w*iiw*", &ab, &kl, &ku, &pivots))
        return NULL;
    PyObject *result = NULL;
    if (shapes(&ab, &pivots, kl, ku, &ldab, &n) == 0) {
        int info;
        Py_BEGIN_ALLOW_THREADS
        info = factorise((double *)ab.buf, ldab, n, kl, ku, (int *)pivots.buf);
        Py_END_ALLOW_THREADS
        result = PyLong_FromLong(info);
    }
    PyBuffer_Release(&ab);
    PyBuffer_Release(&pivots);
    return result;
}

static PyObject *py_solve(PyObject *self, PyObject *args)
{
    Py_buffer ab, pivots, b;
    int kl, ku, ldab, n;
    (void)self;
    if (!PyArg_ParseTuple(args, "y*iiy*w*", &ab, &kl, &ku, &pivots, &b))
        return NULL;
    PyObject *result = NULL;
    if (shapes(&ab, &pivots, kl, ku, &ldab, &n) == 0) {
        if (b.len != (Py_ssize_t)sizeof(double) * n)
            PyErr_Format(PyExc_ValueError, "b must hold %d doubles", n);
        else {
            Py_BEGIN_ALLOW_THREADS
            solve((const double *)ab.buf, ldab, n, kl, ku, (const int *)pivots.buf,
                  (double *)b.buf);
            Py_END_ALLOW_THREADS
            result = Py_NewRef(Py_None);
        }
    }
    PyBuffer_Release(&ab);
    PyBuffer_Release(&pivots);
    PyBuffer_Release(&b);
    return result;
}

static PyMethodDef methods[] = {
    {"factorise", py_factorise, METH_VARARGS,
     "factorise(ab, kl, ku, pivots) -> info: dgbtf2 in place on the column-major band ab"},
    {"solve", py_solve, METH_VARARGS,
     "solve(lu, kl, ku, pivots, b): dgbtrs for one right-hand side, b overwritten"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_banded", "Banded LU and its solve, LAPACK's without the BLAS calls.",
    -1, methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__banded(void) { return PyModule_Create(&module); }
