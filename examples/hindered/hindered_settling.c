/* The paper's hindered-settling experiment (docs/model.md §7) — the main job.
 *
 * One run: R random realisations (default 50) of the one-step experiment; prints n (mean and
 * standard deviation), C and r; writes DIR/classes.csv (per-class data of every realisation) and
 * DIR/fit.png (log C_D/C'_D against log eps_3D with the fitted line); then the same for the
 * reading the sweep found closest to the paper (fixed below, `closest`), beside the paper's n.
 * --sweep: e in {1, 0.95, 0.9, 0.8, 0.5, 0.1} for every radial function, collision model,
 * reading and class selection (default R = 20), and writes FILE with its plots. */
#include "experiment.h"
#include "options.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char usage[] =
    "usage: hindered_settling [--e E] [--beta B] [--mu M] [--radial g0_a|g0_b|g0_c|g0_h]\n"
    "                         [--model paper|kinetic] [--rate paper|kinetic] [--normal paper|averaged]\n"
    "                         [--drag-work full|drag] [--accounting applied|estimate] [--classes all|covered]\n"
    "                         [--realisations R] [--seed S] [--out DIR] [--no-plot]\n"
    "       hindered_settling --sweep [--realisations R] [--seed S] --docs FILE [--out DIR]\n"
    "The paper's hindered-settling experiment (docs/hindered-settling.md): R realisations (default 50;\n"
    "20 with --sweep) of one step with collisions; prints the fitted n, C and r and writes\n"
    "DIR/classes.csv and DIR/fit.png (DIR: hindered-out); then the same for the reading the sweep\n"
    "found closest to the paper. --sweep runs every reading and writes FILE and its plots into DIR.\n";

static void die(const char *what) {
    fprintf(stderr, "hindered_settling: %s\n", what);
    exit(1);
}

typedef struct summary {
    double n_mean, n_sd, C_mean, r_mean, ratio_max, excess_cells, excess_work;
    int realisations;
} summary;

/* Sums over realisations, turned into a summary by finish(). */
typedef struct tally {
    double sum, sum2, logc, r, ratio_max, excess_cells, excess_work;
    int count;
} tally;

static void add(tally *t, const hs_result *result) {
    t->sum += result->n;
    t->sum2 += result->n * result->n;
    t->logc += log(result->C);
    t->r += result->r;
    t->excess_cells += result->excess_cells;
    t->excess_work += result->excess_work;
    for (int k = 0; k < HS_CLASSES; ++k)
        if (result->members[k] && result->ratio[k] > t->ratio_max) t->ratio_max = result->ratio[k];
    t->count++;
}

static summary finish(const tally *t) {
    const int R = t->count;
    summary out = {t->sum / R, R > 1 ? sqrt(fmax(t->sum2 - t->sum * t->sum / R, 0) / (R - 1)) : 0,
                   exp(t->logc / R), t->r / R, t->ratio_max, t->excess_cells / R, t->excess_work / R, R};
    return out;
}

static int show_progress;

static void progress(const char *label, int done, int total) {
    if (!show_progress) return;
    fprintf(stderr, "\r%-70s %4d/%d", label, done, total);
    if (done == total) fprintf(stderr, "\n");
    fflush(stderr);
}

static void failed(int realisation, lpm_status status) {
    fprintf(stderr, "\nhindered_settling: realisation %d: %s: %s\n", realisation, lpm_status_name(status), lpm_last_error());
    exit(1);
}

/* Per class k over the realisations: the mean of log eps_3D and of log C_D/C'_D. */
typedef struct class_means {
    double x[HS_CLASSES], y[HS_CLASSES];
    int count[HS_CLASSES];
} class_means;

/* R realisations of s (its class selection); per-class rows go to csv and means when not NULL. */
static summary run(const hs_settings *s, int realisations, uint64_t seed, FILE *csv, class_means *means,
                   const char *label) {
    tally t = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < realisations; ++i) {
        hs_result result;
        const lpm_status status = hs_realisation(s, seed + (uint64_t)i, &result);
        if (status != LPM_OK) failed(i, status);
        add(&t, &result);
        for (int k = 0; k < HS_CLASSES; ++k) {
            if (!result.members[k]) continue;
            if (csv)
                fprintf(csv, "%d,%d,%.9g,%.9g,%.9g,%d,%.12g\n", i, k, result.phi_mid[k], result.eps3d[k],
                        log(result.eps3d[k]), result.members[k], result.ratio[k]);
            if (means) {
                means->x[k] += log(result.eps3d[k]);
                means->y[k] += log(result.ratio[k]);
                means->count[k]++;
            }
        }
        progress(label, i + 1, realisations);
    }
    return finish(&t);
}

