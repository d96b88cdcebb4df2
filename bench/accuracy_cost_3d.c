/* The 3-D cases of accuracy_cost (the section "3-D" of docs/accuracy-cost.md).
 *
 * Case 3a in 3-D, uniform flow: the cloud of case 3a in a periodic cube, settling under gravity
 * along z (tau_p = 0.1 s) through a uniform rising stream. It is the study's settling case: the
 * only one with gravity, where each particle's slip relaxes exponentially to the terminal velocity
 * [2.1-2.2]. References: the exact cloud of infinitely many particles (a Gaussian per axis) and the
 * lumped model's own input particles, each in closed form. The lumped model sweeps dt on one
 * lattice with every scheme and dx at a fixed step with the best scheme and the paper's; measured
 * orders from successive halvings (log2 of error ratios), against the same particles (free of the
 * sample's noise), with the errors against the exact cloud beside them.
 * Case 4 in 3-D, Richardson-Zaki: the suspension of case 4 in a periodic box of cubic cells, where
 * the hindered closure takes eps = 1 - phi of the volume fraction (MODEL §1, no pseudo-3-D [4.7]):
 * identical lumps, equal counts per cell and a random placement. */
#include "accuracy_cost.h"
#include "timing.h"

#include <math.h>
#include <string.h>

static const double UZ = 0.3;                              /* the stream's z component, m/s */
static const double TAU = 0.1, SD = 0.05, SPREAD = 0.1;    /* as case 3a in 2-D */
static const double CENTRE[3] = {0.3, 0.3, 0.65};          /* the cloud's start, m */
static const double RZ3_DX = 1e-3;                         /* the 3-D suspension's cells, m */

static double stream(int a) { return a == 0 ? UX : a == 1 ? UY : UZ; }
/* the terminal velocity along axis a: u + tau g_b, g_b = (1 - rho_f/rho_p) g along z (MODEL §2.1) */
static double terminal(int a) { return stream(a) + (a == 2 ? TAU * (1 - RHO_F / RHO_P) * G : 0); }

typedef struct cloud3 { size_t count; double *r[3], *v[3]; } cloud3; /* positions, velocities */

static cloud3 new_cloud(size_t n) {
    cloud3 c = {n, {NULL, NULL, NULL}, {NULL, NULL, NULL}};
    for (int a = 0; a < 3; ++a) {
        c.r[a] = malloc(n * sizeof(double));
        c.v[a] = malloc(n * sizeof(double));
        if (!c.r[a] || !c.v[a]) exit(1);
    }
    return c;
}
static void free_cloud3(cloud3 *c) {
    for (int a = 0; a < 3; ++a) { free(c->r[a]); free(c->v[a]); }
}
/* n particles around the centre, velocity = the stream + a Gaussian spread */
static cloud3 make_cloud3(size_t n, uint64_t seed) {
    cloud3 c = new_cloud(n);
    seed_random(seed);
    for (size_t p = 0; p < n; ++p) {
        for (int a = 0; a < 3; ++a) c.r[a][p] = CENTRE[a] + SD * gaussian();
        for (int a = 0; a < 3; ++a) c.v[a][p] = stream(a) + SPREAD * gaussian();
    }
    return c;
}
/* each particle at T in closed form: x0 + V_inf T + (v0 - V_inf) tau (1 - e^(-T/tau)) [2.1-2.2] */
static cloud3 closed_form(const cloud3 *c) {
    cloud3 e = new_cloud(c->count);
    const double lag = -TAU * expm1(-T / TAU), decay = exp(-T / TAU);
    for (int a = 0; a < 3; ++a)
        for (size_t p = 0; p < c->count; ++p) {
            e.r[a][p] = c->r[a][p] + terminal(a) * T + (c->v[a][p] - terminal(a)) * lag;
            e.v[a][p] = terminal(a) + (c->v[a][p] - terminal(a)) * decay;
        }
    return e;
}

static int cell_of(double x, int n) {
    const int i = (int)(wrap(x) / L * n);
    return i < n ? i : n - 1;
}

/* Concentration (fraction of particles) per cell on an n^3 lattice, cell i + n (j + n k). */
static double *binned3(const cloud3 *c, int n) {
    double *f = calloc((size_t)n * n * n, sizeof *f);
    if (!f) exit(1);
    for (size_t p = 0; p < c->count; ++p)
        f[cell_of(c->r[0][p], n) + (size_t)n * (cell_of(c->r[1][p], n) + (size_t)n * cell_of(c->r[2][p], n))] += 1.0 / c->count;
    return f;
}

