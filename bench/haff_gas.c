#include "haff_gas.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double cell_size = 0.01;  /* m */
static const double speed = 0.1;       /* velocity standard deviation per axis, m/s */

double haff_uniform(uint64_t *state) {
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

double haff_gaussian(uint64_t *state) {
    const double u = haff_uniform(state), v = haff_uniform(state);
    return sqrt(-2.0 * log(1.0 - u)) * cos(2.0 * M_PI * v);
}

static double radial_function(const char *radial, double phi, double packing) {
    if (!strcmp(radial, "g0_cs")) { /* Carnahan-Starling, spheres */
        const double p = fmin(phi, 1 - 1e-6);
        return (1 - p / 2) / ((1 - p) * (1 - p) * (1 - p));
    }
    if (!strcmp(radial, "g0_h")) {
        const double p = fmin(phi, 1 - 1e-6);
        return (1 - 7 * p / 16) / ((1 - p) * (1 - p));
    }
    const double p = fmin(phi, (1 - 1e-6) * packing);
    if (!strcmp(radial, "g0_c")) {
        const double r = p / packing;
        return 1 + 4 * p * (1 + 2.5 * p + 4.5904 * p * p + 4.515439 * p * p * p) / pow(1 - r * r * r, 0.67802);
    }
    const double g = 1 / (1 - cbrt(p / packing));
    return !strcmp(radial, "g0_b") ? 0.6 * g : g;
}

/* tan gamma_0 = 7 mu (1 + e) / (2 (1 + beta)) [3.14]: sticking below, sliding above. */
double haff_mean_loss(int dim, double e, double beta, double mu) {
    const double gamma0 = atan(7 * mu * (1 + e) / (2 * (1 + beta)));
    const double a = mu * (1 + e), b = (5 - 2 * beta) / 7;
    double loss;
    if (dim == 3) { /* u = sin^2 gamma uniform on [0, 1] */
        const double u0 = sin(gamma0) * sin(gamma0), r = 1 - u0;
        /* int_0^u0 (1 - e^2 (1 - u) - b^2 u) du */
        const double sticking = u0 - e * e * (u0 - u0 * u0 / 2) - b * b * u0 * u0 / 2;
        /* int_u0^1 sqrt(u (1 - u)) du = int_gamma0^(pi/2) 2 sin^2 cos^2 = [x/4 - sin(4x)/16] */
        const double cross = (M_PI / 2 - gamma0) / 4 + sin(4 * gamma0) / 16;
        /* int_u0^1 (1 - e^2 (1 - u) - (sqrt(u) - a sqrt(1 - u))^2) du */
        const double sliding = (1 - e * e - a * a) * r * r / 2 + 2 * a * cross;
        loss = sticking + sliding;
    } else { /* s = sin gamma uniform on [0, 1] (on [-1, 1], even) */
        const double s0 = sin(gamma0), c0 = cos(gamma0);
        const double sticking = s0 * (1 - e * e) + (e * e - b * b) * s0 * s0 * s0 / 3;
        const double sliding = (1 - e * e - a * a) * ((1 - s0) - (1 - s0 * s0 * s0) / 3) + 2 * a * c0 * c0 * c0 / 3;
        loss = sticking + sliding;
    }
    return fmin(fmax(loss, 0.0), 1.0);
}

double haff_theory_t0(int dim, const char *radial, double phi, double max_packing, double diameter, double density,
                      double theta, double restitution, double tangential, double friction) {
    const double g0 = radial_function(radial, phi, max_packing);
    const double omega = dim == 3 ? 4 * sqrt(M_PI) * density * diameter * diameter * g0 * sqrt(theta)
                                  : 2 * sqrt(M_PI) * density * diameter * g0 * sqrt(theta);
    const double zeta = (dim + 1.0) / (2.0 * dim) * haff_mean_loss(dim, restitution, tangential, friction) * omega;
    return 2 / zeta;
}

/* identical_cells = 3: every cell's mean velocity taken out of its particles (the cells at rest,
 * their counts those of the random placement); 0 when out of memory. */
static int remove_cell_means(int dim, size_t side, size_t count, double *const *position, double *const *velocity) {
    const size_t cells = dim == 3 ? side * side * side : side * side;
    double *sum = calloc(cells * 4, sizeof *sum); /* per cell: count, then the velocity sums */
    size_t *owner = malloc(count * sizeof *owner);
    if (!sum || !owner) {
        free(sum);
        free(owner);
        return 0;
    }
    for (size_t q = 0; q < count; ++q) {
        size_t cell = 0, stride = 1;
        for (int a = 0; a < dim; ++a, stride *= side) {
            size_t i = (size_t)(position[a][q] / cell_size);
            cell += stride * (i < side ? i : side - 1);
        }
        owner[q] = cell;
        sum[4 * cell] += 1;
        for (int a = 0; a < dim; ++a) sum[4 * cell + 1 + (size_t)a] += velocity[a][q];
    }
    for (size_t q = 0; q < count; ++q)
        for (int a = 0; a < dim; ++a) velocity[a][q] -= sum[4 * owner[q] + 1 + (size_t)a] / sum[4 * owner[q]];
    free(sum);
    free(owner);
    return 1;
}

#define TRY(call)                        \
    do {                                 \
        status = (call);                 \
        if (status != LPM_OK) goto done; \
    } while (0)

/* Count-weighted granular temperature: sum N theta / sum N. */
static lpm_status temperature(const lpm_sim *sim, size_t n, double *count, double *theta, double *out) {
    lpm_status status = lpm_sim_get_field(sim, "count", n, count);
    if (status == LPM_OK) status = lpm_sim_get_field(sim, "granular_temperature", n, theta);
    if (status != LPM_OK) return status;
    double weighted = 0, total = 0;
    for (size_t c = 0; c < n; ++c) {
        weighted += count[c] * theta[c];
        total += count[c];
    }
    *out = weighted / total;
    return LPM_OK;
}

lpm_status haff_run(const haff_case *hc, haff_result *result, FILE *trace) {
    const int dim = hc->dim == 3 ? 3 : 2;
    const int per_cell = hc->per_cell > 0 ? hc->per_cell : hc->phi > 0.2 ? 48 : 16; /* even: pairs (v, -v) */
    const double volume = pow(cell_size, dim); /* a cell's area in 2-D */
    const double diameter = dim == 3 ? cbrt(hc->phi * 6 * volume / (M_PI * per_cell)) /* phi = N pi d^3 / (6 V) */
                                     : sqrt(hc->phi * 4 * volume / (M_PI * per_cell)); /* phi = N pi d^2 / (4 A) */
    const size_t side = (size_t)hc->cells;
    const size_t n = dim == 3 ? side * side * side : side * side, count = n * (size_t)per_cell;
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    double *position[3], *velocity[3], *pattern[6];
    for (int a = 0; a < 3; ++a) {
        position[a] = malloc(count * sizeof *position[a]);
        velocity[a] = malloc(count * sizeof *velocity[a]);
    }
    for (int a = 0; a < 6; ++a) pattern[a] = malloc((size_t)per_cell * sizeof *pattern[a]);
    double *cnt = malloc(n * sizeof *cnt), *theta = malloc(n * sizeof *theta);
    lpm_status status = LPM_ERROR_OUT_OF_MEMORY;
    memset(result, 0, sizeof *result);
    for (int a = 0; a < 3; ++a)
        if (!position[a] || !velocity[a]) goto done;
    for (int a = 0; a < 6; ++a)
        if (!pattern[a]) goto done;
    if (!cnt || !theta) goto done;
    /* the gas: in every cell per_cell/2 pairs with opposite velocities (mean exactly zero);
     * pattern[0..2] positions within the cell, pattern[3..5] velocities */
    uint64_t seed = hc->seed;
    size_t p = 0;
    for (size_t cell = 0; cell < n; ++cell) {
        if (cell == 0 || !hc->identical_cells) {
            for (int k = 0; k < per_cell; k += 2) {
                for (int m = 0; m < 2; ++m)
                    for (int a = 0; a < dim; ++a) pattern[a][k + m] = (0.02 + 0.96 * haff_uniform(&seed)) * cell_size;
                for (int a = 0; a < dim; ++a) {
                    pattern[3 + a][k] = speed * haff_gaussian(&seed);
                    pattern[3 + a][k + 1] = -pattern[3 + a][k];
                }
            }
        }
        const size_t index[3] = {cell % side, cell / side % side, cell / (side * side)};
        for (int k = 0; k < per_cell; ++k, ++p)
            for (int a = 0; a < dim; ++a) {
                position[a][p] = (double)index[a] * cell_size + pattern[a][k];
                velocity[a][p] = pattern[3 + a][k];
            }
    }
    if (hc->identical_cells >= 2) /* the same velocities, each particle anywhere in the box */
        for (size_t q = 0; q < count; ++q)
            for (int a = 0; a < dim; ++a) position[a][q] = haff_uniform(&seed) * (double)side * cell_size;
    if (hc->identical_cells == 3 && !remove_cell_means(dim, side, count, position, velocity)) goto done;
    double *const z = dim == 3 ? position[2] : NULL, *const vz = dim == 3 ? velocity[2] : NULL;
    TRY(lpm_scene_create(&scene));
    if (dim == 3) {
        TRY(lpm_scene_set_real(scene, "lattice.nz", hc->cells));
        TRY(lpm_scene_set_real(scene, "lattice.dz", cell_size));
        TRY(lpm_scene_set(scene, "boundary.zlo", "periodic"));
        TRY(lpm_scene_set(scene, "boundary.zhi", "periodic"));
    }
    const struct { const char *name; double value; } reals[] = {
        {"lattice.nx", hc->cells}, {"lattice.ny", hc->cells}, {"lattice.dx", cell_size}, {"lattice.dy", cell_size},
        {"time.dt", 1.0}, {"particle.diameter", diameter}, {"particle.density", 2500},
        {"collision.restitution", hc->restitution}, {"collision.friction", hc->friction}};
    for (size_t i = 0; i < sizeof reals / sizeof *reals; ++i) TRY(lpm_scene_set_real(scene, reals[i].name, reals[i].value));
    const char *texts[][2] = {{"collisions", "on"}, {"collision.model", hc->model}, {"collision.radial", hc->radial},
                              {"collision.rate", hc->rate}, {"collision.normal", "averaged"},
                              {"dispersion", hc->dispersion}, {"dispersion.axes", hc->axes ? hc->axes : "principal"},
                              {"collision.transport", hc->transport ? hc->transport : "ballistic"},
                              {"landing", hc->landing ? hc->landing : "point"},
                              {"boundary.xlo", "periodic"},
                              {"boundary.xhi", "periodic"}, {"boundary.ylo", "periodic"}, {"boundary.yhi", "periodic"}};
    for (size_t i = 0; i < sizeof texts / sizeof *texts; ++i) TRY(lpm_scene_set(scene, texts[i][0], texts[i][1]));
    /* the step is a fraction of the theory's t0, which needs theta0 of the binned gas: bin once in
     * a probe simulation, then build the real one with the step set */
    TRY(lpm_sim_create(scene, &sim));
    TRY(lpm_sim_add_particles(sim, count, position[0], position[1], z, velocity[0], velocity[1], vz));
    TRY(temperature(sim, n, cnt, theta, &result->theta0));
    lpm_sim_destroy(sim);
    sim = NULL;
    const double density = per_cell / volume;
    char beta[64];
    TRY(lpm_scene_get(scene, "collision.tangential_restitution", beta, sizeof beta, NULL));
    result->tangential = strtod(beta, NULL);
    result->t0_theory = haff_theory_t0(dim, hc->radial, hc->phi, 0.64, diameter, density, result->theta0, hc->restitution,
                                       result->tangential, hc->friction);
    const double dt = hc->dt_over_t0 * result->t0_theory;
    TRY(lpm_scene_set_real(scene, "time.dt", dt));
    TRY(lpm_sim_create(scene, &sim));
    TRY(lpm_sim_add_particles(sim, count, position[0], position[1], z, velocity[0], velocity[1], vz));
    int steps = (int)ceil(hc->duration / hc->dt_over_t0);
    if (steps < 5) steps = 5;
    double sxy = 0, sxx = 0, sxy_total = 0;
    /* the whole gas's temperature: its kinetic energy per particle and degree of freedom (the mean
     * velocity of the box is zero), so T_total / T_total(0) = KE / KE(0) */
    double energy0 = 0;
    TRY(lpm_sim_get_real(sim, "kinetic_energy", &energy0));
    result->finite = 1;
    if (trace) fprintf(trace, "0 1 1\n");
    for (int s = 1; s <= steps; ++s) {
        TRY(lpm_sim_step(sim, 1));
        double T;
        TRY(temperature(sim, n, cnt, theta, &T));
        const double t = s * dt;
        if (!(isfinite(T) && T > 0)) {
            result->finite = 0;
            break;
        }
        const double haff = 1 / pow(1 + t / result->t0_theory, 2);
        const double deviation = fabs(T / result->theta0 / haff - 1);
        if (deviation > result->worst_deviation) result->worst_deviation = deviation;
        /* sqrt(T0/T) - 1 = t / t0: least squares through the origin */
        const double yv = sqrt(result->theta0 / T) - 1;
        sxy += t * yv;
        sxx += t * t;
        double energy = 0;
        TRY(lpm_sim_get_real(sim, "kinetic_energy", &energy));
        sxy_total += t * (sqrt(energy0 / energy) - 1);
        if (trace) fprintf(trace, "%.6g %.9g %.9g\n", t / result->t0_theory, T / result->theta0, haff);
    }
    result->steps = steps;
    result->t0_measured = sxy > 0 ? sxx / sxy : INFINITY;
    result->t0_total = sxy_total > 0 ? sxx / sxy_total : INFINITY;
    status = LPM_OK;
done:
    lpm_sim_destroy(sim);
    lpm_scene_destroy(scene);
    for (int a = 0; a < 3; ++a) {
        free(position[a]);
        free(velocity[a]);
    }
    for (int a = 0; a < 6; ++a) free(pattern[a]);
    free(cnt); free(theta);
    return status;
}
