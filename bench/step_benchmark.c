/* The step benchmark behind docs/performance.md.
 *
 *   step_benchmark [--sizes 256,1024,2048] [--repeats R] [--steps S] [--docs FILE] [--smoke]
 *   step_benchmark --case N,SET,THREADS,OCCUPANCY[,DIM] [--steps S] [--repeats R] [--warm-up W]
 *                  (one case, for a profiler;
 *                  SET 0 advection, 1 +drag+gravity, 2 +collisions (paper form),
 *                  3 +diffusion (on 2, D_B dt/dx^2 = 0.2: the 3-point stencil),
 *                  4 +drag+gravity+packing, 5 +hindered drag+gravity+packing,
 *                  6 advection with every other effect's parameters named but off,
 *                  7 +kinetic collisions (on 1, collision.model = kinetic, dispersion =
 *                  conservative), 8 +diffusion on 7 (D_B dt/dx^2 = 0.2, 3-point stencil),
 *                  9 advection+diffusion only, D_B dt/dx^2 = 10 (the wide stencil))
 *
 * The report opens with the performance issue's target table (case | measured | target | met?),
 * every measured value from this run (the instructions per cell update excepted: callgrind's,
 * read from docs/performance-profile.md, which bench/profile_step.sh makes). Then, for each
 * lattice size, occupancy (100 % and 1 %) and effect set 0-8, with 1 thread and with all cores:
 * cell updates per second (median of R repeats of S steps, after warm-up steps until one takes no
 * page fault: the steady state's rate; the first steps of a fresh simulation are reported apart),
 * the stage costs as differences
 * between effect sets, and the cost of effects that are switched off (set 6 against a bare
 * scene). In the same run: the memory per cell; set 9 (wide diffusion) on the largest of 128²,
 * 256², 512², 1024² that runs (at most ~60 s a step, within the memory and the library's
 * memory.limit), its peak resident memory against the `memory_bound` scalar; 3-D lattices; the
 * machine's memory bandwidth (STREAM triad), the bytes a step moves per cell update (counted from
 * the state's layout) and the fraction of that roofline reached; the paper's reference experiment
 * per realisation; and a particle tracker on the same physics. The report goes to FILE, or to
 * stdout without --docs. --smoke: tiny sizes, one repeat, to stdout (for CI). */
#include "experiment.h"
#include "options.h"
#include "timing.h"
#include "tracker.h"

#include <lpm/lpm.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>



#define CHECK(call)                                                                                \
    do {                                                                                           \
        lpm_status s_ = (call);                                                                    \
        if (s_ != LPM_OK) {                                                                        \
            fprintf(stderr, "step_benchmark: %s: %s\n", #call, lpm_last_error());                  \
            exit(1);                                                                               \
        }                                                                                          \
    } while (0)

/* STREAM triad a = b + s c over arrays far larger than the caches: bytes moved per second. */
static double triad_bandwidth(void) {
    const size_t n = 32u << 20; /* 3 x 256 MiB */
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    if (!a || !b || !c) exit(1);
    for (size_t i = 0; i < n; ++i) { a[i] = 0; b[i] = 1; c[i] = 2; }
    double best = 0;
    for (int r = 0; r < 5; ++r) {
        const double t0 = now();
        for (size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
        const double t = now() - t0;
        const double rate = 3.0 * n * sizeof(double) / t; /* STREAM counts 3 arrays */
        if (rate > best) best = rate;
    }
    volatile double sink = a[n / 2];
    (void)sink;
    free(a); free(b); free(c);
    return best;
}

/* The effect sets; their numbers are --case's SET (bench/profile_step.sh names them too): append,
 * never renumber. */
enum {
    ADVECTION, DRAG, COLLISIONS, DIFFUSION, PACKING, HINDERED_PACKING, OFF_NAMED,
    KINETIC, KINETIC_DIFFUSION, WIDE_DIFFUSION, SETS
};
static const char *set_names[SETS] = {"advection", "+drag+gravity", "+collisions", "+diffusion",
                                      "+drag+gravity+packing", "+hindered drag+gravity+packing",
                                      "advection, others named but off",
                                      "+kinetic collisions (conservative dispersion)",
                                      "+kinetic collisions+diffusion (3-point stencil)",
                                      "diffusion only, D_B Δt/Δx² = 10"};
/* D_B dt / dx^2: at most 1/2 gives the 3-point stencil (src/model/diffusion.hpp); above, a sampled
 * Gaussian of 2K+1 points per axis, K = ceil(5 sqrt(2 D_B dt / dx^2)) (47 at 10) */
static const double narrow_diffusion = 0.2, wide_diffusion = 10;

static int has_drag(int set) {
    return set == DRAG || set == COLLISIONS || set == DIFFUSION || set == PACKING || set == HINDERED_PACKING ||
           set == KINETIC || set == KINETIC_DIFFUSION;
}
static int has_collisions(int set) {
    return set == COLLISIONS || set == DIFFUSION || set == KINETIC || set == KINETIC_DIFFUSION;
}
static int is_kinetic(int set) { return set == KINETIC || set == KINETIC_DIFFUSION; }
/* Quasi-particle slots per cell, as src/engine/simulation.cpp's slots_for: the 2D+1 sigma points
 * of the conservative dispersion; the paper's 3, and 5 with the paper's collisions (c6, c7). */
static int slots_of(int set, int dim) {
    if (is_kinetic(set)) return 2 * dim + 1;
    return set == COLLISIONS || set == DIFFUSION ? 5 : 3;
}

/* An n x n lattice (n x n x n when dim = 3), every side periodic. With `refused` given, a
 * simulation the library will not create or fill (e.g. LPM_ERROR_OUT_OF_MEMORY: memory.limit)
 * gives NULL and the status there; without, it ends the program. */
static lpm_sim *make_lattice_or(int n, int set, int threads, double occupancy, int dim, lpm_status *refused) {
    lpm_scene *scene = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", n));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", n));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", 0.01));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", 0.01));
    if (dim == 3) {
        CHECK(lpm_scene_set_real(scene, "lattice.nz", n));
        CHECK(lpm_scene_set_real(scene, "lattice.dz", 0.01));
        CHECK(lpm_scene_set(scene, "boundary.zlo", "periodic"));
        CHECK(lpm_scene_set(scene, "boundary.zhi", "periodic"));
    }
    CHECK(lpm_scene_set_real(scene, "time.dt", 0.01));
    /* no memory.limit for the packing sets: the bound of a packing step counts 4D transfers and
     * 2^D (+2D) parts for every occupied cell (docs/memory.md), which at 2048² exceeds this
     * machine's memory while the step uses a fraction of it */
    if (set == PACKING || set == HINDERED_PACKING) CHECK(lpm_scene_set_real(scene, "memory.limit", 1e15));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 1e-3));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set_real(scene, "threads", threads));
    const char *sides[] = {"boundary.xlo", "boundary.xhi", "boundary.ylo", "boundary.yhi"};
    for (int s = 0; s < 4; ++s) CHECK(lpm_scene_set(scene, sides[s], "periodic"));
    if (has_drag(set)) {
        CHECK(lpm_scene_set(scene, "drag", "stokes"));
        CHECK(lpm_scene_set(scene, "gravity", "on"));
        CHECK(lpm_scene_set_real(scene, dim == 3 ? "gravity.z" : "gravity.y", -0.5));
    }
    if (has_collisions(set)) CHECK(lpm_scene_set(scene, "collisions", "on"));
    if (is_kinetic(set)) {
        CHECK(lpm_scene_set(scene, "collision.model", "kinetic"));
        CHECK(lpm_scene_set(scene, "dispersion", "conservative"));
    }
    if (set == PACKING || set == HINDERED_PACKING) CHECK(lpm_scene_set(scene, "packing", "on"));
    if (set == HINDERED_PACKING) CHECK(lpm_scene_set(scene, "drag", "hindered")); /* Kynch's face fluxes */
    if (set == DIFFUSION || set == KINETIC_DIFFUSION || set == WIDE_DIFFUSION) {
        const double ratio = set == WIDE_DIFFUSION ? wide_diffusion : narrow_diffusion; /* D dt/dx^2 */
        CHECK(lpm_scene_set(scene, "diffusion", "on"));
        CHECK(lpm_scene_set_real(scene, "diffusion.coefficient", ratio * 0.01 * 0.01 / 0.01));
    }
    if (set == OFF_NAMED) { /* every other effect's parameters given, the effects off */
        CHECK(lpm_scene_set(scene, "drag", "off"));
        CHECK(lpm_scene_set(scene, "gravity", "off"));
        CHECK(lpm_scene_set(scene, "collisions", "off"));
        CHECK(lpm_scene_set(scene, "diffusion", "off"));
        CHECK(lpm_scene_set(scene, "packing", "off"));
        CHECK(lpm_scene_set_real(scene, "packing.limit", 0.5));
        CHECK(lpm_scene_set_real(scene, "diffusion.coefficient", 1e-3));
        CHECK(lpm_scene_set_real(scene, "collision.restitution", 0.5));
        CHECK(lpm_scene_set_real(scene, "drag.tau", 0.1));
    }
    lpm_sim *sim = NULL;
    const lpm_status created = lpm_sim_create(scene, &sim);
    lpm_scene_destroy(scene);
    if (created != LPM_OK && refused) {
        *refused = created;
        return NULL;
    }
    CHECK(created);
    /* two parcels per occupied cell with different velocities (so sigma > 0 and collisions
     * happen), moving about 0.3 cells per step; occupancy > 0: that share of the cells, at
     * random; < 0: every cell of the lowest -occupancy of the rows (a bed, not a gas) */
    const size_t cells = dim == 3 ? (size_t)n * n * n : (size_t)n * n;
    size_t occupied = 0;
    double *x = malloc(2 * cells * sizeof *x), *y = malloc(2 * cells * sizeof *y), *z = malloc(2 * cells * sizeof *z);
    double *vx = malloc(2 * cells * sizeof *vx), *vy = malloc(2 * cells * sizeof *vy), *w = malloc(2 * cells * sizeof *w);
    double *vz = malloc(2 * cells * sizeof *vz);
    if (!x || !y || !z || !vx || !vy || !vz || !w) exit(1);
    uint64_t seed = 5;
    for (size_t c = 0; c < cells; ++c) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        if (occupancy < 0 ? (double)(c / n % n) >= -occupancy * n : (double)(seed >> 11) * 0x1.0p-53 >= occupancy)
            continue;
        for (int k = 0; k < 2; ++k) {
            x[occupied] = ((double)(c % n) + 0.3 + 0.4 * k) * 0.01;
            y[occupied] = ((double)(c / n % n) + 0.5) * 0.01;
            z[occupied] = ((double)(c / n / n) + 0.5) * 0.01;
            vx[occupied] = k ? 0.25 : 0.35;
            vy[occupied] = k ? -0.1 : 0.1;
            vz[occupied] = k ? 0.05 : -0.15;
            w[occupied] = 3.0;
            ++occupied;
        }
    }
    const lpm_status added = dim == 3 ? lpm_sim_add_parcels(sim, occupied, x, y, z, vx, vy, vz, w)
                                      : lpm_sim_add_parcels(sim, occupied, x, y, NULL, vx, vy, NULL, w);
    free(x); free(y); free(z); free(vx); free(vy); free(vz); free(w);
    if (added != LPM_OK && refused) {
        *refused = added;
        lpm_sim_destroy(sim);
        return NULL;
    }
    CHECK(added);
    return sim;
}
static lpm_sim *make_lattice(int n, int set, int threads, double occupancy, int dim) {
    return make_lattice_or(n, set, threads, occupancy, dim, NULL);
}
static lpm_sim *make(int n, int set, int threads, double occupancy) { return make_lattice(n, set, threads, occupancy, 2); }

