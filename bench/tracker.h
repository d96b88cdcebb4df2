/* A reference particle tracker for non-colliding particles (a reference, not a product
 * feature): every particle integrated on its own with Stokes drag and gravity, exactly (the
 * exponential update), in a given fluid velocity. */
#ifndef LPM_TRACKER_H
#define LPM_TRACKER_H

#include <stddef.h>

typedef struct tracker {
    size_t count;
    double *x, *y, *vx, *vy;
    double tau;   /* relaxation time, s */
    double gx, gy; /* buoyancy-corrected gravity, m/s^2 */
} tracker;

/* Advances every particle by dt in the fluid velocity u(x, y) (exact for u constant along the
 * step); fluid == NULL means fluid at rest. */
void tracker_step(tracker *t, double dt, void (*fluid)(double x, double y, double *ux, double *uy));

/* Seconds per step for `count` particles at rest in still fluid (median-free: one timing of
 * `steps` steps). */
double tracker_step_time(size_t count, int steps);

#endif
