#include "tracker.h"

#include <math.h>
#include <stdlib.h>
#include <time.h>

void tracker_step(tracker *t, double dt, void (*fluid)(double, double, double *, double *)) {
    const double decay = -expm1(-dt / t->tau), x = dt / t->tau;
    const double lag = x < 1e-4 ? x * x / 2 - x * x * x / 6 : x - decay; /* x - 1 + e^-x */
    for (size_t p = 0; p < t->count; ++p) {
        double ux = 0, uy = 0;
        if (fluid) fluid(t->x[p], t->y[p], &ux, &uy);
        const double gap_x = ux + t->tau * t->gx - t->vx[p], gap_y = uy + t->tau * t->gy - t->vy[p];
        t->x[p] += t->vx[p] * dt + gap_x * t->tau * lag;
        t->y[p] += t->vy[p] * dt + gap_y * t->tau * lag;
        t->vx[p] += gap_x * decay;
        t->vy[p] += gap_y * decay;
    }
}

double tracker_step_time(size_t count, int steps) {
    tracker t = {count, calloc(count, sizeof(double)), calloc(count, sizeof(double)), calloc(count, sizeof(double)),
                 calloc(count, sizeof(double)), 2.34, 0, -6.0};
    if (!t.x || !t.y || !t.vx || !t.vy) return -1;
    for (size_t p = 0; p < count; ++p) t.vx[p] = 0.1;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (int s = 0; s < steps; ++s) tracker_step(&t, 1.0, NULL);
    clock_gettime(CLOCK_MONOTONIC, &b);
    volatile double sink = t.x[count / 2];
    (void)sink;
    free(t.x); free(t.y); free(t.vx); free(t.vy);
    return ((double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec)) / steps;
}