/* Resident memory of this process, bytes (Linux /proc/self/statm). */
static double resident_bytes(void) {
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, resident = 0;
    if (!f) return 0;
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    fclose(f);
    return (double)resident * 4096.0;
}

/* Linux: the peak resident memory (VmHWM) set back to the resident memory now (writing 5 to
 * /proc/self/clear_refs); 0 where that fails. */
static int reset_peak_resident(void) {
    FILE *f = fopen("/proc/self/clear_refs", "w");
    if (!f) return 0;
    int ok = fputs("5", f) >= 0;
    if (fclose(f) != 0) ok = 0;
    return ok;
}

/* The peak resident memory of this process since the last reset, bytes (VmHWM); 0 if unknown. */
static double peak_resident_bytes(void) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0;
    if (!f) return 0;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "VmHWM:", 6)) kb = strtod(line + 6, NULL);
    fclose(f);
    return kb * 1024.0;
}

/* The scalar `name` (lpm_sim_get_real), or NAN where this build has no such scalar. */
static double scalar_or_nan(const lpm_sim *sim, const char *name) {
    double value = 0;
    return lpm_sim_get_real(sim, name, &value) == LPM_OK ? value : NAN;
}

/* Cells holding particles now. */
static double occupied_cells(lpm_sim *sim) {
    double cells_read = 0;
    CHECK(lpm_sim_get_real(sim, "ncells", &cells_read));
    const size_t cells = (size_t)cells_read;
    double *count = malloc(cells * sizeof *count);
    if (!count) exit(1);
    CHECK(lpm_sim_get_field(sim, "count", cells, count));
    double occupied = 0;
    for (size_t c = 0; c < cells; ++c) occupied += count[c] > 0;
    free(count);
    return occupied;
}

/* Minor page faults of this process so far. */
static double minor_faults(void) {
    struct rusage usage;
    return getrusage(RUSAGE_SELF, &usage) == 0 ? (double)usage.ru_minflt : NAN;
}

/* The most warm-up steps a timing takes (warm_up). */
enum { MOST_WARM_UP_STEPS = 12 };

/* Steps a simulation until one step takes no minor page fault (at most MOST_WARM_UP_STEPS), so that
 * the steps timed after it are the steady state's. A simulation's first steps write its state
 * buffers, scratch and sums for the first time, and the kernel zeroes every page they touch: on
 * this machine that zeroing costs more than the step itself and lasts several steps (a first call
 * of 2 steps also writes the buffer that parks a call's start, engine/rollback.hpp). The faults are
 * the process's, so no other simulation may step meanwhile. Returns the steps taken. */
static int fixed_warm_up = 0; /* --warm-up W: exactly W steps instead (a profiler's fixed count) */
static int warm_up(lpm_sim *sim) {
    if (fixed_warm_up > 0) {
        CHECK(lpm_sim_step(sim, fixed_warm_up));
        return fixed_warm_up;
    }
    CHECK(lpm_sim_step(sim, 2));
    int taken = 2;
    for (double faults = 1; faults > 0 && taken < MOST_WARM_UP_STEPS; ++taken) {
        const double before = minor_faults();
        CHECK(lpm_sim_step(sim, 1));
        faults = minor_faults() - before;
    }
    return taken;
}

/* Median seconds per step of two simulations, their repeats interleaved (a then b, R times), so
 * that the machine's drifts reach both alike; *ratio is the median of the R ratios a/b of
 * neighbouring repeats (steadier than the ratio of the medians on a shared machine). */
static void time_pair(lpm_sim *a, lpm_sim *b, int repeats, int steps, double *ta, double *tb, double *ratio) {
    double t[2][32], r_ab[32];
    lpm_sim *sims[2] = {a, b};
    for (int k = 0; k < 2; ++k) warm_up(sims[k]);
    for (int r = 0; r < repeats; ++r)
        for (int k = 0; k < 2; ++k) {
            const double t0 = now();
            CHECK(lpm_sim_step(sims[k], steps));
            t[k][r] = (now() - t0) / steps;
        }
    for (int r = 0; r < repeats; ++r) r_ab[r] = t[0][r] / t[1][r];
    *ta = median(t[0], repeats);
    *tb = median(t[1], repeats);
    *ratio = median(r_ab, repeats);
}

/* Median seconds per step. */
static double time_steps(lpm_sim *sim, int repeats, int steps, int *warm_up_steps) {
    double t[16];
    *warm_up_steps = warm_up(sim);
    for (int r = 0; r < repeats; ++r) {
        const double t0 = now();
        CHECK(lpm_sim_step(sim, steps));
        t[r] = (now() - t0) / steps;
    }
    return median(t, repeats);
}

/* A fresh simulation's first steps, one at a time (n², advection, every cell, 1 thread), with the
 * minor page faults each takes: what the warm-up (warm_up) leaves out of the rates. */
static void write_first_steps(FILE *md, int n) {
    enum { FIRST_STEPS = 8 };
    double seconds[FIRST_STEPS], faults[FIRST_STEPS];
    const double f0 = minor_faults(), t0 = now();
    lpm_sim *sim = make(n, ADVECTION, 1, 1.0);
    const double created = now() - t0, created_faults = minor_faults() - f0;
    for (int s = 0; s < FIRST_STEPS; ++s) {
        const double f = minor_faults(), t = now();
        CHECK(lpm_sim_step(sim, s == 1 ? 2 : 1)); /* the second call is of 2 steps: it parks its start */
        seconds[s] = (now() - t) / (s == 1 ? 2 : 1);
        faults[s] = minor_faults() - f;
    }
    lpm_sim_destroy(sim);
    fprintf(md, "\n## First steps\n\nA fresh %d² advection simulation (every cell occupied, 1 thread): created and "
                "filled in %.3g s (%.0f minor page faults), then its first calls, one step each but the second (2 "
                "steps, per step; it writes the buffer that parks a call's start). The rates above leave these out: "
                "each timing starts after warm-up steps until one takes no page fault (at most %d). A step's first "
                "touch of a buffer's pages costs the kernel's zeroing of them.\n\n| call | s/step | minor faults |\n"
                "|---|---|---|\n",
            n, created, created_faults, MOST_WARM_UP_STEPS);
    for (int s = 0; s < FIRST_STEPS; ++s) fprintf(md, "| %d | %.4g | %.0f |\n", s + 1, seconds[s], faults[s]);
}

/* 3-D lattices of n^3 cells, every cell occupied: each effect set on 1 thread and all cores
 * (interleaved), the resident memory each adds per cell, and the largest lattice this machine's
 * memory holds with room to spare (two such simulations, timed side by side, in 40 % of the
 * physical memory at the costliest of the sets timed there), timed for advection, drag+gravity and
 * collisions. The 1-thread time per quasi-particle piece (occupied cells x slots) of the kinetic
 * and the paper's collisions goes to pieces[0] and pieces[1], at 128³ if that is run, else at the
 * largest size run. */
