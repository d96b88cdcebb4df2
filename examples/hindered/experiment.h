/* The paper's hindered-settling experiment (docs/model.md §7), one realisation at a time: bin 28 900
 * particles into lumps on 151 x 151 cells, step once with collisions, and fit
 * log(C_D/C'_D) = log C - n log eps_3D over 15 classes of volume fraction. Shared by the example
 * program and the tests. */
#ifndef LPM_HINDERED_EXPERIMENT_H
#define LPM_HINDERED_EXPERIMENT_H

#include <lpm/lpm.h>

#include <stdint.h>

#define HS_CLASSES 15

typedef struct hs_settings {
    double restitution;             /* e */
    double tangential_restitution;  /* beta */
    double friction;                /* mu_c */
    const char *radial;             /* g0_a, g0_b, g0_c, g0_h */
    const char *model;              /* paper, kinetic */
    const char *rate;               /* A2: paper, kinetic */
    const char *normal;             /* A5: paper, averaged */
    const char *drag_work;          /* A6: full, drag */
    const char *accounting;         /* collision_work.accounting: applied, estimate */
    int covered;                    /* the classes: 0 every colliding cell, 1 only the cells the
                                       particle square [1, 2]^2 covers entirely */
    int team;                       /* 1: threads.serial_below = 0, so that even this small step
                                       takes a thread team (for the benchmark's comparison) */
} hs_settings;

/* The paper's settings: e = 0.8, beta = 0.1, mu_c = 0.1, g0_a, paper model, paper readings,
 * applied work, every colliding cell. */
hs_settings hs_default_settings(void);

typedef struct hs_result {
    double n, C, r;        /* the fit [4.9], [4.10] */
    int classes_used;      /* non-empty classes */
    int cells;             /* cells where a collision occurred */
    double phi_min, phi_max;
    double phi_mid[HS_CLASSES], eps3d[HS_CLASSES], ratio[HS_CLASSES];
    int members[HS_CLASSES];
    /* of the cells in the classes: the share with collision_work_excess > 0, and the share of
     * their booked |W_c| that exceeds the energy they held (both 0 under `applied`) */
    double excess_cells, excess_work;
} hs_result;

/* A realisation's host buffers: the particles it bins (28 900 each) and the fields it reads
 * (151 x 151 each). A host that runs many realisations allocates them once. */
typedef struct hs_buffers {
    double *x, *y, *vx, *vy;                     /* the particles */
    double *phi, *colliding, *wc, *w, *excess;   /* volume_fraction before the step; collision_count,
                                                    collision_work, drag_work, collision_work_excess */
} hs_buffers;

/* 0, or -1 when an allocation fails (then nothing is left allocated). */
int hs_buffers_alloc(hs_buffers *buffers);
void hs_buffers_free(hs_buffers *buffers);

/* The host's part before the library: the particles drawn with `seed`. */
void hs_draw(uint64_t seed, hs_buffers *buffers);

/* The library's part of a realisation: scene and simulation created, the drawn particles binned,
 * one step, the five fields read into `buffers`, the simulation destroyed. */
lpm_status hs_simulate(const hs_settings *settings, hs_buffers *buffers);

/* One realisation with the given seed for the particle positions and velocities. Returns
 * LPM_OK, or the failing status (lpm_last_error() says why; a fit with fewer than two classes is
 * LPM_ERROR_NUMERICAL). */
lpm_status hs_realisation(const hs_settings *settings, uint64_t seed, hs_result *result);

/* The same realisation fitted over both class selections at once (settings->covered is
 * ignored): `all` over every colliding cell, `covered` over the entirely covered ones. */
lpm_status hs_realisation_both(const hs_settings *settings, uint64_t seed, hs_result *all, hs_result *covered);

#endif
