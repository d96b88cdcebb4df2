/* What accuracy costs: the study behind docs/accuracy-cost.md.
 *
 *   accuracy_cost [--repeats R] [--docs FILE] [--out DIR] [--smoke]
 *
 * Inertial particles (Stokes drag, tau_p = 0.05 s) released as a Gaussian cloud with a velocity
 * spread into a steady cellular (Taylor-Green) flow, periodic box of 1 m, until T = 1 s. The
 * reference is the same cloud tracked particle by particle (bench/tracker.c, exact update over
 * sub-steps of T/4000) with 2 x 10^6 particles. The lumped model sweeps dx, dt, the integrator, the
 * drag basis and the dispersion; the tracker sweeps its particle count at a fine step. Errors:
 * L1 of the concentration field against the reference binned on the same lattice, and the
 * centroid and variance (second moment) of the cloud. Time: median of R repeats. (Settling against
 * the closed form and a point release against 2 D t are exact in the model: tests/test_accuracy.c.) */
#include "timing.h"
#include "tracker.h"

#include <lpm/lpm.h>

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const double L = 1.0, T = 1.0, TAU = 0.05, U0 = 0.5;


static void flow(double x, double y, double *ux, double *uy) { /* steady Taylor-Green cells */
    const double k = 2 * M_PI / L;
    *ux = U0 * sin(k * x) * cos(k * y);
    *uy = -U0 * cos(k * x) * sin(k * y);
}

static uint64_t state_;
static double uniform(void) {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}
static double gaussian(void) { return sqrt(-2 * log(1 - uniform())) * cos(2 * M_PI * uniform()); }

/* The cloud: N particles around (0.3, 0.4), sd 0.05 m, velocity = fluid + spread of 0.1 m/s. */
static tracker make_cloud(size_t n, uint64_t seed) {
    tracker t = {n, malloc(n * sizeof(double)), malloc(n * sizeof(double)), malloc(n * sizeof(double)),
                 malloc(n * sizeof(double)), TAU, 0, 0};
    state_ = seed;
    for (size_t p = 0; p < n; ++p) {
        t.x[p] = 0.3 + 0.05 * gaussian();
        t.y[p] = 0.4 + 0.05 * gaussian();
        double ux, uy;
        flow(t.x[p], t.y[p], &ux, &uy);
        t.vx[p] = ux + 0.1 * gaussian();
        t.vy[p] = uy + 0.1 * gaussian();
    }
    return t;
}
static void free_cloud(tracker *t) { free(t->x); free(t->y); free(t->vx); free(t->vy); }

static double wrap(double x) { return x - L * floor(x / L); }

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

typedef struct moments { double cx, cy, var; } moments;
/* unwrapped centroid and variance (the cloud stays well inside one period here) */
static moments tracker_moments(const tracker *t) {
    moments m = {0, 0, 0};
    for (size_t p = 0; p < t->count; ++p) { m.cx += t->x[p]; m.cy += t->y[p]; }
    m.cx /= t->count; m.cy /= t->count;
    for (size_t p = 0; p < t->count; ++p) m.var += (t->x[p] - m.cx) * (t->x[p] - m.cx) + (t->y[p] - m.cy) * (t->y[p] - m.cy);
    m.var /= t->count;
    return m;
}

static void track(tracker *t, double dt, int steps) {
    for (int s = 0; s < steps; ++s) tracker_step(t, dt, flow);
}

