/* What accuracy costs: the study behind docs/accuracy-cost.md.
 *
 *   accuracy_cost [--repeats R] [--docs FILE] [--out DIR] [--smoke]
 *
 * Case 3, Taylor-Green: inertial particles (Stokes drag, tau_p = 0.05 s) released as a Gaussian
 * cloud with a velocity spread into a steady cellular flow, periodic box of 1 m, until T = 1 s.
 * Reference: the same cloud tracked particle by particle (bench/tracker.c, exact update over
 * sub-steps of T/4000) with 2 x 10^6 particles, and the lumped model's own input particles tracked
 * the same way (for the centroid's convergence, free of sampling noise).
 * Case 3a, uniform flow: the same kind of cloud settling under gravity (tau_p = 0.1 s) through a
 * uniform rising stream. References: the lumped model's own particles, each in closed form (one
 * exact step of bench/tracker.c), and the exact cloud of infinitely many particles, a Gaussian.
 * The lumped model sweeps dx, dt, the integrator, the drag basis and the dispersion; the tracker
 * sweeps its particle count at a fine step. Errors: L1 of the concentration field against the
 * reference binned on the same lattice and on a common 16^2 analysis lattice, the centroid, the
 * variance (second moment) and the mean velocity of the cloud. Measured orders of convergence in
 * dt and dx from successive halvings (log2 of error ratios).
 * Case 4, Richardson-Zaki: a homogeneous suspension settling with `drag = hindered`, the measured
 * mean settling velocity against v_t eps^n for several phi.
 * 3-D (accuracy_cost_3d.c): case 3a in a periodic cube, with orders in dt and dx, and case 4 in a
 * box of cubic cells (eps = 1 - phi).
 * Time: median of R repeats, one thread, binning and stepping. The report goes to FILE (default:
 * stdout), the plots to DIR (only with --out). --smoke: every case at a tiny size, the report on
 * stdout. No timing is asserted anywhere. */
#include "accuracy_cost.h"
#include "options.h"
#include "timing.h"
#include "tracker.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const double U0 = 0.5; /* Taylor-Green amplitude, m/s */

static void taylor_green(double x, double y, double *ux, double *uy) { /* steady cells of L/2 */
    const double k = 2 * M_PI / L;
    *ux = U0 * sin(k * x) * cos(k * y);
    *uy = -U0 * cos(k * x) * sin(k * y);
}
static void uniform_stream(double x, double y, double *ux, double *uy) {
    (void)x; (void)y;
    *ux = UX;
    *uy = UY;
}

/* A case: the flow, the relaxation time, gravity and the cloud released into it. */
typedef struct scenario {
    const char *name;
    void (*flow)(double x, double y, double *ux, double *uy);
    double tau;                /* drag.tau, s */
    int gravity;               /* on: g_b = (1 - rho_f/rho_p) g [2.1] */
    double cx, cy, sd, spread; /* centre, sd of the positions (m), of the velocities about the fluid's (m/s) */
} scenario;
static const scenario TAYLOR_GREEN = {"Taylor-Green", taylor_green, 0.05, 0, 0.3, 0.4, 0.05, 0.1};
static const scenario UNIFORM = {"uniform", uniform_stream, 0.1, 1, 0.3, 0.65, 0.05, 0.1};

static double buoyant_g(const scenario *s) { return s->gravity ? (1 - RHO_F / RHO_P) * G : 0; }
double particle_mass(void) { return RHO_P * M_PI * DIAMETER * DIAMETER * DIAMETER / 6; }

static uint64_t state_;
void seed_random(uint64_t seed) { state_ = seed; }
double uniform(void) {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}
double gaussian(void) { return sqrt(-2 * log(1 - uniform())) * cos(2 * M_PI * uniform()); }

/* The cloud: n particles around the case's centre, velocity = fluid + a Gaussian spread. */
static tracker make_cloud(const scenario *s, size_t n, uint64_t seed) {
    tracker t = {n, malloc(n * sizeof(double)), malloc(n * sizeof(double)), malloc(n * sizeof(double)),
                 malloc(n * sizeof(double)), s->tau, 0, buoyant_g(s)};
    if (!t.x || !t.y || !t.vx || !t.vy) exit(1);
    seed_random(seed);
    for (size_t p = 0; p < n; ++p) {
        t.x[p] = s->cx + s->sd * gaussian();
        t.y[p] = s->cy + s->sd * gaussian();
        double ux, uy;
        s->flow(t.x[p], t.y[p], &ux, &uy);
        t.vx[p] = ux + s->spread * gaussian();
        t.vy[p] = uy + s->spread * gaussian();
    }
    return t;
}
static tracker copy_cloud(const tracker *t) {
    tracker c = *t;
    const size_t bytes = t->count * sizeof(double);
    c.x = malloc(bytes); c.y = malloc(bytes); c.vx = malloc(bytes); c.vy = malloc(bytes);
    if (!c.x || !c.y || !c.vx || !c.vy) exit(1);
    memcpy(c.x, t->x, bytes); memcpy(c.y, t->y, bytes); memcpy(c.vx, t->vx, bytes); memcpy(c.vy, t->vy, bytes);
    return c;
}
static void free_cloud(tracker *t) { free(t->x); free(t->y); free(t->vx); free(t->vy); }

/* Concentration (fraction of particles) per cell on an n x n lattice. */
static void bin(const tracker *t, int n, double *c) {
    memset(c, 0, (size_t)n * n * sizeof *c);
    for (size_t p = 0; p < t->count; ++p) {
        int i = (int)(wrap(t->x[p]) / L * n), j = (int)(wrap(t->y[p]) / L * n);
        if (i >= n) i = n - 1;
        if (j >= n) j = n - 1;
        c[i + n * j] += 1.0 / t->count;
    }
}
static double *binned(const tracker *t, int n) {
    double *c = malloc((size_t)n * n * sizeof *c);
    if (!c) exit(1);
    bin(t, n, c);
    return c;
}
double l1(const double *a, const double *b, int cells) {
    double sum = 0;
    for (int c = 0; c < cells; ++c) sum += fabs(a[c] - b[c]);
    return sum;
}

/* Centroid, variance (sum over both axes) and mean velocity of a cloud in the periodic box. Every
 * position is taken as its image nearest a fixed centre (ox, oy), the same for every model of a
 * case, so that a particle flung more than L/2 from the cloud counts alike in the tracker (whose
 * positions are unwrapped) and in the lumped model (whose lumps lie in the box). */
typedef struct moments { double cx, cy, var, vx, vy, ox, oy; } moments;
static moments tracker_moments(const tracker *t, double ox, double oy) {
    moments m = {0, 0, 0, 0, 0, ox, oy};
    for (size_t p = 0; p < t->count; ++p) {
        m.cx += nearest_image(t->x[p], ox); m.cy += nearest_image(t->y[p], oy);
        m.vx += t->vx[p]; m.vy += t->vy[p];
    }
    m.cx /= t->count; m.cy /= t->count; m.vx /= t->count; m.vy /= t->count;
    for (size_t p = 0; p < t->count; ++p) {
        const double x = nearest_image(t->x[p], ox) - m.cx, y = nearest_image(t->y[p], oy) - m.cy;
        m.var += x * x + y * y;
    }
    m.var /= t->count;
    return m;
}
/* the centre of the images: the cloud's unwrapped mean position */
static void cloud_centre(const tracker *t, double *ox, double *oy) {
    *ox = *oy = 0;
    for (size_t p = 0; p < t->count; ++p) { *ox += t->x[p]; *oy += t->y[p]; }
    *ox /= t->count; *oy /= t->count;
}

static void track(tracker *t, const scenario *s, double dt, int steps) {
    for (int k = 0; k < steps; ++k) tracker_step(t, dt, s->flow);
}

/* The exact cloud of infinitely many particles in the uniform stream at T. Per axis a particle
 * ends at x0 + V_inf T + (v0 - V_inf) tau (1 - e^(-T/tau)) [2.1-2.2] with x0 and v0 independent
 * Gaussians: a Gaussian with the mean and sd below. */
typedef struct gaussian_cloud { double mx, my, sd; moments m; } gaussian_cloud;
static gaussian_cloud uniform_truth(const scenario *s) {
    const double a = -s->tau * expm1(-T / s->tau), decay = exp(-T / s->tau);
    const double vinf_x = UX, vinf_y = UY + s->tau * buoyant_g(s); /* terminal velocity (MODEL §2.1) */
    gaussian_cloud g;
    g.mx = s->cx + vinf_x * T + (UX - vinf_x) * a;
    g.my = s->cy + vinf_y * T + (UY - vinf_y) * a;
    g.sd = sqrt(s->sd * s->sd + s->spread * s->spread * a * a);
    g.m.cx = g.mx; g.m.cy = g.my; g.m.var = 2 * g.sd * g.sd;
    g.m.ox = g.mx; g.m.oy = g.my; /* the centre of the images */
    g.m.vx = vinf_x + (UX - vinf_x) * decay;
    g.m.vy = vinf_y + (UY - vinf_y) * decay;
    return g;
}
/* mass of N(mean, sd^2) in [a, b) of the periodic box (the nearest images) */
double interval_mass(double a, double b, double mean, double sd) {
    double sum = 0;
    for (int k = -2; k <= 2; ++k)
        sum += 0.5 * (erf((b + k * L - mean) / (M_SQRT2 * sd)) - erf((a + k * L - mean) / (M_SQRT2 * sd)));
    return sum;
}
static double *truth_binned(const gaussian_cloud *g, int n) {
    double *c = malloc((size_t)n * n * sizeof *c), *px = malloc((size_t)n * sizeof *px), *py = malloc((size_t)n * sizeof *py);
    if (!c || !px || !py) exit(1);
    for (int i = 0; i < n; ++i) {
        px[i] = interval_mass(i * L / n, (i + 1) * L / n, g->mx, g->sd);
        py[i] = interval_mass(i * L / n, (i + 1) * L / n, g->my, g->sd);
    }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) c[i + n * j] = px[i] * py[j];
    free(px); free(py);
    return c;
}

/* What a lumped run is compared with. */
typedef struct reference {
    const double *coarse; /* the reference concentration on the 16^2 analysis lattice */
    const double *truth;  /* 16^2: the exact cloud of infinitely many particles, or NULL */
    moments m;            /* the reference's centroid, variance and mean velocity */
} target;
typedef struct run {
    int n, steps;
    size_t sample; /* particles binned */
    scheme s;
    double l1, coarse, truth, centroid, variance;              /* against the reference (truth: the exact cloud) */
    double own_coarse, own_centroid, own_variance, velocity;   /* against the same particles tracked (-1: unknown) */
    double seconds;
    int occupied; /* cells holding a lump at T */
} run;

