/* Symplectic Euler on the 5-point Laplacian of an M x M grid with Rayleigh damping
 * D = ALPHA I + BETA K, both in CSR storage (size_t column indices and row pointers, double
 * values: teq's Csr layout), with the arithmetic of teq's step in the same order:
 *   a_i = -((K x)_i + (D v)_i)   each row summed left to right over its stored entries
 *   v_i += h a_i, then x_i += h v_i
 * from teq's default initial state x0_i = 2 frac(0.5 + (i + 1) phi) - 1, v0 = 0. Build with
 *   gcc -O3 -march=native -ffp-contract=off docs/perf/se_csr.c -o se_csr
 * Usage: se_csr M STEPS DT ALPHA BETA; prints a checksum of x and v, and the seconds and
 * microseconds per step of the loop. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct { size_t n, *ptr, *col; double *val; } csr;

/* Row p of the grid Laplacian: its neighbours and itself in increasing column order. */
static csr grid(size_t m, double diag_scale, double diag_add, double off) {
    size_t n = m * m;
    csr a = {n, malloc((n + 1) * sizeof(size_t)), malloc(5 * n * sizeof(size_t)),
             malloc(5 * n * sizeof(double))};
    size_t q = 0;
    a.ptr[0] = 0;
    for (size_t i = 0; i < m; i++)
        for (size_t j = 0; j < m; j++) {
            size_t p = i * m + j;
            if (i > 0) { a.col[q] = p - m; a.val[q++] = off; }
            if (j > 0) { a.col[q] = p - 1; a.val[q++] = off; }
            a.col[q] = p; a.val[q++] = diag_add + diag_scale * 4.0;
            if (j + 1 < m) { a.col[q] = p + 1; a.val[q++] = off; }
            if (i + 1 < m) { a.col[q] = p + m; a.val[q++] = off; }
            a.ptr[p + 1] = q;
        }
    return a;
}

int main(int argc, char **argv) {
    size_t m = argc > 1 ? (size_t)atol(argv[1]) : 316;
    long steps = argc > 2 ? atol(argv[2]) : 200;
    volatile double hv = argc > 3 ? atof(argv[3]) : 0.01;
    double alpha = argc > 4 ? atof(argv[4]) : 0.0, beta = argc > 5 ? atof(argv[5]) : 0.001;
    double h = hv;
    /* K: 4 on the diagonal, -1 off it; D = alpha M + beta K entry by entry as teq forms it
     * (alpha * 1 + beta * 4 on the diagonal, beta * -1 off it). */
    csr k = grid(m, 1.0, 0.0, -1.0);
    csr d = grid(m, beta, alpha * 1.0, beta * -1.0);
    size_t n = k.n;
    double *x = malloc(n * sizeof(double)), *v = malloc(n * sizeof(double)),
           *a = malloc(n * sizeof(double));
    double phi = 0.6180339887498949;
    for (size_t i = 0; i < n; i++) {
        double s = 0.5 + (double)(i + 1) * phi;
        x[i] = 2.0 * (s - trunc(s)) - 1.0;
        v[i] = 0.0;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long s = 0; s < steps; s++) {
        for (size_t i = 0; i < n; i++) {
            double sk = 0.0, sd = 0.0;
            for (size_t p = k.ptr[i]; p < k.ptr[i + 1]; p++) sk += k.val[p] * x[k.col[p]];
            for (size_t p = d.ptr[i]; p < d.ptr[i + 1]; p++) sd += d.val[p] * v[d.col[p]];
            a[i] = -(sk + sd);
        }
        for (size_t i = 0; i < n; i++) {
            v[i] += h * a[i];
            x[i] += h * v[i];
        }
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double sec = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    double cx = 0.0, cv = 0.0;
    for (size_t i = 0; i < n; i++) { cx += fabs(x[i]); cv += fabs(v[i]); }
    printf("n %zu steps %ld sum|x| %.17g sum|v| %.17g\nseconds %.4f us_per_step %.1f\n", n, steps,
           cx, cv, sec, 1e6 * sec / steps);
    return 0;
}
