/* Homogeneous cooling of a granular gas (Haff's law) in a periodic box: no fluid, no gravity,
 * every cell at rest on average. Shared by the study (bench/haff_cooling.c) and the tests. */
#ifndef LPM_HAFF_GAS_H
#define LPM_HAFF_GAS_H

#include <lpm/lpm.h>

#include <stdint.h>
#include <stdio.h>

typedef struct haff_case {
    const char *radial;      /* g0_a, g0_b, g0_c, g0_h, g0_cs */
    const char *model;       /* kinetic, paper */
    const char *rate;        /* paper model only: paper, kinetic */
    const char *dispersion;  /* conservative (kinetic model), paper */
    double restitution;      /* e */
    double phi;              /* 0.1 or 0.3 */
    double dt_over_t0;       /* time step in units of the Enskog t0 */
    int identical_cells;     /* 1: every cell holds the same particles; 0: random gas, each cell its own
                              * per_cell particles; 2: the same particles placed anywhere in the box
                              * (cell counts of a random placement); 3: as 2 with every cell's mean
                              * velocity taken out (the cells at rest) */
    int cells;               /* n x n lattice (n x n x n in 3-D) */
    double duration;         /* in units of t0 */
    uint64_t seed;
    int dim;                 /* 3: a 3-D box; 2 (or 0, unset): 2-D */
    int per_cell;            /* particles per cell, even; 0: 16 (phi = 0.1) or 48 (phi = 0.3) */
    double friction;         /* Coulomb mu_c (collision.friction); 0: frictionless. The tangential
                              * restitution beta is the scene's default (collision.tangential_restitution,
                              * read back from the scene for the theory) */
    const char *axes;        /* dispersion.axes: principal (NULL) or symmetric */
    const char *transport;   /* collision.transport: ballistic (NULL) or collisional */
    const char *landing;     /* landing: point (NULL) or cell */
} haff_case;

typedef struct haff_result {
    double theta0;           /* count-weighted granular temperature at t = 0, m^2/s^2 */
    double t0_theory;        /* 2 / zeta(theta0), Enskog in the box's dimension with the scene's g0 and
                              * Walton's lambda-bar at the case's e, beta and mu_c */
    double tangential;       /* beta, read back from the scene */
    double t0_measured;      /* fitted to T(t) = T0 / (1 + t/t0)^2 */
    double t0_total;         /* the same fit of the whole gas's temperature, 2 KE / (D N m_p): the
                              * energy of the cells' mean velocities included (they are noise of a
                              * gas at rest, moved into and out of the cells' theta by the transport) */
    double worst_deviation;  /* max |T/T_Haff - 1| over the run, T_Haff with the theory's t0 */
    int steps;
    int finite;              /* every T finite and positive */
} haff_result;

/* Walton's loss averaged over the impact geometry of a dim-D gas (docs/model.md §4 and §4.3),
 * written here from the integrals, not taken from the library: lambda(gamma) = 1 - e^2 cos^2 - b^2 sin^2
 * sticking, 1 - e^2 cos^2 - (sin - a cos)^2 sliding (a = mu (1 + e), b = (5 - 2 beta)/7), averaged over
 * sin gamma uniform on [0, 1] (2-D) or sin^2 gamma uniform on [0, 1] (3-D). Frictionless: (2/3)(1 - e^2)
 * in 2-D, (1 - e^2)/2 in 3-D. */
double haff_mean_loss(int dim, double restitution, double tangential, double friction);

/* The Enskog cooling time of docs/model.md §4.2-4.3, with its own g0 formulas and lambda-bar:
 * zeta = (D + 1)/(2D) lambda-bar omega, in 2-D omega = 2 sqrt(pi) n d g0 sqrt(theta), in 3-D
 * omega = 4 sqrt(pi) n d^2 g0 sqrt(theta); t0 = 2 / zeta. n is per area (2-D) or per volume (3-D). */
double haff_theory_t0(int dim, const char *radial, double phi, double max_packing, double diameter, double density,
                      double theta, double restitution, double tangential, double friction);

/* The study's random numbers (splitmix64): uniform on [0, 1), and a standard normal (Box-Muller). */
double haff_uniform(uint64_t *state);
double haff_gaussian(uint64_t *state);

/* Runs one case; writes "t/t0 T/T0 T_Haff/T0" lines to trace when it is not NULL. */
lpm_status haff_run(const haff_case *c, haff_result *result, FILE *trace);

#endif