/* The lumped model on n x n cells with `steps` steps to T. Errors against `ref` (on the run's
 * lattice: `field`) and, when `own` is given, against the same particles tracked one by one. */
static run lumped(const scenario *sc, int n, int steps, scheme s, const tracker *initial, const double *field,
                  const target *ref, const target *own, int repeats) {
    run r = {n, steps, initial->count, s, 0, 0, -1, 0, 0, -1, -1, -1, -1, 0, 0};
    double coarse[COARSE * COARSE];
    double times[9];
    const size_t cells = (size_t)n * n;
    double *count = malloc(cells * sizeof *count), *ox = malloc(cells * sizeof *ox), *oy = malloc(cells * sizeof *oy),
           *ux = malloc(cells * sizeof *ux), *uy = malloc(cells * sizeof *uy);
    if (!count || !ox || !oy || !ux || !uy) exit(1);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) sc->flow((i + 0.5) * L / n, (j + 0.5) * L / n, &ux[i + n * j], &uy[i + n * j]);
    for (int rep = 0; rep < repeats; ++rep) {
        lpm_sim *sim = NULL;
        lpm_scene *scene = cloud_scene(2, n, steps, sc->tau, sc->gravity ? G : 0, s);
        if (lpm_sim_create(scene, &sim) != LPM_OK) { /* e.g. euler beyond 2 tau */
            lpm_scene_destroy(scene);
            r.seconds = -1;
            break;
        }
        lpm_scene_destroy(scene);
        const double t0 = now();
        CHECK(lpm_sim_set_fluid_velocity(sim, cells, ux, uy, NULL));
        CHECK(lpm_sim_add_particles(sim, initial->count, initial->x, initial->y, NULL, initial->vx, initial->vy, NULL));
        CHECK(lpm_sim_step(sim, steps));
        times[rep] = now() - t0;
        if (rep == 0) {
            CHECK(lpm_sim_get_field(sim, "count", cells, count));
            CHECK(lpm_sim_get_field(sim, "offset_x", cells, ox));
            CHECK(lpm_sim_get_field(sim, "offset_y", cells, oy));
            double total = 0, mx = 0, my = 0, m2 = 0, px, py, particles;
            for (size_t c = 0; c < cells; ++c) { total += count[c]; r.occupied += count[c] > 0; }
            for (size_t c = 0; c < cells; ++c) {
                r.l1 += fabs(count[c] / total - field[c]);
                /* the lump's centroid [2.14], the image nearest the case's centre */
                const double x = nearest_image((double)(c % n + 0.5) * L / n + ox[c], ref->m.ox),
                             y = nearest_image((double)(c / n + 0.5) * L / n + oy[c], ref->m.oy);
                mx += count[c] * x; my += count[c] * y;
            }
            mx /= total; my /= total;
            for (size_t c = 0; c < cells; ++c) {
                const double x = nearest_image((double)(c % n + 0.5) * L / n + ox[c], ref->m.ox),
                             y = nearest_image((double)(c / n + 0.5) * L / n + oy[c], ref->m.oy);
                m2 += count[c] * ((x - mx) * (x - mx) + (y - my) * (y - my));
            }
            r.centroid = hypot(mx - ref->m.cx, my - ref->m.cy);
            r.variance = fabs(m2 / total - ref->m.var) / ref->m.var;
            /* mean velocity of the quasi-particles as they stand: momentum / (m_p N) */
            CHECK(lpm_sim_get_real(sim, "momentum_x", &px));
            CHECK(lpm_sim_get_real(sim, "momentum_y", &py));
            CHECK(lpm_sim_get_real(sim, "particles", &particles));
            if (own) {
                r.own_centroid = hypot(mx - own->m.cx, my - own->m.cy);
                r.own_variance = fabs(m2 / total - own->m.var) / own->m.var;
                r.velocity = hypot(px / (particle_mass() * particles) - own->m.vx, py / (particle_mass() * particles) - own->m.vy);
            }
            /* the lumps' mass at their centroids, binned on the common coarse lattice */
            memset(coarse, 0, sizeof coarse);
            for (size_t c = 0; c < cells; ++c) {
                if (count[c] == 0) continue;
                const double x = wrap((double)(c % n + 0.5) * L / n + ox[c]), y = wrap((double)(c / n + 0.5) * L / n + oy[c]);
                int i = (int)(x / L * COARSE), j = (int)(y / L * COARSE);
                if (i >= COARSE) i = COARSE - 1;
                if (j >= COARSE) j = COARSE - 1;
                coarse[i + COARSE * j] += count[c] / total;
            }
            r.coarse = l1(coarse, ref->coarse, COARSE * COARSE);
            if (ref->truth) r.truth = l1(coarse, ref->truth, COARSE * COARSE);
            if (own) r.own_coarse = l1(coarse, own->coarse, COARSE * COARSE);
        }
        lpm_sim_destroy(sim);
    }
    if (r.seconds == 0) r.seconds = median(times, repeats);
    free(count); free(ox); free(oy); free(ux); free(uy);
    return r;
}

/* ---- the sweeps ------------------------------------------------------------------------------ */

static const char *INTEGRATORS[] = {"euler", "verlet", "exponential"}, *BASES[] = {"lump", "quasi"},
                  *DISPERSIONS[] = {"paper", "conservative"};
const scheme BEST = {"exponential", "quasi", "conservative"}, PAPER = {"euler", "lump", "paper"};
enum { MAX_RUNS = 512 };
scheme scheme_of(int k) {
    scheme s = {INTEGRATORS[k / 4], BASES[(k / 2) % 2], DISPERSIONS[k % 2]};
    return s;
}
int same_scheme(scheme a, scheme b) {
    return !strcmp(a.integrator, b.integrator) && !strcmp(a.basis, b.basis) && !strcmp(a.dispersion, b.dispersion);
}

/* Everything one case needs to run the lumped model and judge it. */
typedef struct study {
    const scenario *sc;
    const tracker *initial, *reference; /* the lumped model's input; what its fields are compared with */
    const target *own;                  /* the input particles tracked to T (NULL: not known) */
    const tracker *input_at_T;          /* the same, particle by particle */
    target ref;
    int repeats;
    run runs[MAX_RUNS];
    int count;
} study;

static const run *find(const study *st, int n, int steps, size_t sample, scheme s) {
    for (int k = 0; k < st->count; ++k)
        if (st->runs[k].n == n && st->runs[k].steps == steps && st->runs[k].sample == sample && same_scheme(st->runs[k].s, s))
            return &st->runs[k];
    return NULL;
}
/* runs (or finds) the lumped model on the study's input; NULL when the scene is refused */
static const run *lumped_run(study *st, int n, int steps, scheme s) {
    const run *found = find(st, n, steps, st->initial->count, s);
    if (found) return found->seconds > 0 ? found : NULL;
    if (st->count == MAX_RUNS) exit(1);
    double *field = binned(st->reference, n);
    st->runs[st->count] = lumped(st->sc, n, steps, s, st->initial, field, &st->ref, st->own, st->repeats);
    free(field);
    const run *r = &st->runs[st->count++];
    return r->seconds > 0 ? r : NULL;
}

/* The tracker with `count` particles: `steps` steps to T, errors against the reference on the
 * analysis lattices; seconds: median over the repeats (one from 10^6 particles at fine steps and
 * for 10^7). */
typedef struct tracked { size_t count; int steps; double l1, coarse, centroid, variance, velocity, seconds, one_step; } tracked;
static tracked tracker_run(const scenario *sc, size_t count, uint64_t seed, int steps, const double *fine_ref, int fine,
                           const double *coarse_ref, moments ref, int repeats, int time_one_step) {
    tracked r = {count, steps, 0, 0, 0, 0, 0, 0, -1};
    double times[9];
    const int reps = count >= 10000000 || (count >= 1000000 && steps > 200) ? 1 : repeats;
    tracker t = make_cloud(sc, count, seed);
    for (int rep = 0; rep < reps; ++rep) {
        tracker copy = make_cloud(sc, count, seed);
        const double t0 = now();
        track(&copy, sc, T / steps, steps);
        times[rep] = now() - t0;
        if (rep == 0) { free_cloud(&t); t = copy; } else free_cloud(&copy);
    }
    r.seconds = median(times, reps);
    if (time_one_step) { /* the closed form: one exact step to T (uniform flow) */
        for (int rep = 0; rep < reps; ++rep) {
            tracker copy = make_cloud(sc, count, seed);
            const double t0 = now();
            track(&copy, sc, T, 1);
            times[rep] = now() - t0;
            free_cloud(&copy);
        }
        r.one_step = median(times, reps);
    }
    double *mine = binned(&t, fine), coarse[COARSE * COARSE];
    r.l1 = l1(mine, fine_ref, fine * fine);
    bin(&t, COARSE, coarse);
    r.coarse = l1(coarse, coarse_ref, COARSE * COARSE);
    const moments m = tracker_moments(&t, ref.ox, ref.oy);
    r.centroid = hypot(m.cx - ref.cx, m.cy - ref.cy);
    r.variance = fabs(m.var - ref.var) / ref.var;
    r.velocity = hypot(m.vx - ref.vx, m.vy - ref.vy);
    free(mine);
    free_cloud(&t);
    return r;
}

/* The lumped model's input particles themselves, tracked at each step count: centroid and L1 on
 * 16^2 against the same particles at the reference's step (the tracker's own step error). */
static void input_tracked(const scenario *sc, const tracker *initial, const int *steps, int nsteps, const target *own,
                          double *centroid, double *coarse_l1) {
    double coarse[COARSE * COARSE];
    for (int k = 0; k < nsteps; ++k) {
        tracker t = copy_cloud(initial);
        track(&t, sc, T / steps[k], steps[k]);
        const moments m = tracker_moments(&t, own->m.ox, own->m.oy);
        centroid[k] = hypot(m.cx - own->m.cx, m.cy - own->m.cy);
        bin(&t, COARSE, coarse);
        coarse_l1[k] = l1(coarse, own->coarse, COARSE * COARSE);
        free_cloud(&t);
    }
}

/* ---- the tables ------------------------------------------------------------------------------ */

static double metric_own(const run *r) { return r->own_centroid; }
static double metric_velocity(const run *r) { return r->velocity; }
static double metric_own_coarse(const run *r) { return r->own_coarse; }
static double metric_own_variance(const run *r) { return r->own_variance; }