/* The same realisations fitted over every colliding cell (out[0]) and the covered ones (out[1]). */
static void run_both(const hs_settings *s, int realisations, uint64_t seed, summary out[2], const char *label) {
    tally t[2] = {{0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}};
    for (int i = 0; i < realisations; ++i) {
        hs_result all, covered;
        const lpm_status status = hs_realisation_both(s, seed + (uint64_t)i, &all, &covered);
        if (status != LPM_OK) failed(i, status);
        add(&t[0], &all);
        add(&t[1], &covered);
        progress(label, i + 1, realisations);
    }
    out[0] = finish(&t[0]);
    out[1] = finish(&t[1]);
}

static int have_gnuplot(void) { return system("command -v gnuplot >/dev/null 2>&1") == 0; }

static void make_directory(const char *path) {
    if (mkdir(path, 0755) != 0 && errno != EEXIST) die("cannot create the output directory");
}

static const char *classes_name(int covered) { return covered ? "covered" : "all"; }

/* A reading in words, for titles: "the paper's procedure, rate [3.13], normal [3.19], ..." */
static void describe(const hs_settings *s, char *text, size_t size) {
    if (!strcmp(s->model, "kinetic"))
        snprintf(text, size, "kinetic collision model, drag work of the %s displacement, %s cells", s->drag_work,
                 s->covered ? "covered" : "all colliding");
    else
        snprintf(text, size, "paper's collisions: %s rate, %s normal, %s-displacement drag work, %s work, %s cells",
                 s->rate, s->normal, s->drag_work, s->accounting, s->covered ? "covered" : "all colliding");
}

/* fit.png: every realisation's classes, the mean of each class, and the line of the mean n and C. */
static void plot_fit(const char *dir, const summary *sum, const hs_settings *s, const class_means *means) {
    if (!have_gnuplot()) {
        fprintf(stderr, "hindered_settling: gnuplot not found, no plot (apt-get install gnuplot-nox)\n");
        return;
    }
    char script[1024], command[1200], words[256], radial[32];
    describe(s, words, sizeof words);
    size_t r = 0;  /* the radial function's name with its '_' escaped for gnuplot's enhanced text */
    for (const char *c = s->radial; *c && r + 3 < sizeof radial; ++c) {
        if (*c == '_') radial[r++] = '\\', radial[r++] = '\\';
        radial[r++] = *c;
    }
    radial[r] = '\0';
    snprintf(script, sizeof script, "%s/class-means.csv", dir);
    FILE *mean_file = fopen(script, "w");
    if (!mean_file) die("cannot write class-means.csv");
    fprintf(mean_file, "class,mean_log_eps3d,mean_log_ratio,realisations\n");
    for (int k = 0; k < HS_CLASSES; ++k)
        if (means->count[k])
            fprintf(mean_file, "%d,%.9g,%.9g,%d\n", k, means->x[k] / means->count[k], means->y[k] / means->count[k],
                    means->count[k]);
    fclose(mean_file);
    snprintf(script, sizeof script, "%s/fit.gp", dir);
    FILE *gp = fopen(script, "w");
    if (!gp) die("cannot write the plot script");
    fprintf(gp,
            "set terminal pngcairo size 1000,640 font ',10'\nset output '%s/fit.png'\nset datafile separator ','\n"
            "set xlabel 'log {/Symbol e}_{3D}  (voidage [4.7]; denser cells to the left)'\n"
            "set ylabel 'log C_D / C_D^{/Symbol \\242}  (drag increase by collisions [4.6])'\nset key top right box opaque\n"
            "set title \"Drag increase against voidage in one step, restitution e = %g, {/Symbol b} = %g, {/Symbol m}_c = %g, %s\\n%s\"\n"
            "set label 1 'the fit [4.9] is a straight line in these axes; where the class means bend, n depends on the range fitted' "
            "at graph 0.02, graph 0.05 font ',9'\n"
            "plot '%s/classes.csv' skip 1 using 5:(log($7)) with points pt 7 ps 0.35 lc rgb '#9bb7d4' title 'classes of each of %d realisations', \\\n"
            "     '%s/class-means.csv' skip 1 using 2:3 with linespoints pt 5 ps 0.9 lw 1.5 lc rgb '#20508a' title 'mean of each class', \\\n"
            "     log(%.12g) - %.12g * x with lines lw 2 lc rgb '#c03020' title sprintf('fit: n = %.3f, C = %.3f (means over realisations)')\n",
            dir, s->restitution, s->tangential_restitution, s->friction, radial, words, dir,
            sum->realisations, dir, sum->C_mean, sum->n_mean, sum->n_mean, sum->C_mean);
    fclose(gp);
    snprintf(command, sizeof command, "gnuplot '%s'", script);
    if (system(command) != 0) fprintf(stderr, "hindered_settling: gnuplot failed\n");
}
static const double sweep_e[] = {1.0, 0.95, 0.9, 0.8, 0.5, 0.1};
#define SWEEP_E (int)(sizeof sweep_e / sizeof *sweep_e)
#define E08 3 /* sweep_e[E08] = 0.8, the paper's converged case */
static const char *radials[] = {"g0_a", "g0_b", "g0_c", "g0_h"};
typedef struct reading { const char *model, *rate, *normal, *drag_work, *accounting; } reading;
/* every reading where it means something: `estimate` counts the paper's pairs, so not with `kinetic` */
static const reading readings[] = {
    {"paper", "paper", "paper", "full", "applied"},      {"paper", "paper", "paper", "drag", "applied"},
    {"paper", "paper", "averaged", "full", "applied"},   {"paper", "paper", "averaged", "drag", "applied"},
    {"paper", "kinetic", "paper", "full", "applied"},    {"paper", "kinetic", "paper", "drag", "applied"},
    {"paper", "kinetic", "averaged", "full", "applied"}, {"paper", "kinetic", "averaged", "drag", "applied"},
    {"kinetic", "-", "-", "full", "applied"},            {"kinetic", "-", "-", "drag", "applied"},
    {"paper", "paper", "paper", "full", "estimate"},     {"paper", "paper", "paper", "drag", "estimate"},
    {"paper", "paper", "averaged", "full", "estimate"},  {"paper", "paper", "averaged", "drag", "estimate"},
    {"paper", "kinetic", "paper", "full", "estimate"},   {"paper", "kinetic", "paper", "drag", "estimate"},
    {"paper", "kinetic", "averaged", "full", "estimate"}, {"paper", "kinetic", "averaged", "drag", "estimate"}};