/* The exact cloud at T: per axis a Gaussian (x0 and v0 independent Gaussians). */
typedef struct moments3 { double c[3], var, v[3]; } moments3; /* centroid, variance (sum of 3 axes), mean velocity */
typedef struct exact3 { double sd; moments3 m; } exact3;
static exact3 exact_cloud(void) {
    const double lag = -TAU * expm1(-T / TAU), decay = exp(-T / TAU);
    exact3 g;
    g.sd = sqrt(SD * SD + SPREAD * SPREAD * lag * lag);
    for (int a = 0; a < 3; ++a) {
        g.m.c[a] = CENTRE[a] + terminal(a) * T + (stream(a) - terminal(a)) * lag;
        g.m.v[a] = terminal(a) + (stream(a) - terminal(a)) * decay;
    }
    g.m.var = 3 * g.sd * g.sd;
    return g;
}
static double *exact_binned(const exact3 *g, int n) {
    double *f = malloc((size_t)n * n * n * sizeof *f), *p[3];
    if (!f) exit(1);
    for (int a = 0; a < 3; ++a) {
        p[a] = malloc((size_t)n * sizeof *p[a]);
        if (!p[a]) exit(1);
        for (int i = 0; i < n; ++i) p[a][i] = interval_mass(i * L / n, (i + 1) * L / n, g->m.c[a], g->sd);
    }
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) f[i + (size_t)n * (j + (size_t)n * k)] = p[0][i] * p[1][j] * p[2][k];
    for (int a = 0; a < 3; ++a) free(p[a]);
    return f;
}
/* every position as its image nearest the exact centroid `o` (the same for every model) */
static moments3 cloud_moments(const cloud3 *c, const double *o) {
    moments3 m = {{0, 0, 0}, 0, {0, 0, 0}};
    for (int a = 0; a < 3; ++a) {
        for (size_t p = 0; p < c->count; ++p) { m.c[a] += nearest_image(c->r[a][p], o[a]); m.v[a] += c->v[a][p]; }
        m.c[a] /= c->count;
        m.v[a] /= c->count;
        for (size_t p = 0; p < c->count; ++p) {
            const double d = nearest_image(c->r[a][p], o[a]) - m.c[a];
            m.var += d * d;
        }
    }
    m.var /= c->count;
    return m;
}
static double distance(const double *a, const double *b) { return sqrt(pow(a[0] - b[0], 2) + pow(a[1] - b[1], 2) + pow(a[2] - b[2], 2)); }

/* ---- the lumped model ------------------------------------------------------------------------ */

/* One lumped run against the same particles in closed form (own) and the exact cloud. */
typedef struct run3 {
    int n, steps;
    scheme s;
    double l1, coarse, centroid, variance, velocity;                          /* against the same particles */
    double l1_exact, coarse_exact, centroid_exact, variance_exact, velocity_exact; /* against the exact cloud */
    double seconds;
    int occupied; /* cells holding a lump at T */
} run3;
enum { MAX_RUNS_3D = 128 };

struct study_3d {
    int smoke, repeats;
    cloud3 input, at_t; /* the lumped model's input; the same particles at T in closed form */
    exact3 exact;
    moments3 own;       /* of at_t */
    double own_coarse[COARSE * COARSE * COARSE], exact_coarse[COARSE * COARSE * COARSE];
    run3 runs[MAX_RUNS_3D];
    int count;
    int on, steps[8], nsteps, sizes[8], nsizes, dx_steps; /* the dt sweep on on^3; the dx sweep at T/dx_steps */
    double input_l1[8], input_coarse;                     /* the input at T against the exact cloud */
    double cloud_seconds, rz_seconds;                     /* wall time of each part */
    box rz_box;
    int nphi, settle_cells;
    settling rz[6];
};

static void coarse_of_lumps(const double *count, const double *const *offset, int n, double total, double *coarse) {
    memset(coarse, 0, COARSE * COARSE * COARSE * sizeof *coarse);
    const size_t cells = (size_t)n * n * n;
    for (size_t c = 0; c < cells; ++c) {
        if (count[c] == 0) continue;
        const size_t index[3] = {c % n, c / n % n, c / ((size_t)n * n)};
        int i[3];
        for (int a = 0; a < 3; ++a) i[a] = cell_of((index[a] + 0.5) * L / n + offset[a][c], COARSE);
        coarse[i[0] + COARSE * (i[1] + COARSE * i[2])] += count[c] / total;
    }
}