typedef struct piece_time {
    int n;     /* lattice side; 0: not measured */
    double ns; /* 1-thread time per step / (occupied cells x slots), ns */
} piece_time;
static void write_3d(FILE *md, const int *sizes, int repeats, int steps, int smoke, piece_time pieces[2]) {
    const int sets[] = {ADVECTION, DRAG, COLLISIONS, DIFFUSION, PACKING, HINDERED_PACKING, KINETIC};
    const int nsets = sizeof sets / sizeof *sets;
    fprintf(md, "\n## 3-D lattices\n\nn³ cells, every side periodic, every cell occupied (two parcels each), the "
                "same effect sets (gravity along z); 1 thread and all cores interleaved as above. 'bytes per cell': "
                "the resident memory the 1-thread simulation adds from before `lpm_sim_create` to after two "
                "steps, per cell (at small sizes the allocator may reuse memory the run freed before, and read low). "
                "'ns per piece': the 1-thread time per step over the occupied cells × the quasi-particle slots "
                "(7 with the conservative dispersion, 5 with the paper's collisions, else 3).\n\n"
                "| lattice | effects | threads | s/step | Mcell-updates/s | speed-up | bytes per cell | ns per piece |\n"
                "|---|---|---|---|---|---|---|---|\n");
    double per_cell_of[8] = {0};
    int largest_measured = 0;
    const double memory = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    for (int si = 0; si < 4 && sizes[si] > 0; ++si) {
        const int n = sizes[si];
        largest_measured = n > largest_measured ? n : largest_measured;
        for (int k = 0; k < nsets; ++k) {
            /* two simulations side by side: from the bytes per cell measured at a smaller size, a
             * set that would need more than 40 % of the memory is left out (the share the largest
             * lattice below is sized for: 20 % each) */
            const double needed = 2 * per_cell_of[k] * (double)n * n * n;
            if (needed > 0.4 * memory) {
                fprintf(md, "| %d³ | %s | | left out: two simulations would need about %.3g GB (%.0f bytes per cell "
                            "at the smaller size), more than 40 %% of the %.3g GB | | | | |\n",
                        n, set_names[sets[k]], needed / 1e9, per_cell_of[k], memory / 1e9);
                continue;
            }
            const double before = resident_bytes();
            lpm_sim *one = make_lattice(n, sets[k], 1, 1.0, 3);
            CHECK(lpm_sim_step(one, 2)); /* every buffer and the scratch touched */
            const double per_cell = (resident_bytes() - before) / ((double)n * n * n);
            lpm_sim *all = make_lattice(n, sets[k], 0, 1.0, 3);
            double t1 = 0, tall = 0, ratio = 1;
            time_pair(one, all, repeats, steps, &t1, &tall, &ratio);
            const double piece_ns = 1e9 * t1 / (occupied_cells(one) * slots_of(sets[k], 3));
            for (int p = 0; p < 2; ++p)
                if (sets[k] == (p ? COLLISIONS : KINETIC) && pieces[p].n != 128) {
                    pieces[p].n = n;
                    pieces[p].ns = piece_ns;
                }
            lpm_sim_destroy(one);
            lpm_sim_destroy(all);
            per_cell_of[k] = per_cell > per_cell_of[k] ? per_cell : per_cell_of[k];
            const double cells = (double)n * n * n;
            fprintf(md, "| %d³ | %s | 1 | %.4g | %.2f | | %.0f | %.1f |\n| | | all | %.4g | %.2f | %.2f× | | |\n", n,
                    set_names[sets[k]], t1, cells / t1 / 1e6, per_cell, piece_ns, tall, cells / tall / 1e6, ratio);
            fprintf(stderr, "3-D %d %s: %.4g s/step (1), %.4g (all)\n", n, set_names[sets[k]], t1, tall);
            fflush(md);
        }
    }
    /* the largest is timed for the first three sets (advection, drag+gravity, collisions): its
     * size comes from the most memory per cell any of them needed at the smaller sizes */
    const int largest_sets = 3;
    double largest_per_cell = 0;
    for (int k = 0; k < largest_sets; ++k) largest_per_cell = per_cell_of[k] > largest_per_cell ? per_cell_of[k] : largest_per_cell;
    if (smoke || !(largest_per_cell > 0)) return;
    /* two simulations live side by side while a pair is timed: each gets 20 % */
    int n = (int)floor(cbrt(0.2 * memory / largest_per_cell) / 16) * 16;
    if (n <= largest_measured) return;
    fprintf(md, "| %d³ | (the largest: two simulations of %.3g GB each at %.0f bytes per cell, of %.3g GB; "
                "the sets that need more memory per cell are not run here) | | | | | | |\n", n,
            largest_per_cell * n * n * (double)n / 1e9, largest_per_cell, memory / 1e9);
    for (int k = 0; k < largest_sets; ++k) {
        lpm_sim *one = make_lattice(n, sets[k], 1, 1.0, 3), *all = make_lattice(n, sets[k], 0, 1.0, 3);
        double t1 = 0, tall = 0, ratio = 1;
        time_pair(one, all, repeats, steps, &t1, &tall, &ratio);
        lpm_sim_destroy(one);
        lpm_sim_destroy(all);
        const double cells = (double)n * n * n;
        fprintf(md, "| %d³ | %s | 1 | %.4g | %.2f | | | |\n| | | all | %.4g | %.2f | %.2f× | | |\n", n, set_names[sets[k]],
                t1, cells / t1 / 1e6, tall, cells / tall / 1e6, ratio);
        fflush(md);
    }
}

/* Set 9, the wide diffusion (D_B dt/dx^2 = 10), every cell occupied, one thread, on 128², 256²,
 * 512², 1024² in turn (16² for --smoke), up to the first that the library refuses
 * (LPM_ERROR_OUT_OF_MEMORY: its memory.limit), or that the smaller's time or peak memory per cell
 * predicts to take more than 60 s a step or more than 25 % of the physical memory. For each: its
 * rate, the `memory_bound` scalar (the bound of the next step's heap: the larger of its readings
 * after the parcels are added and after the steps), and the resident memory: the simulation's
 * peak during the steps (the peak reset after the parcels are added, less the resident memory
 * before lpm_sim_create) and the growth during the steps alone. The largest that ran goes to *out. */
typedef struct wide_result {
    int n;                  /* 0: none ran */
    double seconds;         /* per step */
    double bound;           /* memory_bound, bytes; NAN: no such scalar */
    double footprint;       /* the simulation's peak resident memory during the steps; NAN: unknown */
    char note[320];         /* why no larger lattice ran */
} wide_result;
static void write_wide(FILE *md, int smoke, int repeats, int steps, wide_result *out) {
    static const int full_sizes[] = {128, 256, 512, 1024}, smoke_sizes[] = {16};
    const int *sizes = smoke ? smoke_sizes : full_sizes;
    const int count = smoke ? 1 : 4;
    const double memory = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    const double limit_s = 60;
    double seconds_per_cell = 0, bytes_per_cell = 0;
    out->n = 0;
    out->note[0] = 0;
    fprintf(md, "\n## Wide diffusion\n\nSet 9 (advection and diffusion only, no drag or collisions; "
                "D_B Δt/Δx² = %g, a sampled Gaussian of 2K+1 = %d points per axis), every cell occupied, one thread, "
                "on %s in turn: up to the first that the library refuses (LPM_ERROR_OUT_OF_MEMORY, its "
                "`memory.limit`) or that the smaller lattice's time or peak memory per cell predicts to take more "
                "than %.0f s a step or more than 25 %% of the %.3g GB of memory. One warm-up step, then the median "
                "of at most 3 repeats of at most 2 steps. `memory_bound`: the scalar (the bound of the next step's "
                "heap; the larger of its readings after the parcels are added and after the steps). 'peak': the "
                "simulation's peak resident memory during the steps (VmHWM, reset after the parcels are added, "
                "less the resident memory before `lpm_sim_create`); 'growth': that peak less the resident memory "
                "just before the steps.\n\n"
                "| lattice | s/step | Mcell-updates/s | memory_bound | memory_limit | peak | growth | peak within the bound? |\n"
                "|---|---|---|---|---|---|---|---|\n",
            wide_diffusion, 2 * (int)ceil(5 * sqrt(2 * wide_diffusion)) + 1,
            smoke ? "16²" : "128², 256², 512², 1024²", limit_s, memory / 1e9);
    for (int i = 0; i < count; ++i) {
        const int n = sizes[i];
        const double cells = (double)n * n;
        if (seconds_per_cell * cells > limit_s) {
            snprintf(out->note, sizeof out->note, "%d² left out: about %.3g s a step predicted from %d²", n,
                     seconds_per_cell * cells, sizes[i - 1]);
            break;
        }
        if (bytes_per_cell * cells > 0.25 * memory) {
            snprintf(out->note, sizeof out->note, "%d² left out: about %.3g GB predicted from %d², more than 25 %% of "
                     "the %.3g GB", n, bytes_per_cell * cells / 1e9, sizes[i - 1], memory / 1e9);
            break;
        }
        const double before = resident_bytes();
        lpm_status refused = LPM_OK;
        lpm_sim *sim = make_lattice_or(n, WIDE_DIFFUSION, 1, 1.0, 2, &refused);
        if (!sim && refused != LPM_ERROR_OUT_OF_MEMORY) {
            fprintf(stderr, "step_benchmark: wide diffusion on %d²: %s\n", n, lpm_last_error());
            exit(1);
        }
        if (!sim) {
            snprintf(out->note, sizeof out->note, "%d² refused by the library (%s: %.200s)", n,
                     lpm_status_name(refused), lpm_last_error());
            break;
        }
        double bound = scalar_or_nan(sim, "memory_bound");
        const double limit = scalar_or_nan(sim, "memory_limit");
        const int have_peak = reset_peak_resident();
        const double start = resident_bytes();
        double t[3];
        int timed = 0;
        lpm_status failed = LPM_OK;
        const double t0 = now();
        failed = lpm_sim_step(sim, 1); /* warm-up */
        const double warm_up_seconds = now() - t0;
        const int nsteps = smoke || warm_up_seconds > 10 ? 1 : steps < 2 ? steps : 2;
        const int nrepeats = smoke || warm_up_seconds > 2 ? 1 : repeats < 3 ? repeats : 3;
        for (; failed == LPM_OK && timed < nrepeats; ++timed) {
            const double t1 = now();
            failed = lpm_sim_step(sim, nsteps);
            t[timed] = (now() - t1) / nsteps;
        }
        const double peak = have_peak ? peak_resident_bytes() : 0;
        if (failed != LPM_OK && failed != LPM_ERROR_OUT_OF_MEMORY) {
            fprintf(stderr, "step_benchmark: wide diffusion on %d²: %s\n", n, lpm_last_error());
            exit(1);
        }
        if (failed != LPM_OK) {
            snprintf(out->note, sizeof out->note, "%d² refused by the library at a step (%s: %.200s)", n,
                     lpm_status_name(failed), lpm_last_error());
            lpm_sim_destroy(sim);
            break;
        }
        const double after = scalar_or_nan(sim, "memory_bound");
        if (after > bound) bound = after;
        const double held = resident_bytes() - before;
        lpm_sim_destroy(sim);
        const double seconds = median(t, timed);
        const double footprint = peak > 0 ? peak - before : NAN;
        char bound_text[64], limit_text[64], peak_text[64], growth_text[64];
        if (isnan(bound)) snprintf(bound_text, sizeof bound_text, "n/a (no memory_bound scalar)");
        else snprintf(bound_text, sizeof bound_text, "%.4g MB", bound / 1e6);
        if (isnan(limit)) snprintf(limit_text, sizeof limit_text, "n/a (no memory_limit scalar)");
        else snprintf(limit_text, sizeof limit_text, "%.4g MB", limit / 1e6);
        if (isnan(footprint)) {
            snprintf(peak_text, sizeof peak_text, "n/a (no VmHWM reset)");
            snprintf(growth_text, sizeof growth_text, "n/a");
        } else {
            snprintf(peak_text, sizeof peak_text, "%.4g MB", footprint / 1e6);
            snprintf(growth_text, sizeof growth_text, "%.4g MB", (peak - start) / 1e6);
        }
        fprintf(md, "| %d² | %.4g | %.3f | %s | %s | %s | %s | %s |\n", n, seconds, cells / seconds / 1e6, bound_text,
                limit_text, peak_text, growth_text,
                isnan(bound) || isnan(footprint) ? "n/a" : footprint <= bound ? "yes" : "no");
        fprintf(stderr, "wide diffusion %d: %.4g s/step, peak %.4g MB\n", n, seconds, footprint / 1e6);
        fflush(md);
        out->n = n;
        out->seconds = seconds;
        out->bound = bound;
        out->footprint = footprint;
        /* the next lattice's predictions, from this one's (warm-up included: the first step may cost more) */
        seconds_per_cell = (seconds > warm_up_seconds ? seconds : warm_up_seconds) / cells;
        bytes_per_cell = (isnan(footprint) ? held : footprint) / cells;
    }
    if (out->note[0]) fprintf(md, "\n%s.\n", out->note);
}

