/* The C call of the generated quadruped controller (feature `capi`), timed as
 * benches/controller_step.rs times the Rust step: the same excitation, a reset every 1024
 * steps, best of 7 rounds of 2^20 steps. Prints "c_step_ns <ns per step>". Built and run
 * by `cargo bench --bench controller_step`. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>

#include "quadruped_controller.h"

#define P QUADRUPED_CONTROLLER_P
#define U QUADRUPED_CONTROLLER_U

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

int main(void) {
    static double ys[1024][P];
    const long steps = 1L << 20;
    double best = INFINITY;
    double sink = 0.0;
    int k, i, round;
    for (k = 0; k < 1024; k++) {
        for (i = 0; i < P; i++) {
            ys[k][i] = QUADRUPED_CONTROLLER_Y_OP[i] + 1e-3 * sin((double)(k * (i + 1)) * 0.001);
        }
    }
    for (round = 0; round < 7; round++) {
        quadruped_controller_t c;
        double u[U];
        long s;
        double t0 = now_ns(), dt;
        quadruped_controller_init(&c);
        for (s = 0; s < steps; s++) {
            if ((s & 1023) == 0) quadruped_controller_reset(&c);
            if (quadruped_controller_step(&c, ys[s & 1023], u) != QUADRUPED_CONTROLLER_OK) return 1;
            sink += u[0];
        }
        dt = (now_ns() - t0) / (double)steps;
        if (dt < best) best = dt;
    }
    printf("c_step_ns %.3f\n", best);
    fprintf(stderr, "(checksum %g)\n", sink);
    return 0;
}
