/* The paper's hindered-settling experiment (docs/model.md §7) — the main job.
 *
 *   hindered_settling [--e E] [--beta B] [--mu M] [--radial g0_a|g0_b|g0_c|g0_h]
 *                     [--model paper|kinetic] [--rate paper|kinetic] [--normal paper|averaged]
 *                     [--drag-work full|drag] [--realisations R] [--seed S] [--out DIR] [--no-plot]
 *   hindered_settling --sweep [--realisations R] [--seed S] [--docs FILE] [--out DIR]
 *
 * One run: R random realisations (default 50) of the one-step experiment; prints n (mean and
 * standard deviation), C and r; writes DIR/classes.csv (per-class data of every realisation) and
 * DIR/fit.png (log C_D/C'_D against log eps_3D with the fitted line).
 * --sweep: e in {1, 0.95, 0.9, 0.8, 0.5, 0.1} for every radial function, collision model and
 * reading (default R = 20), and writes FILE (default docs/hindered-settling.md) with its plots. */
#include "experiment.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void die(const char *what) {
    fprintf(stderr, "hindered_settling: %s\n", what);
    exit(1);
}

typedef struct summary {
    double n_mean, n_sd, C_mean, r_mean, ratio_max;
    int realisations;
} summary;

static int show_progress;

static void progress(const char *label, int done, int total) {
    if (!show_progress) return;
    fprintf(stderr, "\r%-60s %4d/%d", label, done, total);
    if (done == total) fprintf(stderr, "\n");
    fflush(stderr);
}

/* R realisations; per-class rows go to csv when it is not NULL. */
static summary run(const hs_settings *s, int realisations, uint64_t seed, FILE *csv, const char *label) {
    summary out = {0, 0, 0, 0, 0, 0};
    double sum = 0, sum2 = 0, logc = 0, r = 0;
    for (int i = 0; i < realisations; ++i) {
        hs_result result;
        lpm_status status = hs_realisation(s, seed + (uint64_t)i, &result);
        if (status != LPM_OK) {
            fprintf(stderr, "\nhindered_settling: realisation %d: %s: %s\n", i, lpm_status_name(status), lpm_last_error());
            exit(1);
        }
        sum += result.n;
        sum2 += result.n * result.n;
        logc += log(result.C);
        r += result.r;
        for (int k = 0; k < HS_CLASSES; ++k) {
            if (result.members[k] && result.ratio[k] > out.ratio_max) out.ratio_max = result.ratio[k];
            if (csv && result.members[k])
                fprintf(csv, "%d,%d,%.9g,%.9g,%.9g,%d,%.12g\n", i, k, result.phi_mid[k], result.eps3d[k],
                        log(result.eps3d[k]), result.members[k], result.ratio[k]);
        }
        progress(label, i + 1, realisations);
    }
    out.realisations = realisations;
    out.n_mean = sum / realisations;
    out.n_sd = realisations > 1 ? sqrt(fmax(sum2 - sum * sum / realisations, 0) / (realisations - 1)) : 0;
    out.C_mean = exp(logc / realisations);
    out.r_mean = r / realisations;
    return out;
}

static int have_gnuplot(void) { return system("command -v gnuplot >/dev/null 2>&1") == 0; }

static void make_directory(const char *path) {
    if (mkdir(path, 0755) != 0 && errno != EEXIST) die("cannot create the output directory");
}