#define READINGS (int)(sizeof readings / sizeof *readings)

/* The reading the sweep (20 realisations, docs/hindered-settling.md) found closest to the paper's
 * n = 4.7 at e = 0.8, fixed here by name: the main job runs it beside the default. */
static const hs_settings closest = {0.8, 0.1, 0.1, "g0_h", "paper", "kinetic", "paper", "full", "estimate", 1, 0};

static hs_settings settings_of(int g, int k, double e, int covered) {
    hs_settings s = hs_default_settings();
    s.restitution = e;
    s.radial = radials[g];
    s.model = readings[k].model;
    if (strcmp(readings[k].rate, "-")) s.rate = readings[k].rate;
    if (strcmp(readings[k].normal, "-")) s.normal = readings[k].normal;
    s.drag_work = readings[k].drag_work;
    s.accounting = readings[k].accounting;
    s.covered = covered;
    return s;
}

/* How far n is from the paper: from 4.7 at e = 0.8, else from its range 3.0-6.5 (0 inside). */
static double miss(double n, int e_index) {
    if (e_index == E08) return fabs(n - 4.7);
    return n < 3.0 ? 3.0 - n : n > 6.5 ? n - 6.5 : 0.0;
}

static void plot_sweep(const char *dir, int g, int covered, summary table[][READINGS][SWEEP_E][2], int realisations) {
    char path[1024], script[1024], command[1200], image[1024];
    snprintf(path, sizeof path, "%s/n-vs-e-%s-%s.dat", dir, radials[g], classes_name(covered));
    FILE *data = fopen(path, "w");
    if (!data) die("cannot write plot data");
    for (int k = 0; k < READINGS; ++k) {
        fprintf(data, "# %s %s %s %s %s\n", readings[k].model, readings[k].rate, readings[k].normal,
                readings[k].drag_work, readings[k].accounting);
        for (int i = 0; i < SWEEP_E; ++i)
            fprintf(data, "%g %.6g %.6g\n", sweep_e[i], table[g][k][i][covered].n_mean, table[g][k][i][covered].n_sd);
        fprintf(data, "\n\n");
    }
    fclose(data);
    snprintf(script, sizeof script, "%s/n-vs-e-%s-%s.gp", dir, radials[g], classes_name(covered));
    snprintf(image, sizeof image, "%s/hindered-n-vs-e-%s-%s.png", dir, radials[g], classes_name(covered));
    FILE *gp = fopen(script, "w");
    if (!gp) die("cannot write plot script");
    fprintf(gp, "set terminal pngcairo size 1000,760 font ',10'\nset output '%s'\nset xlabel 'restitution e'\n"
                "set ylabel 'fitted exponent n (mean, bars: sd over %d realisations)'\n"
                "set key below maxcols 3 font ',8' samplen 2 spacing 0.9\nset grid\nset logscale y\n"
                "set title \"Fitted hindered-settling exponent n against restitution, radial function %s,\\n"
                "classes over %s; solid: work applied, dashed: the paper's uncapped estimate\" noenhanced\n"
                "set xrange [0:1.05]\nset yrange [0.01:100]\n"
                "set object 1 rect from 0.1,3.0 to 1.0,6.5 fc rgb '#e6e6e6' fs solid behind\n"
                "set label 1 \"the paper's range of n\" at 0.12,5.6 font ',9'\n"
                "plot ", image, realisations, radials[g], covered ? "the entirely covered cells" : "every colliding cell");
    static const char *colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                                    "#7f7f7f", "#17becf", "#bcbd22"};
    for (int k = 0; k < READINGS; ++k)
        fprintf(gp, "'%s' index %d using 1:($2 > 0 ? $2 : 1/0):3 with yerrorlines lc rgb '%s' dt %d pt 7 ps 0.5 "
                    "title \"%s%s%s%s, A6 %s%s\" noenhanced, ",
                path, k, colours[k % 10], strcmp(readings[k].accounting, "estimate") ? 1 : 2,
                strcmp(readings[k].model, "kinetic") ? "paper's procedure: A2 " : "kinetic model",
                strcmp(readings[k].rate, "-") ? readings[k].rate : "",
                strcmp(readings[k].normal, "-") ? ", A5 " : "", strcmp(readings[k].normal, "-") ? readings[k].normal : "",
                readings[k].drag_work, strcmp(readings[k].accounting, "estimate") ? "" : ", estimate");
    fprintf(gp, "'-' using 1:2 with points pt 3 ps 2.5 lw 2 lc rgb 'black' title 'the paper, e = 0.8: n = 4.7'\n0.8 4.7\ne\n");
    fclose(gp);
    snprintf(command, sizeof command, "gnuplot '%s' 2>/dev/null", script);
    if (system(command) != 0) fprintf(stderr, "hindered_settling: gnuplot failed for %s\n", image);
}
static void table_rows(FILE *md, int g, int covered, summary table[][READINGS][SWEEP_E][2]) {
    fprintf(md, "| model | rate (A2) | normal (A5) | drag work (A6) | W_c |");
    for (int i = 0; i < SWEEP_E; ++i) fprintf(md, " e = %g |", sweep_e[i]);
    fprintf(md, " C at e = 0.8 | r at e = 0.8 |\n|---|---|---|---|---|");
    for (int i = 0; i < SWEEP_E + 2; ++i) fprintf(md, "---|");
    fprintf(md, "\n");
    for (int k = 0; k < READINGS; ++k) {
        fprintf(md, "| %s | %s | %s | %s | %s |", readings[k].model, readings[k].rate, readings[k].normal,
                readings[k].drag_work, readings[k].accounting);
        for (int i = 0; i < SWEEP_E; ++i)
            fprintf(md, " %.3f +- %.3f |", table[g][k][i][covered].n_mean, table[g][k][i][covered].n_sd);
        fprintf(md, " %.3g | %.3f |\n", table[g][k][E08][covered].C_mean, table[g][k][E08][covered].r_mean);
    }
    fprintf(md, "\n");
}