#define CHECK(call)                                                                      \
    do {                                                                                 \
        if ((call) != LPM_OK) { fprintf(stderr, "accuracy_cost: %s: %s\n", #call, lpm_last_error()); exit(1); } \
    } while (0)

enum { COARSE = 16 }; /* a common analysis lattice: L1 at the cloud's scale, for every model */
typedef struct run { int n, steps; const char *integrator, *basis, *dispersion; double l1, coarse, centroid, variance, seconds; } run;

/* The lumped model on n x n cells with `steps` steps to T; errors against the reference. */
static run lumped(int n, int steps, const char *integrator, const char *basis, const char *dispersion,
                  const tracker *initial, const double *reference, const double *coarse_reference, moments ref,
                  int repeats) {
    run r = {n, steps, integrator, basis, dispersion, 0, 0, 0, 0, 0};
    double coarse[COARSE * COARSE];
    double times[9];
    double *count = malloc((size_t)n * n * sizeof *count), *ox = malloc((size_t)n * n * sizeof *ox),
           *oy = malloc((size_t)n * n * sizeof *oy), *ux = malloc((size_t)n * n * sizeof *ux),
           *uy = malloc((size_t)n * n * sizeof *uy);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) flow((i + 0.5) * L / n, (j + 0.5) * L / n, &ux[i + n * j], &uy[i + n * j]);
    for (int rep = 0; rep < repeats; ++rep) {
        lpm_scene *scene = NULL;
        lpm_sim *sim = NULL;
        CHECK(lpm_scene_create(&scene));
        CHECK(lpm_scene_set_real(scene, "lattice.nx", n));
        CHECK(lpm_scene_set_real(scene, "lattice.ny", n));
        CHECK(lpm_scene_set_real(scene, "lattice.dx", L / n));
        CHECK(lpm_scene_set_real(scene, "lattice.dy", L / n));
        CHECK(lpm_scene_set_real(scene, "time.dt", T / steps));
        CHECK(lpm_scene_set_real(scene, "particle.diameter", 1e-4));
        CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
        CHECK(lpm_scene_set(scene, "drag", "stokes"));
        CHECK(lpm_scene_set_real(scene, "drag.tau", TAU));
        CHECK(lpm_scene_set(scene, "integrator", integrator));
        CHECK(lpm_scene_set(scene, "drag.basis", basis));
        CHECK(lpm_scene_set(scene, "dispersion", dispersion));
        CHECK(lpm_scene_set_real(scene, "threads", 1));
        const char *sides[] = {"boundary.xlo", "boundary.xhi", "boundary.ylo", "boundary.yhi"};
        for (int s = 0; s < 4; ++s) CHECK(lpm_scene_set(scene, sides[s], "periodic"));
        if (lpm_sim_create(scene, &sim) != LPM_OK) { /* e.g. euler beyond 2 tau */
            lpm_scene_destroy(scene);
            r.seconds = -1;
            break;
        }
        lpm_scene_destroy(scene);
        const double t0 = now();
        CHECK(lpm_sim_set_fluid_velocity(sim, (size_t)n * n, ux, uy, NULL));
        CHECK(lpm_sim_add_particles(sim, initial->count, initial->x, initial->y, NULL, initial->vx, initial->vy, NULL));
        CHECK(lpm_sim_step(sim, steps));
        times[rep] = now() - t0;
        if (rep == 0) {
            CHECK(lpm_sim_get_field(sim, "count", (size_t)n * n, count));
            CHECK(lpm_sim_get_field(sim, "offset_x", (size_t)n * n, ox));
            CHECK(lpm_sim_get_field(sim, "offset_y", (size_t)n * n, oy));
            double total = 0, mx = 0, my = 0, m2 = 0;
            for (int c = 0; c < n * n; ++c) total += count[c];
            for (int c = 0; c < n * n; ++c) {
                r.l1 += fabs(count[c] / total - reference[c]);
                const double x = ((c % n) + 0.5) * L / n + ox[c], y = ((c / n) + 0.5) * L / n + oy[c];
                mx += count[c] * x; my += count[c] * y;
            }
            mx /= total; my /= total;
            for (int c = 0; c < n * n; ++c) {
                const double x = ((c % n) + 0.5) * L / n + ox[c], y = ((c / n) + 0.5) * L / n + oy[c];
                m2 += count[c] * ((x - mx) * (x - mx) + (y - my) * (y - my));
            }
            r.centroid = hypot(mx - ref.cx, my - ref.cy);
            r.variance = fabs(m2 / total - ref.var) / ref.var;
            /* the lumps' mass at their centroids, binned on the common coarse lattice */
            memset(coarse, 0, sizeof coarse);
            for (int c = 0; c < n * n; ++c) {
                if (count[c] == 0) continue;
                const double x = wrap(((c % n) + 0.5) * L / n + ox[c]), y = wrap(((c / n) + 0.5) * L / n + oy[c]);
                int i = (int)(x / L * COARSE), j = (int)(y / L * COARSE);
                if (i >= COARSE) i = COARSE - 1;
                if (j >= COARSE) j = COARSE - 1;
                coarse[i + COARSE * j] += count[c] / total;
            }
            for (int c = 0; c < COARSE * COARSE; ++c) r.coarse += fabs(coarse[c] - coarse_reference[c]);
        }
        lpm_sim_destroy(sim);
    }
    if (r.seconds == 0) {
        r.seconds = median(times, repeats);
    }
    free(count); free(ox); free(oy); free(ux); free(uy);
    return r;
}

int main(int argc, char **argv) {
    int repeats = 3, smoke = 0;
    const char *docs = "docs/accuracy-cost.md", *dir = "docs/img";
    for (int a = 1; a < argc; ++a) {
        if (!strcmp(argv[a], "--smoke")) { smoke = 1; continue; }
        if (a + 1 >= argc) return 2;
        if (!strcmp(argv[a], "--repeats")) repeats = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--docs")) docs = argv[++a];
        else if (!strcmp(argv[a], "--out")) dir = argv[++a];
        else return 2;
    }
    if (repeats < 1 || repeats > 9) repeats = 3;
    if (smoke) repeats = 1;
    const size_t reference_count = smoke ? 20000 : 2000000, initial_count = smoke ? 2000 : 20000;
    /* the reference: many particles, fine steps */
    const int fine = smoke ? 400 : 4000;
    tracker reference = make_cloud(reference_count, 1);
    track(&reference, T / fine, fine);
    const moments ref = tracker_moments(&reference);
    /* the lumped model starts from a sample of the same cloud */
    tracker initial = make_cloud(initial_count, 2);
    const int sizes[] = {32, 64, 128}, step_counts[] = {25, 50, 100, 200};
    const char *integrators[] = {"euler", "verlet", "exponential"}, *bases[] = {"lump", "quasi"},
               *dispersions[] = {"paper", "conservative"};
    const int nsizes = smoke ? 1 : 3, nsteps = smoke ? 2 : 4;
    run runs[3 * 4 * 3 * 2 * 2];
    int count = 0;
    double coarse_reference[COARSE * COARSE];
    bin(&reference, COARSE, coarse_reference);
    for (int si = 0; si < nsizes; ++si) {
        const int n = sizes[si];
        double *binned = malloc((size_t)n * n * sizeof *binned);
        bin(&reference, n, binned);
        for (int st = 0; st < nsteps; ++st)
            for (int ig = 0; ig < 3; ++ig)
                for (int b = 0; b < 2; ++b)
                    for (int d = 0; d < 2; ++d) {
                        const run r = lumped(n, step_counts[st], integrators[ig], bases[b], dispersions[d], &initial,
                                             binned, coarse_reference, ref, repeats);
                        if (r.seconds > 0) runs[count++] = r;
                        fprintf(stderr, "\rlumped %d/%d", count, nsizes * nsteps * 12);
                    }
        free(binned);
    }
    fprintf(stderr, "\n");
    /* the tracker: N particles at dt = T/200, errors against the reference on the 64^2 lattice */
    const size_t tracked_counts[] = {1000, 10000, 100000, 1000000, 10000000};
    const int ntracked = smoke ? 2 : 5, analysis = 64;
    run tracked[5];
    double *binned = malloc(analysis * analysis * sizeof *binned), *mine = malloc(analysis * analysis * sizeof *mine);
    bin(&reference, analysis, binned);
    for (int k = 0; k < ntracked; ++k) {
        double times[9];
        tracker t = make_cloud(tracked_counts[k], 3 + k);
        for (int rep = 0; rep < (tracked_counts[k] >= 10000000 ? 1 : repeats); ++rep) {
            tracker copy = make_cloud(tracked_counts[k], 3 + k);
            const double t0 = now();
            track(&copy, T / 200, 200);
            times[rep] = now() - t0;
            if (rep == 0) { free_cloud(&t); t = copy; } else free_cloud(&copy);
        }
        const int reps = tracked_counts[k] >= 10000000 ? 1 : repeats;
        median(times, reps);
        bin(&t, analysis, mine);
        run r = {analysis, 200, "tracker", "-", "-", 0, 0, 0, 0, times[reps / 2]};
        for (int c = 0; c < analysis * analysis; ++c) r.l1 += fabs(mine[c] - binned[c]);
        double coarse[COARSE * COARSE];
        bin(&t, COARSE, coarse);
        for (int c = 0; c < COARSE * COARSE; ++c) r.coarse += fabs(coarse[c] - coarse_reference[c]);
        const moments m = tracker_moments(&t);
        r.centroid = hypot(m.cx - ref.cx, m.cy - ref.cy);
        r.variance = fabs(m.var - ref.var) / ref.var;
        tracked[k] = r;
        free_cloud(&t);
        fprintf(stderr, "tracker %zu: L1 %.3g, %.3g s\n", tracked_counts[k], r.l1, r.seconds);
    }
    free(binned); free(mine);

    FILE *md = smoke ? stdout : fopen(docs, "w");
    if (!md) return 1;
    fprintf(md, "# What accuracy costs\n\nGenerated by `accuracy_cost --repeats %d` (bench/accuracy_cost.c); do not edit.\n\n"
                "Inertial particles (tau_p = %.2f s, Stokes drag) released as a Gaussian cloud (sd 0.05 m at (0.3, 0.4), "
                "velocity = fluid + 0.1 m/s spread) into a steady Taylor-Green flow (U = %.1f m/s, cells of 0.5 m) in a "
                "periodic 1 m box, until T = %.0f s; no collisions, no diffusion. Reference: %zu particles tracked one by one "
                "(exact update over %d sub-steps). The lumped model bins %zu particles of the same cloud. Errors: L1 of the "
                "concentration against the reference binned on the same lattice (0 = identical, 2 = disjoint), the same on "
                "a common 16² analysis lattice (the lumps' mass placed at their centroids: the error at the cloud's scale), "
                "centroid distance (m), relative error of the cloud's variance. Times: median of %d repeats, one thread, binning "
                "and stepping.\n\n",
            repeats, TAU, U0, T, reference_count, fine, initial_count, repeats);
    fprintf(md, "| model | cells | steps | integrator | drag basis | dispersion | L1 | L1 on 16² | centroid (m) | variance | time (s) |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < count; ++k)
        fprintf(md, "| lumped | %d² | %d | %s | %s | %s | %.4f | %.4f | %.2e | %.3f | %.4f |\n", runs[k].n, runs[k].steps,
                runs[k].integrator, runs[k].basis, runs[k].dispersion, runs[k].l1, runs[k].coarse, runs[k].centroid,
                runs[k].variance, runs[k].seconds);
    for (int k = 0; k < ntracked; ++k)
        fprintf(md, "| tracker, %zu particles | (64² for L1) | 200 | exact | - | - | %.4f | %.4f | %.2e | %.3f | %.4f |\n",
                tracked_counts[k], tracked[k].l1, tracked[k].coarse, tracked[k].centroid, tracked[k].variance, tracked[k].seconds);
    /* convergence orders in dt of the centroid, finest lattice */
    fprintf(md, "\n## Measured convergence in dt (centroid error, %d² cells, lump basis, paper dispersion)\n\n", sizes[nsizes - 1]);
    for (int ig = 0; ig < 3; ++ig) {
        double e[4] = {0};
        int have = 0;
        for (int k = 0; k < count; ++k)
            if (runs[k].n == sizes[nsizes - 1] && !strcmp(runs[k].integrator, integrators[ig]) &&
                !strcmp(runs[k].basis, "lump") && !strcmp(runs[k].dispersion, "paper"))
                for (int st = 0; st < nsteps; ++st) if (runs[k].steps == step_counts[st]) { e[st] = runs[k].centroid; ++have; }
        fprintf(md, "- `%s`:", integrators[ig]);
        for (int st = 1; st < nsteps; ++st)
            if (e[st] > 0 && e[st - 1] > 0) fprintf(md, " %d→%d steps: order %.2f;", step_counts[st - 1], step_counts[st], log2(e[st - 1] / e[st]));
        fprintf(md, "\n");
    }
    fprintf(md, "\nIn this flow the lattice's error (the lump keeps one centroid and a few quasi-particles per cell) dominates "
                "once dt is small: the centroid error stops falling with dt, so the orders above flatten at the finer "
                "steps. The exact orders of the integrators on their own (1 for `euler`, 2 for `verlet`, exact for "
                "`exponential` in uniform flow) are asserted in tests/test_accuracy.c and tests/test_settling.c.\n");
    /* the answer: at equal error on the common 16^2 lattice, lumped vs tracker */
    double finest_l1 = 1e9;
    for (int k = 0; k < count; ++k) finest_l1 = fmin(finest_l1, runs[k].l1);
    fprintf(md, "\n## At equal error, how much cheaper is the lumped model?\n\n"
                "Compared at the cloud's scale (L1 on the common 16² lattice). At each lattice's own scale (the L1 "
                "column) the best lumped run has L1 %.3f against %.3f for %zu tracked particles: a lump carries its "
                "cell's mass at one centroid with a few quasi-particles, so its field is blocky at the cell scale, and "
                "every recombination merges the pieces that meet in a cell.\n\n",
            finest_l1, tracked[0].l1, tracked_counts[0]);
    for (int k = 0; k < ntracked; ++k) {
        double cheapest = 1e30;
        int which = -1;
        for (int j = 0; j < count; ++j)
            if (runs[j].coarse <= tracked[k].coarse && runs[j].seconds < cheapest) { cheapest = runs[j].seconds; which = j; }
        if (which >= 0)
            fprintf(md, "- As accurate as tracking %zu particles (L1 on 16² %.4f, %.4f s): lumped %d², %d steps, %s/%s/%s in "
                        "%.4f s, **%.1f× %s**.\n",
                    tracked_counts[k], tracked[k].coarse, tracked[k].seconds, runs[which].n, runs[which].steps,
                    runs[which].integrator, runs[which].basis, runs[which].dispersion, cheapest,
                    tracked[k].seconds > cheapest ? tracked[k].seconds / cheapest : cheapest / tracked[k].seconds,
                    tracked[k].seconds > cheapest ? "cheaper" : "dearer");
        else
            fprintf(md, "- Tracking %zu particles (L1 on 16² %.4f, %.4f s): no lumped run is as accurate; from here on the "
                        "lumped model stops being worth it.\n", tracked_counts[k], tracked[k].coarse, tracked[k].seconds);
    }
    double best_coarse = 1e9;
    int best = -1;
    for (int k = 0; k < count; ++k) if (runs[k].coarse < best_coarse) { best_coarse = runs[k].coarse; best = k; }
    if (best >= 0)
        fprintf(md, "\nThe most accurate lumped run (L1 on 16² %.4f: %d², %d steps, %s/%s/%s, %.4f s) sets the floor of the "
                    "lumped model here; the tracker's error keeps falling as 1/sqrt(N) down to the reference's own "
                    "sampling noise.\n",
                best_coarse, runs[best].n, runs[best].steps, runs[best].integrator, runs[best].basis, runs[best].dispersion,
                runs[best].seconds);
    /* Pareto plot */
    if (!smoke) {
        if (mkdir(dir, 0755) != 0 && errno != EEXIST) return 1;
        char data[1024], script[1024], command[1200];
        snprintf(data, sizeof data, "%s/accuracy-cost.dat", dir);
        FILE *f = fopen(data, "w");
        for (int ig = 0; ig < 3; ++ig) {
            fprintf(f, "# %s\n", integrators[ig]);
            for (int k = 0; k < count; ++k) if (!strcmp(runs[k].integrator, integrators[ig])) fprintf(f, "%g %g\n", runs[k].seconds, runs[k].coarse);
            fprintf(f, "\n\n");
        }
        fprintf(f, "# tracker\n");
        for (int k = 0; k < ntracked; ++k) fprintf(f, "%g %g\n", tracked[k].seconds, tracked[k].coarse);
        fclose(f);
        snprintf(script, sizeof script, "%s/accuracy-cost.gp", dir);
        f = fopen(script, "w");
        fprintf(f, "set terminal pngcairo size 800,560 font ',10'\nset output '%s/accuracy-cost.png'\nset logscale xy\n"
                   "set xlabel 'wall time (s)'\nset ylabel 'L1 error of the concentration (16^2 analysis lattice)'\nset grid\nset key top right\n"
                   "plot '%s' index 0 with points pt 7 title 'lumped, euler', '' index 1 with points pt 5 title 'lumped, verlet', "
                   "'' index 2 with points pt 9 title 'lumped, exponential', '' index 3 with linespoints lw 2 pt 13 title 'particle tracker, 10^3..10^7'\n",
                dir, data);
        fclose(f);
        snprintf(command, sizeof command, "gnuplot '%s'", script);
        if (system(command) == 0) fprintf(md, "\n![error against time](img/accuracy-cost.png)\n");
        fclose(md);
    }
    free_cloud(&reference);
    free_cloud(&initial);
    printf("%s\n", smoke ? "smoke run done" : docs);
    return 0;
}