/* fit.png: every realisation's classes and the line with the mean n and C. */
static void plot_fit(const char *dir, const summary *sum, const hs_settings *s) {
    if (!have_gnuplot()) {
        fprintf(stderr, "hindered_settling: gnuplot not found, no plot (apt-get install gnuplot-nox)\n");
        return;
    }
    char script[1024], command[1200];
    snprintf(script, sizeof script, "%s/fit.gp", dir);
    FILE *gp = fopen(script, "w");
    if (!gp) die("cannot write the plot script");
    fprintf(gp,
            "set terminal pngcairo size 900,600 font ',10'\nset output '%s/fit.png'\nset datafile separator ','\n"
            "set xlabel 'log eps_{3D}'\nset ylabel 'log(C_D / C_D^{/Symbol \\242})'\nset key top right\n"
            "set title 'e = %g, beta = %g, mu_c = %g, %s, model %s, A2 %s, A5 %s, A6 %s' noenhanced\n"
            "plot '%s/classes.csv' skip 1 using 5:(log($7)) with points pt 7 ps 0.4 lc rgb '#6090c0' title 'classes, %d realisations', \\\n"
            "     log(%.12g) - %.12g * x with lines lw 2 lc rgb '#c03020' title sprintf('fit: n = %.3f, C = %.3f')\n",
            dir, s->restitution, s->tangential_restitution, s->friction, s->radial, s->model, s->rate, s->normal,
            s->drag_work, dir, sum->realisations, sum->C_mean, sum->n_mean, sum->n_mean, sum->C_mean);
    fclose(gp);
    snprintf(command, sizeof command, "gnuplot '%s'", script);
    if (system(command) != 0) fprintf(stderr, "hindered_settling: gnuplot failed\n");
}

static const double sweep_e[] = {1.0, 0.95, 0.9, 0.8, 0.5, 0.1};
#define SWEEP_E (int)(sizeof sweep_e / sizeof *sweep_e)
static const char *radials[] = {"g0_a", "g0_b", "g0_c", "g0_h"};
typedef struct reading { const char *model, *rate, *normal, *drag_work; } reading;
static const reading readings[] = {
    {"paper", "paper", "paper", "full"},      {"paper", "paper", "paper", "drag"},
    {"paper", "paper", "averaged", "full"},   {"paper", "paper", "averaged", "drag"},
    {"paper", "kinetic", "paper", "full"},    {"paper", "kinetic", "paper", "drag"},
    {"paper", "kinetic", "averaged", "full"}, {"paper", "kinetic", "averaged", "drag"},
    {"kinetic", "-", "-", "full"},            {"kinetic", "-", "-", "drag"}};
#define READINGS (int)(sizeof readings / sizeof *readings)

