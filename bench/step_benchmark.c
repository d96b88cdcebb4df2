/* The step benchmark behind docs/performance.md.
 *
 *   step_benchmark [--sizes 256,1024,2048] [--repeats R] [--steps S] [--docs FILE] [--smoke]
 *   step_benchmark --case N,SET,THREADS,OCCUPANCY [--steps S]   (one case, for a profiler;
 *                  SET 0 advection, 1 +drag+gravity, 2 +collisions, 3 +diffusion,
 *                  4 +drag+gravity+packing, 5 +hindered drag+gravity+packing)
 *
 * For each lattice size, occupancy (100 % and 1 %) and effect set ({advection}, {+drag+gravity},
 * {+collisions}, {+diffusion}, {+drag+gravity+packing}, {+hindered drag+gravity+packing}), with 1 thread and with all cores: cell updates per second (median
 * of R repeats of S steps), the stage costs as differences between effect sets, and the cost of
 * effects that are switched off (a scene naming every disabled effect's parameters against the
 * bare scene). In the same run: the machine's memory bandwidth (STREAM triad), the bytes a step
 * must move per cell update and the fraction of that roofline reached; the paper's reference
 * experiment per realisation; and a particle tracker on the same physics. The report goes to FILE,
 * or to stdout without --docs. --smoke: tiny sizes, one repeat, to stdout (for CI). */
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
#include <unistd.h>
#include <time.h>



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

enum { ADVECTION, DRAG, COLLISIONS, DIFFUSION, PACKING, HINDERED_PACKING, OFF_NAMED, SETS };
static const char *set_names[SETS] = {"advection", "+drag+gravity", "+collisions", "+diffusion",
                                      "+drag+gravity+packing", "+hindered drag+gravity+packing",
                                      "advection, others named but off"};