static run3 lumped3(const study_3d *st, int n, int steps, scheme s) {
    run3 r;
    memset(&r, 0, sizeof r);
    r.n = n; r.steps = steps; r.s = s;
    const size_t cells = (size_t)n * n * n;
    double *count = malloc(cells * sizeof *count), *offset[3], *u[3], times[9];
    if (!count) exit(1);
    for (int a = 0; a < 3; ++a) {
        offset[a] = malloc(cells * sizeof(double));
        u[a] = malloc(cells * sizeof(double));
        if (!offset[a] || !u[a]) exit(1);
        for (size_t c = 0; c < cells; ++c) u[a][c] = stream(a);
    }
    for (int rep = 0; rep < st->repeats; ++rep) {
        lpm_sim *sim = NULL;
        lpm_scene *scene = cloud_scene(3, n, steps, TAU, G, s);
        if (lpm_sim_create(scene, &sim) != LPM_OK) { /* e.g. euler beyond 2 tau */
            lpm_scene_destroy(scene);
            r.seconds = -1;
            break;
        }
        lpm_scene_destroy(scene);
        const cloud3 *in = &st->input;
        const double t0 = now();
        CHECK(lpm_sim_set_fluid_velocity(sim, cells, u[0], u[1], u[2]));
        CHECK(lpm_sim_add_particles(sim, in->count, in->r[0], in->r[1], in->r[2], in->v[0], in->v[1], in->v[2]));
        CHECK(lpm_sim_step(sim, steps));
        times[rep] = now() - t0;
        if (rep == 0) {
            const char *offsets[] = {"offset_x", "offset_y", "offset_z"}, *momenta[] = {"momentum_x", "momentum_y", "momentum_z"};
            CHECK(lpm_sim_get_field(sim, "count", cells, count));
            for (int a = 0; a < 3; ++a) CHECK(lpm_sim_get_field(sim, offsets[a], cells, offset[a]));
            double total = 0, centroid[3] = {0, 0, 0}, m2 = 0, v[3], particles;
            for (size_t c = 0; c < cells; ++c) { total += count[c]; r.occupied += count[c] > 0; }
            /* the lump's centroid [2.14], the image nearest the exact cloud's centroid */
            for (int a = 0; a < 3; ++a) {
                for (size_t c = 0; c < cells; ++c) {
                    if (count[c] == 0) continue;
                    const size_t i = a == 0 ? c % n : a == 1 ? c / n % n : c / ((size_t)n * n);
                    centroid[a] += count[c] * nearest_image((i + 0.5) * L / n + offset[a][c], st->exact.m.c[a]);
                }
                centroid[a] /= total;
                for (size_t c = 0; c < cells; ++c) {
                    if (count[c] == 0) continue;
                    const size_t i = a == 0 ? c % n : a == 1 ? c / n % n : c / ((size_t)n * n);
                    const double d = nearest_image((i + 0.5) * L / n + offset[a][c], st->exact.m.c[a]) - centroid[a];
                    m2 += count[c] * d * d;
                }
            }
            m2 /= total;
            /* mean velocity of the quasi-particles as they stand: momentum / (m_p N) */
            CHECK(lpm_sim_get_real(sim, "particles", &particles));
            for (int a = 0; a < 3; ++a) {
                CHECK(lpm_sim_get_real(sim, momenta[a], &v[a]));
                v[a] /= particle_mass() * particles;
            }
            double *own = binned3(&st->at_t, n), *exact = exact_binned(&st->exact, n);
            for (size_t c = 0; c < cells; ++c) {
                r.l1 += fabs(count[c] / total - own[c]);
                r.l1_exact += fabs(count[c] / total - exact[c]);
            }
            free(own); free(exact);
            double coarse[COARSE * COARSE * COARSE];
            coarse_of_lumps(count, (const double *const *)offset, n, total, coarse);
            r.coarse = l1(coarse, st->own_coarse, COARSE * COARSE * COARSE);
            r.coarse_exact = l1(coarse, st->exact_coarse, COARSE * COARSE * COARSE);
            r.centroid = distance(centroid, st->own.c);
            r.centroid_exact = distance(centroid, st->exact.m.c);
            r.variance = fabs(m2 - st->own.var) / st->own.var;
            r.variance_exact = fabs(m2 - st->exact.m.var) / st->exact.m.var;
            r.velocity = distance(v, st->own.v);
            r.velocity_exact = distance(v, st->exact.m.v);
        }
        lpm_sim_destroy(sim);
    }
    if (r.seconds == 0) r.seconds = median(times, st->repeats);
    free(count);
    for (int a = 0; a < 3; ++a) { free(offset[a]); free(u[a]); }
    return r;
}

