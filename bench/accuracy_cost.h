/* What the two files of accuracy_cost share (accuracy_cost.c: the program, the 2-D cases and the
 * Richardson-Zaki suspension in any dimension; accuracy_cost_3d.c: the 3-D cases): the particles
 * and the fluid, the random numbers, the schemes, how an error and its order are printed. */
#ifndef LPM_BENCH_ACCURACY_COST_H
#define LPM_BENCH_ACCURACY_COST_H

#include <lpm/lpm.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static const double L = 1.0, T = 1.0;                                    /* box (m), end time (s) */
static const double RHO_P = 2500, RHO_F = 1000, DIAMETER = 1e-4, G = -9.81; /* glass in water */
static const double UX = 0.3, UY = 0.3;                                  /* the uniform stream, m/s */

#define CHECK(call)                                                                      \
    do {                                                                                 \
        if ((call) != LPM_OK) { fprintf(stderr, "accuracy_cost: %s: %s\n", #call, lpm_last_error()); exit(1); } \
    } while (0)

/* positions in the periodic box: into it, and the image nearest a centre */
static inline double wrap(double x) { return x - L * floor(x / L); }
static inline double nearest_image(double x, double centre) { return x - L * floor((x - centre) / L + 0.5); }

enum { COARSE = 16 }; /* a common analysis lattice: L1 at the cloud's scale, for every model */
static const double ROUNDOFF = 1e-12; /* errors below this (m, m/s) are round-off: no order is fitted */

typedef struct scheme { const char *integrator, *basis, *dispersion; } scheme;
enum { SCHEMES = 12 };
extern const scheme BEST, PAPER;
scheme scheme_of(int k); /* k < SCHEMES: integrator, basis, dispersion, the last fastest */
int same_scheme(scheme a, scheme b);

/* The scene of cases 3 and 3a: n cells a side over the periodic box (n^2 or n^3), dt = T/steps,
 * Stokes drag with tau, gravity along the last axis (0: off), the scheme, one thread. */
lpm_scene *cloud_scene(int dim, int n, int steps, double tau, double gravity, scheme s);
void set_periodic(lpm_scene *scene, int dim); /* every side of the lattice */

void seed_random(uint64_t seed);
double uniform(void);  /* on [0, 1) */
double gaussian(void); /* N(0, 1) */

double particle_mass(void);
double stokes_tau(void); /* [2.3], water */
/* mass of N(mean, sd^2) in [a, b) of the periodic box (the nearest images) */
double interval_mass(double a, double b, double mean, double sd);
double l1(const double *a, const double *b, int cells);

/* one error with the order measured from the previous (coarser) one: log2 of their ratio */
void print_with_order(FILE *md, double previous, double error);
double order_between(double previous, double error);

/* ---- case 4, Richardson-Zaki, in 2-D (nz = 0) or 3-D ---- */
static const double RZ_EXPONENT = 4.65, RZ_PACKING = 0.64;
typedef struct box { int nx, ny, nz; double dx; } box; /* cubic (square) cells of dx */
/* One placement of the suspension: the mean settling velocity after 20 tau_p and averaged over the
 * second half of the run, and at its end the fraction of cells holding a lump and the largest phi. */
typedef struct settled { double phi, law, early, late, occupied, phi_max; } settled;
typedef struct settling { double phi, per_cell; settled lumps, jittered, random; int steps; } settling;
double settling_law(double phi, box b); /* v_t eps^n */
settling richardson_zaki(double phi, box b, double cells, uint64_t seed);

/* ---- the 3-D cases (accuracy_cost_3d.c) ---- */
typedef struct study_3d study_3d;
study_3d *run_3d(int smoke, int repeats); /* progress on stderr */
void report_3d(FILE *md, const study_3d *s); /* the section "3-D" */
void runs_3d(FILE *md, const study_3d *s);   /* the table of every 3-D run */
void free_3d(study_3d *s);

#endif
