#include "experiment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { CELLS = 151, PARTICLES = 28900 };
static const double L = 5.0, tau = 2.34, dt = 1.0, radius = 0.002, density = 2630, v0 = 0.1;

hs_settings hs_default_settings(void) {
    hs_settings s = {0.8, 0.1, 0.1, "g0_a", "paper", "paper", "paper", "full", "applied", 0, 0};
    return s;
}

static double uniform(uint64_t *state) { /* splitmix64 in [0, 1) */
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

#define TRY(call)                            \
    do {                                     \
        status = (call);                     \
        if (status != LPM_OK) goto done;     \
    } while (0)

static lpm_status make_scene(const hs_settings *s, lpm_scene **out) {
    lpm_scene *scene = NULL;
    lpm_status status = lpm_scene_create(&scene);
    if (status != LPM_OK) return status;
    const struct { const char *name; double value; } reals[] = {
        {"lattice.nx", CELLS}, {"lattice.ny", CELLS}, {"lattice.dx", L / CELLS}, {"lattice.dy", L / CELLS},
        {"time.dt", dt}, {"particle.diameter", 2 * radius}, {"particle.density", density},
        {"drag.tau", tau}, {"collision.max_packing", 0.64},
        {"collision.restitution", s->restitution}, {"collision.tangential_restitution", s->tangential_restitution},
        {"collision.friction", s->friction}};
    const struct { const char *name, *value; } texts[] = {
        {"drag", "stokes"}, {"integrator", "euler"}, {"drag.basis", "lump"}, {"gravity", "off"},
        {"collisions", "on"}, {"collision.radial", s->radial}, {"collision.model", s->model},
        {"collision.rate", s->rate}, {"collision.normal", s->normal}, {"drag_work.displacement", s->drag_work},
        {"collision_work.accounting", s->accounting}};
    for (size_t i = 0; i < sizeof reals / sizeof *reals; ++i) TRY(lpm_scene_set_real(scene, reals[i].name, reals[i].value));
    for (size_t i = 0; i < sizeof texts / sizeof *texts; ++i) TRY(lpm_scene_set(scene, texts[i].name, texts[i].value));
    if (s->team) TRY(lpm_scene_set_real(scene, "threads.serial_below", 0));
done:
    if (status != LPM_OK) lpm_scene_destroy(scene);
    else *out = scene;
    return status;
}

/* Least-squares line y = a + b x and the correlation coefficient. */
static void fit_line(const double *x, const double *y, int n, double *a, double *b, double *r) {
    double mx = 0, my = 0;
    for (int i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
    mx /= n;
    my /= n;
    double sxx = 0, syy = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
        sxy += (x[i] - mx) * (y[i] - my);
    }
    *b = sxx > 0 ? sxy / sxx : 0;
    *a = my - *b * mx;
    *r = sxx > 0 && syy > 0 ? sxy / sqrt(sxx * syy) : 0;
}

/* A cell that the particle square [1, 2]^2 covers entirely (i dx >= 1 and (i + 1) dx <= 2 on
 * both axes): the paper's phi range, 0.21-0.58, is theirs; partly covered edge cells reach phi = 0. */
static int is_covered(int cell) {
    const double dx = L / CELLS;
    const int i = cell % CELLS, j = cell / CELLS;
    return i * dx >= 1.0 && (i + 1) * dx <= 2.0 && j * dx >= 1.0 && (j + 1) * dx <= 2.0;
}

/* The classes and the fit [4.9], [4.10] over the colliding cells (the covered ones only if asked). */
static lpm_status fit_classes(const double *phi, const double *colliding, const double *wc, const double *w,
                              const double *excess, int covered, hs_result *result) {
    enum { N = CELLS * CELLS };
    memset(result, 0, sizeof *result);
    double excess_sum = 0, work_sum = 0;
    int exceeding = 0;
    double lo = INFINITY, hi = -INFINITY;
    for (int c = 0; c < N; ++c) {
        if (!(colliding[c] > 0 && w[c] != 0) || (covered && !is_covered(c))) continue;
        if (phi[c] < lo) lo = phi[c];
        if (phi[c] > hi) hi = phi[c];
        result->cells++;
    }
    result->phi_min = lo;
    result->phi_max = hi;
    double sum[HS_CLASSES] = {0};
    const double width = (hi - lo) / HS_CLASSES;
    for (int c = 0; c < N; ++c) {
        if (!(colliding[c] > 0 && w[c] != 0) || (covered && !is_covered(c))) continue;
        excess_sum += excess[c];
        work_sum += fabs(wc[c]);
        exceeding += excess[c] > 0;
        int k = width > 0 ? (int)((phi[c] - lo) / width) : 0;
        if (k >= HS_CLASSES) k = HS_CLASSES - 1; /* the top class is closed */
        sum[k] += 1.0 + fabs(wc[c]) / fabs(w[c]); /* C_D/C'_D = 1 + |W_c|/|W| [4.6] */
        result->members[k]++;
    }
    double lx[HS_CLASSES], ly[HS_CLASSES];
    int used = 0;
    for (int k = 0; k < HS_CLASSES; ++k) {
        result->phi_mid[k] = lo + (k + 0.5) * width;
        result->eps3d[k] = 1.0 - (2.0 / 3.0) * result->phi_mid[k]; /* [4.7] */
        result->ratio[k] = result->members[k] ? sum[k] / result->members[k] : NAN;
        if (!result->members[k]) continue;
        lx[used] = log(result->eps3d[k]);
        ly[used] = log(result->ratio[k]);
        ++used;
    }
    result->classes_used = used;
    result->excess_cells = result->cells ? (double)exceeding / result->cells : 0;
    result->excess_work = work_sum > 0 ? excess_sum / work_sum : 0;
    if (used < 2) return LPM_ERROR_NUMERICAL; /* nothing to fit: no collisions, or one class */
    double a, b, r;
    fit_line(lx, ly, used, &a, &b, &r); /* log(C_D/C'_D) = log C - n log eps_3D [4.9] */
    result->n = -b;
    result->C = exp(a);
    result->r = r;
    return LPM_OK;
}

int hs_buffers_alloc(hs_buffers *b) {
    enum { N = CELLS * CELLS };
    b->x = malloc(PARTICLES * sizeof *b->x);
    b->y = malloc(PARTICLES * sizeof *b->y);
    b->vx = malloc(PARTICLES * sizeof *b->vx);
    b->vy = malloc(PARTICLES * sizeof *b->vy);
    b->phi = malloc(N * sizeof *b->phi);
    b->colliding = malloc(N * sizeof *b->colliding);
    b->wc = malloc(N * sizeof *b->wc);
    b->w = malloc(N * sizeof *b->w);
    b->excess = malloc(N * sizeof *b->excess);
    if (b->x && b->y && b->vx && b->vy && b->phi && b->colliding && b->wc && b->w && b->excess) return 0;
    hs_buffers_free(b);
    return -1;
}

void hs_buffers_free(hs_buffers *b) {
    free(b->x); free(b->y); free(b->vx); free(b->vy);
    free(b->phi); free(b->colliding); free(b->wc); free(b->w); free(b->excess);
    memset(b, 0, sizeof *b);
}

/* 28 900 particles uniform in [1, 2]^2, v = v0 (cos psi, sin psi), psi uniform in [-pi/3, pi/3] */
void hs_draw(uint64_t seed, hs_buffers *b) {
    for (int p = 0; p < PARTICLES; ++p) {
        b->x[p] = 1.0 + uniform(&seed);
        b->y[p] = 1.0 + uniform(&seed);
        const double psi = (2.0 * uniform(&seed) - 1.0) * M_PI / 3.0;
        b->vx[p] = v0 * cos(psi);
        b->vy[p] = v0 * sin(psi);
    }
}

lpm_status hs_simulate(const hs_settings *settings, hs_buffers *b) {
    enum { N = CELLS * CELLS };
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    lpm_status status = LPM_OK;
    TRY(make_scene(settings, &scene));
    TRY(lpm_sim_create(scene, &sim));
    TRY(lpm_sim_add_particles(sim, PARTICLES, b->x, b->y, NULL, b->vx, b->vy, NULL));
    TRY(lpm_sim_get_field(sim, "volume_fraction", N, b->phi)); /* at the start of the step */
    TRY(lpm_sim_step(sim, 1));
    TRY(lpm_sim_get_field(sim, "collision_count", N, b->colliding));
    TRY(lpm_sim_get_field(sim, "collision_work", N, b->wc));
    TRY(lpm_sim_get_field(sim, "drag_work", N, b->w));
    TRY(lpm_sim_get_field(sim, "collision_work_excess", N, b->excess));
done:
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    return status;
}

/* One realisation; the fits' own statuses go to fitted[0] (all) and fitted[1] (covered). */
static lpm_status realise(const hs_settings *settings, uint64_t seed, hs_result *all, hs_result *covered,
                          lpm_status fitted[2]) {
    hs_buffers b;
    if (hs_buffers_alloc(&b) != 0) return LPM_ERROR_OUT_OF_MEMORY;
    hs_draw(seed, &b);
    const lpm_status status = hs_simulate(settings, &b);
    if (status == LPM_OK) {
        fitted[0] = fit_classes(b.phi, b.colliding, b.wc, b.w, b.excess, 0, all);
        fitted[1] = fit_classes(b.phi, b.colliding, b.wc, b.w, b.excess, 1, covered);
    }
    hs_buffers_free(&b);
    return status;
}

lpm_status hs_realisation_both(const hs_settings *settings, uint64_t seed, hs_result *all, hs_result *covered) {
    lpm_status fitted[2] = {LPM_OK, LPM_OK};
    const lpm_status status = realise(settings, seed, all, covered, fitted);
    if (status != LPM_OK) return status;
    return fitted[0] != LPM_OK ? fitted[0] : fitted[1];
}

lpm_status hs_realisation(const hs_settings *settings, uint64_t seed, hs_result *result) {
    hs_result other;
    lpm_status fitted[2] = {LPM_OK, LPM_OK};
    const lpm_status status = settings->covered ? realise(settings, seed, &other, result, fitted)
                                                : realise(settings, seed, result, &other, fitted);
    return status != LPM_OK ? status : fitted[settings->covered ? 1 : 0];
}
