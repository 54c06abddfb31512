/* Classic RK4 on the spring x'' = -K x, with the arithmetic of teq's FixedRk<Rk4> in the same
 * order: stage Y_i = z + (h a_ij) K_j, K_i = (v, -K x) of Y_i, then z += (h b_i) K_i for
 * i = 1..4, the products h a_ij and h b_i formed once. Build with no contraction of a*b+c into
 * a fused multiply-add (docs/perf/steps.sh):
 *   gcc -O3 -march=native -ffp-contract=off docs/perf/rk4.c -o rk4
 * Usage: rk4 STEPS DT; prints x, v (and their bits) and the seconds of the loop. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static uint64_t bits(double d) { uint64_t u; memcpy(&u, &d, 8); return u; }

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 50000000;
    volatile double hv = argc > 2 ? atof(argv[2]) : 1e-6, kv = 1.0;
    double h = hv, k = kv, nk = -k;
    double a21 = h * 0.5, a32 = h * 0.5, a43 = h * 1.0;
    double b1 = h * (1.0 / 6.0), b2 = h * (1.0 / 3.0), b3 = h * (1.0 / 3.0), b4 = h * (1.0 / 6.0);
    double x = 1.0, v = 0.0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (long n = 0; n < steps; n++) {
        double k1x = v, k1v = nk * x;
        double y2x = x + a21 * k1x, y2v = v + a21 * k1v;
        double k2x = y2v, k2v = nk * y2x;
        double y3x = x + a32 * k2x, y3v = v + a32 * k2v;
        double k3x = y3v, k3v = nk * y3x;
        double y4x = x + a43 * k3x, y4v = v + a43 * k3v;
        double k4x = y4v, k4v = nk * y4x;
        x += b1 * k1x; v += b1 * k1v;
        x += b2 * k2x; v += b2 * k2v;
        x += b3 * k3x; v += b3 * k3v;
        x += b4 * k4x; v += b4 * k4v;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double s = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    printf("x %.17g %016" PRIx64 "\nv %.17g %016" PRIx64 "\nseconds %.4f\n", x, bits(x), v, bits(v), s);
    return 0;
}