static const run3 *find3(const study_3d *st, int n, int steps, scheme s) {
    for (int k = 0; k < st->count; ++k)
        if (st->runs[k].n == n && st->runs[k].steps == steps && same_scheme(st->runs[k].s, s)) return &st->runs[k];
    return NULL;
}
static void lumped_run3(study_3d *st, int n, int steps, scheme s) {
    if (find3(st, n, steps, s)) return;
    if (st->count == MAX_RUNS_3D) exit(1);
    st->runs[st->count++] = lumped3(st, n, steps, s);
    fprintf(stderr, "\r3-D uniform: lumped %d", st->count);
}
static double metric_l1(const run3 *r) { return r->l1; }
static double metric_coarse(const run3 *r) { return r->coarse; }
static double metric_centroid(const run3 *r) { return r->centroid; }
static double metric_variance(const run3 *r) { return r->variance; }
static double metric_velocity(const run3 *r) { return r->velocity; }
static double metric_coarse_exact(const run3 *r) { return r->coarse_exact; }
/* an error of a run that ran (-1: none) */
static double error3(const study_3d *st, int n, int steps, scheme s, double (*metric)(const run3 *)) {
    const run3 *r = find3(st, n, steps, s);
    return r && r->seconds > 0 ? metric(r) : -1;
}

study_3d *run_3d(int smoke, int repeats) {
    study_3d *st = calloc(1, sizeof *st);
    if (!st) exit(1);
    st->smoke = smoke;
    st->repeats = repeats;
    const double t0 = now();
    /* ---- case 3a in 3-D ---- */
    static const int steps[] = {25, 50, 100, 200, 400, 800}, sizes[] = {8, 16, 32, 64};
    st->on = smoke ? 16 : 32;
    st->nsteps = smoke ? 3 : 6;
    st->nsizes = smoke ? 2 : 4;
    st->dx_steps = smoke ? 100 : 400;
    memcpy(st->steps, steps, sizeof steps);
    memcpy(st->sizes, sizes, sizeof sizes);
    st->input = make_cloud3(smoke ? 2000 : 20000, 42);
    st->at_t = closed_form(&st->input);
    st->exact = exact_cloud();
    st->own = cloud_moments(&st->at_t, st->exact.m.c);
    double *own = binned3(&st->at_t, COARSE), *exact = exact_binned(&st->exact, COARSE);
    memcpy(st->own_coarse, own, sizeof st->own_coarse);
    memcpy(st->exact_coarse, exact, sizeof st->exact_coarse);
    st->input_coarse = l1(own, exact, COARSE * COARSE * COARSE);
    free(own); free(exact);
    for (int k = 0; k < st->nsizes; ++k) {
        const int n = st->sizes[k];
        own = binned3(&st->at_t, n);
        exact = exact_binned(&st->exact, n);
        st->input_l1[k] = l1(own, exact, n * n * n);
        free(own); free(exact);
    }
    for (int j = 0; j < st->nsteps; ++j)
        for (int k = 0; k < SCHEMES; ++k) lumped_run3(st, st->on, st->steps[j], scheme_of(k));
    for (int k = 0; k < st->nsizes; ++k) {
        lumped_run3(st, st->sizes[k], st->dx_steps, BEST);
        lumped_run3(st, st->sizes[k], st->dx_steps, PAPER);
    }
    fprintf(stderr, "\n");
    st->cloud_seconds = now() - t0;

    /* ---- case 4 in 3-D ---- */
    const double fractions[] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5}, smoke_fractions[] = {0.1, 0.4};
    const box b = {smoke ? 4 : 8, smoke ? 4 : 8, smoke ? 8 : 16, RZ3_DX};
    st->rz_box = b;
    st->nphi = smoke ? 2 : 6;
    st->settle_cells = smoke ? 1 : 5;
    for (int k = 0; k < st->nphi; ++k) {
        st->rz[k] = richardson_zaki(smoke ? smoke_fractions[k] : fractions[k], b, st->settle_cells, 61 + k);
        fprintf(stderr, "Richardson-Zaki in 3-D: phi %.2f: %.4g (random) against %.4g m/s\n", st->rz[k].phi,
                st->rz[k].random.late, st->rz[k].random.law);
    }
    st->rz_seconds = now() - t0 - st->cloud_seconds;
    return st;
}