/* Bytes per cell update, counted from the state's layout (src/engine/lump_state.hpp and
 * recombiner.hpp, doubles and longs of 8 bytes), each read or write of an entry counted once (no
 * write-allocate reads, no reuse between cells but in the window of sums below): a count, not a
 * measurement. */
typedef struct traffic {
    double state;      /* one cell's state: N, ds, v-bar, V, Sigma (packed), q_k, c_k */
    double state_read; /* what advancing a cell reads: N, ds, V, q_k, c_k */
    double minimum;    /* that, the fluid velocity, the next state and the drag work and force written */
    double sums;       /* one cell's recombination sums (PieceSums) */
    double window;     /* one thread: the bytes of the window the sums live in (engine/early_recombination.hpp,
                          for pieces that move less than a block a step, as here), reused as the sources
                          advance and not counted */
    double moved;      /* one thread: the minimum, the diagnostics of the step before last cleared, the cell
                          lists (sources, next occupied, diagnostics written) */
    double moved_threads; /* more threads: that and the sums 4 times (read and written back around the
                             pieces' adds, read and reset by the recombination) */
} traffic;
static traffic traffic_of(int dim, int slots, int n) {
    traffic t;
    const double symmetric = dim * (dim + 1) / 2;
    t.state = 8.0 * (1 + 3 * dim + symmetric + slots + dim * slots);
    t.state_read = 8.0 * (1 + 2 * dim + slots + dim * slots);
    t.minimum = t.state_read + 8.0 * dim + t.state + 8.0 * (1 + dim);
    t.sums = 8.0 * (1 + 4 * dim + dim * dim);
    /* the canonical order's block (src/engine/schedule.cpp) in 64-cell words, and the window's ring of
     * them: a power of two holding the block being advanced and the one below it */
    long cells = 1;
    for (int a = 0; a < dim; ++a) cells *= n;
    long block = (cells / 128) & ~63L;
    block = block < 64 ? 64 : block > 32768 ? 32768 : block;
    long ring = 1;
    while (ring < 2 * (block / 64)) ring *= 2;
    t.window = (double)ring * 64 * t.sums;
    t.moved = t.minimum + 8.0 * (1 + dim) + 8.0 * 3;
    t.moved_threads = t.moved + 4 * t.sums;
    return t;
}

/* From FILE (performance-profile.md, which bench/profile_step.sh makes): the rest of the first
 * advection header line ("## advection: 1545 instructions per cell update (...)", any number of
 * #) into `instructions`. Returns 0 where there is no such file; `instructions` stays empty where
 * there is no such line. */
static int read_profile(const char *path, char *instructions, size_t size) {
    FILE *f = fopen(path, "r");
    char line[1024];
    instructions[0] = 0;
    if (!f) return 0;
    while (!instructions[0] && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = 0;
        if (line[0] != '#') continue;
        const char *text = line + strspn(line, "#");
        text += strspn(text, " ");
        if (!strncmp(text, "advection: ", 11) && strstr(text, " instructions per cell update"))
            snprintf(instructions, size, "%s", text + 11);
    }
    fclose(f);
    return 1;
}

/* "yes"/"no", or "n/a (why)" where the case was not measured as the target states. */
static const char *met(int measured_as_stated, int ok, const char *why) {
    static char text[8][128];
    static int next = 0;
    char *t = text[next++ % 8];
    if (!measured_as_stated) snprintf(t, sizeof text[0], "n/a (%s)", why);
    else snprintf(t, sizeof text[0], "%s", ok ? "yes" : "no");
    return t;
}

/* What the first touch of a page costs here: 2048 fresh pages mapped, one byte of each written,
 * unmapped; seconds per page, the median of 5. */