/* one error with the order measured from the previous (coarser) one: log2 of their ratio */
void print_with_order(FILE *md, double previous, double error) {
    if (error < 0) fprintf(md, " - |");
    else if (previous < 0) fprintf(md, " %.2e |", error);
    else if (error < ROUNDOFF && previous < ROUNDOFF) fprintf(md, " %.1e (round-off) |", error);
    else fprintf(md, " %.2e (%.2f) |", error, log2(previous / error));
}
void set_periodic(lpm_scene *scene, int dim) {
    const char *sides[] = {"boundary.xlo", "boundary.xhi", "boundary.ylo", "boundary.yhi", "boundary.zlo", "boundary.zhi"};
    for (int k = 0; k < 2 * dim; ++k) CHECK(lpm_scene_set(scene, sides[k], "periodic"));
}

lpm_scene *cloud_scene(int dim, int n, int steps, double tau, double gravity, scheme s) {
    lpm_scene *scene = NULL;
    CHECK(lpm_scene_create(&scene));
    const char *lattice[] = {"lattice.nx", "lattice.ny", "lattice.nz", "lattice.dx", "lattice.dy", "lattice.dz"};
    for (int a = 0; a < dim; ++a) {
        CHECK(lpm_scene_set_real(scene, lattice[a], n));
        CHECK(lpm_scene_set_real(scene, lattice[a + 3], L / n));
    }
    CHECK(lpm_scene_set_real(scene, "time.dt", T / steps));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", DIAMETER));
    CHECK(lpm_scene_set_real(scene, "particle.density", RHO_P));
    CHECK(lpm_scene_set_real(scene, "fluid.density", RHO_F));
    CHECK(lpm_scene_set(scene, "drag", "stokes"));
    CHECK(lpm_scene_set_real(scene, "drag.tau", tau));
    if (gravity != 0) {
        CHECK(lpm_scene_set(scene, "gravity", "on"));
        CHECK(lpm_scene_set_real(scene, dim == 3 ? "gravity.z" : "gravity.y", gravity));
    }
    CHECK(lpm_scene_set(scene, "integrator", s.integrator));
    CHECK(lpm_scene_set(scene, "drag.basis", s.basis));
    CHECK(lpm_scene_set(scene, "dispersion", s.dispersion));
    CHECK(lpm_scene_set_real(scene, "threads", 1));
    set_periodic(scene, dim);
    return scene;
}

double order_between(double previous, double error) {
    return previous > 0 && error > 0 ? log2(previous / error) : NAN;
}

static void errors_row(FILE *md, const char *label, const double *errors, int nsteps) {
    fprintf(md, "| %s |", label);
    for (int j = 0; j < nsteps; ++j) print_with_order(md, j ? errors[j - 1] : -1, errors[j]);
    fprintf(md, "\n");
}

/* Errors against dt on n x n cells, one row per scheme that ran there, with the orders of
 * successive halvings. */
static void dt_orders_table(FILE *md, const study *st, int n, const int *steps, int nsteps, double (*metric)(const run *),
                            const char *what) {
    fprintf(md, "| scheme |");
    for (int k = 0; k < nsteps; ++k) fprintf(md, " %s, dt = T/%d |", what, steps[k]);
    fprintf(md, "\n|---|");
    for (int k = 0; k < nsteps; ++k) fprintf(md, "---|");
    fprintf(md, "\n");
    for (int k = 0; k < SCHEMES; ++k) {
        const scheme s = scheme_of(k);
        double e[16];
        int any = 0;
        for (int j = 0; j < nsteps; ++j) {
            const run *r = find(st, n, steps[j], st->initial->count, s);
            e[j] = r && r->seconds > 0 ? metric(r) : -1;
            any |= e[j] >= 0;
        }
        if (!any) continue;
        char label[128];
        snprintf(label, sizeof label, "%s/%s/%s", s.integrator, s.basis, s.dispersion);
        errors_row(md, label, e, nsteps);
    }
}
static double error_at(const study *st, int n, int steps, scheme s, double (*metric)(const run *)) {
    const run *r = find(st, n, steps, st->initial->count, s);
    return r && r->seconds > 0 ? metric(r) : -1;
}

/* Errors against dx at a fixed step, with the orders of successive halvings. */
static void dx_table(FILE *md, const study *st, scheme s, const int *sizes, int nsizes, int steps) {
    fprintf(md, "\n`%s`/`%s`/`%s`, dt = T/%d:\n\n"
                "| cells | dx (m) | L1 on 16² (order) | variance (order) | centroid, m (order) | cells occupied: lumps / the input particles at T | time (s) |\n"
                "|---|---|---|---|---|---|---|\n",
            s.integrator, s.basis, s.dispersion, steps);
    const run *previous = NULL;
    for (int k = 0; k < nsizes; ++k) {
        const run *r = find(st, sizes[k], steps, st->initial->count, s);
        if (!r || r->seconds <= 0) continue;
        fprintf(md, "| %d² | %.5f |", sizes[k], L / sizes[k]);
        double (*metrics[3])(const run *) = {metric_own_coarse, metric_own_variance, metric_own};
        for (int m = 0; m < 3; ++m) print_with_order(md, previous ? metrics[m](previous) : -1, metrics[m](r));
        double *c = binned(st->input_at_T, sizes[k]);
        int occupied = 0;
        for (int j = 0; j < sizes[k] * sizes[k]; ++j) occupied += c[j] > 0;
        free(c);
        fprintf(md, " %d / %d | %.4f |\n", r->occupied, occupied, r->seconds);
        previous = r;
    }
}

/* The full table of one case's lumped runs; `uniform` adds the mean velocity and the L1 against
 * the exact cloud. */
static void runs_table(FILE *md, const study *st, int uniform) {
    fprintf(md, "| model | cells | steps | integrator | drag basis | dispersion | L1 | L1 on 16² | centroid (m) | variance |%s time (s) |\n"
                "|---|---|---|---|---|---|---|---|---|---|%s---|\n",
            uniform ? " mean velocity (m/s) | L1 on 16² vs the exact cloud |" : "", uniform ? "---|---|" : "");
    for (int k = 0; k < st->count; ++k) {
        const run *r = &st->runs[k];
        if (r->seconds <= 0) continue;
        if (r->sample == st->initial->count) fprintf(md, "| lumped |");
        else fprintf(md, "| lumped, %zu binned |", r->sample);
        fprintf(md, " %d² | %d | %s | %s | %s | %.4f | %.4f | %.2e | %.3f |", r->n, r->steps, r->s.integrator, r->s.basis,
                r->s.dispersion, r->l1, r->coarse, r->centroid, r->variance);
        if (uniform) fprintf(md, " %.2e | %.4f |", r->velocity, r->truth);
        fprintf(md, " %.4f |\n", r->seconds);
    }
}

static void tracker_rows(FILE *md, const tracked *t, int ntracked, int uniform) {
    for (int k = 0; k < ntracked; ++k) {
        fprintf(md, "| tracker, %zu particles | (64² for L1) | %d | exact | - | - | %.4f | %.4f | %.2e | %.3f |", t[k].count,
                t[k].steps, t[k].l1, t[k].coarse, t[k].centroid, t[k].variance);
        if (uniform) fprintf(md, " %.2e | %.4f |", t[k].velocity, t[k].coarse);
        fprintf(md, " %.4f |\n", t[k].seconds);
    }
}

static const char *cheaper(double tracker, double lumped) { return tracker > lumped ? "cheaper" : "dearer"; }
static double ratio(double a, double b) { return a > b ? a / b : b / a; }

/* At equal error on the 16^2 lattice: the cheapest lumped run as accurate as each tracker. Returns
 * how many trackers a lumped run beats (as accurate and cheaper). */
static int equal_error(FILE *md, const study *st, const tracked *t, int ntracked, int truth) {
    int wins = 0;
    for (int k = 0; k < ntracked; ++k) {
        double cheapest = 1e30;
        int which = -1;
        for (int j = 0; j < st->count; ++j) {
            const run *r = &st->runs[j];
            const double e = truth ? r->truth : r->coarse;
            if (r->seconds > 0 && e <= t[k].coarse && r->seconds < cheapest) { cheapest = r->seconds; which = j; }
        }
        if (which < 0) {
            fprintf(md, "- Tracking %zu particles at T/%d (L1 on 16² %.4f, %.4f s): no lumped run is as accurate.\n", t[k].count,
                    t[k].steps, t[k].coarse, t[k].seconds);
            continue;
        }
        const run *r = &st->runs[which];
        fprintf(md, "- As accurate as tracking %zu particles at T/%d (L1 on 16² %.4f, %.4f s): lumped %d², %d steps, %s/%s/%s",
                t[k].count, t[k].steps, t[k].coarse, t[k].seconds, r->n, r->steps, r->s.integrator, r->s.basis, r->s.dispersion);
        if (r->sample != st->initial->count) fprintf(md, ", %zu particles binned", r->sample);
        fprintf(md, " (L1 %.4f) in %.4f s, **%.1f× %s**", truth ? r->truth : r->coarse, cheapest, ratio(t[k].seconds, cheapest),
                cheaper(t[k].seconds, cheapest));
        if (t[k].one_step > 0)
            fprintf(md, "; against the closed form in one step (%.2e s), %.0f× %s", t[k].one_step, ratio(t[k].one_step, cheapest),
                    cheaper(t[k].one_step, cheapest));
        fprintf(md, ".\n");
        wins += t[k].seconds > cheapest;
    }
    return wins;
}
/* the most accurate lumped run on the study's own input (sample) or any */
static const run *most_accurate(const study *st, int truth, size_t sample) {
    const run *best = NULL;
    for (int j = 0; j < st->count; ++j) {
        const run *r = &st->runs[j];
        if (r->seconds <= 0 || (sample && r->sample != sample)) continue;
        if (!best || (truth ? r->truth < best->truth : r->coarse < best->coarse)) best = r;
    }
    return best;
}

/* ---- case 4: Richardson-Zaki ----------------------------------------------------------------- */

static const double RZ_DX = 2e-3; /* the 2-D box's cells */
double stokes_tau(void) { return RHO_P * DIAMETER * DIAMETER / (18 * 1e-3); } /* [2.3], water */
/* v_t eps^n, v_t = (1 - rho_f/rho_p) g tau_p; in 2-D eps = eps_3D [4.7] of the area fraction, in 3-D
 * eps = 1 - phi of the volume fraction (MODEL §1) */
double settling_law(double phi, box b) {
    return (1 - RHO_F / RHO_P) * G * stokes_tau() * pow(b.nz ? 1 - phi : 1 - 2.0 / 3.0 * phi, RZ_EXPONENT);
}
static size_t box_cells(box b) { return (size_t)b.nx * b.ny * (b.nz ? b.nz : 1); }
/* what one particle adds to its cell's phi: pi d^2 / (4 dx dy), or pi d^3 / (6 dx dy dz) (MODEL §1) */
static double phi_of_one(box b) {
    return b.nz ? M_PI * DIAMETER * DIAMETER * DIAMETER / (6 * b.dx * b.dx * b.dx) : M_PI * DIAMETER * DIAMETER / (4 * b.dx * b.dx);
}