void free_3d(study_3d *st) {
    free_cloud3(&st->input);
    free_cloud3(&st->at_t);
    free(st);
}

/* ---- the report ------------------------------------------------------------------------------ */

/* Errors against dt on on^3 cells, one row per scheme, with the orders of successive halvings. */
static void dt_table(FILE *md, const study_3d *st, double (*metric)(const run3 *), const char *what) {
    fprintf(md, "| scheme |");
    for (int j = 0; j < st->nsteps; ++j) fprintf(md, " %s, dt = T/%d |", what, st->steps[j]);
    fprintf(md, "\n|---|");
    for (int j = 0; j < st->nsteps; ++j) fprintf(md, "---|");
    fprintf(md, "\n");
    for (int k = 0; k < SCHEMES; ++k) {
        const scheme s = scheme_of(k);
        fprintf(md, "| %s/%s/%s |", s.integrator, s.basis, s.dispersion);
        double previous = -1;
        for (int j = 0; j < st->nsteps; ++j) {
            const double e = error3(st, st->on, st->steps[j], s, metric);
            print_with_order(md, previous, e);
            previous = e;
        }
        fprintf(md, "\n");
    }
}

static void dx_table(FILE *md, const study_3d *st, scheme s) {
    fprintf(md, "\n`%s`/`%s`/`%s`, dt = T/%d:\n\n"
                "| cells | dx (m) | L1 on the lattice (order) | L1 on 16³ (order) | variance (order) | centroid, m (order) | "
                "mean velocity, m/s (order) | L1 on 16³ vs the exact cloud (order) | cells occupied: lumps / the input particles at T | time (s) |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n",
            s.integrator, s.basis, s.dispersion, st->dx_steps);
    double (*metrics[])(const run3 *) = {metric_l1, metric_coarse, metric_variance, metric_centroid, metric_velocity,
                                         metric_coarse_exact};
    for (int k = 0; k < st->nsizes; ++k) {
        const int n = st->sizes[k];
        const run3 *r = find3(st, n, st->dx_steps, s);
        if (!r || r->seconds <= 0) continue;
        fprintf(md, "| %d³ | %.5f |", n, L / n);
        for (int m = 0; m < 6; ++m)
            print_with_order(md, k ? error3(st, st->sizes[k - 1], st->dx_steps, s, metrics[m]) : -1,
                             error3(st, n, st->dx_steps, s, metrics[m]));
        double *c = binned3(&st->at_t, n);
        int occupied = 0;
        for (size_t j = 0; j < (size_t)n * n * n; ++j) occupied += c[j] > 0;
        free(c);
        fprintf(md, " %d / %d | %.4f |\n", r->occupied, occupied, r->seconds);
    }
}