/* An n x n lattice (n x n x n when dim = 3), every side periodic. */
static lpm_sim *make_lattice(int n, int set, int threads, double occupancy, int dim) {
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
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 1e-3));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set_real(scene, "threads", threads));
    const char *sides[] = {"boundary.xlo", "boundary.xhi", "boundary.ylo", "boundary.yhi"};
    for (int s = 0; s < 4; ++s) CHECK(lpm_scene_set(scene, sides[s], "periodic"));
    if (set >= DRAG && set != OFF_NAMED) {
        CHECK(lpm_scene_set(scene, "drag", "stokes"));
        CHECK(lpm_scene_set(scene, "gravity", "on"));
        CHECK(lpm_scene_set_real(scene, dim == 3 ? "gravity.z" : "gravity.y", -0.5));
    }
    if (set == COLLISIONS || set == DIFFUSION) CHECK(lpm_scene_set(scene, "collisions", "on"));
    if (set == PACKING || set == HINDERED_PACKING) CHECK(lpm_scene_set(scene, "packing", "on"));
    if (set == HINDERED_PACKING) CHECK(lpm_scene_set(scene, "drag", "hindered")); /* Kynch's face fluxes */
    if (set == DIFFUSION) {
        CHECK(lpm_scene_set(scene, "diffusion", "on"));
        CHECK(lpm_scene_set_real(scene, "diffusion.coefficient", 0.2 * 1e-4 / 0.01)); /* D dt/dx^2 = 0.2 */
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
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    /* two parcels per occupied cell with different velocities (so sigma > 0 and collisions
     * happen), moving about 0.3 cells per step */
    const size_t cells = dim == 3 ? (size_t)n * n * n : (size_t)n * n;
    size_t occupied = 0;
    double *x = malloc(2 * cells * sizeof *x), *y = malloc(2 * cells * sizeof *y), *z = malloc(2 * cells * sizeof *z);
    double *vx = malloc(2 * cells * sizeof *vx), *vy = malloc(2 * cells * sizeof *vy), *w = malloc(2 * cells * sizeof *w);
    double *vz = malloc(2 * cells * sizeof *vz);
    if (!x || !y || !z || !vx || !vy || !vz || !w) exit(1);
    uint64_t seed = 5;
    for (size_t c = 0; c < cells; ++c) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        if ((double)(seed >> 11) * 0x1.0p-53 >= occupancy) continue;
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
    if (dim == 3) CHECK(lpm_sim_add_parcels(sim, occupied, x, y, z, vx, vy, vz, w));
    else CHECK(lpm_sim_add_parcels(sim, occupied, x, y, NULL, vx, vy, NULL, w));
    free(x); free(y); free(z); free(vx); free(vy); free(vz); free(w);
    return sim;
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

/* Median seconds per step of two simulations, their repeats interleaved (a then b, R times), so
 * that the machine's drifts reach both alike; *ratio is the median of the R ratios a/b of
 * neighbouring repeats (steadier than the ratio of the medians on a shared machine). */
static void time_pair(lpm_sim *a, lpm_sim *b, int repeats, int steps, double *ta, double *tb, double *ratio) {
    double t[2][32], r_ab[32];
    lpm_sim *sims[2] = {a, b};
    for (int k = 0; k < 2; ++k) CHECK(lpm_sim_step(sims[k], 1)); /* warm up */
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
static double time_steps(lpm_sim *sim, int repeats, int steps) {
    double t[16];
    CHECK(lpm_sim_step(sim, 1)); /* warm up: scratch allocated, pages touched */
    for (int r = 0; r < repeats; ++r) {
        const double t0 = now();
        CHECK(lpm_sim_step(sim, steps));
        t[r] = (now() - t0) / steps;
    }
    return median(t, repeats);
}

/* 3-D lattices of n^3 cells, every cell occupied: each effect set on 1 thread and all cores
 * (interleaved), the resident memory each adds per cell, and the largest lattice this machine's
 * memory holds with room to spare (two such simulations, timed side by side, in 40 % of the
 * physical memory at the costliest of the sets timed there), timed for advection, drag+gravity and
 * collisions. */
static void write_3d(FILE *md, const int *sizes, int repeats, int steps, int smoke) {
    const int sets[] = {ADVECTION, DRAG, COLLISIONS, DIFFUSION, PACKING, HINDERED_PACKING};
    const int nsets = sizeof sets / sizeof *sets;
    fprintf(md, "\n## 3-D lattices\n\nn³ cells, every side periodic, every cell occupied (two parcels each), the "
                "same effect sets (gravity along z); 1 thread and all cores interleaved as above. 'bytes per cell': "
                "the resident memory the 1-thread simulation adds from before `lpm_sim_create` to after two "
                "steps, per cell (at small sizes the allocator may reuse memory the run freed before, and read low).\n\n| lattice | effects | threads | s/step | Mcell-updates/s | speed-up | bytes per cell |\n"
                "|---|---|---|---|---|---|---|\n");
    double per_cell_of[8] = {0};
    int largest_measured = 0;
    const double memory = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
    for (int si = 0; si < 4 && sizes[si] > 0; ++si) {
        const int n = sizes[si];
        largest_measured = n > largest_measured ? n : largest_measured;
        for (int k = 0; k < nsets; ++k) {
            /* two simulations side by side: from the bytes per cell measured at a smaller size, a
             * set that would need more than 25 % of the memory is left out (the step's memory is
             * not bounded yet) */
            const double needed = 2 * per_cell_of[k] * (double)n * n * n;
            if (needed > 0.25 * memory) {
                fprintf(md, "| %d³ | %s | | left out: two simulations would need about %.3g GB (%.0f bytes per cell "
                            "at the smaller size), more than 25 %% of the %.3g GB | | | |\n",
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
            lpm_sim_destroy(one);
            lpm_sim_destroy(all);
            per_cell_of[k] = per_cell > per_cell_of[k] ? per_cell : per_cell_of[k];
            const double cells = (double)n * n * n;
            fprintf(md, "| %d³ | %s | 1 | %.4g | %.2f | | %.0f |\n| | | all | %.4g | %.2f | %.2f× | |\n", n,
                    set_names[sets[k]], t1, cells / t1 / 1e6, per_cell, tall, cells / tall / 1e6, ratio);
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
                "the sets that need more memory per cell are not run here) | | | | | |\n", n,
            largest_per_cell * n * n * (double)n / 1e9, largest_per_cell, memory / 1e9);
    for (int k = 0; k < largest_sets; ++k) {
        lpm_sim *one = make_lattice(n, sets[k], 1, 1.0, 3), *all = make_lattice(n, sets[k], 0, 1.0, 3);
        double t1 = 0, tall = 0, ratio = 1;
        time_pair(one, all, repeats, steps, &t1, &tall, &ratio);
        lpm_sim_destroy(one);
        lpm_sim_destroy(all);
        const double cells = (double)n * n * n;
        fprintf(md, "| %d³ | %s | 1 | %.4g | %.2f | | |\n| | | all | %.4g | %.2f | %.2f× | |\n", n, set_names[sets[k]],
                t1, cells / t1 / 1e6, tall, cells / tall / 1e6, ratio);
        fflush(md);
    }
}

static const char usage[] =
    "usage: step_benchmark [--sizes N,N,N] [--sizes-3d N,N] [--repeats R] [--steps S] [--docs FILE] [--smoke]\n"
    "       step_benchmark --case N,SET,THREADS,OCCUPANCY [--steps S]\n"
    "\n"
    "The step benchmark: cell updates per second for lattices of N x N cells (default 256,1024,2048),\n"
    "occupancy 100 % and 1 %, five effect sets, 1 thread and all cores (median of R repeats, default\n"
    "5, of S steps, default 5); memory per cell, the roofline, the reference experiment and a particle\n"
    "tracker. Writes the report (Markdown) to FILE, or to stdout without --docs; progress on stderr.\n"
    "To regenerate docs/performance.md, from the repository's root:\n"
    "  step_benchmark --repeats 5 --steps 2 --docs docs/performance.md\n"
    "\n"
    "  --sizes-3d  3-D lattices of N^3 cells (default 64,128, then the largest of which two fit in\n"
    "           40 % of the memory; 0: none)\n"
    "  --smoke  tiny sizes, one repeat, the report on stdout (for CI)\n"
    "  --case   one case, timed once, for a profiler (bench/profile_step.sh): SET 0 advection,\n"
    "           1 +drag+gravity, 2 +collisions, 3 +diffusion, 4 +drag+gravity+packing,\n"
    "           5 +hindered drag+gravity+packing; THREADS 0 all\n"
    "           cores; OCCUPANCY in (0, 1]\n";

int main(int argc, char **argv) {
    int sizes[3] = {256, 1024, 2048}, nsizes = 3, repeats = 5, steps = 5, smoke = 0;
    int sizes_3d[5] = {64, 128, 0, 0, 0};
    const char *docs = NULL, *one_case = NULL;
    program_options o = options_start(argc, argv, "step_benchmark", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--smoke")) smoke = 1;
        else if (!strcmp(arg, "--case")) one_case = options_value(&o);
        else if (!strcmp(arg, "--repeats")) repeats = (int)options_long(&o, 1, 16);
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
    if (one_case) {
        int n = 0, set = 0, threads = 1;
        double occupancy = 1;
        if (sscanf(one_case, "%d,%d,%d,%lf", &n, &set, &threads, &occupancy) != 4 || n < 1 || set < 0 || set >= SETS)
            options_fail(&o, "--case takes N,SET,THREADS,OCCUPANCY, e.g. 256,2,1,1, not '%s'", one_case);
        lpm_sim *sim = make(n, set, threads, occupancy);
        printf("%d² %g %% %s, threads %d: %.4g s/step\n", n, 100 * occupancy, set_names[set], threads,
               time_steps(sim, 1, steps));
        lpm_sim_destroy(sim);
        return 0;
    }
    if (smoke) { sizes[0] = 64; nsizes = 1; repeats = 1; steps = 2; sizes_3d[0] = 12; sizes_3d[1] = 0; }
    if (repeats > 16) repeats = 16;
    const int cores = 0; /* threads = 0: all cores */
    const double bandwidth = smoke ? 1 : triad_bandwidth();
    FILE *md = smoke || !docs ? stdout : fopen(docs, "w");
    if (!md) {
        perror(docs);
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
    fprintf(md, "# Performance\n\nGenerated by `step_benchmark %s%s%s` (bench/step_benchmark.c) "
                "on this project's 2-core machine; do not edit. Medians of %d repeats of %d steps, after one warm-up step; "
                "the 1-thread and all-core runs of a row pair are interleaved repeat by repeat.\n\n",
            command, md != stdout ? " --docs " : "", md != stdout ? docs : "", repeats, steps);
    if (!smoke)
        fprintf(md, "Memory bandwidth (STREAM triad, best of 5, one thread): **%.2f GB/s**.\n\n", bandwidth / 1e9);
    fprintf(md, "Mcell-updates/s counts every cell of the lattice; the last column divides the time by the cells that "
                "hold particles after the timed steps (the cost per occupied cell: flat in occupancy when the step "
                "visits only occupied cells).\n\n");
    fprintf(md, "| lattice | occupancy | effects | threads | s/step | Mcell-updates/s | speed-up | occupied cells | ns per occupied cell |\n"
                "|---|---|---|---|---|---|---|---|---|\n");
    double advection_1024 = 0, drag_1024 = 0, collisions_1024_1 = 0, speedup_2048 = 0;
    for (int si = 0; si < nsizes; ++si) {
        const int n = sizes[si];
        for (int occ = 0; occ < 2; ++occ) {
            const double occupancy = occ ? 0.01 : 1.0;
            double t_set[SETS][2];
            /* each set on 1 thread and on all cores, interleaved; the disabled effects interleaved
             * with a bare advection run of their own */
            double t_bare = 0;
            for (int set = 0; set < SETS; ++set) {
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
                fflush(md);
                if (n == 1024 && occ == 0 && set == ADVECTION) advection_1024 = t_first;
                if (n == 1024 && occ == 0 && set == DRAG) drag_1024 = t_first;
                if (n == 1024 && occ == 0 && set == COLLISIONS) collisions_1024_1 = t_first;
                if (n == 2048 && occ == 0 && set == COLLISIONS) speedup_2048 = ratio;
            }
            fprintf(md, "| %d² | %g %% | stage costs, 1 thread: drag+gravity %.3g s, collisions %.3g s, diffusion %.3g s, "
                        "packing %.3g s (the hindered closure with packing and its face fluxes, against Stokes drag+gravity: %.3g s); disabled effects named (against a bare run interleaved with it): %+.1f %% | | | | | | |\n",
                    n, 100 * occupancy, t_set[DRAG][0] - t_set[ADVECTION][0], t_set[COLLISIONS][0] - t_set[DRAG][0],
                    t_set[DIFFUSION][0] - t_set[COLLISIONS][0], t_set[PACKING][0] - t_set[DRAG][0],
                    t_set[HINDERED_PACKING][0] - t_set[DRAG][0], 100 * (t_set[OFF_NAMED][0] / t_bare - 1));
        }
    }
    /* the speed-up target, measured once more with more pairs: 2048², every cell, collisions */
    int speedup_pairs = 0;
    for (int si = 0; si < nsizes && !smoke; ++si)
        if (sizes[si] == 2048) {
            speedup_pairs = 9;
            lpm_sim *one = make(2048, COLLISIONS, 1, 1.0), *all = make(2048, COLLISIONS, cores, 1.0);
            double t_one = 0, t_all = 0;
            time_pair(one, all, speedup_pairs, steps, &t_one, &t_all, &speedup_2048);
            lpm_sim_destroy(one);
            lpm_sim_destroy(all);
            fprintf(stderr, "speed-up 2048 collisions, %d pairs: %.3f\n", speedup_pairs, speedup_2048);
        }
    /* memory per cell: resident growth from creating a simulation to after a multi-step call
     * (every buffer and the scratch touched), full occupancy */
    if (!smoke) {
        const int n = 1024;
        fprintf(md, "\n## Memory per cell\n\nResident memory added by one simulation of %d² cells, every cell occupied, "
                    "measured from before `lpm_sim_create` to after `lpm_sim_step(sim, 2)` (three state buffers, the "
                    "recombination sums, the diagnostics, the cell lists and, with threads, the pieces filed "
                    "between bands):\n\n| effects | threads | bytes per cell |\n|---|---|---|\n", n);
        const int sets[] = {ADVECTION, COLLISIONS, DIFFUSION};
        for (int i = 0; i < 3; ++i)
            for (int th = 0; th < 2; ++th) {
                const double before = resident_bytes();
                lpm_sim *sim = make(n, sets[i], th ? cores : 1, 1.0);
                CHECK(lpm_sim_step(sim, 2));
                const double grown = resident_bytes() - before;
                lpm_sim_destroy(sim);
                fprintf(md, "| %s | %s | %.0f |\n", set_names[sets[i]], th ? "all" : "1", grown / ((double)n * n));
                fflush(md);
            }
    }
    if (!smoke || sizes_3d[0] > 0) write_3d(md, sizes_3d, repeats, steps, smoke);
    /* the roofline: bytes per cell update, from the state layout (3 quasi-particle slots, doubles) */
    const double state = 8.0 * (1 + 2 + 2 + 2 + 3 + 3 + 6);      /* N, ds, v-bar, V, Sigma, q_k, c_k */
    const double state_read = 8.0 * (1 + 2 + 2 + 3 + 6);         /* what advancing a cell reads: N, ds, V, q_k, c_k */
    const double minimum = state_read + 8.0 * 2 /* fluid velocity */ + state /* next state */ + 8.0 * 3 /* drag work, force */;
    const double sums = 8.0 * 13;                                 /* one cell's recombination sums */
    const double moved = minimum + 8.0 * 3 /* diagnostics of the step before last cleared */
                         + 4 * sums /* sums: read and written back around the pieces' adds, read and reset by recombination */
                         + 8.0 * 3 /* cell lists: sources, next occupied, diagnostics written */;
    if (!smoke) {
        fprintf(md, "\n## Roofline\n\nPer cell update (3 quasi-particle slots): the least any implementation must move is "
                    "the part of the state a step reads, the fluid velocity, the next state and the diagnostics: "
                    "**%.0f bytes** (roofline %.1f Mcell-updates/s per core at %.2f GB/s). This implementation also "
                    "moves its recombination sums (%.0f bytes per cell, not cache-resident at these sizes: read and "
                    "written back around the pieces' adds, read and reset by the recombination), clears the "
                    "diagnostics of the step before last and reads and writes its cell lists: **%.0f bytes** "
                    "(roofline %.1f Mcell-updates/s).\n\n",
                minimum, bandwidth / minimum / 1e6, bandwidth / 1e9, sums, moved, bandwidth / moved / 1e6);
        if (advection_1024 > 0) {
            const double rate_a = 1024.0 * 1024 / advection_1024, rate_d = 1024.0 * 1024 / drag_1024;
            fprintf(md, "At 1024², 100 %%, one thread: advection %.1f Mcell-updates/s = **%.0f %%** of the implementation's "
                        "roofline (%.0f %% of the minimum's); drag+gravity %.1f = **%.0f %%** (%.0f %%); with collisions "
                        "%.1f Mcell-updates/s (target 10 per core). Speed-up on all cores at 2048² with collisions "
                        "(median of the ratios of %d interleaved pairs of runs): **%.2f×** (target 1.8×).\n\n",
                    rate_a / 1e6, 100 * moved * rate_a / bandwidth, 100 * minimum * rate_a / bandwidth, rate_d / 1e6,
                    100 * moved * rate_d / bandwidth, 100 * minimum * rate_d / bandwidth,
                    1024.0 * 1024 / collisions_1024_1 / 1e6, speedup_pairs ? speedup_pairs : repeats, speedup_2048);
        }
    }
    /* the reference experiment and the tracker */
    hs_settings settings = hs_default_settings();
    double t_ref[16];
    for (int r = 0; r < repeats; ++r) {
        hs_result result;
        const double t0 = now();
        if (hs_realisation(&settings, 1 + (uint64_t)r, &result) != LPM_OK) return 1;
        t_ref[r] = now() - t0;
    }
    const double reference = median(t_ref, repeats);
    double t_track[16];
    for (int r = 0; r < repeats; ++r) t_track[r] = tracker_step_time(28900, 10);
    const double tracked = median(t_track, repeats);
    fprintf(md, "\n## The paper's experiment and a particle tracker\n\n"
                "- The reference scene's whole one-step experiment (scene and simulation created, 28 900 particles "
                "binned, one step with collisions, four fields read, the class fit): **%.1f ms per realisation** "
                "(target 20 ms).\n"
                "- The reference particle tracker (bench/tracker.c) on the same physics (28 900 particles, Stokes drag, "
                "exact exponential update, no collisions): %.3f ms per step = %.3f ms per simulated second at dt = 1 s.\n",
            1e3 * reference, 1e3 * tracked, 1e3 * tracked);
    if (md != stdout) {
        fclose(md);
        printf("wrote %s\n", docs);
    } else if (smoke) {
        printf("smoke run done\n");
    }
    return 0;
}