static void sweep(int realisations, uint64_t seed, const char *docs, const char *dir) {
    static summary table[4][READINGS][SWEEP_E][2];
    make_directory(dir);
    const int total = 4 * READINGS * SWEEP_E;
    int done = 0;
    for (int g = 0; g < 4; ++g)
        for (int k = 0; k < READINGS; ++k)
            for (int i = 0; i < SWEEP_E; ++i) {
                const hs_settings s = settings_of(g, k, sweep_e[i], 0);
                char label[160];
                snprintf(label, sizeof label, "sweep %d/%d: %s %s/%s/%s/%s/%s e=%g", ++done, total, s.radial, s.model,
                         readings[k].rate, readings[k].normal, s.drag_work, s.accounting, s.restitution);
                run_both(&s, realisations, seed, table[g][k][i], label);
            }
    const int plots = have_gnuplot();
    for (int g = 0; g < 4 && plots; ++g)
        for (int covered = 0; covered < 2; ++covered) plot_sweep(dir, g, covered, table, realisations);
    FILE *md = fopen(docs, "w");
    if (!md) die("cannot write the docs file");
    /* images are linked relative to the document's folder */
    const char *slash = strrchr(docs, '/');
    const size_t docs_dir = slash ? (size_t)(slash - docs + 1) : 0;
    const char *link = strncmp(dir, docs, docs_dir) == 0 ? dir + docs_dir : dir;
    fprintf(md, "# The hindered-settling experiment\n\n");
    fprintf(md, "Generated by `hindered_settling --sweep --realisations %d --seed %llu --docs %s --out %s` "
                "(examples/hindered/); do not edit by hand.\n\n", realisations, (unsigned long long)seed, docs, dir);
    fprintf(md, "The paper's reference scene (docs/model.md §7): 28 900 particles (d = 4 mm, rho_p = 2630 kg/m^3) "
                "uniform in [1, 2]^2 m on 151 x 151 cells over 5 m, v0 = 0.1 m/s at angles uniform in "
                "[-pi/3, pi/3], tau_p = 2.34 s, dt = 1 s, `euler`, lump drag basis, no gravity, u = 0, "
                "beta = mu_c = 0.1; one step with collisions. In every cell with N_c > 0 and W != 0, "
                "C_D/C'_D = 1 + |W_c|/|W|, averaged over 15 classes of phi; fit "
                "log(C_D/C'_D) = log C - n log eps_3D. Each entry is the mean n +- the standard deviation "
                "over %d realisations (seeds %llu...%llu); C is the geometric mean, r the mean.\n\n",
            realisations, (unsigned long long)seed, (unsigned long long)(seed + realisations - 1));
    fprintf(md, "Readings: `collision.rate` (A2: `paper` [3.13] or 2-D Enskog `kinetic`), `collision.normal` "
                "(A5: `paper` [3.19] or energy-`averaged`), `drag_work.displacement` (A6: `full` or `drag`), "
                "`collision_work.accounting` (W_c `applied`: the energy the step removed; `estimate`: "
                "(N_c/2) x one pair's loss with N_c as the rate predicts, not capped at N, the state unchanged); "
                "the `kinetic` collision model (docs/model.md §4.2) has no rate, normal or estimate. Classes "
                "(`--classes`): `all` over every colliding cell, edge cells included (docs/model.md §7); "
                "`covered` over the cells that the particle square [1, 2]^2 covers entirely, which is the "
                "range the paper quotes, phi = 0.21-0.58 (partly covered edge cells reach phi = 0). Both "
                "fits come from the same realisations.\n\n");
    double largest_ratio[2] = {0, 0};
    for (int g = 0; g < 4; ++g) {
        fprintf(md, "## Radial function `%s`\n\n", radials[g]);
        for (int covered = 0; covered < 2; ++covered) {
            fprintf(md, "### Classes over %s\n\n", covered ? "the covered cells" : "every colliding cell");
            if (plots)
                fprintf(md, "![n against e, %s, classes %s](%s/hindered-n-vs-e-%s-%s.png)\n\n", radials[g],
                        classes_name(covered), link, radials[g], classes_name(covered));
            table_rows(md, g, covered, table);
            for (int k = 0; k < READINGS; ++k)
                for (int i = 0; i < SWEEP_E; ++i) {
                    const int drag = !strcmp(readings[k].drag_work, "drag");
                    if (!strcmp(readings[k].accounting, "applied") && table[g][k][i][covered].ratio_max > largest_ratio[drag])
                        largest_ratio[drag] = table[g][k][i][covered].ratio_max;
                }
        }
    }
    /* the closest combination at each e: radial function, reading and classes */
    fprintf(md, "## The combination closest to the paper\n\n");
    fprintf(md, "The paper reports n converging to about 4.7 for e = 0.8 and, over e from 0.1 to 1 and its radial "
                "functions, n between about 3.0 and 6.5, rising as e falls. Distance: |n - 4.7| at e = 0.8; "
                "elsewhere the distance from the range 3.0-6.5 (0 inside it; then the one nearest 4.7). Over "
                "every radial function, reading and class selection above whose mean n is known to +-0.5 (its "
                "standard error sd/sqrt(R) below 0.25); noisier ones are left out. The scatter is largest "
                "for `estimate` with classes over the covered cells: where random placement overpacks a cell "
                "(phi near Phi), g0 reaches its clamp (g0_a: 3e6), the rate predicts a huge N_c and that one "
                "cell's booked W_c dominates its class; `g0_h` diverges only at phi = 1 and scatters least.\n\n");
    fprintf(md, "| e | closest combination | n | the paper | how far | colliding cells whose W_c exceeds their "
                "energy | share of the booked W_c beyond the cells' energy |\n|---|---|---|---|---|---|---|\n");
    int best_at_08[3] = {0, 0, 0};
    for (int i = 0; i < SWEEP_E; ++i) {
        double best = INFINITY, best_tie = INFINITY;
        int bg = 0, bk = 0, bc = 0;
        for (int g = 0; g < 4; ++g)
            for (int k = 0; k < READINGS; ++k)
                for (int c = 0; c < 2; ++c) {
                    const summary *t = &table[g][k][i][c];
                    const double n = t->n_mean, d = miss(n, i), tie = fabs(n - 4.7);
                    if (t->n_sd / sqrt(t->realisations) >= 0.25) continue;  /* a mean known to +-0.5 (2 se) */
                    if (d < best || (d == best && tie < best_tie)) { best = d; best_tie = tie; bg = g; bk = k; bc = c; }
                }
        const summary *b = &table[bg][bk][i][bc];
        fprintf(md, "| %g | `%s`, %s / %s / %s / %s, %s, classes %s | %.3f +- %.3f | %s | %.2f | %.2f %% | %.2f %% |\n",
                sweep_e[i], radials[bg], readings[bk].model, readings[bk].rate, readings[bk].normal,
                readings[bk].drag_work, readings[bk].accounting, classes_name(bc), b->n_mean, b->n_sd,
                i == E08 ? "4.7" : "3.0-6.5", best, 100 * b->excess_cells, 100 * b->excess_work);
        if (i == E08) { best_at_08[0] = bg; best_at_08[1] = bk; best_at_08[2] = bc; }
    }
    const reading *r08 = &readings[best_at_08[1]];
    const int fixed_matches = !strcmp(closest.radial, radials[best_at_08[0]]) && !strcmp(closest.model, r08->model) &&
                              (!strcmp(r08->rate, "-") || !strcmp(closest.rate, r08->rate)) &&
                              (!strcmp(r08->normal, "-") || !strcmp(closest.normal, r08->normal)) &&
                              !strcmp(closest.drag_work, r08->drag_work) && !strcmp(closest.accounting, r08->accounting) &&
                              closest.covered == best_at_08[2];
    fprintf(md, "\nThe main job (`bash scripts/demo.sh`) runs, after the paper's default reading, the combination "
                "fixed by name in examples/hindered/hindered_settling.c: `%s`, %s / %s / %s / %s, %s, classes %s; "
                "%s.\n\n", closest.radial, closest.model, closest.rate, closest.normal, closest.drag_work,
            closest.accounting, classes_name(closest.covered),
            fixed_matches ? "it is the sweep's closest at e = 0.8 above"
                          : "NOTE: this sweep found another combination closest at e = 0.8 (above): the fixed one "
                            "is from an earlier sweep");
    fprintf(md, "Why the closest combinations are bookkeeping, not physics: with `estimate` the work booked in a "
                "dense cell is what (N_c/2) pairs would lose with N_c as the rate predicts, several times the N "
                "particles the cell has; the last two columns say how many of the colliding cells are booked more "
                "energy than they hold (the field `collision_work_excess` > 0) and what share of all the colliding "
                "cells' booked |W_c| lies beyond the energy the cells held (both are 0 under `applied`). The state itself is updated with N_c "
                "capped at N, so the particles lose no more than under `applied`.\n\n");
    const double tau = 2.34, dt = 1.0;
    fprintf(md, "## Why no energy-consistent reading reaches n = 4.7\n\n");
    fprintf(md, "With W_c `applied`, the largest class average of C_D/C'_D anywhere in the sweep is %.4f under `full` "
                "and %.4f under `drag`. The energy available to collisions bounds the ratio. A cell's collisions can "
                "at most remove the kinetic energy of its particles, 1/2 m_p N |V|^2, while the drag work of the step "
                "is |W| = (m_p N / tau_p) |V|^2 dt (1 - dt/(2 tau_p)) under `full` and (m_p N / tau_p^2) |V|^2 dt^2 / 2 "
                "under `drag`. So C_D/C'_D <= 1 + tau_p / (2 dt (1 - dt/(2 tau_p))) = %.3f under `full` and "
                "<= 1 + tau_p^2/dt^2 = %.3f under `drag` in every cell, whatever e, the radial function or "
                "the rate. A fit with n = 4.7 over the classes' range of eps_3D (about 0.97 down to 0.6) "
                "needs the ratio to grow by (0.97/0.6)^4.7 = %.1f times from the dilute to the dense class; "
                "the bound allows at most a factor %.2f (`full`) or %.2f (`drag`) even if the dilute class "
                "had no collisions at all. In practice far less of the energy is lost in one step: collisions "
                "only remove energy of relative motion (the paper's procedure puts only the pair c1, c2, of "
                "relative speed about 2 sigma, into collision, and only N_c of the N particles), and at "
                "e = 1 only friction (mu_c = 0.1) dissipates, so n is smallest there. The `estimate` "
                "accounting is not bounded this way: that is how it gets closer.\n\n",
            largest_ratio[0], largest_ratio[1], 1 + tau / (2 * dt * (1 - dt / (2 * tau))), 1 + tau * tau / (dt * dt),
            pow(0.97 / 0.6, 4.7), 1 + tau / (2 * dt * (1 - dt / (2 * tau))), 1 + tau * tau / (dt * dt));
    fprintf(md, "- `collision.rate = kinetic` gives N_c of 2-D Enskog, which in this scene exceeds N in most "
                "cells: the cap N_c = N (A3) then makes every cell collide fully, whatever phi, and the "
                "dependence on phi (hence n) almost vanishes.\n"
                "- `collision.normal = averaged` removes exactly the mean Walton loss of each pair instead of "
                "the loss at the one normal [3.19] gives; the results change little.\n"
                "- `drag_work.displacement = drag` counts only the force-driven part of the displacement, a "
                "much smaller |W|, so the same collision loss gives a larger ratio and a larger n.\n"
                "- The `kinetic` model cools the whole spread of each cell at the Enskog rate (docs/model.md §4.2); "
                "its rate and normal readings do not apply, so those rows repeat.\n"
                "- n against e (classes over every colliding cell):");
    for (int k = 0; k < READINGS; ++k) {
        int rising = 0;
        for (int g = 0; g < 4; ++g) rising += table[g][k][SWEEP_E - 1][0].n_mean > table[g][k][0][0].n_mean;
        fprintf(md, "%s `%s/%s/%s/%s/%s` %s", k ? ";" : "", readings[k].model, readings[k].rate, readings[k].normal,
                readings[k].drag_work, readings[k].accounting,
                rising == 4 ? "rises as e falls" : rising == 0 ? "falls as e falls" : "changes direction with g0");
    }
    fprintf(md, ". Under the paper's procedure more energy is lost per collision as e falls, so the dense "
                "classes gain more than the dilute ones and n rises (as in the paper's figures). Under the "
                "kinetic form the dense cells already lose nearly all their granular energy in the step "
                "(zeta dt >> 1 there); lowering e brings the dilute cells towards that saturation too, "
                "which flattens the ratio across phi and lowers n.\n");
    fclose(md);
    printf("wrote %s\n", docs);
}