static double page_touch_seconds(void) {
    enum { PAGES = 2048 };
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    double t[5];
    for (int r = 0; r < 5; ++r) {
        const double t0 = now();
        volatile char *p = mmap(NULL, PAGES * page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (p == MAP_FAILED) return NAN;
        for (size_t i = 0; i < PAGES; ++i) p[i * page] = 1;
        munmap((void *)p, PAGES * page);
        t[r] = (now() - t0) / PAGES;
    }
    return median(t, 5);
}

enum { REALISATIONS = 51 };

typedef struct reference_cost {
    double seconds;   /* the library's part of a realisation (hs_simulate), median */
    double whole;     /* the whole example realisation (hs_realisation), median */
    double faults;    /* minor page faults per library part, mean */
    double per_fault; /* seconds a first touch costs (page_touch_seconds) */
    double with_team; /* the library's part with threads.serial_below = 0 (a thread team), median */
} reference_cost;

/* REALISATIONS realisations of the reference experiment (seeds 1, 2, ...), each both ways: the
 * library's part alone (create, bin, step, read, destroy: hs_simulate, with the host's buffers
 * allocated once and its particles drawn before the clock starts), then the whole example
 * realisation (hs_realisation: the drawing, buffers and class fit as well; not where whole is
 * NULL, so that the library's parts run back to back). Medians; the page faults of the library's
 * parts, per realisation. 0 if one fails. */
static int realisation_times(const hs_settings *settings, double *library, double *whole, double *faults) {
    double t_library[REALISATIONS], t_whole[REALISATIONS], fault_count = 0;
    hs_buffers buffers;
    if (hs_buffers_alloc(&buffers) != 0) return 0;
    for (int r = 0; r < REALISATIONS; ++r) {
        hs_draw(1 + (uint64_t)r, &buffers);
        const double f0 = minor_faults(), t0 = now();
        const lpm_status status = hs_simulate(settings, &buffers);
        t_library[r] = now() - t0;
        fault_count += minor_faults() - f0;
        hs_result result;
        const double t1 = now();
        if (status != LPM_OK || (whole && hs_realisation(settings, 1 + (uint64_t)r, &result) != LPM_OK)) {
            hs_buffers_free(&buffers);
            return 0;
        }
        t_whole[r] = now() - t1;
    }
    hs_buffers_free(&buffers);
    *library = median(t_library, REALISATIONS);
    if (whole) *whole = median(t_whole, REALISATIONS);
    *faults = fault_count / REALISATIONS;
    return 1;
}

/* The performance issue's target table, from this run's measurements. t and occupied: the 1-thread
 * time per step and the occupied cells of each set at tn², every cell occupied. */
static void write_targets(FILE *out, const char *docs, int tn, const double *t, const double *occupied, int sn,
                          int pairs, const double speedup[2], const wide_result *wide, const piece_time pieces[2],
                          const traffic *bytes, reference_cost ref, double bandwidth) {
    const double minimum = bytes->minimum, moved = bytes->moved, moved_threads = bytes->moved_threads;
    const double reference = ref.seconds;
    const double cells = (double)tn * tn;
    char size_why[64], speedup_why[64], wide_why[64];
    snprintf(size_why, sizeof size_why, "%d², not 1024²", tn);
    snprintf(speedup_why, sizeof speedup_why, "%d², not 2048²", sn);
    snprintf(wide_why, sizeof wide_why, "%d², not 1024²", wide->n);
    const int at_size = tn == 1024;
    fprintf(out, "## The performance issue's targets\n\n"
                 "One thread unless said, every cell occupied, this machine; each value measured in this run (the "
                 "command above) except the instructions per cell update (callgrind's, read from the file the row "
                 "names). The rates are the 1-thread rows of the table below.\n\n"
                 "| case | measured | target | met? |\n|---|---|---|---|\n");
    const struct { int set; const char *name; double target; } rates[] = {
        {ADVECTION, "advection (set 0)", 30},
        {DRAG, "+ drag + gravity (set 1)", 25},
        {KINETIC, "+ collisions, kinetic form, conservative dispersion (set 7)", 12},
        {COLLISIONS, "+ collisions, the paper's form (set 2)", 0},
        {KINETIC_DIFFUSION, "+ diffusion, 3-point stencil (set 8: on set 7, D_B Δt/Δx² = 0.2)", 8},
        {DIFFUSION, "+ diffusion, 3-point stencil, on the paper's form (set 3)", 0},
    };
    for (size_t k = 0; k < sizeof rates / sizeof *rates; ++k) {
        const double rate = t[rates[k].set] > 0 ? cells / t[rates[k].set] / 1e6 : 0;
        if (rates[k].target > 0)
            fprintf(out, "| %s | %.2f M cell-updates/s (%d²) | ≥ %g M | %s |\n", rates[k].name, rate, tn,
                    rates[k].target, met(at_size, rate >= rates[k].target, size_why));
        else
            fprintf(out, "| %s | %.2f M cell-updates/s (%d²) | (none) | |\n", rates[k].name, rate, tn);
    }
    /* the wide diffusion */
    if (wide->n == 0) {
        fprintf(out, "| diffusion, D_B Δt/Δx² = %g (set 9) | did not run: %s | ≥ 1 M on 1024², memory within the "
                     "documented bound | no |\n", wide_diffusion, wide->note);
    } else {
        const double rate = (double)wide->n * wide->n / wide->seconds / 1e6;
        char memory[160];
        if (isnan(wide->bound)) snprintf(memory, sizeof memory, "memory: n/a (no memory_bound scalar)");
        else if (isnan(wide->footprint)) snprintf(memory, sizeof memory, "memory: n/a (no peak resident memory)");
        else
            snprintf(memory, sizeof memory, "peak resident memory %.4g MB vs `memory_bound` %.4g MB",
                     wide->footprint / 1e6, wide->bound / 1e6);
        const int memory_ok = !isnan(wide->bound) && !isnan(wide->footprint) && wide->footprint <= wide->bound;
        /* a larger lattice left out (too slow, too much memory) or refused (memory.limit): 1024²
         * misses the target */
        const char *verdict = wide->note[0] ? "no"
                              : wide->n != 1024 ? met(0, 0, wide_why)
                              : rate < 1 ? "no"
                              : isnan(wide->bound) || isnan(wide->footprint) ? met(0, 0, "no memory_bound scalar")
                                                                             : met(1, memory_ok, "");
        fprintf(out, "| diffusion, D_B Δt/Δx² = %g (set 9: advection and diffusion only) | %.3f M cell-updates/s at %d²%s%s%s; "
                     "%s | ≥ 1 M on 1024², memory within the documented bound | %s |\n",
                wide_diffusion, rate, wide->n, wide->note[0] ? " (" : "", wide->note, wide->note[0] ? ")" : "", memory,
                verdict);
    }
    /* the instructions, from the profile */
    char profile[512] = "docs/performance-profile.md", instructions[512];
    const char *slash = docs ? strrchr(docs, '/') : NULL;
    if (slash) snprintf(profile, sizeof profile, "%.*s/performance-profile.md", (int)(slash - docs), docs);
    else if (docs) snprintf(profile, sizeof profile, "performance-profile.md");
    const int have_profile = read_profile(profile, instructions, sizeof instructions);
    if (instructions[0])
        fprintf(out, "| instructions per cell update, advection | %s (not measured here: from %s, made by "
                     "`bench/profile_step.sh`) | ≤ 300 | %s |\n",
                instructions, profile, met(1, strtod(instructions, NULL) <= 300, ""));
    else
        fprintf(out, "| instructions per cell update, advection | n/a (%s %s; `bench/profile_step.sh` measures it) | "
                     "≤ 300 | n/a |\n", have_profile ? "no advection line in" : "no", profile);
    /* the bytes, counted */
    fprintf(out, "| bytes moved per cell update vs the minimum | %.0f vs %.0f bytes: %.2f× (advection, 2-D, 3 slots, one "
                 "thread; %.0f bytes, %.2f×, with more threads; counted from the state's layout, not measured: see "
                 "Roofline below) | ≤ 1.5× the minimum | %s |\n",
            moved, minimum, moved / minimum, moved_threads, moved_threads / minimum,
            met(1, moved <= 1.5 * minimum, ""));
    /* the speed-up */
    fprintf(out, "| 2 threads at 2048² with collisions (kinetic, set 7) | %.2f× at %d² (median of the ratios of %d "
                 "interleaved pairs) | ≥ 1.9× | %s |\n",
            speedup[0], sn, pairs, met(sn == 2048, speedup[0] >= 1.9, speedup_why));
    fprintf(out, "| 2 threads at 2048², the paper's collisions (set 2) | %.2f× at %d² | (none) | |\n", speedup[1], sn);
    /* the reference experiment */
    fprintf(out, "| reference experiment, one realisation (create, bin, step, read, destroy) | %.2f ms (the library's "
                 "calls, `hs_simulate`, median of %d; %.2f ms when its one small step takes a thread team, "
                 "`threads.serial_below = 0`; the whole example realisation with the host's particle drawing, "
                 "buffers and class fit, `hs_realisation`: %.2f ms) | ≤ 1 ms | %s |\n",
            1e3 * reference, REALISATIONS, 1e3 * ref.with_team, 1e3 * ref.whole, met(1, reference <= 1e-3, ""));
    /* 3-D against 2-D, per quasi-particle piece */
    double piece_ratio[2] = {0, 0}; /* kinetic, paper; 0: not run */
    for (int p = 0; p < 2; ++p) {
        const int set = p ? COLLISIONS : KINETIC;
        const char *name = p ? "3-D, the paper's collisions (set 2)" : "3-D 128³, with collisions (kinetic, set 7)";
        if (pieces[p].n == 0 || !(t[set] > 0)) {
            fprintf(out, "| %s | n/a (not run) | %s | %s |\n", name, p ? "(none)" : "within 25 % of 2-D's", p ? "" : "n/a");
            continue;
        }
        const double ns_2d = 1e9 * t[set] / (occupied[set] * slots_of(set, 2));
        const double ratio = pieces[p].ns / ns_2d;
        piece_ratio[p] = ratio;
        char why[64];
        snprintf(why, sizeof why, "%d³ and %d², not 128³ and 1024²", pieces[p].n, tn);
        fprintf(out, "| %s | %.1f ns per piece at %d³ (%d slots) vs %.1f at %d² (%d slots): %.2f× | %s | %s |\n", name,
                pieces[p].ns, pieces[p].n, slots_of(set, 3), ns_2d, tn, slots_of(set, 2), ratio,
                p ? "(none)" : "within 25 % of 2-D's (at most 1.25×)",
                p ? "" : met(pieces[p].n == 128 && at_size, ratio <= 1.25, why));
    }
    fprintf(out, "\nPieces per step: occupied cells × quasi-particle slots (2D+1 with the conservative dispersion; "
                 "with the paper's dispersion 3, and 5 with its collisions: src/engine/simulation.cpp's slots_for).\n\n");
    /* why the missed ones are missed, from this run's numbers and the profile's */
    const double advection_rate = t[ADVECTION] > 0 ? cells / t[ADVECTION] : 0;
    const double per_update = strtod(instructions, NULL);
    fprintf(out, "### Where the targets are missed, and what would reach them\n\n");
    if (per_update > 0 && advection_rate > 0) {
        const double per_ns = per_update * advection_rate / 1e9;
        const double share = bandwidth > 1 ? moved * advection_rate / bandwidth : 0; /* (--smoke: none measured) */
        fprintf(out, "- **The step's rates** are %s. Advection runs %.0f "
                     "instructions per cell update (the profile: the AVX2 build's count; where the processor has "
                     "AVX-512 the step runs that build, with fewer), so at this run's %.2f M cell-updates/s the core "
                     "retires at most %.1f instructions per ns, while the %.0f bytes counted per update move %.2f GB/s, %.0f %% of the "
                     "triad bandwidth. At that instruction rate 30 M cell-updates/s needs at most %.0f instructions per "
                     "update. The step streams some fifty per-cell arrays: they start at staggered cache-line offsets "
                     "(base/cell_array.hpp), so that one cell's entries do not compete for one L1 set, and an array above "
                     "4 MiB is advised to use 2 MiB pages (docs/memory.md: fewer faults and TLB misses). Stages 2-3 run as "
                     "a batch of up to 32 source "
                     "cells where the drag relaxation time is constant "
                     "(model/kick_batch.hpp, KickBatch: every quasi-particle's kick, drag work and landing in one loop "
                     "the compiler vectorises, built for SSE2, AVX2 and AVX-512 and chosen at run time; jumps of any length "
                     "once a batch finds them), with the kinetic collisions of the same cells before them "
                     "(model/collision_batch.hpp, with the radial function g0 of those cells as one vectorised loop; "
                     "the paper's procedure stays per cell), and the recombination's moments and dispersion as a "
                     "batch of up to 64 cells (model/recombination.hpp, LumpBatch: both dispersions, in 2-D and 3-D). The sums the pieces enter are kept entry by entry in blocks of 64 cells "
                     "(model/piece_sums.hpp): where each quasi-particle slot of a batch lands at one shift (a smooth "
                     "flow, as here), a slot's pieces are added as one vectorised loop per block, and a word of 64 "
                     "reached cells is recombined from its block where it lies, straight into the next state's arrays. On one "
                     "thread a block of the canonical order is recombined as soon as no piece can reach it any more, "
                     "while its sums are still in cache (engine/early_recombination.hpp). A "
                     "batch of consecutive source cells reads the state's arrays where they lie "
                     "(engine/batch_gather.hpp). What is left per update (the profile, by function): the kick loop "
                     "itself, the recombination's loop, the slot sums, and the per-batch bookkeeping (locating the "
                     "cells, the lists of occupied cells). What would reach it: fewer streams (the quasi-particles' "
                     "velocities recomputed from the lump instead of stored), and a kick loop for the slots a scene "
                     "uses rather than one pass per slot.\n",
                bandwidth <= 1   ? "not compared with the memory bandwidth here (a smoke run measures none)"
                : share < 0.5 ? "not bound by memory bandwidth"
                              : "near the memory bandwidth one core reaches here",
                per_update, advection_rate / 1e6, per_ns, moved, moved * advection_rate / 1e9, 100 * share,
                per_ns * 1e9 / 30e6);
    }
    if (t[OFF_NAMED] > 0 && t[ADVECTION] > 0)
        fprintf(out, "- **This machine's speed drifts** within a run: advection at %d², one thread, measured twice "
                     "in this run, took %.4g s/step in its row and %.4g s/step later (the bare run beside set 6): "
                     "%.0f %% apart, with nothing changed. The rates above carry that uncertainty; a target missed "
                     "by less is not told apart from one met.\n",
                tn, t[ADVECTION], t[OFF_NAMED], 100 * fabs(t[ADVECTION] - t[OFF_NAMED]) / fmin(t[ADVECTION], t[OFF_NAMED]));
    if (t[KINETIC_DIFFUSION] > t[KINETIC] && t[KINETIC] > 0) {
        const double stage = t[KINETIC_DIFFUSION] - t[KINETIC];
        const double bytes = 2 * 3 * 13 * sizeof(double); /* two passes: a cell's sums read, written, allocated */
        fprintf(out, "- **Diffusion** (set 8 against set 7): %.3g s a step, %.1f ns per cell update, for two passes "
                     "that each read a cell's sums (13 doubles) and write its new ones (13, and the write's "
                     "allocation read): %.0f bytes per update, %.2f GB/s (%.0f %% of the triad bandwidth). A run of "
                     "cells whose sources are all in the box is merged as one vectorised loop (model/piece_sums.cpp, "
                     "merge_lanes). What would reach it: the x pass fused into the y pass through a buffer of 2R+1 "
                     "rows of sums, which saves one write and one read of the whole array.\n",
                stage, 1e9 * stage / cells, bytes, bytes * cells / stage / 1e9,
                bandwidth > 1 ? 100 * bytes * cells / stage / bandwidth : 0);
    }
    if (moved > 1.5 * minimum)
        fprintf(out, "- **The bytes per update** (%.0f counted against the minimum %.0f on one thread, %.0f with more "
                     "threads): on one thread a block is recombined as soon as no piece can reach it, its sums in a "
                     "window the blocks reuse (engine/early_recombination.hpp); with more threads each band's sums "
                     "span the band, written as pieces land, read when the cells are recombined and then zeroed. What "
                     "would reach it there: the same window per band, its blocks recombined early once the pieces "
                     "filed across the band's ends are in.\n", moved, minimum, moved_threads);
    if (!(sn == 2048 && speedup[0] >= 1.9))
        fprintf(out, "- **Two threads** (both times are in the speed-up section below): one thread recombines each "
                     "block as soon as no piece can reach it, its sums in a window that stays in cache "
                     "(engine/early_recombination.hpp); two threads still recombine each band after a barrier, with "
                     "its sums streaming through memory (%.0f bytes counted per update against %.0f), and they share "
                     "one memory bus. What would reach it: the same window per band, its inner blocks recombined "
                     "early and the blocks at its ends, which the neighbouring bands' pieces reach, after the barrier "
                     "(a table from each 64-cell word to its sums' storage would put every band's window in one small "
                     "array).\n", moved_threads, moved);
    if (piece_ratio[0] > 1.25)
        fprintf(out, "- **3-D per piece** (%.2f× 2-D's with the kinetic collisions, %.2f× with the paper's): both "
                     "dispersions run in the recombination's batch in 3-D as in 2-D (model/recombination.hpp, LumpBatch; "
                     "the conservative one's eigenpairs of Σ by five sweeps of the cyclic Jacobi method, "
                     "model/symmetric_eigen.hpp), but a 3-D piece costs more instructions: its kick and landing have "
                     "three components, its cell's Σ six entries instead of three and its sums 22 doubles instead of 13. "
                     "performance-profile.md's 3-D section gives the instructions per piece of both (callgrind, set 7); "
                     "where the ratio of times here is larger than that ratio, the rest is memory traffic (a 3-D cell's "
                     "state and sums are larger, and its pieces land in three planes of cells). What would reach it: "
                     "fewer instructions per piece in the kick loop, and recombining a plane of cells as soon as no "
                     "piece can reach it any more, so that its sums are still in cache.\n",
                piece_ratio[0], piece_ratio[1]);
    fprintf(out, "- **The reference experiment**'s library calls run about as many instructions as "
                 "performance-profile.md's reference section gives per realisation (binning 28 900 particles, located "
                 "64 at a time and then added one by one into their cells' sums, the paper's collision step of the "
                 "occupied cells, whose kicks and landings go as batches, the fields "
                 "read), plus %.0f minor page faults per realisation (getrusage) at %.2f µs each on this machine (a "
                 "fresh page mapped, written and unmapped, median of 5): %.2f of the %.2f ms. The faults are few "
                 "because a destroyed simulation's arrays are kept for the next one, zeroed again (base/kept_mappings.hpp; "
                 "that zeroing is part of the destroy: the state's arrays are cleared at the cells it lists, the "
                 "others where a resident page holds a nonzero byte), and a field is read at the cells that hold "
                 "something.",
            ref.faults, 1e6 * ref.per_fault, 1e3 * ref.faults * ref.per_fault, 1e3 * reference);
    if (!(reference <= 1e-3))
        fprintf(out, " What would reach 1 ms: binning and the small step with fewer "
                     "instructions (the same per-cell code as the large step, above), and a tiled cell order, so "
                     "that a compact cloud of particles writes fewer pages of each of the state's arrays than the rows "
                     "of the lattice it spans.");
    else
        fprintf(out, " The target is met in this run; the machine's speed varies between runs by more than the "
                     "margin (docs/performance.md's rows move by tens of per cent from one run to the next).");
    fprintf(out, "\n\n");
}

static const char usage[] =
    "usage: step_benchmark [--sizes N,N,N] [--sizes-3d N,N] [--repeats R] [--steps S] [--docs FILE] [--smoke]\n"
    "       step_benchmark --case N,SET,THREADS,OCCUPANCY[,DIM] [--steps S] [--repeats R] [--warm-up W]\n"
    "\n"
    "The step benchmark: the performance issue's target table (measured in this run; the instructions\n"
    "per cell update read from performance-profile.md beside FILE, made by bench/profile_step.sh),\n"
    "then cell updates per second for lattices of N x N cells (default 256,1024,2048), occupancy\n"
    "100 % and 1 %, effect sets 0-8, 1 thread and all cores (median of R repeats, default 5, of S\n"
    "steps, default 5); memory per cell, the wide diffusion (set 9) against the memory_bound scalar,\n"
    "3-D lattices, the roofline, the reference experiment and a particle tracker. Writes the report\n"
    "(Markdown) to FILE, or to stdout without --docs; progress on stderr. To regenerate\n"
    "docs/performance.md, from the repository's root:\n"
    "  step_benchmark --repeats 5 --steps 2 --docs docs/performance.md\n"
    "\n"
    "  --sizes-3d  3-D lattices of N^3 cells (default 64,128, then the largest of which two fit in\n"
    "           40 % of the memory; 0: none)\n"
    "  --smoke  tiny sizes, one repeat, the report on stdout (for CI)\n"
    "  --case   one case, timed once, for a profiler (bench/profile_step.sh): SET\n"
    "           0 advection\n"
    "           1 +drag+gravity\n"
    "           2 +collisions (on 1; the paper's form and dispersion)\n"
    "           3 +diffusion (on 2; D_B dt/dx^2 = 0.2: the 3-point stencil)\n"
    "           4 +drag+gravity+packing\n"
    "           5 +hindered drag+gravity+packing\n"
    "           6 advection, every other effect's parameters named but off\n"
    "           7 +kinetic collisions (on 1; collision.model = kinetic, dispersion = conservative)\n"
    "           8 +diffusion on 7 (D_B dt/dx^2 = 0.2: the 3-point stencil)\n"
    "           9 advection+diffusion only, D_B dt/dx^2 = 10 (the wide stencil, 47 points an axis)\n"
    "           THREADS 0 all cores; OCCUPANCY in (0, 1] (that share of the cells, at random) or in\n"
    "           [-1, 0) (every cell of the lowest -OCCUPANCY of the rows); DIM 2 (default) or 3 (N^3 cells)\n"
    "           (after warm-up steps; with --repeats R, then R more timings of S steps, one line\n"
    "           each, with their minor page faults)\n"
    "  --warm-up W  exactly W warm-up steps before each timing, not until a step takes no page\n"
    "           fault (bench/profile_step.sh: a fixed step count, as the scene changes from step to step)\n"
    "  --realisations R  only the reference experiment, R realisations, for a profiler\n"
    "  --reference  only the reference experiment's row of the target table: the medians of its\n"
    "           realisations, the library's calls and the whole example's, and their page faults\n"
    "  --reference-alone  only the library's calls of those realisations, back to back, with no\n"
    "           whole realisation between them (whose frees change how glibc trims the heap)\n";

int main(int argc, char **argv) {
    int sizes[3] = {256, 1024, 2048}, nsizes = 3, repeats = 5, steps = 5, smoke = 0, repeats_given = 0;
    int sizes_3d[5] = {64, 128, 0, 0, 0};
    const char *docs = NULL, *one_case = NULL;
    int realisations = 0, reference_only = 0;
    program_options o = options_start(argc, argv, "step_benchmark", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--smoke")) smoke = 1;
        else if (!strcmp(arg, "--reference")) reference_only = 1;
        else if (!strcmp(arg, "--reference-alone")) reference_only = 2;
        else if (!strcmp(arg, "--case")) one_case = options_value(&o);
        else if (!strcmp(arg, "--repeats")) repeats = (int)options_long(&o, 1, 16), repeats_given = 1;
        else if (!strcmp(arg, "--warm-up")) fixed_warm_up = (int)options_long(&o, 1, 1000);
        else if (!strcmp(arg, "--steps")) steps = (int)options_long(&o, 1, 1000000);
        else if (!strcmp(arg, "--docs")) docs = options_value(&o);
        else if (!strcmp(arg, "--sizes-3d")) {
            char *list = (char *)options_value(&o), *end = list;
            int count = 0;
            for (; count < 4 && *end;) {
                const long n = strtol(end, &end, 10);
                if (n < 0 || n > 1024 || (*end && *end != ',')) break;
                sizes_3d[count++] = (int)n;
                if (*end) ++end;
            }
            if (count == 0 || *end) options_fail(&o, "--sizes-3d takes 1 to 4 sizes, e.g. 64,128 (0: none), not '%s'", list);
            sizes_3d[count] = 0;
        } else if (!strcmp(arg, "--realisations")) {
            const char *value = options_value(&o);
            char *end = NULL;
            realisations = (int)strtol(value, &end, 10);
            if (realisations < 1 || *end) options_fail(&o, "--realisations takes a count >= 1, not '%s'", value);
        } else if (!strcmp(arg, "--sizes")) {
            char *list = (char *)options_value(&o), *end = list;
            for (nsizes = 0; nsizes < 3 && *end;) {
                const long n = strtol(end, &end, 10);
                if (n < 1 || n > 65536 || (*end && *end != ',')) break;
                sizes[nsizes++] = (int)n;
                if (*end) ++end;
            }
            if (nsizes == 0 || *end) options_fail(&o, "--sizes takes 1 to 3 lattice sizes, e.g. 256,1024, not '%s'", list);
        } else options_unknown(&o);
    }
    if (reference_only) { /* the target table's reference row alone, or its library's calls back to back */
        hs_settings settings = hs_default_settings();
        double library, whole, faults;
        if (!realisation_times(&settings, &library, reference_only == 2 ? NULL : &whole, &faults)) return 1;
        if (reference_only == 2)
            printf("reference experiment, the library's calls back to back (the host's buffers kept): %.3f ms "
                   "(median of %d), %.1f minor page faults per realisation\n",
                   1e3 * library, REALISATIONS, faults);
        else
            printf("reference experiment: the library's calls %.3f ms, the whole realisation %.3f ms (medians of %d), "
                   "%.1f minor page faults in the library's calls per realisation\n",
                   1e3 * library, 1e3 * whole, REALISATIONS, faults);
        return 0;
    }
    if (realisations) { /* the reference experiment alone, for a profiler */
        hs_settings settings = hs_default_settings();
        double t_ref[64];
        const int timed = realisations < 64 ? realisations : 64;
        for (int r = 0; r < realisations; ++r) {
            hs_result result;
            const double t0 = now();
            if (hs_realisation(&settings, 1 + (uint64_t)r, &result) != LPM_OK) return 1;
            if (r < timed) t_ref[r] = now() - t0;
        }
        printf("reference experiment: %.3f ms per realisation (median of %d)\n", 1e3 * median(t_ref, timed), timed);
        return 0;
    }
    if (one_case) {
        int n = 0, set = 0, threads = 1, dim = 2;
        double occupancy = 1;
        const int fields = sscanf(one_case, "%d,%d,%d,%lf,%d", &n, &set, &threads, &occupancy, &dim);
        if (fields < 4 || n < 1 || set < 0 || set >= SETS || (dim != 2 && dim != 3))
            options_fail(&o, "--case takes N,SET,THREADS,OCCUPANCY[,DIM], e.g. 256,2,1,1 or 64,7,1,1,3, not '%s'", one_case);
        lpm_sim *sim = make_lattice(n, set, threads, occupancy, dim);
        int warm_up_steps = 0;
        const double seconds = time_steps(sim, 1, steps, &warm_up_steps);
        /* bench/profile_step.sh reads the steps in all (callgrind counts every lpm_sim_step call) */
        printf("%d^%d %g %%%s %s, threads %d: %.4g s/step (warm-up: %d steps; %d steps in all)\n", n, dim,
               100 * fabs(occupancy), occupancy < 0 ? " (the lowest rows)" : "", set_names[set], threads, seconds,
               warm_up_steps, warm_up_steps + steps);
        /* with --repeats: R more timings of S steps each, one line each, with the minor page
         * faults they took (whether later steps still touch fresh pages) */
        for (int r = 0; repeats_given && r < repeats; ++r) {
            const double f0 = minor_faults(), t0 = now();
            CHECK(lpm_sim_step(sim, steps));
            printf("  repeat %d: %.4g s/step, %.0f minor faults\n", r + 1, (now() - t0) / steps, minor_faults() - f0);
        }
        lpm_sim_destroy(sim);
        return 0;
    }
    if (smoke) { sizes[0] = 64; nsizes = 1; repeats = 1; steps = 2; sizes_3d[0] = 12; sizes_3d[1] = 0; }
    if (repeats > 16) repeats = 16;
    const int cores = 0; /* threads = 0: all cores */
    const double bandwidth = smoke ? 1 : triad_bandwidth();
    /* the detailed tables go to a scratch file first: the target table that opens the report
     * needs every measurement */
    FILE *md = tmpfile();
    if (!md) {
        perror("step_benchmark: tmpfile");
        return 1;
    }
    char command[256];
    int at = snprintf(command, sizeof command, "--repeats %d --steps %d --sizes ", repeats, steps);
    for (int si = 0; si < nsizes && at > 0 && (size_t)at < sizeof command; ++si)
        at += snprintf(command + at, sizeof command - (size_t)at, "%s%d", si ? "," : "", sizes[si]);
    if (at > 0 && (size_t)at < sizeof command)
        at += snprintf(command + at, sizeof command - (size_t)at, " --sizes-3d ");
    for (int si = 0; si < 4 && sizes_3d[si] > 0 && at > 0 && (size_t)at < sizeof command; ++si)
        at += snprintf(command + at, sizeof command - (size_t)at, "%s%d", si ? "," : "", sizes_3d[si]);
    if (sizes_3d[0] == 0 && at > 0 && (size_t)at < sizeof command)
        at += snprintf(command + at, sizeof command - (size_t)at, "0");
    fprintf(md, "## Lattices, effect sets and threads\n\n"
                "Mcell-updates/s counts every cell of the lattice; the last column divides the time by the cells that "
                "hold particles after the timed steps (the cost per occupied cell: flat in occupancy when the step "
                "visits only occupied cells). The sets (their numbers are `--case`'s): 0 advection; 1 +drag+gravity "
                "(Stokes); 2 +collisions on 1 in the paper's form (and its dispersion: 5 quasi-particle slots); 3 "
                "+diffusion on 2, D_B Δt/Δx² = %g (the 3-point stencil); 4 +drag+gravity+packing; 5 +hindered "
                "drag+gravity+packing; 6 advection with every other effect's parameters named but off; 7 +kinetic "
                "collisions on 1 (`collision.model = kinetic`, `dispersion = conservative`: 2D+1 = 5 slots); 8 "
                "+diffusion on 7, D_B Δt/Δx² = %g (the 3-point stencil). Set 9, the wide diffusion, has a section of "
                "its own below.\n\n",
            narrow_diffusion, narrow_diffusion);
    fprintf(md, "| lattice | occupancy | effects | threads | s/step | Mcell-updates/s | speed-up | occupied cells | ns per occupied cell |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    /* the 1-thread time per step and the occupied cells after it, every cell occupied, per size */
    double t_full[3][SETS] = {{0}}, occupied_full[3][SETS] = {{0}};
    for (int si = 0; si < nsizes; ++si) {
        const int n = sizes[si];
        for (int occ = 0; occ < 2; ++occ) {
            const double occupancy = occ ? 0.01 : 1.0;
            double t_set[SETS][2] = {{0}};
            /* each set on 1 thread and on all cores, interleaved; the disabled effects interleaved
             * with a bare advection run of their own; the wide diffusion apart (write_wide) */
            double t_bare = 0;
            for (int set = 0; set < SETS; ++set) {
                if (set == WIDE_DIFFUSION) continue;
                lpm_sim *first = make(n, set == OFF_NAMED ? ADVECTION : set, 1, occupancy);
                lpm_sim *second = make(n, set, set == OFF_NAMED ? 1 : cores, occupancy);
                double t_first = 0, t_second = 0, ratio = 1;
                time_pair(first, second, repeats, steps, &t_first, &t_second, &ratio);
                const double occupied[2] = {occupied_cells(first), occupied_cells(second)};
                lpm_sim_destroy(first);
                lpm_sim_destroy(second);
                if (set == OFF_NAMED) {
                    t_bare = t_first;
                    t_set[set][0] = t_second;
                    t_set[set][1] = 0;
                } else {
                    t_set[set][0] = t_first;
                    t_set[set][1] = t_second;
                }
                for (int th = 0; th < (set == OFF_NAMED ? 1 : 2); ++th) {
                    const double t = t_set[set][th];
                    const double rate = (double)n * n / t; /* lattice cells per second */
                    fprintf(md, "| %d² | %g %% | %s | %s | %.4g | %.1f | | %.0f | %.0f |\n", n, 100 * occupancy,
                            set_names[set], th ? "all" : "1", t, rate / 1e6, occupied[set == OFF_NAMED ? 1 : th],
                            1e9 * t / occupied[set == OFF_NAMED ? 1 : th]);
                    if (th) fprintf(md, "| | | | | | | %.2f× | | |\n", ratio);
                    fprintf(stderr, "%d %g %s %d: %.4g s/step\n", n, occupancy, set_names[set], th, t);
                }
                if (occ == 0 && set != OFF_NAMED) {
                    t_full[si][set] = t_first;
                    occupied_full[si][set] = occupied[0];
                }
                /* advection again, minutes after its own row: the machine's drift (write_targets) */
                if (occ == 0 && set == OFF_NAMED) t_full[si][OFF_NAMED] = t_bare;
            }
            fprintf(md, "| %d² | %g %% | stage costs, 1 thread: drag+gravity %.3g s, collisions %.3g s (kinetic, "
                        "conservative dispersion: %.3g s), diffusion on them %.3g s (on the kinetic: %.3g s), "
                        "packing %.3g s (the hindered closure with packing and its face fluxes, against Stokes "
                        "drag+gravity: %.3g s); disabled effects named (against a bare run interleaved with it): "
                        "%+.1f %% | | | | | | |\n",
                    n, 100 * occupancy, t_set[DRAG][0] - t_set[ADVECTION][0], t_set[COLLISIONS][0] - t_set[DRAG][0],
                    t_set[KINETIC][0] - t_set[DRAG][0], t_set[DIFFUSION][0] - t_set[COLLISIONS][0],
                    t_set[KINETIC_DIFFUSION][0] - t_set[KINETIC][0], t_set[PACKING][0] - t_set[DRAG][0],
                    t_set[HINDERED_PACKING][0] - t_set[DRAG][0], 100 * (t_set[OFF_NAMED][0] / t_bare - 1));
        }
    }
    /* the targets' 2-D size: 1024², else the largest run */
    int ti = 0;
    for (int si = 0; si < nsizes; ++si)
        if (sizes[si] == 1024 || (sizes[ti] != 1024 && sizes[si] > sizes[ti])) ti = si;
    const int tn = sizes[ti];
    /* the speed-up target: 2 threads against 1 at 2048² (else the largest size), every cell,
     * collisions in both forms, more pairs */
    int sn = sizes[0];
    for (int si = 0; si < nsizes; ++si)
        if (sizes[si] == 2048 || (sn != 2048 && sizes[si] > sn)) sn = sizes[si];
    const int speedup_pairs = smoke ? 1 : 9;
    double speedup[2] = {0, 0}; /* kinetic, paper */
    fprintf(md, "\n## Speed-up on 2 threads\n\n%d², every cell occupied (the last row: every cell of the lowest quarter "
                "of the rows, the rest empty), 2 threads against 1: the median of the ratios of %d interleaved pairs of "
                "runs.\n\n| effects | 1 thread, s/step | 2 threads, s/step | speed-up |\n"
                "|---|---|---|---|\n", sn, speedup_pairs);
    for (int p = 0; p < 2; ++p) {
        const int set = p ? COLLISIONS : KINETIC;
        lpm_sim *one = make(sn, set, 1, 1.0), *two = make(sn, set, 2, 1.0);
        double t_one = 0, t_two = 0;
        time_pair(one, two, speedup_pairs, steps, &t_one, &t_two, &speedup[p]);
        lpm_sim_destroy(one);
        lpm_sim_destroy(two);
        fprintf(md, "| %s | %.4g | %.4g | %.2f× |\n", set_names[set], t_one, t_two, speedup[p]);
        fprintf(stderr, "speed-up %d %s, %d pairs: %.3f\n", sn, set_names[set], speedup_pairs, speedup[p]);
    }
    {  /* the particles in one part of the lattice: the bands that hold them are shared out as the
        * threads come free (src/engine/schedule.hpp), not one half of the lattice to each thread */
        lpm_sim *one = make(sn, KINETIC, 1, -0.25), *two = make(sn, KINETIC, 2, -0.25);
        double t_one = 0, t_two = 0, ratio = 0;
        time_pair(one, two, speedup_pairs, steps, &t_one, &t_two, &ratio);
        lpm_sim_destroy(one);
        lpm_sim_destroy(two);
        fprintf(md, "| %s, only the lowest quarter of the rows occupied | %.4g | %.4g | %.2f× |\n", set_names[KINETIC],
                t_one, t_two, ratio);
        fprintf(stderr, "speed-up %d %s, lowest quarter, %d pairs: %.3f\n", sn, set_names[KINETIC], speedup_pairs, ratio);
    }
    /* memory per cell: resident growth from creating a simulation to after a multi-step call
     * (every buffer and the scratch touched), full occupancy */
    if (!smoke) {
        const int n = 1024;
        fprintf(md, "\n## Memory per cell\n\nResident memory added by one simulation of %d² cells, every cell occupied, "
                    "measured from before `lpm_sim_create` to after `lpm_sim_step(sim, 2)` (three state buffers, the "
                    "recombination sums, the diagnostics, the cell lists and, with threads, the pieces filed "
                    "between bands):\n\n| effects | threads | bytes per cell |\n|---|---|---|\n", n);
        const int sets[] = {ADVECTION, COLLISIONS, DIFFUSION, KINETIC, KINETIC_DIFFUSION};
        for (int i = 0; i < 5; ++i)
            for (int th = 0; th < 2; ++th) {
                const double before = resident_bytes();
                lpm_sim *sim = make(n, sets[i], th ? cores : 1, 1.0);
                CHECK(lpm_sim_step(sim, 2));
                const double grown = resident_bytes() - before;
                lpm_sim_destroy(sim);
                fprintf(md, "| %s | %s | %.0f |\n", set_names[sets[i]], th ? "all" : "1", grown / ((double)n * n));
            }
    }
    int first_size = sizes[0]; /* the targets' size: 1024², else the largest run */
    for (int si = 0; si < nsizes; ++si)
        if (sizes[si] == 1024 || (first_size != 1024 && sizes[si] > first_size)) first_size = sizes[si];
    write_first_steps(md, first_size);
    wide_result wide;
    write_wide(md, smoke, repeats, steps, &wide);
    piece_time pieces[2] = {{0, 0}, {0, 0}};
    if (!smoke || sizes_3d[0] > 0) write_3d(md, sizes_3d, repeats, steps, smoke, pieces);
    /* the roofline: bytes per cell update of advection (2-D, 3 quasi-particle slots), counted from
     * the state's layout */
    const traffic advection_bytes = traffic_of(2, slots_of(ADVECTION, 2), tn);
    const double minimum = advection_bytes.minimum, moved = advection_bytes.moved;
    if (!smoke) {
        fprintf(md, "\n## Roofline\n\nPer cell update of advection (2-D, 3 quasi-particle slots), counted from the state's "
                    "layout (src/engine/lump_state.hpp, recombiner.hpp; doubles and longs, each read or write of an "
                    "entry counted once: no write-allocate reads, no cache reuse between cells but in the window "
                    "of sums below; not measured): the "
                    "least any implementation must move is the part of the state a step reads (N, ds, V, q_k, c_k: "
                    "%.0f bytes), the fluid velocity, the next state (%.0f bytes) and the diagnostics it writes: "
                    "**%.0f bytes** (roofline %.1f Mcell-updates/s per core at %.2f GB/s). On one thread this "
                    "implementation also clears the diagnostics of the step before last and reads and writes its cell "
                    "lists: **%.0f bytes** (roofline %.1f Mcell-updates/s), %.2f× the minimum. Its recombination sums "
                    "(%.0f bytes per cell) are not counted there: a block of the canonical order is recombined as soon "
                    "as no piece can reach it any more, and the sums live in a window of %.2f MB at %d² that the "
                    "blocks reuse as the sources advance (engine/early_recombination.hpp; this machine's caches, by "
                    "sysconf: L2 %.2f MB, L3 %.0f MB). With more threads the sums span each band and stream, read "
                    "and written back around the pieces' adds, read and reset by the recombination: %.0f bytes, "
                    "%.2f× the minimum.\n\n",
                advection_bytes.state_read, advection_bytes.state, minimum, bandwidth / minimum / 1e6,
                bandwidth / 1e9, moved, bandwidth / moved / 1e6, moved / minimum, advection_bytes.sums,
                advection_bytes.window / 1e6, tn, (double)sysconf(_SC_LEVEL2_CACHE_SIZE) / 1e6,
                (double)sysconf(_SC_LEVEL3_CACHE_SIZE) / 1e6, advection_bytes.moved_threads,
                advection_bytes.moved_threads / minimum);
        if (t_full[ti][ADVECTION] > 0) {
            const double cells = (double)tn * tn;
            const double rate_a = cells / t_full[ti][ADVECTION], rate_d = cells / t_full[ti][DRAG];
            fprintf(md, "At %d², 100 %%, one thread: advection %.1f Mcell-updates/s = **%.0f %%** of the implementation's "
                        "roofline (%.0f %% of the minimum's); drag+gravity %.1f = **%.0f %%** (%.0f %%); with collisions "
                        "%.1f Mcell-updates/s (kinetic, conservative dispersion; %.1f in the paper's form).\n\n",
                    tn, rate_a / 1e6, 100 * moved * rate_a / bandwidth, 100 * minimum * rate_a / bandwidth, rate_d / 1e6,
                    100 * moved * rate_d / bandwidth, 100 * minimum * rate_d / bandwidth,
                    cells / t_full[ti][KINETIC] / 1e6, cells / t_full[ti][COLLISIONS] / 1e6);
        }
    }
    /* the reference experiment and the tracker */
    hs_settings settings = hs_default_settings();
    reference_cost ref = {0, 0, 0, page_touch_seconds(), 0};
    hs_settings with_team = settings;  /* the same realisations with a thread team on the small step */
    with_team.team = 1;
    double whole_with_team = 0, faults_with_team = 0;
    if (!realisation_times(&settings, &ref.seconds, &ref.whole, &ref.faults) ||
        !realisation_times(&with_team, &ref.with_team, &whole_with_team, &faults_with_team))
        return 1;
    const double reference = ref.seconds;
    double t_track[16];
    for (int r = 0; r < repeats; ++r) t_track[r] = tracker_step_time(28900, 10);
    const double tracked = median(t_track, repeats);
    fprintf(md, "\n## The paper's experiment and a particle tracker\n\n"
                "- The reference scene's one-step experiment, the library's calls (scene and simulation created, "
                "28 900 particles binned, one step with collisions, five fields read, the simulation destroyed; "
                "`hs_simulate` of examples/hindered/experiment.h): **%.2f ms per realisation** (median of %d; "
                "target ≤ 1 ms); the whole example realisation (`hs_realisation`: the host's particles drawn into "
                "fresh buffers and the class fit as well) %.2f ms.\n"
                "- The reference particle tracker (bench/tracker.c) on the same physics (28 900 particles, Stokes drag, "
                "exact exponential update, no collisions): %.3f ms per step = %.3f ms per simulated second at dt = 1 s.\n",
            1e3 * reference, REALISATIONS, 1e3 * ref.whole, 1e3 * tracked, 1e3 * tracked);

    /* the report: the header, the target table, the detailed tables */
    FILE *out = smoke || !docs ? stdout : fopen(docs, "w");
    if (!out) {
        perror(docs);
        return 1;
    }
    char date[64] = "";
    const time_t clock_now = time(NULL);
    strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", gmtime(&clock_now));
    fprintf(out, "# Performance\n\nGenerated by `step_benchmark %s%s%s` (bench/step_benchmark.c) "
                 "on this project's %ld-core machine, %s; do not edit. Medians of %d repeats of %d steps, after "
                 "warm-up steps until one takes no page fault (at most %d; see First steps); the 1-thread and all-core "
                 "runs of a row pair are interleaved repeat by repeat.\n\n",
            command, docs && !smoke ? " --docs " : "", docs && !smoke ? docs : "", sysconf(_SC_NPROCESSORS_ONLN), date,
            repeats, steps, MOST_WARM_UP_STEPS);
    if (!smoke)
        fprintf(out, "Memory bandwidth (STREAM triad, best of 5, one thread): **%.2f GB/s**.\n\n", bandwidth / 1e9);
    write_targets(out, docs, tn, t_full[ti], occupied_full[ti], sn, speedup_pairs, speedup, &wide, pieces,
                  &advection_bytes, ref, bandwidth);
    rewind(md);
    char buffer[8192];
    for (size_t got; (got = fread(buffer, 1, sizeof buffer, md)) > 0;) fwrite(buffer, 1, got, out);
    fclose(md);
    if (out != stdout) {
        if (fclose(out) != 0) {
            perror(docs);
            return 1;
        }
        printf("wrote %s\n", docs);
    } else if (smoke) {
        printf("smoke run done\n");
    }
    return 0;
}