void report_3d(FILE *md, const study_3d *st) {
    const exact3 *g = &st->exact;
    const int last = st->nsteps - 1;
    fprintf(md, "\n## 3-D\n\n"
                "Case 3a and case 4 on 3-D lattices (a scene is 3-D when `lattice.nz` is set, MODEL §1), by "
                "bench/accuracy_cost_3d.c; gravity and the settling are along z. The 3-D part took %.1f s (case 3a) and %.1f s "
                "(case 4) of this run.\n\n"
                "- **Case 3a in 3-D, uniform flow.** The cloud of case 3a in a periodic 1 m cube: %zu particles, sd %.2f m at "
                "(%.2f, %.2f, %.2f), velocity = fluid + %.1f m/s spread per axis, tau_p = %.2f s, gravity on along z (terminal "
                "slip %.3f m/s), uniform rising stream u = (%.1f, %.1f, %.1f) m/s, until T = %.0f s. This is the study's "
                "settling case: the only one with gravity, where each particle's slip relaxes exponentially to the terminal "
                "velocity [2.1-2.2] (case 4, the hindered suspension, is judged against the settling law, not by orders). "
                "References: the lumped model's own %zu particles each in closed form, and the exact cloud (a Gaussian: "
                "centroid (%.4f, %.4f, %.4f) m, sd %.4f m per axis). The dt sweep runs every scheme on %d³ cells (%d cells), the "
                "dx sweep %d³ to %d³ (up to %d cells) at T/%d. The orders are measured against the same particles in closed "
                "form; the %zu-particle sample itself is %.4f away from the exact cloud on 16³ (%.2e m in centroid, %.2e m/s "
                "in mean velocity).\n"
                "- **Case 4 in 3-D, Richardson-Zaki.** The suspension of case 4 in a periodic box of %d × %d × %d cubic cells "
                "of %g mm, `drag = hindered`, where the closure takes ε = 1 − φ of the volume fraction (MODEL §1; the "
                "pseudo-3-D ε₃D [4.7] belongs to the 2-D area fraction).\n\n",
            st->cloud_seconds, st->rz_seconds, st->input.count, SD, CENTRE[0], CENTRE[1], CENTRE[2], SPREAD, TAU,
            -TAU * (1 - RHO_F / RHO_P) * G, UX, UY, UZ, T, st->input.count, g->m.c[0], g->m.c[1], g->m.c[2], g->sd, st->on,
            st->on * st->on * st->on, st->sizes[0], st->sizes[st->nsizes - 1],
            st->sizes[st->nsizes - 1] * st->sizes[st->nsizes - 1] * st->sizes[st->nsizes - 1], st->dx_steps, st->input.count,
            st->input_coarse, distance(st->own.c, g->m.c), distance(st->own.v, g->m.v), st->rz_box.nx, st->rz_box.ny,
            st->rz_box.nz, st->rz_box.dx * 1e3);

    fprintf(md, "### Case 3a in 3-D: orders in dt (%d³ cells)\n\nCentroid error (m) against the same particles in closed "
                "form; in brackets log2(e(2 dt)/e(dt)), `round-off` where both errors are below %.0e:\n\n",
            st->on, ROUNDOFF);
    dt_table(md, st, metric_centroid, "centroid");
    fprintf(md, "\nMean-velocity error (m/s) against the same particles:\n\n");
    dt_table(md, st, metric_velocity, "mean velocity");
    {
        const scheme euler = {"euler", "quasi", "conservative"}, verlet = {"verlet", "quasi", "conservative"};
        double worst = 0, paper_low = 1e9, paper_high = 0, floor_low = 1e9, floor_high = 0;
        for (int k = 0; k < st->count; ++k) {
            const run3 *r = &st->runs[k];
            if (r->seconds <= 0) continue;
            if (!strcmp(r->s.integrator, "exponential") && !strcmp(r->s.dispersion, "conservative")) {
                worst = fmax(worst, fmax(r->centroid, r->velocity));
                floor_low = fmin(floor_low, r->centroid_exact);
                floor_high = fmax(floor_high, r->centroid_exact);
            }
            if (!strcmp(r->s.integrator, "exponential") && !strcmp(r->s.dispersion, "paper")) {
                paper_low = fmin(paper_low, r->centroid);
                paper_high = fmax(paper_high, r->centroid);
            }
        }
        double (*c)(const run3 *) = metric_centroid, (*v)(const run3 *) = metric_velocity;
        fprintf(md, "\nAs in 2-D, with `conservative` dispersion the centroid and the mean velocity follow the integrator "
                    "alone: at the last halving (T/%d → T/%d) `euler` has order %.2f in the centroid and %.2f in the mean "
                    "velocity, `verlet` %.2f and %.2f, and `exponential` %s with either drag basis (its largest centroid "
                    "or mean-velocity error over every lattice and step here: %.1e). With `paper` dispersion the rescaling "
                    "[2.13]/[2.18] changes the momentum of every cell with a spread: `exponential`/`paper` is %.2e to %.2e m "
                    "off at every step and lattice. Against the exact cloud `exponential`/`conservative` is off in centroid by "
                    "the sample's own offset, %.2e m (%.2e to %.2e over its runs).\n",
                st->steps[last - 1], st->steps[last],
                order_between(error3(st, st->on, st->steps[last - 1], euler, c), error3(st, st->on, st->steps[last], euler, c)),
                order_between(error3(st, st->on, st->steps[last - 1], euler, v), error3(st, st->on, st->steps[last], euler, v)),
                order_between(error3(st, st->on, st->steps[last - 1], verlet, c), error3(st, st->on, st->steps[last], verlet, c)),
                order_between(error3(st, st->on, st->steps[last - 1], verlet, v), error3(st, st->on, st->steps[last], verlet, v)),
                worst < ROUNDOFF ? "is exact" : "is not exact", worst, paper_low, paper_high, distance(st->own.c, st->exact.m.c),
                floor_low, floor_high);
    }

    fprintf(md, "\n### Case 3a in 3-D: orders in dx\n\nAt a fixed step, the best scheme and the paper's; errors against the "
                "same particles in closed form binned on the same lattice (L1 on the lattice) and on the common 16³ analysis "
                "lattice (the lumps' mass at their centroids), the last L1 against the exact cloud; in brackets the order from "
                "the previous, twice coarser lattice, log2(e(2 dx)/e(dx)). As in 2-D the occupied cells show why the "
                "concentration converges slowly: the recombination [2.14] merges lumps that come within a cell of each other, "
                "and lumps at the same velocity are never separated again, so the cloud coalesces into fewer, heavier lumps "
                "than its particles fill cells (at %d³ the cell at the cloud's centre holds %.1f of the %zu particles on "
                "average).\n",
            st->sizes[st->nsizes - 1],
            st->input.count * pow(L / st->sizes[st->nsizes - 1], 3) / pow(sqrt(2 * M_PI) * g->sd, 3), st->input.count);
    dx_table(md, st, BEST);
    dx_table(md, st, PAPER);
    {
        const int fine = st->sizes[st->nsizes - 1], coarser = st->sizes[st->nsizes - 2], at = st->dx_steps;
        const double lattice_order = order_between(error3(st, coarser, at, BEST, metric_l1), error3(st, fine, at, BEST, metric_l1));
        double worst = 0; /* the best scheme's centroid and mean velocity over the lattices */
        for (int k = 0; k < st->nsizes; ++k)
            worst = fmax(worst, fmax(error3(st, st->sizes[k], at, BEST, metric_centroid), error3(st, st->sizes[k], at, BEST, metric_velocity)));
        fprintf(md, "\nAt the last halving (%d³ → %d³) `%s`/`%s`/`%s` has order %.2f in the L1 on 16³ (%.2f against the "
                    "exact cloud) and %.2f in the variance, while its L1 on the lattice itself %s (%.2f): the "
                    "lumps stay fewer than the cells the particles fill. Its centroid and mean velocity are %s on every "
                    "lattice (at most %.1e; momentum-conserving dispersion and the exact update), while the centroid of "
                    "`%s`/`%s`/`%s` stays at its step's and the `paper` dispersion's error (%.2e m at %d³).\n",
                coarser, fine, BEST.integrator, BEST.basis, BEST.dispersion,
                order_between(error3(st, coarser, at, BEST, metric_coarse), error3(st, fine, at, BEST, metric_coarse)),
                order_between(error3(st, coarser, at, BEST, metric_coarse_exact), error3(st, fine, at, BEST, metric_coarse_exact)),
                order_between(error3(st, coarser, at, BEST, metric_variance), error3(st, fine, at, BEST, metric_variance)),
                lattice_order < 0.25 ? "does not fall" : "falls", lattice_order, worst < ROUNDOFF ? "exact" : "not exact", worst, PAPER.integrator,
                PAPER.basis, PAPER.dispersion, error3(st, fine, at, PAPER, metric_centroid), fine);
    }

    /* Richardson-Zaki */
    const box b = st->rz_box;
    const double tau_st = stokes_tau();
    fprintf(md, "\n### Case 4 in 3-D: Richardson-Zaki\n\n"
                "The suspension of case 4 (%g µm, %g kg/m³ spheres in water, tau_p = %.3e s, v_t = %.4e m/s [2.3]) settling "
                "from rest in a periodic box of %d × %d × %d cells of %g mm (φ = N (π d³/6) / (Δx Δy Δz)), `drag = hindered` "
                "with n = %.2f, Φ = %.2f, `%s`/`%s`/`%s`, dt = tau_p, for the time it takes to settle %d cells at the law "
                "v_t εⁿ with ε = 1 − φ at the suspension's mean φ; the same three placements as in 2-D (identical lumps, equal "
                "counts per cell at random places within it, the same number of particles at random in the box).\n\n"
                "| φ | φ/Φ | particles per cell | ε = 1 − φ | v_t εⁿ (m/s) | identical lumps (m/s) | rel. error | random, after 20 tau_p (m/s) | rel. error |\n"
                "|---|---|---|---|---|---|---|---|---|\n",
            DIAMETER * 1e6, RHO_P, tau_st, (1 - RHO_F / RHO_P) * G * tau_st, b.nx, b.ny, b.nz, b.dx * 1e3, RZ_EXPONENT,
            RZ_PACKING, BEST.integrator, BEST.basis, BEST.dispersion, st->settle_cells);
    double worst_lumps = 0, worst_start = 0, worst_early = 0, worst_late = 0, densest = 0;
    for (int k = 0; k < st->nphi; ++k) {
        const settling *z = &st->rz[k];
        const double e_lumps = (z->lumps.late - z->lumps.law) / z->lumps.law,
                     e_early = (z->random.early - z->random.law) / z->random.law;
        worst_lumps = fmax(worst_lumps, fabs(e_lumps));
        worst_start = fmax(worst_start, fabs((z->lumps.early - z->lumps.law) / z->lumps.law));
        worst_early = fmax(worst_early, fabs(e_early));
        fprintf(md, "| %.2f | %.3f | %.1f | %.4f | %.5e | %.5e | %.1e | %.5e | %+.4f |\n", z->phi, z->phi / RZ_PACKING,
                z->per_cell, 1 - z->phi, z->lumps.law, z->lumps.late, e_lumps, z->random.early, e_early);
    }
    fprintf(md, "\nAfter settling %d cells (mean over the second half of the run; relative error against the law at each "
                "placement's mean φ; the fraction of cells that hold a lump and the largest φ of a cell at the end):\n\n"
                "| φ | steps | identical lumps: error | occupied | equal counts: error | occupied | largest φ | random: error | occupied | largest φ |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n", st->settle_cells);
    for (int k = 0; k < st->nphi; ++k) {
        const settling *z = &st->rz[k];
        const double eb = (z->jittered.late - z->jittered.law) / z->jittered.law,
                     ec = (z->random.late - z->random.law) / z->random.law;
        worst_late = fmax(worst_late, fmax(fabs(eb), fabs(ec)));
        densest = fmax(densest, fmax(z->jittered.phi_max, z->random.phi_max));
        fprintf(md, "| %.2f | %d | %.1e | %.2f | %+.3f | %.2f | %.2f | %+.3f | %.2f | %.2f |\n", z->phi, z->steps,
                (z->lumps.late - z->lumps.law) / z->lumps.law, z->lumps.occupied, eb, z->jittered.occupied,
                z->jittered.phi_max, ec, z->random.occupied, z->random.phi_max);
    }
    fprintf(md, "\nIdentical lumps settle at v_t (1 − φ)ⁿ to %.1e (relative, averaged over the run; %.1e after 20 tau_p, "
                "what is left of the start from rest). A random suspension starts at the law to %.1f %% (each lump "
                "at the law of its own cell's φ)%s: the largest φ of a cell reaches %.2f%s, and the "
                "mean settling velocity departs from the law by up to %.0f %%. `packing` is off here, as in 2-D (MODEL §8).\n",
            worst_lumps, worst_start, 100 * worst_early,
            worst_late > 0.05 ? " and then clusters, as in 2-D (merged lumps are denser and settle more slowly under hindered "
                                "drag, and the lumps above catch up with them)" : "",
            densest,
            densest > M_PI / (3 * sqrt(2.0)) ? " (beyond the densest packing of spheres, 0.740)" : densest > RZ_PACKING ? " (beyond Φ)" : "",
            100 * worst_late);
}