static const char *choose(const char *value, const char *option, const char *a, const char *b, const char *c,
                          const char *d) {
    const char *allowed[] = {a, b, c, d};
    for (int i = 0; i < 4; ++i)
        if (allowed[i] && !strcmp(value, allowed[i])) return allowed[i];
    fprintf(stderr, "hindered_settling: %s takes %s%s%s%s%s%s%s, not '%s'\n%s", option, a, b ? ", " : "", b ? b : "",
            c ? ", " : "", c ? c : "", d ? ", " : "", d ? d : "", value, usage);
    exit(2);
}

/* One run of R realisations: the summary printed, classes.csv and fit.png into dir when asked. */
static summary report(const hs_settings *s, int realisations, uint64_t seed, const char *dir, int plot) {
    char path[1024];
    snprintf(path, sizeof path, "%s/classes.csv", dir);
    FILE *csv = dir ? fopen(path, "w") : NULL;
    if (dir && !csv) die("cannot write classes.csv");
    if (csv) fprintf(csv, "realisation,class,phi_mid,eps3d,log_eps3d,cells,ratio\n");
    class_means means;
    memset(&means, 0, sizeof means);
    const summary sum = run(s, realisations, seed, csv, &means, "realisations");
    if (csv) fclose(csv);
    if (plot && dir) plot_fit(dir, &sum, s, &means);
    return sum;
}