static lpm_sim *suspension(box b) {
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", b.nx));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", b.ny));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", b.dx));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", b.dx));
    if (b.nz) {
        CHECK(lpm_scene_set_real(scene, "lattice.nz", b.nz));
        CHECK(lpm_scene_set_real(scene, "lattice.dz", b.dx));
    }
    CHECK(lpm_scene_set_real(scene, "time.dt", stokes_tau()));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", DIAMETER));
    CHECK(lpm_scene_set_real(scene, "particle.density", RHO_P));
    CHECK(lpm_scene_set_real(scene, "fluid.density", RHO_F));
    CHECK(lpm_scene_set_real(scene, "fluid.viscosity", 1e-3));
    CHECK(lpm_scene_set(scene, "gravity", "on"));
    CHECK(lpm_scene_set_real(scene, b.nz ? "gravity.z" : "gravity.y", G)); /* the settling axis */
    CHECK(lpm_scene_set(scene, "drag", "hindered"));
    CHECK(lpm_scene_set_real(scene, "drag.exponent", RZ_EXPONENT));
    CHECK(lpm_scene_set_real(scene, "collision.max_packing", RZ_PACKING));
    CHECK(lpm_scene_set(scene, "integrator", BEST.integrator));
    CHECK(lpm_scene_set(scene, "drag.basis", BEST.basis));
    CHECK(lpm_scene_set(scene, "dispersion", BEST.dispersion));
    CHECK(lpm_scene_set_real(scene, "threads", 1));
    set_periodic(scene, b.nz ? 3 : 2);
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    return sim;
}
static double settling_velocity(const lpm_sim *sim, box b) { /* mean vertical velocity of the particles */
    double py, particles;
    CHECK(lpm_sim_get_real(sim, b.nz ? "momentum_z" : "momentum_y", &py));
    CHECK(lpm_sim_get_real(sim, "particles", &particles));
    return py / (particle_mass() * particles);
}

static settled settle(lpm_sim *sim, box b, int steps) {
    settled r;
    const size_t ncells = box_cells(b);
    double particles;
    CHECK(lpm_sim_get_real(sim, "particles", &particles));
    r.phi = b.nz ? particles * phi_of_one(b) / ncells /* the suspension's mean phi */
                 : particles * M_PI * DIAMETER * DIAMETER / (4 * ncells * b.dx * b.dx);
    r.law = settling_law(r.phi, b);
    CHECK(lpm_sim_step(sim, 20));
    r.early = settling_velocity(sim, b);
    double sum = 0;
    int samples = 0;
    for (int step = 21; step <= steps; ++step) {
        CHECK(lpm_sim_step(sim, 1));
        if (step > steps / 2) { sum += settling_velocity(sim, b); ++samples; }
    }
    r.late = samples ? sum / samples : r.early;
    double *count = malloc(ncells * sizeof *count), *phi = malloc(ncells * sizeof *phi);
    if (!count || !phi) exit(1);
    CHECK(lpm_sim_get_field(sim, "count", ncells, count));
    CHECK(lpm_sim_get_field(sim, "volume_fraction", ncells, phi));
    r.occupied = 0;
    r.phi_max = 0;
    for (size_t c = 0; c < ncells; ++c) { r.occupied += count[c] > 0; r.phi_max = fmax(r.phi_max, phi[c]); }
    r.occupied /= (double)ncells;
    free(count); free(phi);
    lpm_sim_destroy(sim);
    return r;
}

/* A homogeneous suspension at phi in a periodic box, from rest, run for the time it takes to settle
 * `cells` cells at v_t eps^n, placed three ways: identical lumps (one parcel of phi's particles at
 * every cell centre); the same whole number of particles in every cell at random places within
 * it; the same number of particles at random in the whole box. */
settling richardson_zaki(double phi, box b, double cells, uint64_t seed) {
    settling r;
    const size_t ncells = box_cells(b), nx = (size_t)b.nx, ny = (size_t)b.ny;
    const double dx = b.dx;
    r.phi = phi;
    r.per_cell = b.nz ? phi / phi_of_one(b) : phi * 4 * dx * dx / (M_PI * DIAMETER * DIAMETER); /* MODEL §1 */
    r.steps = (int)ceil(cells * dx / fabs(settling_law(phi, b)) / stokes_tau());
    double *x = malloc(ncells * sizeof *x), *y = malloc(ncells * sizeof *y), *z = malloc(ncells * sizeof *z),
           *w = malloc(ncells * sizeof *w), *v = calloc(ncells, sizeof *v);
    if (!x || !y || !z || !w || !v) exit(1);
    for (size_t c = 0; c < ncells; ++c) {
        x[c] = ((double)(c % nx) + 0.5) * dx;
        y[c] = ((double)(c / nx % ny) + 0.5) * dx;
        z[c] = ((double)(c / (nx * ny)) + 0.5) * dx;
        w[c] = r.per_cell;
    }
    lpm_sim *sim = suspension(b);
    CHECK(lpm_sim_add_parcels(sim, ncells, x, y, b.nz ? z : NULL, v, v, b.nz ? v : NULL, w));
    r.lumps = settle(sim, b, r.steps);
    free(x); free(y); free(z); free(w); free(v);

    const size_t whole = (size_t)llround(r.per_cell), count = (size_t)llround(r.per_cell * ncells);
    const size_t most = whole * ncells > count ? whole * ncells : count;
    x = malloc(most * sizeof *x); y = malloc(most * sizeof *y); z = b.nz ? malloc(most * sizeof *z) : NULL;
    v = calloc(most, sizeof *v);
    if (!x || !y || (b.nz && !z) || !v) exit(1);
    seed_random(seed);
    for (size_t p = 0; p < whole * ncells; ++p) {
        const size_t c = p % ncells;
        x[p] = ((double)(c % nx) + uniform()) * dx;
        y[p] = ((double)(c / nx % ny) + uniform()) * dx;
        if (z) z[p] = ((double)(c / (nx * ny)) + uniform()) * dx;
    }
    sim = suspension(b);
    CHECK(lpm_sim_add_particles(sim, whole * ncells, x, y, z, v, v, z ? v : NULL));
    r.jittered = settle(sim, b, r.steps);
    for (size_t p = 0; p < count; ++p) {
        x[p] = uniform() * b.nx * dx;
        y[p] = uniform() * b.ny * dx;
        if (z) z[p] = uniform() * b.nz * dx;
    }
    sim = suspension(b);
    CHECK(lpm_sim_add_particles(sim, count, x, y, z, v, v, z ? v : NULL));
    r.random = settle(sim, b, r.steps);
    free(x); free(y); free(z); free(v);
    return r;
}

/* ---- the plots ------------------------------------------------------------------------------- */

/* Error against time, one panel per drag basis: every lumped run a point, its colour the lattice,
 * its shape the integrator, filled for conservative dispersion and open for the paper's, its size
 * the number of steps (larger: a shorter step); the runs fed a larger input sample ringed; the
 * runs no other run of the panel beats in both time and error labelled with lattice and step.
 * The tracker's particle counts as a line in both panels, and a second tracker series (`t2`: at a
 * finer step, or the closed form's one step when t2 is NULL and the trackers timed it). */