static void sweep(int realisations, uint64_t seed, const char *docs, const char *dir) {
    static summary table[4][READINGS][SWEEP_E];
    make_directory(dir);
    const int total = 4 * READINGS * SWEEP_E;
    int done = 0;
    for (int g = 0; g < 4; ++g)
        for (int k = 0; k < READINGS; ++k)
            for (int i = 0; i < SWEEP_E; ++i) {
                hs_settings s = hs_default_settings();
                s.restitution = sweep_e[i];
                s.radial = radials[g];
                s.model = readings[k].model;
                if (strcmp(readings[k].rate, "-")) s.rate = readings[k].rate;
                if (strcmp(readings[k].normal, "-")) s.normal = readings[k].normal;
                s.drag_work = readings[k].drag_work;
                char label[128];
                snprintf(label, sizeof label, "sweep %d/%d: %s %s/%s/%s/%s e=%g", ++done, total, s.radial, s.model,
                         readings[k].rate, readings[k].normal, s.drag_work, s.restitution);
                table[g][k][i] = run(&s, realisations, seed, NULL, label);
            }
    /* plots: n against e, one per radial function, a line per reading */
    char path[1024];
    const int plots = have_gnuplot();
    for (int g = 0; g < 4 && plots; ++g) {
        snprintf(path, sizeof path, "%s/n-vs-e-%s.dat", dir, radials[g]);
        FILE *data = fopen(path, "w");
        if (!data) die("cannot write plot data");
        for (int k = 0; k < READINGS; ++k) {
            fprintf(data, "# %s %s %s %s\n", readings[k].model, readings[k].rate, readings[k].normal, readings[k].drag_work);
            for (int i = 0; i < SWEEP_E; ++i)
                fprintf(data, "%g %.6g %.6g\n", sweep_e[i], table[g][k][i].n_mean, table[g][k][i].n_sd);
            fprintf(data, "\n\n");
        }
        fclose(data);
        char script[1024], command[1200], image[1024];
        snprintf(script, sizeof script, "%s/n-vs-e-%s.gp", dir, radials[g]);
        snprintf(image, sizeof image, "%s/hindered-n-vs-e-%s.png", dir, radials[g]);
        FILE *gp = fopen(script, "w");
        if (!gp) die("cannot write plot script");
        fprintf(gp, "set terminal pngcairo size 1000,600 font ',10'\nset output '%s'\nset xlabel 'restitution e'\n"
                    "set ylabel 'n (mean +- sd over %d realisations)'\nset key outside right\nset grid\n"
                    "set title 'Fitted exponent n, radial function %s' noenhanced\nset xrange [0:1.05]\n"
                    "set yrange [0:7]\nset object 1 rect from 0,3.0 to 1.05,6.5 fc rgb '#eeeeee' behind\n"
                    "set label 1 'the paper: n = 3.0 to 6.5' at 0.02,6.2\nplot ",
                image, realisations, radials[g]);
        for (int k = 0; k < READINGS; ++k)
            fprintf(gp, "'%s' index %d using 1:2:3 with yerrorlines title 'model %s, A2 %s, A5 %s, A6 %s' noenhanced, ",
                    path, k, readings[k].model, readings[k].rate, readings[k].normal, readings[k].drag_work);
        fprintf(gp, "4.7 with lines dt 2 lc rgb 'black' title 'the paper, e = 0.8: 4.7'\n");
        fclose(gp);
        snprintf(command, sizeof command, "gnuplot '%s' 2>/dev/null", script);
        if (system(command) != 0) fprintf(stderr, "hindered_settling: gnuplot failed for %s\n", radials[g]);
    }
    /* the document */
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
                "over %d realisations (seeds %llu...%llu).\n\n",
            realisations, (unsigned long long)seed, (unsigned long long)(seed + realisations - 1));
    fprintf(md, "Readings: `collision.rate` (A2: `paper` [3.13] or 2-D Enskog `kinetic`), `collision.normal` "
                "(A5: `paper` [3.19] or energy-`averaged`), `drag_work.displacement` (A6: `full` or `drag`); the "
                "`kinetic` collision model (§4.2) has no rate or normal reading.\n\n");
    double best = INFINITY, best_n = 0, largest_ratio[2] = {0, 0};
    int best_g = 0, best_k = 0;
    const int e08 = 3;
    for (int g = 0; g < 4; ++g) {
        fprintf(md, "## Radial function `%s`\n\n", radials[g]);
        if (plots) fprintf(md, "![n against e, %s](%s/hindered-n-vs-e-%s.png)\n\n", radials[g], link, radials[g]);
        fprintf(md, "| model | rate (A2) | normal (A5) | drag work (A6) |");
        for (int i = 0; i < SWEEP_E; ++i) fprintf(md, " e = %g |", sweep_e[i]);
        fprintf(md, " r at e = 0.8 |\n|---|---|---|---|");
        for (int i = 0; i <= SWEEP_E; ++i) fprintf(md, "---|");
        fprintf(md, "\n");
        for (int k = 0; k < READINGS; ++k) {
            fprintf(md, "| %s | %s | %s | %s |", readings[k].model, readings[k].rate, readings[k].normal, readings[k].drag_work);
            for (int i = 0; i < SWEEP_E; ++i) {
                fprintf(md, " %.3f +- %.3f |", table[g][k][i].n_mean, table[g][k][i].n_sd);
                const int drag = !strcmp(readings[k].drag_work, "drag");
                if (table[g][k][i].ratio_max > largest_ratio[drag]) largest_ratio[drag] = table[g][k][i].ratio_max;
            }
            fprintf(md, " %.3f |\n", table[g][k][e08].r_mean);
            const double miss = fabs(table[g][k][e08].n_mean - 4.7);
            if (miss < best) { best = miss; best_n = table[g][k][e08].n_mean; best_g = g; best_k = k; }
        }
        fprintf(md, "\n");
    }
    const double tau = 2.34, dt = 1.0;
    fprintf(md, "## What the readings do, and why none reaches n = 4.7\n\n");
    fprintf(md, "The paper reports n converging to about 4.7 for e = 0.8 (r close to -1) and n between about "
                "3.0 and 6.5 over its range of e and radial functions. The closest of the readings above at "
                "e = 0.8 is `%s` with model `%s`, rate `%s`, normal `%s`, drag work `%s`: n = %.3f, "
                "%.2f below the paper's value. No reading reproduces the paper. The largest class average "
                "of C_D/C'_D anywhere in the sweep is %.4f under `full` and %.4f under `drag`.\n\n",
            radials[best_g], readings[best_k].model, readings[best_k].rate, readings[best_k].normal,
            readings[best_k].drag_work, best_n, 4.7 - best_n, largest_ratio[0], largest_ratio[1]);
    fprintf(md, "The energy available to collisions bounds the ratio. A cell's collisions can at most remove "
                "the kinetic energy of its particles, 1/2 m_p N |V|^2, while the drag work of the step is "
                "|W| = (m_p N / tau_p) |V|^2 dt (1 - dt/(2 tau_p)) under `full` and (m_p N / tau_p^2) |V|^2 dt^2 / 2 "
                "under `drag`. So C_D/C'_D <= 1 + tau_p / (2 dt (1 - dt/(2 tau_p))) = %.3f under `full` and "
                "<= 1 + tau_p^2/dt^2 = %.3f under `drag` in every cell, whatever e, the radial function or "
                "the rate. A fit with n = 4.7 over the classes' range of eps_3D (about 0.97 down to 0.6) "
                "needs the ratio to grow by (0.97/0.6)^4.7 = %.1f times from the dilute to the dense class; "
                "the bound allows at most a factor %.2f (`full`) or %.2f (`drag`) even if the dilute class "
                "had no collisions at all. In practice far less of the energy is lost in one step: collisions "
                "only remove energy of relative motion (the paper's procedure puts only the pair c1, c2, of "
                "relative speed about 2 sigma, into collision, and only N_c of the N particles), and at "
                "e = 1 only friction (mu_c = 0.1) dissipates, so n is smallest there.\n\n",
            1 + tau / (2 * dt * (1 - dt / (2 * tau))), 1 + tau * tau / (dt * dt), pow(0.97 / 0.6, 4.7),
            1 + tau / (2 * dt * (1 - dt / (2 * tau))), 1 + tau * tau / (dt * dt));
    fprintf(md, "- `collision.rate = kinetic` gives N_c of 2-D Enskog, which in this scene exceeds N in most "
                "cells: the cap N_c = N (A3) then makes every cell collide fully, whatever phi, and the "
                "dependence on phi (hence n) almost vanishes.\n"
                "- `collision.normal = averaged` removes exactly the mean Walton loss of each pair instead of "
                "the loss at the one normal [3.19] gives; the results change little.\n"
                "- `drag_work.displacement = drag` counts only the force-driven part of the displacement, a "
                "much smaller |W|, so the same collision loss gives a larger ratio and a larger n.\n"
                "- The `kinetic` model cools the whole spread of each cell at the Enskog rate (§4.2); its "
                "rate and normal readings do not apply, so those rows repeat.\n"
                "- n against e:");
    for (int k = 0; k < READINGS; ++k) {
        int rising = 0;
        for (int g = 0; g < 4; ++g) rising += table[g][k][SWEEP_E - 1].n_mean > table[g][k][0].n_mean;
        fprintf(md, "%s `%s/%s/%s/%s` %s", k ? ";" : "", readings[k].model, readings[k].rate, readings[k].normal,
                readings[k].drag_work,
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

int main(int argc, char **argv) {
    hs_settings s = hs_default_settings();
    int realisations = -1, do_sweep = 0, plot = 1;
    uint64_t seed = 1;
    const char *dir = "hindered-out", *docs = "docs/hindered-settling.md";
    for (int a = 1; a < argc; ++a) {
        const char *arg = argv[a], *value = a + 1 < argc ? argv[a + 1] : NULL;
        if (!strcmp(arg, "--sweep")) { do_sweep = 1; continue; }
        if (!strcmp(arg, "--no-plot")) { plot = 0; continue; }
        if (!value) { fprintf(stderr, "hindered_settling: %s needs a value (see the top of hindered_settling.c)\n", arg); return 2; }
        ++a;
        if (!strcmp(arg, "--e")) s.restitution = atof(value);
        else if (!strcmp(arg, "--beta")) s.tangential_restitution = atof(value);
        else if (!strcmp(arg, "--mu")) s.friction = atof(value);
        else if (!strcmp(arg, "--radial")) s.radial = value;
        else if (!strcmp(arg, "--model")) s.model = value;
        else if (!strcmp(arg, "--rate")) s.rate = value;
        else if (!strcmp(arg, "--normal")) s.normal = value;
        else if (!strcmp(arg, "--drag-work")) s.drag_work = value;
        else if (!strcmp(arg, "--realisations")) realisations = atoi(value);
        else if (!strcmp(arg, "--seed")) seed = strtoull(value, NULL, 10);
        else if (!strcmp(arg, "--out")) dir = value;
        else if (!strcmp(arg, "--docs")) docs = value;
        else { fprintf(stderr, "hindered_settling: unknown option %s\n", arg); return 2; }
    }
    show_progress = isatty(STDERR_FILENO);
    if (realisations < 0) realisations = do_sweep ? 20 : 50;
    if (realisations < 1) die("--realisations must be >= 1");
    if (do_sweep) {
        sweep(realisations, seed, docs, dir);
        return 0;
    }
    make_directory(dir);
    char path[1024];
    snprintf(path, sizeof path, "%s/classes.csv", dir);
    FILE *csv = fopen(path, "w");
    if (!csv) die("cannot write classes.csv");
    fprintf(csv, "realisation,class,phi_mid,eps3d,log_eps3d,cells,ratio\n");
    printf("lumped %s: the paper's hindered-settling experiment (docs/model.md §7)\n", lpm_version_string());
    printf("e = %g, beta = %g, mu_c = %g, radial %s, model %s, rate %s, normal %s, drag work %s\n", s.restitution,
           s.tangential_restitution, s.friction, s.radial, s.model, s.rate, s.normal, s.drag_work);
    const summary sum = run(&s, realisations, seed, csv, "realisations");
    fclose(csv);
    printf("%d realisations (seeds %llu..%llu):\n", realisations, (unsigned long long)seed,
           (unsigned long long)(seed + realisations - 1));
    printf("  n = %.4f +- %.4f (standard deviation; standard error %.4f)\n", sum.n_mean, sum.n_sd,
           sum.n_sd / sqrt(realisations));
    printf("  C = %.4f (geometric mean), r = %.4f (mean)\n", sum.C_mean, sum.r_mean);
    printf("  largest class C_D/C'_D: %.4f\n", sum.ratio_max);
    printf("the paper: n about 4.7 for e = 0.8, beta = mu_c = 0.1 (docs/hindered-settling.md says why we differ)\n");
    printf("per-class data: %s\n", path);
    if (plot) {
        plot_fit(dir, &sum, &s);
        printf("plot: %s/fit.png\n", dir);
    }
    return 0;
}
