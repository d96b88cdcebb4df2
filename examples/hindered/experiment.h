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
} hs_settings;

/* The paper's settings: e = 0.8, beta = 0.1, mu_c = 0.1, g0_a, paper model, paper readings. */
hs_settings hs_default_settings(void);

typedef struct hs_result {
    double n, C, r;        /* the fit [4.9], [4.10] */
    int classes_used;      /* non-empty classes */
    int cells;             /* cells where a collision occurred */
    double phi_min, phi_max;
    double phi_mid[HS_CLASSES], eps3d[HS_CLASSES], ratio[HS_CLASSES];
    int members[HS_CLASSES];
} hs_result;

/* One realisation with the given seed for the particle positions and velocities. Returns
 * LPM_OK, or the failing status (lpm_last_error() says why; a fit with fewer than two classes is
 * LPM_ERROR_NUMERICAL). */
lpm_status hs_realisation(const hs_settings *settings, uint64_t seed, hs_result *result);

#endif