void runs_3d(FILE *md, const study_3d *st) {
    fprintf(md, "\n## All runs, case 3a in 3-D (uniform flow)\n\nErrors against the same %zu particles in closed form "
                "(mean velocity: of the quasi-particles), then against the exact cloud.\n\n"
                "| cells | steps | integrator | drag basis | dispersion | L1 | L1 on 16³ | centroid (m) | variance | mean velocity "
                "(m/s) | exact: L1 | exact: L1 on 16³ | exact: centroid (m) | exact: variance | exact: mean velocity (m/s) | time (s) |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            st->input.count);
    for (int k = 0; k < st->count; ++k) {
        const run3 *r = &st->runs[k];
        if (r->seconds <= 0) continue;
        fprintf(md, "| %d³ | %d | %s | %s | %s | %.4f | %.4f | %.2e | %.3f | %.2e | %.4f | %.4f | %.2e | %.3f | %.2e | %.4f |\n",
                r->n, r->steps, r->s.integrator, r->s.basis, r->s.dispersion, r->l1, r->coarse, r->centroid, r->variance,
                r->velocity, r->l1_exact, r->coarse_exact, r->centroid_exact, r->variance_exact, r->velocity_exact, r->seconds);
    }
    fprintf(md, "\nThe input particles in closed form against the exact cloud: L1 on 16³ %.4f, centroid %.2e m, variance "
                "%.3f, mean velocity %.2e m/s; L1 on the lattice",
            st->input_coarse, distance(st->own.c, st->exact.m.c), fabs(st->own.var - st->exact.m.var) / st->exact.m.var,
            distance(st->own.v, st->exact.m.v));
    for (int k = 0; k < st->nsizes; ++k) fprintf(md, "%s %d³ %.4f", k ? "," : "", st->sizes[k], st->input_l1[k]);
    fprintf(md, ".\n");
}