static void pareto_plot(FILE *md, const char *dir, const char *link, const char *name, const study *st, const tracked *t,
                        int ntracked, const tracked *t2, int ntracked2, int truth, const char *title, const char *ylabel) {
    char data[1024], script[1024], command[1200];
    snprintf(data, sizeof data, "%s/%s.dat", dir, name);
    FILE *f = fopen(data, "w");
    if (!f) return;
    double lo_t = INFINITY, hi_t = 0, lo_e = INFINITY, hi_e = 0;
    size_t large = 0; /* the larger input sample, if any run had it */
#define RANGE(seconds, error)                                                                      \
    do {                                                                                           \
        if ((seconds) > 0 && (error) > 0) {                                                        \
            lo_t = fmin(lo_t, seconds); hi_t = fmax(hi_t, seconds);                                \
            lo_e = fmin(lo_e, error); hi_e = fmax(hi_e, error);                                    \
        }                                                                                          \
    } while (0)
    /* the runs no other run of their panel beats in both time and error, the fastest of each lattice
     * and step labelled, numbered in time order (their labels alternate sides) */
    static int front[MAX_RUNS];
    for (int k = 0; k < st->count; ++k) {
        const run *r = &st->runs[k];
        const double error = truth ? r->truth : r->coarse;
        front[k] = r->seconds > 0;
        for (int j = 0; j < st->count && front[k]; ++j) {
            const run *o = &st->runs[j];
            const double other = truth ? o->truth : o->coarse;
            front[k] = !(j != k && o->seconds > 0 && !strcmp(o->s.basis, r->s.basis) && o->seconds <= r->seconds &&
                         other <= error && (o->seconds < r->seconds || other < error));
        }
    }
    for (int k = 0; k < st->count; ++k) /* a faster front run of the same lattice and step: no label */
        for (int j = 0; j < st->count && front[k]; ++j)
            if (front[j] == 1 && j != k && !strcmp(st->runs[j].s.basis, st->runs[k].s.basis) &&
                st->runs[j].n == st->runs[k].n && st->runs[j].steps == st->runs[k].steps &&
                st->runs[j].seconds < st->runs[k].seconds)
                front[k] = 2;
    fprintf(f, "# seconds error lattice steps integrator(0 euler, 1 verlet, 2 exponential) basis(0 lump, 1 quasi) "
               "dispersion(0 paper, 1 conservative) large_sample labelled(0 no, 1 odd, 2 even in time order) label\n");
    for (int k = 0; k < st->count; ++k) {
        const run *r = &st->runs[k];
        const double error = truth ? r->truth : r->coarse;
        if (r->seconds <= 0) continue;
        int integrator = 0, rank = 0;
        while (integrator < 2 && strcmp(r->s.integrator, INTEGRATORS[integrator])) ++integrator;
        for (int j = 0; j < st->count; ++j)
            rank += front[j] == 1 && !strcmp(st->runs[j].s.basis, r->s.basis) && st->runs[j].seconds < r->seconds;
        if (r->sample != st->initial->count) large = r->sample;
        fprintf(f, "%g %g %d %d %d %d %d %d %d \"%d^2, T/%d\"\n", r->seconds, error, r->n, r->steps, integrator,
                strcmp(r->s.basis, "lump") != 0, strcmp(r->s.dispersion, "paper") != 0, r->sample != st->initial->count,
                front[k] == 1 ? 1 + rank % 2 : 0, r->n, r->steps);
        RANGE(r->seconds, error);
    }
    fprintf(f, "\n\n# tracker, %d steps: seconds error label\n", t[0].steps);
    for (int k = 0; k < ntracked; ++k) {
        fprintf(f, "%g %g \"10^%d\"\n", t[k].seconds, t[k].coarse, (int)lround(log10((double)t[k].count)));
        RANGE(t[k].seconds, t[k].coarse);
    }
    char second[200] = "";
    if (t2) {
        fprintf(f, "\n\n# tracker at T/%d\n", t2[0].steps);
        for (int k = 0; k < ntracked2; ++k) {
            fprintf(f, "%g %g \"10^%d\"\n", t2[k].seconds, t2[k].coarse, (int)lround(log10((double)t2[k].count)));
            RANGE(t2[k].seconds, t2[k].coarse);
        }
        snprintf(second, sizeof second, "particle tracker, T/%d", t2[0].steps);
    } else if (t[0].one_step > 0) {
        fprintf(f, "\n\n# tracker, closed form in one step\n");
        for (int k = 0; k < ntracked; ++k) {
            fprintf(f, "%g %g \"10^%d\"\n", t[k].one_step, t[k].coarse, (int)lround(log10((double)t[k].count)));
            RANGE(t[k].one_step, t[k].coarse);
        }
        snprintf(second, sizeof second, "particle tracker, one exact step");
    }
#undef RANGE
    fclose(f);
    snprintf(script, sizeof script, "%s/%s.gp", dir, name);
    f = fopen(script, "w");
    if (!f) return;
    /* lattices 16..256: Dark2 colours; shapes circle, square, triangle (+1: filled) */
    fprintf(f, "set terminal pngcairo size 1600,660 font ',10'\nset output '%s/%s.png'\n"
               "set logscale xy\nset format x '10^{%%L}'\nset format y '10^{%%L}'\nset grid\n"
               "set xrange [%g:%g]\nset yrange [%g:%g]\n"
               "colour(n) = n == 16 ? 0xe6ab02 : n == 32 ? 0xd95f02 : n == 64 ? 0x7570b3 : n == 128 ? 0x1b9e77 : 0xe7298a\n"
               "shape(i, d) = (i == 0 ? 6 : i == 1 ? 4 : 8) + d\n"
               "size(steps) = 0.5 + 0.3 * log(steps / 25.0) / log(2)\n"
               "set multiplot title \"%s\" font ',13'\n"
               "set tmargin at screen 0.86\nset bmargin at screen 0.10\n"
               "set xlabel 'wall time (s), one thread'\nset ylabel '%s'\n",
            dir, name, lo_t / 1.6, hi_t * 1.6, lo_e / 1.6, hi_e * 1.6, title, ylabel);
    for (int panel = 0; panel < 2; ++panel) {
        fprintf(f, "set lmargin at screen %s\nset rmargin at screen %s\nset title 'drag.basis = %s'\n",
                panel ? "0.435" : "0.05", panel ? "0.77" : "0.385", BASES[panel]);
        if (panel)
            fprintf(f, "unset ylabel\nset key at screen 0.777, 0.86 left top Left reverse samplen 1 spacing 1.1 font ',9' "
                       "box opaque\n");
        else
            fprintf(f, "unset key\n");
        fprintf(f, "plot '%s' index 0 using 1:($6 == %d ? $2 : NaN):(size($4)):(shape($5, $7)):(colour($3)) "
                   "with points ps variable pt variable lc rgb variable lw 1.5 notitle, "
                   "'' index 0 using 1:($6 == %d && $8 > 0 ? $2 : NaN) with points pt 6 ps 3.2 lc rgb 'black' notitle, "
                   "'' index 0 using 1:($6 == %d && $9 == 1 ? $2 : NaN):10 with labels offset char 1.2, 0.6 left font ',8' "
                   "tc rgb '#404040' notitle, "
                   "'' index 0 using 1:($6 == %d && $9 == 2 ? $2 : NaN):10 with labels offset char -1.2, -0.6 right font ',8' "
                   "tc rgb '#404040' notitle, "
                   "'' index 1 using 1:2 with linespoints lw 2 pt 13 ps 0.8 lc rgb '#303030' title 'particle tracker, T/%d', "
                   "'' index 1 using 1:2:3 with labels offset char 0, -1 font ',8' notitle",
                data, panel, panel, panel, panel, t[0].steps);
        if (second[0])
            fprintf(f, ", '' index 2 using 1:2 with linespoints lw 2 dt 2 pt 11 ps 0.8 lc rgb '#909090' title '%s', "
                       "'' index 2 using 1:2:3 with labels offset char 0, 1 font ',8' tc rgb '#909090' notitle", second);
        if (panel) {
            static const int lattices[] = {16, 32, 64, 128, 256};
            for (int k = 0; k < 5; ++k)
                fprintf(f, ", NaN with points pt 5 ps 1.2 lc rgb colour(%d) title 'lattice %d^2'", lattices[k], lattices[k]);
            for (int k = 0; k < 3; ++k)
                fprintf(f, ", NaN with points pt shape(%d, 1) ps 1.2 lc rgb 'black' title 'integrator %s'", k, INTEGRATORS[k]);
            fprintf(f, ", NaN with points pt 7 ps 1.2 lc rgb 'black' title 'filled: dispersion conservative'"
                       ", NaN with points pt 6 ps 1.2 lw 1.5 lc rgb 'black' title 'open: dispersion paper'");
            static const int steps[] = {25, 200, 1600};
            for (int k = 0; k < 3; ++k)
                fprintf(f, ", NaN with points pt 6 ps size(%d) lc rgb 'black' title 'size: T/%d (dt = %g s)'", steps[k],
                        steps[k], T / steps[k]);
            if (large)
                fprintf(f, ", NaN with points pt 6 ps 2.2 lc rgb 'black' title 'ringed: %zu particles binned (not %zu)'",
                        large, st->initial->count);
            fprintf(f, ", NaN with lines lc rgb 'white' title 'labelled: no run of its panel faster and closer'");
        }
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    snprintf(command, sizeof command, "gnuplot '%s'", script);
    if (system(command) == 0) fprintf(md, "\n![%s](%s/%s.png)\n", title, link, name);
}

static const char usage[] =
    "usage: accuracy_cost [--repeats R] [--docs FILE] [--out DIR] [--smoke]\n"
    "\n"
    "What accuracy costs: the lumped model's errors and run times against particle tracking, in a\n"
    "Taylor-Green flow, a uniform stream and a settling suspension (Richardson-Zaki), the last two in\n"
    "2-D and 3-D; times are medians of R repeats (1 to 9, default 3). Writes the report (Markdown) to\n"
    "FILE, or to stdout without --docs; with --out, the plots DIR/accuracy-cost*.png and their data\n"
    "and scripts (needs gnuplot). Progress on stderr. The full study takes minutes; to regenerate\n"
    "docs/accuracy-cost.md,\n"
    "from the repository's root:\n"
    "  accuracy_cost --repeats 3 --docs docs/accuracy-cost.md --out docs/img\n"
    "\n"
    "  --smoke  every case at a tiny size, one repeat, the report on stdout (for CI)\n";

int main(int argc, char **argv) {
    int repeats = 3, smoke = 0;
    const char *docs = NULL, *dir = NULL;
    program_options o = options_start(argc, argv, "accuracy_cost", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--smoke")) smoke = 1;
        else if (!strcmp(arg, "--repeats")) repeats = (int)options_long(&o, 1, 9);
        else if (!strcmp(arg, "--docs")) docs = options_value(&o);
        else if (!strcmp(arg, "--out")) dir = options_value(&o);
        else options_unknown(&o);
    }
    if (smoke) {
        repeats = 1;
        docs = NULL;
    }
    const size_t reference_count = smoke ? 20000 : 2000000, initial_count = smoke ? 2000 : 20000,
                 large_sample = smoke ? 20000 : 1000000;
    /* the sweeps: every scheme on these lattices and steps; then longer dt sweeps for a few schemes,
     * dx sweeps at a fixed step, and a larger input sample */
    const int sizes[] = {32, 64, 128}, nsizes = smoke ? 1 : 3, on = sizes[nsizes - 1];
    const int step_counts[] = {25, 50, 100, 200, 400, 800, 1600};
    const int tg_nsteps = smoke ? 2 : 4, tg_nlong = smoke ? 4 : 7, uniform_nsteps = smoke ? 4 : 6;
    const scheme long_schemes[] = {{"exponential", "quasi", "conservative"}, {"verlet", "quasi", "conservative"},
                                   {"euler", "quasi", "conservative"}};
    const int fine_size = smoke ? 64 : 256;
    const int dx_sizes[] = {16, 32, 64, 128, 256}, ndx = smoke ? 2 : 5, tg_dx_steps = 200, uniform_dx_steps = 400;
    const int large_sizes[] = {64, 128, 256}, large_steps[] = {50, 200}, nlarge = smoke ? 1 : 3;
    const size_t tracked_counts[] = {1000, 10000, 100000, 1000000, 10000000};
    const int ntracked = smoke ? 2 : 5, nfine_tracked = smoke ? 1 : 3, fine_tracker_steps = smoke ? 400 : 1000, analysis = 64;
    static study tg, un; /* large: static */

    /* ---- case 3, Taylor-Green ---- */
    const int fine = smoke ? 400 : 4000; /* the reference: many particles, fine steps */
    tracker reference = make_cloud(&TAYLOR_GREEN, reference_count, 1);
    track(&reference, &TAYLOR_GREEN, T / fine, fine);
    tracker initial = make_cloud(&TAYLOR_GREEN, initial_count, 2); /* the lumped model's input */
    tracker own_tracked = copy_cloud(&initial);
    track(&own_tracked, &TAYLOR_GREEN, T / fine, fine);
    double tg_coarse[COARSE * COARSE], tg_own_coarse[COARSE * COARSE], tg_ox, tg_oy;
    cloud_centre(&reference, &tg_ox, &tg_oy);
    bin(&reference, COARSE, tg_coarse);
    bin(&own_tracked, COARSE, tg_own_coarse);
    const target tg_own = {tg_own_coarse, NULL, tracker_moments(&own_tracked, tg_ox, tg_oy)};
    tg.sc = &TAYLOR_GREEN; tg.initial = &initial; tg.reference = &reference; tg.own = &tg_own; tg.input_at_T = &own_tracked;
    tg.repeats = repeats;
    tg.ref.coarse = tg_coarse; tg.ref.truth = NULL; tg.ref.m = tracker_moments(&reference, tg_ox, tg_oy);
    for (int si = 0; si < nsizes; ++si)
        for (int st = 0; st < tg_nsteps; ++st)
            for (int k = 0; k < SCHEMES; ++k) {
                lumped_run(&tg, sizes[si], step_counts[st], scheme_of(k));
                fprintf(stderr, "\rTaylor-Green: lumped %d", tg.count);
            }
    for (int st = 0; st < tg_nlong; ++st) {
        for (int k = 0; k < 3; ++k) lumped_run(&tg, on, step_counts[st], long_schemes[k]);
        lumped_run(&tg, fine_size, step_counts[st], BEST);
    }
    for (int k = 0; k < ndx; ++k) { lumped_run(&tg, dx_sizes[k], tg_dx_steps, BEST); lumped_run(&tg, dx_sizes[k], tg_dx_steps, PAPER); }
    fprintf(stderr, "\n");
    double tg_input_centroid[8], tg_input_coarse[8]; /* the input tracked at the lumped model's steps */
    input_tracked(&TAYLOR_GREEN, &initial, step_counts, tg_nlong, &tg_own, tg_input_centroid, tg_input_coarse);
    /* the tracker: N particles at dt = T/200 and at a finer step, errors against the reference */
    tracked tg_tracked[5], tg_fine_tracked[5];
    double *tg_fine = binned(&reference, analysis);
    for (int k = 0; k < ntracked; ++k) {
        tg_tracked[k] = tracker_run(&TAYLOR_GREEN, tracked_counts[k], 3 + k, 200, tg_fine, analysis, tg_coarse, tg.ref.m, repeats, 0);
        fprintf(stderr, "Taylor-Green: tracker %zu: L1 %.3g, %.3g s\n", tracked_counts[k], tg_tracked[k].l1, tg_tracked[k].seconds);
    }
    for (int k = 0; k < nfine_tracked; ++k) {
        tg_fine_tracked[k] = tracker_run(&TAYLOR_GREEN, tracked_counts[k], 3 + k, fine_tracker_steps, tg_fine, analysis, tg_coarse,
                                         tg.ref.m, repeats, 0);
        fprintf(stderr, "Taylor-Green: tracker %zu at T/%d: L1 %.3g, %.3g s\n", tracked_counts[k], fine_tracker_steps,
                tg_fine_tracked[k].l1, tg_fine_tracked[k].seconds);
    }
    tracked tg_input = {initial_count, fine, 0, 0, 0, 0, 0, 0, -1};
    {
        double *mine = binned(&own_tracked, analysis);
        tg_input.l1 = l1(mine, tg_fine, analysis * analysis);
        tg_input.coarse = l1(tg_own_coarse, tg_coarse, COARSE * COARSE);
        tg_input.centroid = hypot(tg_own.m.cx - tg.ref.m.cx, tg_own.m.cy - tg.ref.m.cy);
        tg_input.variance = fabs(tg_own.m.var - tg.ref.m.var) / tg.ref.m.var;
        free(mine);
    }
    free(tg_fine);
    /* the lumped model fed a larger sample of the same cloud (its input's sampling noise) */
    tracker tg_large = make_cloud(&TAYLOR_GREEN, large_sample, 9);
    {
        study *st = &tg;
        const tracker *saved = st->initial;
        const target *saved_own = st->own;
        st->initial = &tg_large; st->own = NULL;
        for (int k = 0; k < nlarge; ++k)
            for (int j = 0; j < 2; ++j) { lumped_run(st, large_sizes[k], large_steps[j], BEST); lumped_run(st, large_sizes[k], large_steps[j], PAPER); }
        st->initial = saved; st->own = saved_own;
    }
    free_cloud(&tg_large);

    /* ---- case 3a, uniform flow ---- */
    const gaussian_cloud truth = uniform_truth(&UNIFORM);
    tracker un_initial = make_cloud(&UNIFORM, initial_count, 12);
    tracker un_exact = copy_cloud(&un_initial);
    track(&un_exact, &UNIFORM, T, 1); /* each particle in closed form */
    double un_coarse[COARSE * COARSE];
    bin(&un_exact, COARSE, un_coarse);
    double *un_truth = truth_binned(&truth, COARSE);
    const target un_own = {un_coarse, NULL, tracker_moments(&un_exact, truth.mx, truth.my)};
    un.sc = &UNIFORM; un.initial = &un_initial; un.reference = &un_exact; un.own = &un_own; un.input_at_T = &un_exact;
    un.repeats = repeats;
    un.ref.coarse = un_coarse; un.ref.truth = un_truth; un.ref.m = un_own.m;
    for (int si = 0; si < nsizes; ++si)
        for (int st = 0; st < uniform_nsteps; ++st)
            for (int k = 0; k < SCHEMES; ++k) {
                lumped_run(&un, sizes[si], step_counts[st], scheme_of(k));
                fprintf(stderr, "\runiform: lumped %d", un.count);
            }
    for (int k = 0; k < ndx; ++k) { lumped_run(&un, dx_sizes[k], uniform_dx_steps, BEST); lumped_run(&un, dx_sizes[k], uniform_dx_steps, PAPER); }
    fprintf(stderr, "\n");
    double un_input_centroid[8], un_input_coarse[8];
    input_tracked(&UNIFORM, &un_initial, step_counts, uniform_nsteps, &un_own, un_input_centroid, un_input_coarse);
    tracked un_tracked[5];
    double *un_fine = truth_binned(&truth, analysis);
    for (int k = 0; k < ntracked; ++k) {
        un_tracked[k] = tracker_run(&UNIFORM, tracked_counts[k], 13 + k, 200, un_fine, analysis, un_truth, truth.m, repeats, 1);
        fprintf(stderr, "uniform: tracker %zu: L1 %.3g, %.3g s\n", tracked_counts[k], un_tracked[k].l1, un_tracked[k].seconds);
    }
    tracked un_input = {initial_count, 1, 0, 0, 0, 0, 0, 0, -1};
    {
        double *mine = binned(&un_exact, analysis);
        un_input.l1 = l1(mine, un_fine, analysis * analysis);
        un_input.coarse = l1(un_coarse, un_truth, COARSE * COARSE);
        un_input.centroid = hypot(un_own.m.cx - truth.m.cx, un_own.m.cy - truth.m.cy);
        un_input.variance = fabs(un_own.m.var - truth.m.var) / truth.m.var;
        un_input.velocity = hypot(un_own.m.vx - truth.m.vx, un_own.m.vy - truth.m.vy);
        free(mine);
    }
    free(un_fine);
    {   /* a larger sample: its own particles are known exactly too */
        tracker large = make_cloud(&UNIFORM, large_sample, 19), large_exact = copy_cloud(&large);
        track(&large_exact, &UNIFORM, T, 1);
        double large_coarse[COARSE * COARSE];
        bin(&large_exact, COARSE, large_coarse);
        const target large_own = {large_coarse, NULL, tracker_moments(&large_exact, truth.mx, truth.my)};
        study *st = &un;
        const tracker *saved = st->initial, *saved_reference = st->reference;
        const target *saved_own = st->own, saved_ref = st->ref;
        st->initial = &large; st->reference = &large_exact; st->own = &large_own;
        st->ref.coarse = large_coarse; st->ref.m = large_own.m;
        for (int k = 0; k < nlarge; ++k)
            for (int j = 0; j < 2; ++j) { lumped_run(st, large_sizes[k], large_steps[j], BEST); lumped_run(st, large_sizes[k], large_steps[j], PAPER); }
        st->initial = saved; st->reference = saved_reference; st->own = saved_own; st->ref = saved_ref;
        free_cloud(&large); free_cloud(&large_exact);
    }

    /* ---- case 4, Richardson-Zaki ---- */
    const double fractions[] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5}, smoke_fractions[] = {0.1, 0.4};
    const int nphi = smoke ? 2 : 6, rz_nx = smoke ? 4 : 16, rz_ny = smoke ? 8 : 32, settle_cells = smoke ? 1 : 5;
    settling rz[6];
    for (int k = 0; k < nphi; ++k) {
        const box b = {rz_nx, rz_ny, 0, RZ_DX};
        rz[k] = richardson_zaki(smoke ? smoke_fractions[k] : fractions[k], b, settle_cells, 31 + k);
        fprintf(stderr, "Richardson-Zaki: phi %.2f: %.4g (random) against %.4g m/s\n", rz[k].phi, rz[k].random.late, rz[k].random.law);
    }

    /* ---- the 3-D cases (accuracy_cost_3d.c) ---- */
    study_3d *three = run_3d(smoke, repeats);

    /* ---- the document ---- */
    FILE *md = docs ? fopen(docs, "w") : stdout;
    if (!md) {
        perror(docs);
        return 1;
    }
    const double tau_st = stokes_tau();
    fprintf(md, "# What accuracy costs\n\nGenerated by `accuracy_cost --repeats %d%s%s%s%s` (bench/accuracy_cost.c); "
                "do not edit. Times are wall-clock on the machine that ran it, one thread: they are noisy where the machine was "
                "shared.\n\n"
                "Three reference cases, all without collisions and diffusion, particles of %g µm and %g kg/m³ in water:\n\n"
                "- **Case 3, Taylor-Green.** Inertial particles (tau_p = %.2f s, Stokes drag) released as a Gaussian cloud (sd "
                "%.2f m at (%.1f, %.1f), velocity = fluid + %.1f m/s spread) into a steady Taylor-Green flow (U = %.1f m/s, cells "
                "of 0.5 m) in a periodic 1 m box, until T = %.0f s. Reference: %zu particles tracked one by one (exact update "
                "over %d sub-steps, the fluid velocity frozen along each). The lumped model bins %zu particles of the same "
                "cloud; the same %zu particles tracked the same way are the reference of its convergence (free of the sampling "
                "noise between two samples).\n"
                "- **Case 3a, uniform flow.** The same kind of cloud (sd %.2f m at (%.2f, %.2f), velocity = fluid + %.1f m/s "
                "spread) settling under gravity (gravity on, tau_p = %.2f s, terminal slip %.3f m/s) through a uniform rising "
                "stream u = (%.1f, %.1f) m/s, periodic 1 m box, until T = %.0f s. References: the lumped model's own %zu "
                "particles each in closed form [2.1-2.2] (one exact step of bench/tracker.c), and the exact cloud of infinitely "
                "many particles (a Gaussian: centroid (%.4f, %.4f) m, sd %.4f m per axis). In this flow recombination conserves "
                "mass and centroid [2.14], the `conservative` dispersion conserves momentum, and the exponential update is "
                "exact per quasi-particle, so a centroid error is the integrator's or the `paper` dispersion's (which does not "
                "conserve momentum).\n"
                "- **Case 4, Richardson-Zaki.** A homogeneous suspension settling from rest with `drag = hindered`.\n"
                "- **3-D.** Cases 3a and 4 on 3-D lattices: the section *3-D* below.\n\n"
                "Errors: L1 of the concentration against the reference binned on the same lattice (0 = identical, 2 = disjoint), "
                "the same on a common 16² analysis lattice (the lumps' mass placed at their centroids: the error at the "
                "cloud's scale), centroid distance (m), relative error of the cloud's variance (second moment about the "
                "centroid, both axes), error of the mean velocity (m/s; the lumped model's is the quasi-particles' momentum "
                "over m_p N). Times: median of %d repeats, one thread, binning and stepping.\n\n",
            repeats, docs ? " --docs " : "", docs ? docs : "", dir ? " --out " : "", dir ? dir : "", DIAMETER * 1e6, RHO_P,
            TAYLOR_GREEN.tau, TAYLOR_GREEN.sd, TAYLOR_GREEN.cx, TAYLOR_GREEN.cy,
            TAYLOR_GREEN.spread, U0, T, reference_count, fine, initial_count, initial_count, UNIFORM.sd, UNIFORM.cx,
            UNIFORM.cy, UNIFORM.spread, UNIFORM.tau, -UNIFORM.tau * buoyant_g(&UNIFORM), UX, UY, T, initial_count,
            truth.mx, truth.my, truth.sd, repeats);

    /* the answer */
    double finest_l1 = 1e9;
    for (int k = 0; k < tg.count; ++k) if (tg.runs[k].seconds > 0) finest_l1 = fmin(finest_l1, tg.runs[k].l1);
    const run *tg_best = most_accurate(&tg, 0, initial_count), *tg_best_any = most_accurate(&tg, 0, 0),
              *un_best = most_accurate(&un, 1, initial_count), *un_best_any = most_accurate(&un, 1, 0);
    fprintf(md, "## At equal error, how much cheaper is the lumped model?\n\n### Case 3, Taylor-Green\n\n"
                "Compared at the cloud's scale (L1 on the common 16² lattice against the %zu-particle reference). At each "
                "lattice's own scale (the L1 column) the best lumped run has L1 %.3f against %.3f for %zu tracked particles: "
                "a lump carries its cell's mass at one centroid with a few quasi-particles, so its field is blocky at the cell "
                "scale, and every recombination merges the pieces that meet in a cell.\n\nAgainst the tracker at T/200:\n\n",
            reference_count, finest_l1, tg_tracked[0].l1, tracked_counts[0]);
    equal_error(md, &tg, tg_tracked, ntracked, 0);
    fprintf(md, "\nAgainst the tracker at T/%d:\n\n", fine_tracker_steps);
    equal_error(md, &tg, tg_fine_tracked, nfine_tracked, 0);
    fprintf(md, "\nTwo floors decide this comparison. The tracker's at T/200 is its step: the fluid velocity is frozen along "
                "each step, and the lumped model's %zu input particles tracked at T/200 differ from the same particles at "
                "T/%d by L1 on 16² %.4f (at T/%d: %.4f), which is why its error stops near %.4f from 10⁶ particles on; at "
                "T/%d it falls further (%.4f with %zu particles). The lumped model's input is a sample: its %zu particles, "
                "tracked at T/%d, are %.4f away from the reference, and the best lumped run on them reaches %.4f (%d², %d "
                "steps, %s/%s/%s). Binning %zu particles instead lowers the lumped model's floor to %.4f (%d², %d steps, "
                "%s/%s/%s, %.4f s).\n",
            initial_count, fine, tg_input_coarse[3], step_counts[tg_nlong - 1], tg_input_coarse[tg_nlong - 1],
            tg_tracked[ntracked - 1].coarse, fine_tracker_steps, tg_fine_tracked[nfine_tracked - 1].coarse,
            tg_fine_tracked[nfine_tracked - 1].count, initial_count, fine, tg_input.coarse, tg_best->coarse, tg_best->n,
            tg_best->steps, tg_best->s.integrator, tg_best->s.basis, tg_best->s.dispersion, large_sample, tg_best_any->coarse,
            tg_best_any->n, tg_best_any->steps, tg_best_any->s.integrator, tg_best_any->s.basis, tg_best_any->s.dispersion,
            tg_best_any->seconds);
    fprintf(md, "\n### Case 3a, uniform flow\n\n"
                "Compared with the exact cloud of infinitely many particles (L1 on 16²). The tracker is timed at the 200 steps "
                "of case 3 (a general tracker: in uniform flow its error is the same at any step) and in one exact step to T "
                "(the closed form, which only a uniform flow allows).\n\n");
    const int uniform_wins = equal_error(md, &un, un_tracked, ntracked, 1);
    fprintf(md, "\nThe lumped model's input, its %zu particles in closed form, is %.4f away from the exact cloud; the best lumped "
                "run on it reaches %.4f (%d², %d steps, %s/%s/%s) and the best on %zu particles %.4f (%d², %d steps, %s/%s/%s, "
                "%.4f s), where that sample's own noise is about %.4f (the tracker with %zu particles): there the floor is the "
                "lattice's (see the dx table below: the lumps coalesce). "
                "A tracker costs a few nanoseconds per particle and step in a uniform flow, while the lumped model's step "
                "costs every cell of the lattice, empty ones included%s\n",
            initial_count, un_input.coarse, un_best->truth, un_best->n, un_best->steps, un_best->s.integrator, un_best->s.basis,
            un_best->s.dispersion, large_sample, un_best_any->truth, un_best_any->n, un_best_any->steps,
            un_best_any->s.integrator, un_best_any->s.basis, un_best_any->s.dispersion, un_best_any->seconds,
            un_tracked[ntracked > 3 ? 3 : ntracked - 1].coarse, un_tracked[ntracked > 3 ? 3 : ntracked - 1].count, uniform_wins ? "." : ": in this case tracking is the cheaper way to every accuracy measured, and beyond the "
                                 "lumped model's floor the only way.");

    /* orders in dt */
    fprintf(md, "\n## Measured convergence orders in dt\n\nEach cell: the error, and in brackets the order measured from the "
                "previous, twice larger step, log2(e(2 dt)/e(dt)); `round-off` where both errors are below %.0e.\n\n"
                "### Case 3a, uniform flow (%d² cells)\n\nCentroid error (m) against the same particles in closed form:\n\n",
            ROUNDOFF, on);
    dt_orders_table(md, &un, on, step_counts, uniform_nsteps, metric_own, "centroid");
    errors_row(md, "tracker, the same particles", un_input_centroid, uniform_nsteps);
    fprintf(md, "\nMean-velocity error (m/s) against the same particles:\n\n");
    dt_orders_table(md, &un, on, step_counts, uniform_nsteps, metric_velocity, "mean velocity");
    {
        double worst = 0, paper_low = 1e9, paper_high = 0;
        for (int k = 0; k < un.count; ++k) {
            const run *r = &un.runs[k];
            if (r->seconds <= 0 || r->sample != initial_count) continue;
            if (!strcmp(r->s.integrator, "exponential") && !strcmp(r->s.dispersion, "conservative"))
                worst = fmax(worst, fmax(r->own_centroid, r->velocity));
            if (!strcmp(r->s.integrator, "exponential") && !strcmp(r->s.dispersion, "paper")) {
                paper_low = fmin(paper_low, r->own_centroid);
                paper_high = fmax(paper_high, r->own_centroid);
            }
        }
        const double e1 = error_at(&un, on, step_counts[uniform_nsteps - 2], long_schemes[2], metric_own),
                     e2 = error_at(&un, on, step_counts[uniform_nsteps - 1], long_schemes[2], metric_own),
                     v1 = error_at(&un, on, step_counts[uniform_nsteps - 2], long_schemes[1], metric_own),
                     v2 = error_at(&un, on, step_counts[uniform_nsteps - 1], long_schemes[1], metric_own);
        fprintf(md, "\nWith `conservative` dispersion the centroid and the mean velocity follow the integrator alone, on every "
                    "lattice: `euler` order %.2f and `verlet` order %.2f at the last halving (T/%d → T/%d), and "
                    "`exponential` exact with either drag basis (the lump basis drives every quasi-particle by the mean "
                    "velocity, the quasi basis relaxes each one, both linearly, so the mean relaxes exactly): its largest "
                    "centroid or mean-velocity error over every lattice and step here is %.1e. The mean velocity of `euler` "
                    "reaches its order only at small steps: by T = %.0f tau_p the slip has relaxed to e^-%.0f of its start, "
                    "and (1 - dt/tau_p)^(T/dt) approaches e^(-T/tau_p) at first order only once dt/tau_p is well below "
                    "tau_p/T. With `paper` dispersion the rescaling [2.13]/[2.18] changes the momentum of every cell with a "
                    "spread, so the centroid does not converge: `exponential`/`paper` is %.2e to %.2e m off at every step and "
                    "lattice.\n",
                order_between(e1, e2), order_between(v1, v2), step_counts[uniform_nsteps - 2], step_counts[uniform_nsteps - 1],
                worst, T / UNIFORM.tau, T / UNIFORM.tau, paper_low, paper_high);
    }
    fprintf(md, "\n### Case 3, Taylor-Green (%d² cells, and %d² for the best scheme)\n\nCentroid error (m) against the same %zu "
                "particles tracked at T/%d:\n\n",
            on, fine_size, initial_count, fine);
    dt_orders_table(md, &tg, on, step_counts, tg_nlong, metric_own, "centroid");
    errors_row(md, "tracker, the same particles (u frozen along each step)", tg_input_centroid, tg_nlong);
    fprintf(md, "\n%d² cells:\n\n", fine_size);
    dt_orders_table(md, &tg, fine_size, step_counts, tg_nlong, metric_own, "centroid");
    {
        const int last = tg_nlong - 1, at200 = 3;
        double mean_order = 0; /* verlet and exponential (quasi, conservative), T/25 -> T/200 */
        for (int j = 1; j <= at200; ++j)
            mean_order += (order_between(error_at(&tg, on, step_counts[j - 1], long_schemes[1], metric_own),
                                         error_at(&tg, on, step_counts[j], long_schemes[1], metric_own)) +
                           order_between(error_at(&tg, on, step_counts[j - 1], BEST, metric_own),
                                         error_at(&tg, on, step_counts[j], BEST, metric_own))) / (2.0 * at200);
        const double a0 = error_at(&tg, on, step_counts[0], BEST, metric_own), a1 = error_at(&tg, on, step_counts[last], BEST, metric_own),
                     a2 = error_at(&tg, on, step_counts[last - 1], BEST, metric_own),
                     b1 = error_at(&tg, fine_size, step_counts[last], BEST, metric_own),
                     v200 = error_at(&tg, on, step_counts[at200], long_schemes[1], metric_own),
                     u200 = error_at(&un, on, step_counts[at200], long_schemes[1], metric_own),
                     e0 = error_at(&tg, on, step_counts[0], long_schemes[2], metric_own),
                     e1 = error_at(&tg, on, step_counts[last], long_schemes[2], metric_own);
        fprintf(md, "\nHere the orders flatten, for two reasons. While dt is large the error of `verlet` and `exponential` falls "
                    "at first order (with `quasi`/`conservative`: mean order %.2f from T/%d to T/%d), "
                    "because the fluid velocity is held over each step (the cell's, from the start of the step): the tracker on "
                    "the same particles, with the same frozen velocity along each of its steps, has the same first order and "
                    "the same size (%.2e m at T/%d against %.2e m for `verlet`/`quasi`/`conservative`, which in uniform flow is "
                    "at %.2e m there), so `verlet` shows no second order and `exponential` is not exact. At small dt the "
                    "lattice's error takes over (the fluid velocity of the cell rather than of the lump's position; one centroid "
                    "and a few quasi-particles per lump): `exponential`/`quasi`/`conservative` goes from %.2e m at T/%d to %.2e m "
                    "at T/%d on %d² (order %.2f at the last halving, against %.2f for the tracker), and at T/%d it is %.2e m on "
                    "%d² (order %.2f in dx). `euler`/`quasi`/`conservative` goes from %.2e m to %.2e m: its own first-order "
                    "error and the frozen velocity's largely cancel (alone, each is %.2e m and %.2e m at T/%d: `euler` in "
                    "uniform flow, and the tracker here).\n",
                mean_order, step_counts[0], step_counts[at200], tg_input_centroid[at200], step_counts[at200], v200, u200, a0,
                step_counts[0], a1, step_counts[last], on, order_between(a2, a1),
                order_between(tg_input_centroid[last - 1], tg_input_centroid[last]), step_counts[last], b1, fine_size,
                order_between(a1, b1), e0, e1, error_at(&un, on, step_counts[0], long_schemes[2], metric_own),
                tg_input_centroid[0], step_counts[0]);
    }

    /* orders in dx */
    fprintf(md, "\n## Measured convergence in dx\n\nAt a fixed small step, the best scheme (exact per quasi-particle, "
                "momentum-conserving) and the paper's, against the same particles tracked (so without sampling noise); in "
                "brackets the order from the previous, twice coarser lattice, log2(e(2 dx)/e(dx)). The occupied cells show "
                "why the concentration converges slowly: lumps that come within a cell of each other are merged by the "
                "recombination [2.14], and lumps that move at the same velocity are never separated again, so a translated "
                "cloud coalesces into fewer, heavier lumps than its particles fill cells.\n\n"
                "### Case 3a, uniform flow\n");
    dx_table(md, &un, BEST, dx_sizes, ndx, uniform_dx_steps);
    dx_table(md, &un, PAPER, dx_sizes, ndx, uniform_dx_steps);
    fprintf(md, "\n### Case 3, Taylor-Green\n");
    dx_table(md, &tg, BEST, dx_sizes, ndx, tg_dx_steps);
    dx_table(md, &tg, PAPER, dx_sizes, ndx, tg_dx_steps);
    fprintf(md, "\nIn case 3 at T/%d the centroid's error approaches the frozen fluid velocity's (the tracker on the same "
                "particles at that step: %.2e m) as the lattice is refined, and stops falling with dx there.\n", tg_dx_steps,
            tg_input_centroid[3]);

    /* Richardson-Zaki */
    fprintf(md, "\n## Case 4: Richardson-Zaki\n\n"
                "A homogeneous suspension of %g µm, %g kg/m³ spheres in water (tau_p = %.3e s, v_t = (1 - rho_f/rho_p) g "
                "tau_p = %.4e m/s [2.3]) settling from rest in a periodic box of %d × %d cells of %g mm, `drag = hindered` with "
                "n = %.2f, Φ = %.2f, `%s`/`%s`/`%s`, dt = tau_p, for the time it takes to settle %d cells at the law. The "
                "closure's law is v_t εⁿ with ε = ε₃D = 1 − (2/3)φ [4.7], taken at the suspension's mean φ. Three placements: "
                "identical lumps (one parcel of φ's particles at every cell centre); equal counts (the same whole number of "
                "particles in every cell, at random places within it); random (the same number of particles at random in the "
                "box: φ of the cells fluctuates, about 1/sqrt(N) per cell). Velocity: the particles' mean vertical velocity "
                "(momentum / m_p N), after 20 tau_p and averaged over the second half of the run.\n\n"
                "| φ | φ/Φ | particles per cell | ε₃D | v_t εⁿ (m/s) | identical lumps (m/s) | rel. error | random, after 20 tau_p (m/s) | rel. error |\n"
                "|---|---|---|---|---|---|---|---|---|\n",
            DIAMETER * 1e6, RHO_P, tau_st, (1 - RHO_F / RHO_P) * G * tau_st, rz_nx, rz_ny, RZ_DX * 1e3, RZ_EXPONENT, RZ_PACKING,
            BEST.integrator, BEST.basis, BEST.dispersion, settle_cells);
    double worst_start = 0, worst_lumps = 0, worst_early = 0, worst_late = 0, densest = 0;
    for (int k = 0; k < nphi; ++k) {
        const settled *a = &rz[k].lumps, *c = &rz[k].random;
        const double e_lumps = (a->late - a->law) / a->law, e_early = (c->early - c->law) / c->law;
        worst_start = fmax(worst_start, fabs((a->early - a->law) / a->law));
        worst_lumps = fmax(worst_lumps, fabs(e_lumps));
        worst_early = fmax(worst_early, fabs(e_early));
        fprintf(md, "| %.2f | %.3f | %.1f | %.4f | %.5e | %.5e | %.1e | %.5e | %+.4f |\n", rz[k].phi, rz[k].phi / RZ_PACKING,
                rz[k].per_cell, 1 - 2.0 / 3.0 * rz[k].phi, a->law, a->late, e_lumps, c->early, e_early);
    }
    fprintf(md, "\nAfter settling %d cells (mean over the second half of the run; relative error against the law at each "
                "placement's mean φ; the fraction of cells that hold a lump and the largest φ of a cell at the end):\n\n"
                "| φ | steps | identical lumps: error | occupied | equal counts: error | occupied | largest φ | random: error | occupied | largest φ |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n", settle_cells);
    for (int k = 0; k < nphi; ++k) {
        const settled *a = &rz[k].lumps, *b = &rz[k].jittered, *c = &rz[k].random;
        const double eb = (b->late - b->law) / b->law, ec = (c->late - c->law) / c->law;
        worst_late = fmax(worst_late, fmax(fabs(eb), fabs(ec)));
        densest = fmax(densest, fmax(b->phi_max, c->phi_max));
        fprintf(md, "| %.2f | %d | %.1e | %.2f | %+.3f | %.2f | %.2f | %+.3f | %.2f | %.2f |\n", rz[k].phi, rz[k].steps,
                (a->late - a->law) / a->law, a->occupied, eb, b->occupied, b->phi_max, ec, c->occupied, c->phi_max);
    }
    fprintf(md, "\nIdentical lumps settle at the law to %.1e (relative, averaged over the run; %.1e after 20 tau_p, what is "
                "left of the start from rest): the closure is v_t εⁿ by construction, the lumps move in step and never meet, "
                "and every integrator has the same terminal velocity. A random suspension starts at the law to %.1f %% (each "
                "lump at the law of its own cell's φ: an average of v_t ε(φ)ⁿ over the cells' fluctuating φ). Then it "
                "clusters: lumps whose centroids come within one cell of each other are merged by the recombination [2.14] "
                "(two lumps at the same speed, one near the bottom of its cell and one near the top of the cell below, meet "
                "in one cell), a merged lump is denser, so under hindered drag it settles more slowly and the lumps above "
                "catch up with it. Nothing in the model opposes it (no particle pressure; Φ only caps the closure): the "
                "largest φ of a cell reaches %.2f%s, and the mean settling velocity departs from the law by up to %.0f %%, "
                "with equal counts per cell as with random ones: the differing offsets start it, not the count noise.\n",
            worst_lumps, worst_start, 100 * worst_early, densest,
            densest > M_PI / (2 * sqrt(3.0)) ? " (beyond the densest packing of disks, 0.907)" : densest > RZ_PACKING ? " (beyond Φ)" : "",
            100 * worst_late);

    report_3d(md, three);

    /* the full tables */
    fprintf(md, "\n## All runs, case 3 (Taylor-Green)\n\nErrors against the %zu-particle reference.\n\n", reference_count);
    runs_table(md, &tg, 0);
    tracker_rows(md, tg_tracked, ntracked, 0);
    tracker_rows(md, tg_fine_tracked, nfine_tracked, 0);
    fprintf(md, "| tracker, the lumped model's %zu input particles | (64² for L1) | %d | exact | - | - | %.4f | %.4f | %.2e | %.3f | - |\n",
            initial_count, fine, tg_input.l1, tg_input.coarse, tg_input.centroid, tg_input.variance);
    fprintf(md, "\n## All runs, case 3a (uniform flow)\n\nLumped runs: errors against the same particles in closed form (mean "
                "velocity: of the quasi-particles), and the L1 on 16² against the exact cloud. Tracker rows: every error "
                "against the exact cloud.\n\n");
    runs_table(md, &un, 1);
    tracker_rows(md, un_tracked, ntracked, 1);
    fprintf(md, "| tracker, the lumped model's %zu input particles | (64² for L1) | 1 | exact | - | - | %.4f | %.4f | %.2e | %.3f | %.2e | %.4f | - |\n",
            initial_count, un_input.l1, un_input.coarse, un_input.centroid, un_input.variance, un_input.velocity, un_input.coarse);
    if (dir) {
        if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
            perror(dir);
            return 1;
        }
        const char *slash = docs ? strrchr(docs, '/') : NULL; /* the pictures' links, from the report's folder */
        const size_t docs_dir = slash ? (size_t)(slash - docs + 1) : 0;
        const char *link = docs && strncmp(dir, docs, docs_dir) == 0 ? dir + docs_dir : dir;
        pareto_plot(md, dir, link, "accuracy-cost", &tg, tg_tracked, ntracked, tg_fine_tracked, nfine_tracked, 0,
                    "Case 3, Taylor-Green flow: error against cost, at T = 1 s",
                    "L1 error of the concentration against the reference (16^2 analysis lattice)");
        pareto_plot(md, dir, link, "accuracy-cost-uniform", &un, un_tracked, ntracked, NULL, 0, 1,
                    "Case 3a, uniform stream: error against cost, at T = 1 s",
                    "L1 error against the exact cloud (16^2 analysis lattice)");
    }
    runs_3d(md, three);
    if (md != stdout) fclose(md);
    free_3d(three);
    free(un_truth);
    free_cloud(&reference); free_cloud(&initial); free_cloud(&own_tracked);
    free_cloud(&un_initial); free_cloud(&un_exact);
    if (docs) printf("wrote %s\n", docs);
    else if (smoke) printf("smoke run done\n");
    return 0;
}