int main(int argc, char **argv) {
    hs_settings s = hs_default_settings();
    int realisations = -1, do_sweep = 0, plot = 1;
    uint64_t seed = 1;
    const char *dir = "hindered-out", *docs = NULL;
    for (int a = 1; a < argc; ++a) {
        const char *arg = argv[a], *value = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(arg, "--help") || !strcmp(arg, "-h")) {
            fputs(usage, stdout);
            puts("hindered_settling --list-parameters lists every scene parameter the library knows.");
            return 0;
        }
        if (!strcmp(arg, "--list-parameters")) { options_list_parameters(stdout); return 0; }
        if (!strcmp(arg, "--sweep")) { do_sweep = 1; continue; }
        if (!strcmp(arg, "--no-plot")) { plot = 0; continue; }
        const char *options[] = {"--e", "--beta", "--mu", "--radial", "--model", "--rate", "--normal", "--drag-work",
                                 "--accounting", "--classes", "--realisations", "--seed", "--out", "--docs"};
        int known = 0;
        for (size_t o = 0; o < sizeof options / sizeof *options; ++o) known |= !strcmp(arg, options[o]);
        if (!known) { fprintf(stderr, "hindered_settling: unknown option %s\n%s", arg, usage); return 2; }
        if (!value) { fprintf(stderr, "hindered_settling: %s needs a value\n%s", arg, usage); return 2; }
        ++a;
        if (!strcmp(arg, "--e")) s.restitution = atof(value);
        else if (!strcmp(arg, "--beta")) s.tangential_restitution = atof(value);
        else if (!strcmp(arg, "--mu")) s.friction = atof(value);
        else if (!strcmp(arg, "--radial")) s.radial = choose(value, arg, "g0_a", "g0_b", "g0_c", "g0_h");
        else if (!strcmp(arg, "--model")) s.model = choose(value, arg, "paper", "kinetic", NULL, NULL);
        else if (!strcmp(arg, "--rate")) s.rate = choose(value, arg, "paper", "kinetic", NULL, NULL);
        else if (!strcmp(arg, "--normal")) s.normal = choose(value, arg, "paper", "averaged", NULL, NULL);
        else if (!strcmp(arg, "--drag-work")) s.drag_work = choose(value, arg, "full", "drag", NULL, NULL);
        else if (!strcmp(arg, "--accounting")) s.accounting = choose(value, arg, "applied", "estimate", NULL, NULL);
        else if (!strcmp(arg, "--classes")) s.covered = !strcmp(choose(value, arg, "all", "covered", NULL, NULL), "covered");
        else if (!strcmp(arg, "--realisations")) realisations = atoi(value);
        else if (!strcmp(arg, "--seed")) seed = strtoull(value, NULL, 10);
        else if (!strcmp(arg, "--out")) dir = value;
        else docs = value;
    }
    show_progress = isatty(STDERR_FILENO);
    if (realisations < 0) realisations = do_sweep ? 20 : 50;
    if (realisations < 1) die("--realisations must be >= 1");
    if (do_sweep) {
        if (!docs) { fprintf(stderr, "hindered_settling: --sweep needs --docs FILE\n%s", usage); return 2; }
        sweep(realisations, seed, docs, dir);
        return 0;
    }
    make_directory(dir);
    printf("lumped %s: the paper's hindered-settling experiment (docs/model.md §7)\n", lpm_version_string());
    printf("e = %g, beta = %g, mu_c = %g, radial %s, model %s, rate %s, normal %s, drag work %s, W_c %s, classes %s\n",
           s.restitution, s.tangential_restitution, s.friction, s.radial, s.model, s.rate, s.normal, s.drag_work,
           s.accounting, classes_name(s.covered));
    const summary sum = report(&s, realisations, seed, dir, plot);
    printf("%d realisations (seeds %llu..%llu):\n", realisations, (unsigned long long)seed,
           (unsigned long long)(seed + realisations - 1));
    printf("  n = %.4f +- %.4f (standard deviation; standard error %.4f)\n", sum.n_mean, sum.n_sd,
           sum.n_sd / sqrt(realisations));
    printf("  C = %.4f (geometric mean), r = %.4f (mean)\n", sum.C_mean, sum.r_mean);
    printf("  largest class C_D/C'_D: %.4f\n", sum.ratio_max);
    printf("the paper: n about 4.7 for e = 0.8, beta = mu_c = 0.1 (docs/hindered-settling.md says why we differ)\n");
    printf("per-class data: %s/classes.csv\n", dir);
    if (plot) printf("plot: %s/fit.png\n", dir);
    /* the reading the sweep found closest to the paper, fixed by name, beside the paper's value */
    hs_settings near = closest;
    near.restitution = 0.8;
    const summary best = run(&near, realisations, seed, NULL, NULL, "closest reading");
    printf("closest to the paper (sweep): %s, %s/%s/%s/%s, W_c %s, classes %s: n = %.4f +- %.4f at e = 0.8, "
           "the paper 4.7 (%.0f %% of its colliding cells booked more than they hold; bookkeeping, not physics)\n",
           near.radial, near.model, near.rate, near.normal, near.drag_work, near.accounting, classes_name(near.covered),
           best.n_mean, best.n_sd, 100 * best.excess_cells);
    return 0;
}
