/* Dense beds with packing = on (docs/dense-beds.md, and docs/dense-beds-3d.md with --dim 3): two
 * studies of the packing limit Phi_p in a narrow box (periodic across: 4 cells wide in 2-D, 2 x 2
 * in 3-D), hindered drag, gravity, the exponential integrator.
 *
 * 1. Settling column: a uniform suspension at rest (phi0 = 0.1, 0.3) in a closed box settles
 *    into a packed bed. Checked: the speed of the top front (mass-defined) against
 *    Richardson-Zaki v_t eps0^n; the final bed height against the solids' area / (Phi_p width);
 *    every cell below the bed's top cell at Phi_p; the kinetic energy decaying to rest; no cell
 *    above Phi_p; the particle ledger against the sum of `count`.
 * 2. Fluidised bed: a packed bed on a bottom wall, open top, uniform upward fluid velocity u.
 *    Checked: the expanded height and interior volume fraction against v_t eps^n = u; below
 *    u_min = v_t (1 - 2/3 Phi_p)^n the bed stays packed; above v_t it is carried out.
 *
 * Only the public API (lpm.h). --docs FILE writes the markdown results, --out DIR the plot data,
 * scripts and PNGs (gnuplot), --quick a short smoke run. */
#include "options.h"

#include <lpm/lpm.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const char usage[] =
    "usage: dense_beds [--quick] [--dim 2|3] [--docs FILE] [--out DIR] [--part column|bed] [--dt R] [--phi0 P]\n"
    "Dense beds with packing = on (docs/dense-beds.md): a settling column (phi0 = 0.1, 0.3;\n"
    "dt/tau_p = 0.01, 0.1, 1, 10) and a fluidised bed (u/v_t from 0.5 u_min to 1.2), each checked\n"
    "against its tolerance; prints a summary and exits 1 if a check fails. --docs FILE writes the\n"
    "results as markdown (it needs --out DIR for the plots, written there: dense-*.dat, .gp, .png).\n"
    "--quick: a short smoke run (a low column, a few Delta t), no docs. --dim 3: the same studies in a\n"
    "3-D box (z up, eps = 1 - phi). --part, --dt, --phi0: only those runs (for a look, not for --docs).\n";

/* ------------------------------------------------------------------------------------------------
 * The physics: water, sand-like particles; the cell is sized so that at dt = 10 tau_p a free
 * particle at v_t moves one cell per step (a suspension at eps0^n of that).
 * ---------------------------------------------------------------------------------------------- */
static const double diameter = 5e-4, rho_p = 2500, rho_f = 1000, mu = 1e-3, g = 9.81;
static const double exponent = 4.65, phi_p = 0.64; /* drag.exponent, collision.max_packing (defaults) */
enum { NX = 4, NX_3D = 2 };
static int dim = 2;     /* --dim: 2 (x across, y up) or 3 (x, y across, z up) */
static int cols = NX;   /* cells in one row (a horizontal layer): NX in 2-D, NX_3D^2 in 3-D */
static double tau_p, v_t, dx;
/* the closure's voidage: eps_3D = 1 - (2/3) phi of the 2-D area fraction [4.7]; 1 - phi in 3-D */
static double shrink(void) { return dim == 3 ? 1.0 : 2.0 / 3.0; }
static double voidage(double phi) { return 1 - shrink() * phi; }
static const char *voidage_text(void) { return dim == 3 ? "1 - phi" : "1 - (2/3) phi"; }
static const char *up_name(void) { return dim == 3 ? "z" : "y"; }

static void physics(void) {
    tau_p = rho_p * diameter * diameter / (18 * mu);
    v_t = tau_p * (1 - rho_f / rho_p) * g;
    dx = 10 * v_t * tau_p;
}

/* a particle's share of a cell: its equatorial disk (2-D area fraction) or its volume (3-D) */
static double particle_measure(void) { return dim == 3 ? M_PI * pow(diameter, 3) / 6 : M_PI * diameter * diameter / 4; }
static double cell_measure(void) { return pow(dx, dim); }
/* The kinematic-wave speed of a bed fluidised at phi (u = v_t eps^n): d/dphi of phi (u - v_t eps^n). */
static double wave_speed(double phi) { return phi * v_t * exponent * shrink() * pow(voidage(phi), exponent - 1); }
static double rz_speed(double phi) { return v_t * pow(voidage(phi), exponent); } /* v_t eps^n */
/* How fast the lower edge of the uniform suspension rises in Kynch's solution over a bed at Phi_p
 * (whose flux is 0): the first chord of the lower convex envelope of the flux f(phi) = phi v_s(phi)
 * (downwards) from phi0 towards the bed, W = -min over phi in (phi0, Phi_p] of
 * (f(phi) - f(phi0)) / (phi - phi0) with f(Phi_p) = 0. W = U = f(phi0) / (Phi_p - phi0) when the bed's
 * shock is admissible; larger when a rarefaction fan leads the bed. */
static double lower_edge_speed(double phi0) {
    const double f0 = phi0 * rz_speed(phi0);
    double slope = -f0 / (phi_p - phi0); /* the chord to the bed: -U */
    for (int k = 1; k < 100000; ++k) {
        const double phi = phi0 + (phi_p - phi0) * k / 100000.0;
        slope = fmin(slope, (phi * rz_speed(phi) - f0) / (phi - phi0));
    }
    return -slope;
}

static void die(const char *what) {
    fprintf(stderr, "dense_beds: %s: %s\n", what, lpm_last_error());
    exit(1);
}
#define CHECK(call)                                          \
    do {                                                     \
        if ((call) != LPM_OK) die(#call);                    \
    } while (0)

/* rows: the cells up the column (y in 2-D, z in 3-D) */
static lpm_sim *make_sim(int rows, double dt, int open_top) {
    lpm_scene *scene = NULL;
    CHECK(lpm_scene_create(&scene));
    const struct { const char *name; double value; } reals[] = {
        {"lattice.dx", dx}, {"lattice.dy", dx}, {"time.dt", dt},
        {"particle.diameter", diameter}, {"particle.density", rho_p}, {"fluid.density", rho_f},
        {"fluid.viscosity", mu}, {"drag.exponent", exponent}, {"collision.max_packing", phi_p},
        {"threads", 1}};
    const struct { const char *name, *value; } texts[] = {
        {"gravity", "on"}, {"drag", "hindered"}, {"packing", "on"}, {"integrator", "exponential"},
        {"boundary.xlo", "periodic"}, {"boundary.xhi", "periodic"}};
    for (size_t i = 0; i < sizeof reals / sizeof *reals; ++i) CHECK(lpm_scene_set_real(scene, reals[i].name, reals[i].value));
    for (size_t i = 0; i < sizeof texts / sizeof *texts; ++i) CHECK(lpm_scene_set(scene, texts[i].name, texts[i].value));
    const char *top = open_top ? "open" : "wall";
    if (dim == 3) {
        CHECK(lpm_scene_set_real(scene, "lattice.nx", NX_3D));
        CHECK(lpm_scene_set_real(scene, "lattice.ny", NX_3D));
        CHECK(lpm_scene_set_real(scene, "lattice.nz", rows));
        CHECK(lpm_scene_set_real(scene, "lattice.dz", dx));
        CHECK(lpm_scene_set_real(scene, "gravity.z", -g));
        CHECK(lpm_scene_set(scene, "boundary.ylo", "periodic"));
        CHECK(lpm_scene_set(scene, "boundary.yhi", "periodic"));
        CHECK(lpm_scene_set(scene, "boundary.zlo", "wall"));
        CHECK(lpm_scene_set(scene, "boundary.zhi", top));
    } else {
        CHECK(lpm_scene_set_real(scene, "lattice.nx", NX));
        CHECK(lpm_scene_set_real(scene, "lattice.ny", rows));
        CHECK(lpm_scene_set_real(scene, "gravity.y", -g));
        CHECK(lpm_scene_set(scene, "boundary.ylo", "wall"));
        CHECK(lpm_scene_set(scene, "boundary.yhi", top));
    }
    lpm_sim *sim = NULL;
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    return sim;
}

/* One parcel at each cell centre of rows [0, rows) with volume fraction phi, at rest. */
static void fill_rows(lpm_sim *sim, int rows, double phi) {
    const size_t n = (size_t)cols * rows;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *z = malloc(n * sizeof *z),
           *v = calloc(n, sizeof *v), *w = malloc(n * sizeof *w);
    if (!x || !y || !z || !v || !w) die("out of memory");
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i) {
            const size_t p = (size_t)j * cols + i;
            const int across = dim == 3 ? NX_3D : NX;
            x[p] = (i % across + 0.5) * dx;
            y[p] = dim == 3 ? (i / across + 0.5) * dx : (j + 0.5) * dx;
            z[p] = (j + 0.5) * dx;
            w[p] = phi * cell_measure() / particle_measure();
        }
    if (dim == 3) CHECK(lpm_sim_add_parcels(sim, n, x, y, z, v, v, v, w));
    else CHECK(lpm_sim_add_parcels(sim, n, x, y, NULL, v, v, NULL, w));
    free(x); free(y); free(z); free(v); free(w);
}

/* ------------------------------------------------------------------------------------------------
 * Reading a column by mass: each cell's solids spread uniformly over one cell height centred at
 * its centroid (cell centre + offset along the column: offset_y in 2-D, offset_z in 3-D).
 * ---------------------------------------------------------------------------------------------- */
typedef struct column {
    int ny;
    double *phi, *oy, *ke, *count, *vy;
} column;

static column column_make(int ny) {
    const size_t n = (size_t)cols * ny;
    column c = {ny, malloc(n * sizeof(double)), malloc(n * sizeof(double)), malloc(n * sizeof(double)),
                malloc(n * sizeof(double)), malloc(n * sizeof(double))};
    if (!c.phi || !c.oy || !c.ke || !c.count || !c.vy) die("out of memory");
    return c;
}
static void column_free(column *c) { free(c->phi); free(c->oy); free(c->ke); free(c->count); free(c->vy); }

static void column_read(lpm_sim *sim, column *c) {
    const size_t n = (size_t)cols * c->ny;
    CHECK(lpm_sim_get_field(sim, "volume_fraction", n, c->phi));
    CHECK(lpm_sim_get_field(sim, dim == 3 ? "offset_z" : "offset_y", n, c->oy));
    CHECK(lpm_sim_get_field(sim, "kinetic_energy", n, c->ke));
}

/* Solids above height h per unit width (phi times length): sum of phi * overlap / cols. */
static double amount_above(const column *c, double h) {
    double sum = 0;
    for (int j = 0; j < c->ny; ++j)
        for (int i = 0; i < cols; ++i) {
            const size_t k = (size_t)j * cols + i;
            if (c->phi[k] <= 0) continue;
            const double top = (j + 1) * dx + c->oy[k];  /* centroid + dx/2 */
            const double overlap = top - h;
            sum += c->phi[k] * (overlap <= 0 ? 0 : overlap >= dx ? dx : overlap);
        }
    return sum / cols;
}

/* The height above which `target` (phi times length per unit width) lies. */
static double height_above(const column *c, double target) {
    double lo = -dx, hi = (c->ny + 1) * dx;
    for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (amount_above(c, mid) > target) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

static double sum_of(const double *v, size_t n) {
    double s = 0;
    for (size_t k = 0; k < n; ++k) s += v[k];
    return s;
}
static double max_of(const double *v, size_t n) {
    double m = 0;
    for (size_t k = 0; k < n; ++k) m = v[k] > m ? v[k] : m;
    return m;
}
static double row_phi(const column *c, int j) {
    double s = 0;
    for (int i = 0; i < cols; ++i) s += c->phi[(size_t)j * cols + i];
    return s / cols;
}

static void fit_line(const double *x, const double *y, int n, double *a, double *b) {
    double mx = 0, my = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) { mx += x[i]; my += y[i]; }
    mx /= n; my /= n;
    for (int i = 0; i < n; ++i) { sxx += (x[i] - mx) * (x[i] - mx); sxy += (x[i] - mx) * (y[i] - my); }
    *b = sxx > 0 ? sxy / sxx : 0;
    *a = my - *b * mx;
}

/* ------------------------------------------------------------------------------------------------
 * 1. The settling column
 * ---------------------------------------------------------------------------------------------- */
enum { PROFILES = 6, MAX_SAMPLES = 4096, MAX_BEDS = 24, BED_SAMPLES = 1024 };
static const double profile_at[PROFILES - 1] = {0, 0.25, 0.5, 0.75, 1.0}; /* fractions of t_meet; the last: the end */

typedef struct column_result {
    double phi0, dt_ratio;
    int ny, steps;
    double t_meet, t0, t1;            /* theory's meeting time; the fit window */
    double rise_theory;               /* how fast the suspension's lower edge rises: U, or a fan's */
    double speed, speed_theory, speed_error;
    int fit_points;
    double bed, bed_theory;           /* the bed's top (h_1/2 + dy/2) and solids / (Phi_p width) */
    int bed_top_row;
    double below_worst;               /* largest |phi/Phi_p - 1| below the bed's top cell */
    double above_max;                 /* largest phi in rows above the bed's top cell */
    double ke_max;
    int ke_rest_step;                 /* the first step from which KE <= 1e-12 ke_max for good (-1: never) */
    double ke_after;                  /* the largest KE/ke_max from that step on */
    double phi_max;                   /* over all cells and steps */
    double suspension_dev;            /* largest |row phi/phi0 - 1| between the theory's bed and front */
    double onset;                     /* the first time it exceeds 1 % (-1: never) */
    double ledger, count_sum;         /* scalar `particles` and the sum of `count` at the end */
    double seconds;
    int samples;
    double *ts, *hs;                  /* front samples: time, h_1/2 */
    double profile_t[PROFILES];
    double *profile;                  /* [PROFILES][ny] row-averaged phi */
} column_result;

static void settle(double phi0, double dt_ratio, int ny, column_result *r) {
    const clock_t start = clock();
    memset(r, 0, sizeof *r);
    r->phi0 = phi0;
    r->dt_ratio = dt_ratio;
    r->ny = ny;
    const double dt = dt_ratio * tau_p, H = ny * dx, vs = rz_speed(phi0), U = phi0 * vs / (phi_p - phi0);
    const double rise = lower_edge_speed(phi0); /* U, or faster where a fan leads the bed */
    r->rise_theory = rise;
    r->speed_theory = vs;
    r->t_meet = H / (vs + U);
    r->bed_theory = phi0 * H / phi_p;
    r->onset = -1;
    const double t_end = 1.5 * r->t_meet + 40 * tau_p;
    r->steps = (int)ceil(t_end / dt);
    /* the fit window: after the transient (20 tau_p eps0^n, at least 3 steps, the front 4 cells
     * down) and while the theory's front is more than 8 cells above the theory's bed */
    const double relax = tau_p * pow(voidage(phi0), exponent);
    r->t0 = fmax(fmax(20 * relax, 3 * dt), 4 * dx / vs);
    r->t1 = H / (vs + rise) - 8 * dx / (vs + rise);
    lpm_sim *sim = make_sim(ny, dt, 0);
    fill_rows(sim, ny, phi0);
    column c = column_make(ny);
    const size_t n = (size_t)cols * ny;
    const int every = r->steps / 2000 > 1 ? r->steps / 2000 : 1;
    r->ts = malloc(MAX_SAMPLES * sizeof(double));
    r->hs = malloc(MAX_SAMPLES * sizeof(double));
    r->profile = calloc((size_t)PROFILES * ny, sizeof(double));
    double *ke = malloc(((size_t)r->steps + 1) * sizeof *ke);
    if (!r->ts || !r->hs || !r->profile || !ke) die("out of memory");
    int next_profile = 0;
    for (int s = 0; s <= r->steps; ++s) {
        if (s) CHECK(lpm_sim_step(sim, 1));
        const double t = s * dt;
        column_read(sim, &c);
        ke[s] = sum_of(c.ke, n);
        const double m = max_of(c.phi, n);
        if (m > r->phi_max) r->phi_max = m;
        if (s % every == 0 && r->samples < MAX_SAMPLES) {
            r->ts[r->samples] = t;
            r->hs[r->samples] = height_above(&c, 0.5 * phi0 * dx);
            r->samples++;
            /* the suspension between the theory's bed and front, 3 cells clear of each */
            const double lo = rise * t + 3 * dx, hi = H - vs * t - 3 * dx;
            for (int j = (int)ceil(lo / dx); (j + 1) * dx <= hi && j < ny; ++j) {
                const double dev = fabs(row_phi(&c, j) / phi0 - 1);
                if (dev > r->suspension_dev) r->suspension_dev = dev;
                if (dev > 0.01 && r->onset < 0) r->onset = t;
            }
        }
        while ((next_profile < PROFILES - 1 && t + 0.5 * dt >= profile_at[next_profile] * r->t_meet) ||
               (next_profile == PROFILES - 1 && s == r->steps)) {
            r->profile_t[next_profile] = t;
            for (int j = 0; j < ny; ++j) r->profile[(size_t)next_profile * ny + j] = row_phi(&c, j);
            next_profile++;
        }
    }
    /* the front's speed: least squares over the window */
    double *ft = malloc(r->samples * sizeof *ft), *fh = malloc(r->samples * sizeof *fh);
    if (!ft || !fh) die("out of memory");
    for (int k = 0; k < r->samples; ++k)
        if (r->ts[k] >= r->t0 && r->ts[k] <= r->t1) {
            ft[r->fit_points] = r->ts[k];
            fh[r->fit_points] = r->hs[k];
            r->fit_points++;
        }
    double a, b;
    if (r->fit_points >= 2) {
        fit_line(ft, fh, r->fit_points, &a, &b);
        r->speed = -b;
        r->speed_error = r->speed / vs - 1;
    } else {
        r->speed = NAN;
        r->speed_error = NAN;
    }
    free(ft); free(fh);
    /* the bed at the end */
    r->bed = height_above(&c, 0.5 * phi_p * dx) + 0.5 * dx;
    r->bed_top_row = (int)floor(r->bed / dx - 1e-9);
    if (r->bed_top_row >= ny) r->bed_top_row = ny - 1;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < cols; ++i) {
            const double phi = c.phi[(size_t)j * cols + i];
            if (j < r->bed_top_row) {
                const double d = fabs(phi / phi_p - 1);
                if (d > r->below_worst) r->below_worst = d;
            } else if (j > r->bed_top_row && phi > r->above_max) r->above_max = phi;
        }
    /* kinetic energy: the largest, the step from which it stays below 1e-12 of it */
    for (int s = 0; s <= r->steps; ++s) r->ke_max = ke[s] > r->ke_max ? ke[s] : r->ke_max;
    r->ke_rest_step = -1;
    for (int s = r->steps; s >= 0 && ke[s] <= 1e-12 * r->ke_max; --s) r->ke_rest_step = s;
    r->ke_after = 0;
    if (r->ke_rest_step >= 0)
        for (int s = r->ke_rest_step; s <= r->steps; ++s)
            r->ke_after = ke[s] / r->ke_max > r->ke_after ? ke[s] / r->ke_max : r->ke_after;
    free(ke);
    CHECK(lpm_sim_get_real(sim, "particles", &r->ledger));
    CHECK(lpm_sim_get_field(sim, "count", n, c.count));
    r->count_sum = sum_of(c.count, n);
    column_free(&c);
    lpm_sim_destroy(sim);
    r->seconds = (double)(clock() - start) / CLOCKS_PER_SEC;
}

static int column_speed_ok(const column_result *r) { return fabs(r->speed_error) <= 0.02; }
static int column_bed_ok(const column_result *r) { return fabs(r->bed - r->bed_theory) <= dx; }
static int column_packed_ok(const column_result *r) { return r->below_worst <= 0.01; }
static int column_rest_ok(const column_result *r) { return r->ke_rest_step >= 0 && r->ke_rest_step < r->steps; }
static int limit_ok(double phi_max) { return phi_max <= phi_p * (1 + 1e-12); }
static int column_mass_ok(const column_result *r) {
    return fabs(r->count_sum - r->ledger) <= 1e-9 * r->ledger;
}
static int column_ok(const column_result *r) {
    return column_speed_ok(r) && column_bed_ok(r) && column_packed_ok(r) && column_rest_ok(r) &&
           limit_ok(r->phi_max) && column_mass_ok(r);
}

/* ------------------------------------------------------------------------------------------------
 * 2. The fluidised bed
 * ---------------------------------------------------------------------------------------------- */
typedef struct bed_result {
    double u_ratio;                   /* u / v_t */
    double dt_ratio;                  /* dt / tau_p */
    int kind;                         /* 0 below u_min, 1 between, 2 above v_t */
    int ny, rows, steps;
    double phi_theory, height_theory; /* (3/2)(1 - (u/v_t)^(1/n)); solids / (phi width) */
    double top, top_earlier;          /* h_1/2 + dy/2 at the end; the monitor's reading 1000 tau_p before */
    double drift;                     /* the monitor's change over the last 1000 tau_p */
    double rise;                      /* the monitor's mean speed over the first 1000 tau_p, m/s */
    int settled;                      /* the monitor's top moved < 0.05 dy over the last 1000 tau_p */
    int samples;                      /* the monitor: the top read with the theory's phi, every 50 tau_p */
    double hist_t[BED_SAMPLES], hist_top[BED_SAMPLES];
    double phi_interior;              /* mean phi of the rows well inside the bed */
    double height_from_phi;           /* solids / (phi_interior width) */
    double phi_max, ke_max, vy_max;   /* over the run */
    double added, out;
    double seconds;
    double profile[256];              /* row-averaged phi at the end */
} bed_result;

static void fluidise(double u_ratio, int kind, int ny, int rows, double dt_ratio, double duration, bed_result *r) {
    const clock_t start = clock();
    memset(r, 0, sizeof *r);
    r->u_ratio = u_ratio;
    r->dt_ratio = dt_ratio;
    r->kind = kind;
    r->ny = ny;
    r->rows = rows;
    const double dt = dt_ratio * tau_p, u = u_ratio * v_t, solids = rows * phi_p * dx; /* per unit width */
    r->phi_theory = kind == 1 ? (1 - pow(u_ratio, 1 / exponent)) / shrink() : kind == 0 ? phi_p : 0;
    r->height_theory = kind == 1 ? solids / r->phi_theory : kind == 0 ? rows * dx : 0;
    r->steps = (int)ceil(duration / dt);
    lpm_sim *sim = make_sim(ny, dt, 1);
    fill_rows(sim, rows, phi_p);
    const size_t n = (size_t)cols * ny;
    double *across = calloc(n, sizeof *across), *up = malloc(n * sizeof *up);
    if (!across || !up) die("out of memory");
    for (size_t k = 0; k < n; ++k) up[k] = u;
    if (dim == 3) CHECK(lpm_sim_set_fluid_velocity(sim, n, across, across, up));
    else CHECK(lpm_sim_set_fluid_velocity(sim, n, across, up, NULL));
    free(across); free(up);
    column c = column_make(ny);
    CHECK(lpm_sim_get_real(sim, "particles_added", &r->added));
    /* runs between u_min and v_t stop at equilibrium: from min_duration on, once the monitor moved
     * less than 0.05 dy over the last 1000 tau_p (read every 50 tau_p) */
    const double monitor_target = 0.5 * (kind == 1 ? r->phi_theory : phi_p) * dx, min_duration = 2000 * tau_p;
    const int period = (int)lround(50 * tau_p / dt) > 0 ? (int)lround(50 * tau_p / dt) : 1;
    const int lag = (int)lround(1000 * tau_p / (period * dt));
    for (int s = 1; s <= r->steps; ++s) {
        CHECK(lpm_sim_step(sim, 1));
        column_read(sim, &c);
        CHECK(lpm_sim_get_field(sim, dim == 3 ? "velocity_z" : "velocity_y", n, c.vy));
        const double m = max_of(c.phi, n), e = sum_of(c.ke, n);
        if (m > r->phi_max) r->phi_max = m;
        if (e > r->ke_max) r->ke_max = e;
        for (size_t k = 0; k < n; ++k) r->vy_max = fabs(c.vy[k]) > r->vy_max ? fabs(c.vy[k]) : r->vy_max;
        if (s % period == 0 && r->samples < BED_SAMPLES) {
            r->hist_t[r->samples] = s * dt;
            r->hist_top[r->samples] = height_above(&c, monitor_target) + 0.5 * dx;
            r->samples++;
            if (kind != 2 && r->samples > lag) {
                r->top_earlier = r->hist_top[r->samples - 1 - lag];
                r->settled = fabs(r->hist_top[r->samples - 1] - r->top_earlier) < 0.05 * dx &&
                             r->hist_top[r->samples - 1] < (ny - 2) * dx; /* not pinned at the open top */
                if (kind == 1 && r->settled && s * dt >= min_duration) { r->steps = s; break; }
            }
        }
        if (kind == 2) {
            double out;
            CHECK(lpm_sim_get_real(sim, "particles_out", &out));
            if (out >= (1 - 1e-4) * r->added) { r->steps = s; break; } /* the check asks 0.999 */
        }
    }
    CHECK(lpm_sim_get_real(sim, "particles_out", &r->out));
    if (r->samples > lag) r->drift = r->hist_top[r->samples - 1] - r->top_earlier;
    {
        double ts[BED_SAMPLES + 1], hs[BED_SAMPLES + 1], a;
        int m = 0;
        ts[m] = 0;
        hs[m++] = rows * dx;
        for (int k = 0; k < r->samples && r->hist_t[k] <= 1000 * tau_p && r->hist_top[k] < (ny - 2) * dx; ++k, ++m) {
            ts[m] = r->hist_t[k];
            hs[m] = r->hist_top[k];
        }
        if (m >= 2) fit_line(ts, hs, m, &a, &r->rise);
    }
    if (kind != 2) {
        /* the interior: rows from the second to three below the top read with the theory's phi */
        const double first = height_above(&c, 0.5 * (kind == 1 ? r->phi_theory : phi_p) * dx) + 0.5 * dx;
        const int last = (int)floor(first / dx) - 3;
        double s = 0;
        int m = 0;
        for (int j = 1; j <= last && j < ny; ++j, ++m) s += row_phi(&c, j);
        r->phi_interior = m ? s / m : row_phi(&c, 0);
        r->top = height_above(&c, 0.5 * r->phi_interior * dx) + 0.5 * dx;
        r->height_from_phi = solids / r->phi_interior;
        if (r->out >= (1 - 1e-9) * r->added) { /* nothing left to read */
            r->top = 0;
            r->phi_interior = 0;
            r->height_from_phi = NAN;
        }
    }
    for (int j = 0; j < ny && j < 256; ++j) r->profile[j] = row_phi(&c, j);
    column_free(&c);
    lpm_sim_destroy(sim);
    r->seconds = (double)(clock() - start) / CLOCKS_PER_SEC;
}

static int bed_ok(const bed_result *r) {
    if (!limit_ok(r->phi_max)) return 0;
    if (r->kind == 0) return r->ke_max == 0 && fabs(r->top - r->height_theory) <= 1e-6 * dx;
    if (r->kind == 2) return r->out >= 0.999 * r->added;
    return r->settled && fabs(r->top / r->height_theory - 1) <= 0.02 && fabs(r->phi_interior / r->phi_theory - 1) <= 0.02;
}

/* ------------------------------------------------------------------------------------------------
 * Output
 * ---------------------------------------------------------------------------------------------- */
static const char *yes(int ok) { return ok ? "pass" : "FAIL"; }

static void make_directory(const char *path) {
    if (mkdir(path, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "dense_beds: cannot create %s\n", path);
        exit(1);
    }
}

static FILE *open_in(const char *dir, const char *name) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "dense_beds: cannot write %s\n", path);
        exit(1);
    }
    return f;
}

static int have_gnuplot(void) { return system("command -v gnuplot >/dev/null 2>&1") == 0; }

static void run_gnuplot(const char *dir, const char *script) {
    char command[1200];
    snprintf(command, sizeof command, "cd '%s' && gnuplot '%s'", dir, script);
    if (system(command) != 0) fprintf(stderr, "dense_beds: gnuplot failed on %s/%s\n", dir, script);
}

/* dense-kynch-phiNNN.dat/.gp/.png: row phi against height at the profile times, one panel per dt */
static void plot_kynch(const char *dir, const column_result *runs, int count, double phi0, int plot) {
    char name[64], data[64], image[64];
    const int tag = (int)lround(100 * phi0);
    snprintf(data, sizeof data, "dense-kynch-phi%03d.dat", tag);
    snprintf(name, sizeof name, "dense-kynch-phi%03d.gp", tag);
    snprintf(image, sizeof image, "dense-kynch-phi%03d.png", tag);
    FILE *f = open_in(dir, data);
    int panels = 0;
    for (int k = 0; k < count; ++k) {
        const column_result *r = &runs[k];
        if (r->phi0 != phi0) continue;
        for (int p = 0; p < PROFILES; ++p) {
            fprintf(f, "# dt/tau_p = %g, t/tau_p = %g (t/t_meet = %g): height/dy, row-mean phi\n", r->dt_ratio,
                    r->profile_t[p] / tau_p, r->profile_t[p] / r->t_meet);
            for (int j = 0; j < r->ny; ++j) fprintf(f, "%g %.9g\n", j + 0.5, r->profile[(size_t)p * r->ny + j]);
            fprintf(f, "\n\n");
        }
        panels++;
    }
    fclose(f);
    f = open_in(dir, name);
    const int rows = (panels + 1) / 2;
    fprintf(f, "set terminal pngcairo size 1200,%d font ',9'\nset output '%s'\n"
               "set multiplot layout %d,2 title \"Settling column, {/Symbol f}_0 = %g: the mean {/Symbol f} of each row "
               "against height (Kynch), at 0, 1/4, 1/2, 3/4 and 1 t_{meet} and at the end\"\n"
               "set xlabel 'height / {/Symbol D}y'\nset ylabel '{/Symbol f}'\n"
               "set key top right font ',8'\nset grid\nset yrange [0:0.7]\n",
            380 * rows + 40, image, rows, phi0);
    int b = 0;
    for (int k = 0; k < count; ++k) {
        const column_result *r = &runs[k];
        if (r->phi0 != phi0) continue;
        fprintf(f, "set title '{/Symbol D}t = %g {/Symbol t}_p, t_{meet} = %.0f {/Symbol t}_p'\nset xrange [0:%d]\n"
                   "plot %g with lines dt 2 lc rgb 'black' title '{/Symbol F}_p'",
                r->dt_ratio, r->t_meet / tau_p, r->ny, phi_p);
        for (int p = 0; p < PROFILES; ++p)
            fprintf(f, ", \\\n     '%s' index %d using 1:2 with steps lw 1.2 title 't = %.0f {/Symbol t}_p%s'", data,
                    b * PROFILES + p, r->profile_t[p] / tau_p, p == PROFILES - 1 ? " (end)" : "");
        fprintf(f, "\n");
        b++;
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    if (plot) run_gnuplot(dir, name);
}

/* dense-fronts.dat/.gp/.png: h_1/2 against time, every run, with the Richardson-Zaki lines */
static void plot_fronts(const char *dir, const column_result *runs, int count, int plot) {
    FILE *f = open_in(dir, "dense-fronts.dat");
    for (int k = 0; k < count; ++k) {
        const column_result *r = &runs[k];
        const double H = r->ny * dx;
        fprintf(f, "# phi0 = %g, dt/tau_p = %g: t/tau_p, h_1/2/dy (top front), (h_1/2 - (H - dy/2 - v_s t))/dy "
                   "up to t_meet (? after)\n", r->phi0, r->dt_ratio);
        const int stride = r->samples > 150 ? r->samples / 150 : 1;
        for (int s = 0; s < r->samples; s += stride) {
            fprintf(f, "%g %.9g ", r->ts[s] / tau_p, r->hs[s] / dx);
            if (r->ts[s] <= r->t_meet) fprintf(f, "%.9g\n", (r->hs[s] - (H - 0.5 * dx - r->speed_theory * r->ts[s])) / dx);
            else fprintf(f, "?\n");
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    f = open_in(dir, "dense-fronts.gp");
    const double H = runs[0].ny;
    static const char *colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
    static const int points[] = {6, 4, 8, 12, 10, 14};
    fprintf(f, "set terminal pngcairo size 1000,900 font ',10'\nset output 'dense-fronts.png'\n"
               "set datafile missing '?'\nset multiplot layout 2,1\n"
               "set xlabel 't / {/Symbol t}_p'\nset ylabel 'top front h_{1/2} / {/Symbol D}y'\n"
               "set title 'Settling column: the top front (half a cell of {/Symbol f}_0 above it) against time; "
               "dashed: Richardson-Zaki, H - {/Symbol D}y/2 - v_t {/Symbol e}_0^n t'\n"
               "set key outside right font ',9'\nset grid\nset yrange [0:%g]\n", H);
    for (int panel = 0; panel < 2; ++panel) {
        if (panel)
            fprintf(f, "set title 'the same, minus the Richardson-Zaki line, up to t_{meet}'\n"
                       "set ylabel '(h_{1/2} - (H - {/Symbol D}y/2 - v_s t)) / {/Symbol D}y'\nset autoscale y\n");
        fprintf(f, "plot ");
        for (int k = 0; k < count; ++k) {
            const column_result *r = &runs[k];
            int d = 0; /* the index of this run's dt among the runs of its phi0 */
            for (int m = 0; m < k; ++m) d += runs[m].phi0 == r->phi0;
            fprintf(f, "'dense-fronts.dat' index %d using 1:%d with points pt %d ps 0.8 lc rgb '%s' title "
                       "'{/Symbol f}_0 = %g, {/Symbol D}t = %g {/Symbol t}_p', \\\n     ",
                    k, panel ? 3 : 2, points[d % 6], colours[(d + (r->phi0 < 0.2 ? 0 : 4)) % 8], r->phi0, r->dt_ratio);
        }
        int first = 1;
        for (int k = 0; k < count; ++k) {
            const column_result *r = &runs[k];
            if (k && runs[k - 1].phi0 == r->phi0) continue;
            const double vs = r->speed_theory / (dx / tau_p), tm = r->t_meet / tau_p;
            if (!first) fprintf(f, ", \\\n     ");
            first = 0;
            if (panel) fprintf(f, "(x <= %g ? 0 : 1/0) with lines lw 1.5 dt 2 lc rgb 'black' notitle", tm);
            else
                fprintf(f, "(x <= %g ? %g - 0.5 - %.9g * x : 1/0) with lines lw 1.5 dt 2 lc rgb 'black' title "
                           "'Richardson-Zaki, {/Symbol f}_0 = %g'", tm, H, vs, r->phi0);
        }
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\n");
    fclose(f);
    if (plot) run_gnuplot(dir, "dense-fronts.gp");
}

/* The distinct dt/tau_p of the fluidised runs, in run order (at most 8). */
static int distinct_steps(const bed_result *beds, int count, double dts[8]) {
    int ndt = 0;
    for (int k = 0; k < count; ++k) {
        int seen = 0;
        for (int d = 0; d < ndt; ++d) seen |= dts[d] == beds[k].dt_ratio;
        if (!seen && ndt < 8) dts[ndt++] = beds[k].dt_ratio;
    }
    return ndt;
}

/* dense-fluidised.dat/.gp/.png: the expanded height against u, one block per dt */
static void plot_fluidised(const char *dir, const bed_result *beds, int count, double u_min_ratio, int plot) {
    FILE *f = open_in(dir, "dense-fluidised.dat");
    double dts[8];
    const int ndt = distinct_steps(beds, count, dts);
    for (int d = 0; d < ndt; ++d) {
        fprintf(f, "# dt/tau_p = %g: u/v_t, top (h_1/2 + dy/2)/dy, theory/dy, solids/(phi_interior width)/dy, "
                   "phi_interior, phi_theory\n", dts[d]);
        for (int k = 0; k < count; ++k) {
            const bed_result *r = &beds[k];
            if (r->kind == 2 || r->dt_ratio != dts[d]) continue;
            fprintf(f, "%g %.9g %.9g ", r->u_ratio, r->top / dx, r->height_theory / dx);
            if (isfinite(r->height_from_phi)) fprintf(f, "%.9g", r->height_from_phi / dx);
            else fprintf(f, "?"); /* nothing left in the box */
            fprintf(f, " %.9g %.9g\n", r->phi_interior, r->phi_theory);
        }
        fprintf(f, "\n\n");
    }
    fclose(f);
    f = open_in(dir, "dense-fluidised.gp");
    const int rows = beds[0].rows;
    fprintf(f, "set terminal pngcairo size 900,600 font ',10'\nset output 'dense-fluidised.png'\n"
               "set xlabel 'u / v_t'\nset ylabel 'bed height / {/Symbol D}y'\n"
               "set title 'Fluidised bed (%d packed rows at {/Symbol F}_p = %g): expanded height against the fluid velocity'\n"
               "set key top left\nset grid\nset xrange [0:1]\nset yrange [0:%d]\nset samples 400\n"
               "set datafile missing '?'\n"
               "n = %g\nphi(u) = u < %.9g ? %g : (1 - u**(1/n)) / %.17g\n"
               "plot %d * %g / phi(x) with lines lw 2 lc rgb 'black' title 'theory: v_t {/Symbol e}^n = u, "
               "H = solids / ({/Symbol f} width)'",
            rows, phi_p, beds[0].ny, exponent, u_min_ratio, phi_p, shrink(), rows, phi_p);
    static const int points[] = {7, 5, 9, 11};
    for (int d = 0; d < ndt; ++d)
        fprintf(f, ", \\\n     'dense-fluidised.dat' index %d using 1:2 with points pt %d ps 1.3 lc rgb '#c03020' "
                   "title 'mass-defined top, {/Symbol D}t = %g {/Symbol t}_p', \\\n"
                   "     'dense-fluidised.dat' index %d using 1:4 with points pt %d ps 1.8 lc rgb '#20508a' "
                   "title 'solids / (interior {/Symbol f} width), {/Symbol D}t = %g {/Symbol t}_p'",
                d, points[d % 4], dts[d], d, points[d % 4] - 1, dts[d]);
    fprintf(f, "\n");
    fclose(f);
    if (plot) run_gnuplot(dir, "dense-fluidised.gp");
}

/* dense-fluidised-history and -profiles (.dat/.gp/.png): the monitor's top against time and the
 * final phi against height, one panel per dt */
static void plot_fluidised_runs(const char *dir, const bed_result *beds, int count, int plot) {
    FILE *h = open_in(dir, "dense-fluidised-history.dat"), *p = open_in(dir, "dense-fluidised-profiles.dat");
    for (int k = 0; k < count; ++k) {
        const bed_result *r = &beds[k];
        fprintf(h, "# u/v_t = %g, dt/tau_p = %g: t/tau_p, monitor top/dy (h_1/2 at the theory's phi + dy/2), "
                   "theory H/dy\n", r->u_ratio, r->dt_ratio);
        for (int s = 0; s < r->samples; ++s)
            fprintf(h, "%g %.9g %.9g\n", r->hist_t[s] / tau_p, r->hist_top[s] / dx, r->height_theory / dx);
        fprintf(h, "\n\n");
        fprintf(p, "# u/v_t = %g, dt/tau_p = %g, at t/tau_p = %g: height/dy, row-mean phi; theory phi %g\n", r->u_ratio,
                r->dt_ratio, r->steps * r->dt_ratio, r->phi_theory);
        for (int j = 0; j < r->ny && j < 256; ++j) fprintf(p, "%g %.9g\n", j + 0.5, r->profile[j]);
        fprintf(p, "\n\n");
    }
    fclose(h);
    fclose(p);
    double dts[8];
    const int ndt = distinct_steps(beds, count, dts);
    static const char *colours[] = {"#7f7f7f", "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
    for (int which = 0; which < 2; ++which) {
        const char *stem = which ? "dense-fluidised-profiles" : "dense-fluidised-history";
        char name[64];
        snprintf(name, sizeof name, "%s.gp", stem);
        FILE *f = open_in(dir, name);
        fprintf(f, "set terminal pngcairo size 1000,%d font ',9'\nset output '%s.png'\nset multiplot layout %d,1\n"
                   "set key outside right\nset grid\n", 330 * ndt, stem, ndt);
        if (which)
            fprintf(f, "set xlabel 'height / {/Symbol D}y'\nset ylabel '{/Symbol f} (mean of the row)'\n"
                       "set yrange [0:0.7]\nset xrange [0:%d]\n", beds[0].ny);
        else
            fprintf(f, "set xlabel 't / {/Symbol t}_p'\nset ylabel 'top / {/Symbol D}y'\nset yrange [0:%d]\n", beds[0].ny);
        for (int d = 0; d < ndt; ++d) {
            if (which)
                fprintf(f, "set title 'Fluidised bed, {/Symbol D}t = %g {/Symbol t}_p: {/Symbol f} against height at the "
                           "end; dashed: the theory''s {/Symbol f} up to its H'\nplot ", dts[d]);
            else
                fprintf(f, "set title 'Fluidised bed, {/Symbol D}t = %g {/Symbol t}_p: the top (h_{1/2} at the theory''s "
                           "{/Symbol f}, + {/Symbol D}y/2) against time; dashed: the theory''s H'\nplot ", dts[d]);
            int b = 0;
            for (int k = 0; k < count; ++k) {
                const bed_result *r = &beds[k];
                if (r->dt_ratio != dts[d]) continue;
                const char *c = colours[b % 7];
                if (which) {
                    fprintf(f, "%s'%s.dat' index %d using 1:2 with steps lw 1.5 lc rgb '%s' title 'u = %.3g v_t'",
                            b ? ", \\\n     " : "", stem, k, c, r->u_ratio);
                    if (r->kind != 2)
                        fprintf(f, ", (x <= %.9g ? %.9g : 1/0) with lines dt 2 lc rgb '%s' notitle", r->height_theory / dx,
                                r->phi_theory, c);
                } else {
                    fprintf(f, "%s'%s.dat' index %d using 1:2 with lines lw 1.5 lc rgb '%s' title 'u = %.3g v_t'",
                            b ? ", \\\n     " : "", stem, k, c, r->u_ratio);
                    if (r->kind != 2)
                        fprintf(f, ", '' index %d using 1:3 with lines dt 2 lc rgb '%s' notitle", k, c);
                }
                b++;
            }
            fprintf(f, "\n");
        }
        fprintf(f, "unset multiplot\n");
        fclose(f);
        if (plot) run_gnuplot(dir, name);
    }
}

/* ------------------------------------------------------------------------------------------------
 * docs: the generated block between the markers; the rest of an existing file (the method,
 * written by hand) is kept.
 * ---------------------------------------------------------------------------------------------- */
static const char begin_marker[] = "<!-- generated by examples/dense_beds/dense_beds.c: begin -->";
static const char end_marker[] = "<!-- generated by examples/dense_beds/dense_beds.c: end -->";

static char *read_all(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t size = 0, capacity = 4096;
    char *text = malloc(capacity);
    for (size_t got; text && (got = fread(text + size, 1, capacity - size - 1, f)) > 0;) {
        size += got;
        if (capacity - size < 2) {
            char *more = realloc(text, capacity *= 2);
            if (!more) { free(text); text = NULL; }
            else text = more;
        }
    }
    fclose(f);
    if (text) text[size] = '\0';
    return text;
}

static double max_duration, out_duration; /* the fluidised runs' limits, s */

static void write_results(FILE *md, const char *docs, const char *dir, const column_result *runs, int count,
                          const bed_result *beds, int nbeds, double u_min_ratio, int failures, double seconds) {
    const char *slash = strrchr(docs, '/');
    const size_t docs_dir = slash ? (size_t)(slash - docs + 1) : 0;
    const char *link = strncmp(dir, docs, docs_dir) == 0 ? dir + docs_dir : dir;
    fprintf(md, "%s\n\n", begin_marker);
    fprintf(md, "## Results\n\n");
    fprintf(md, "Generated by `dense_beds%s --docs %s --out %s` (examples/dense_beds/dense_beds.c, built by "
                "`cmake --build --preset ci`, run from the repository root: `build/ci/examples/dense_beds`); "
                "every number in this section comes from that run (%.0f s of CPU, lumped %s). Do not edit it "
                "by hand: the program rewrites the text between the markers and keeps the rest of the file.\n\n",
            dim == 3 ? " --dim 3" : "", docs, dir, seconds, lpm_version_string());
    fprintf(md, "### The scenes\n\n");
    char box[96];
    if (dim == 3) snprintf(box, sizeof box, "a 3-D box %d x %d cells across, x and y periodic, z up", NX_3D, NX_3D);
    else snprintf(box, sizeof box, "a 2-D box %d cells wide, x periodic, y up", NX);
    fprintf(md, "Both studies use %s, a wall below, `gravity = on` (g = %g m/s^2), "
                "`drag = hindered` (n = `drag.exponent` = %g, eps = %s of the cell), "
                "`packing = on` with `packing.limit` unset, so Phi_p = `collision.max_packing` = %g, "
                "`integrator = exponential`, no collisions, `threads = 1`. Particles: d = %g m, rho_p = %g kg/m^3, "
                "in water (rho_f = %g kg/m^3, mu = %g Pa s): tau_p = rho_p d^2 / (18 mu) = %.6g s, "
                "v_t = tau_p (1 - rho_f/rho_p) g = %.6g m/s. Square cells of dx = dy = 10 v_t tau_p = %.6g m, "
                "so that at dt = 10 tau_p a suspension settling at v_t eps0^n moves eps0^n of a cell per step. "
                "The particles are placed with `lpm_sim_add_parcels`, one parcel at rest at each cell centre "
                "with weight %s. Heights below are in cells (dy; dz in 3-D, where dz = dy = dx).\n\n",
            box, g, exponent, voidage_text(), phi_p, diameter, rho_p, rho_f, mu, tau_p, v_t, dx,
            dim == 3 ? "phi dx dy dz / (pi d^3 / 6)" : "phi dx dy / (pi d^2 / 4)");
    fprintf(md, "**Reading a column by mass.** From the fields `volume_fraction` and `offset_%s`, each cell's "
                "solids are taken as spread uniformly over one cell height centred at the cell's "
                "centroid (cell centre + `offset_%s`). h_1/2(a) is the height above which a dy of solids per "
                "unit width lies (half a cell's worth at volume fraction a). A sharp surface at height H over "
                "a layer at a has h_1/2(a) = H - dy/2, so a bed's top is read as h_1/2(a) + dy/2.\n\n",
            up_name(), up_name());

    /* ---- the settling column ---- */
    const column_result *r0 = &runs[0];
    fprintf(md, "### 1. Settling column\n\n");
    fprintf(md, "%d cells a row, %d rows, walls below and above, fluid at rest; a uniform suspension at rest "
                "of phi0 in every cell. Theory (Kynch, Richardson-Zaki): the top front falls at v_s = v_t eps0^n, "
                "eps0 = %s0; the bed rises at U = phi0 v_s / (Phi_p - phi0); they meet at "
                "t_meet = H / (v_s + U); the final bed is phi0 H / Phi_p high. Each run lasts "
                "1.5 t_meet + 40 tau_p. Kynch's solution need not be that single shock from phi0 to Phi_p: "
                "the suspension's lower edge rises at W = -(the first chord slope of the lower convex "
                "envelope of the flux f = phi v_t eps^n from phi0 to the bed, with f = 0 in the bed), which "
                "is U when that shock is admissible and larger when a shock and a rarefaction fan lead the "
                "bed (in 3-D at phi0 = 0.3); the uniform suspension ends at W t and the top front meets "
                "its lower edge at H / (v_s + W).\n\n", cols, r0->ny, voidage_text());
    fprintf(md, "- **front**: the top front is h_1/2(phi0); its speed is the least-squares slope of h_1/2 "
                "against t over t0 <= t <= t1, with t0 the largest of 20 tau_p eps0^n (the transient), 3 dt "
                "and the time to fall 4 cells, and t1 the time at which the theory's front is 8 cells above "
                "the suspension's lower edge (W t). Tolerance: |v/v_s - 1| <= 2 %%.\n"
                "- **bed**: the final top h_1/2(Phi_p) + dy/2 against phi0 H / Phi_p, tolerance one cell; "
                "every cell of the rows below the bed's top cell (the row holding the top) at Phi_p within "
                "1 %% (the column gives the largest |phi/Phi_p - 1|); 'above' is the largest phi left in the "
                "rows above the top cell.\n"
                "- **rest**: the total kinetic energy (sum of the field `kinetic_energy`) after each step; "
                "'rest' is the first step from which it stays at or below 1e-12 of its largest value to the "
                "end of the run, 'after' the largest ratio from that step on.\n"
                "- **limit**: the largest `volume_fraction` of any cell after any step, as phi_max/Phi_p - 1 "
                "(must be <= 1e-12).\n"
                "- **mass**: (sum of `count` - scalar `particles`) / `particles` at the end (must be "
                "<= 1e-9).\n"
                "- **suspension** (reported, not a check): the largest |phi/phi0 - 1| of a row's mean phi "
                "in the suspension, the rows at least 3 cells above its lower edge (W t) and below the "
                "theory's front (H - v_s t), read every sample up to t_meet; and the first time it exceeds "
                "1 %%. In Kynch's picture the suspension stays uniform at phi0 until the front and the bed "
                "meet. 'v_s dt/dy' is how far the suspension settles in one step, in cells.\n\n");
    fprintf(md, "| phi0 | dt/tau_p | steps | v_s (m/s) | W/U | v_s dt/dy | t_meet/tau_p | fit window t/tau_p | points | v/v_s - 1 | "
                "bed (dy) | theory (dy) | below: max abs(phi/Phi_p - 1) | above: max phi | rest at step (t/tau_p) | "
                "after | phi_max/Phi_p - 1 | mass | suspension: max abs(phi/phi0 - 1) | above 1 %% from t/tau_p | result |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < count; ++k) {
        const column_result *r = &runs[k];
        char rest[64];
        if (r->ke_rest_step >= 0)
            snprintf(rest, sizeof rest, "%d (%.1f)", r->ke_rest_step, r->ke_rest_step * r->dt_ratio);
        else
            snprintf(rest, sizeof rest, "never");
        char onset[32] = "never";
        if (r->onset >= 0) snprintf(onset, sizeof onset, "%.1f", r->onset / tau_p);
        fprintf(md, "| %g | %g | %d | %.6g | %.4g | %.2g | %.1f | %.1f-%.1f | %d | %+.2e %s | %.4f %s | %.4f | %.1e %s | %.1e | "
                    "%s %s | %.1e | %+.1e %s | %+.1e %s | %.2e | %s | %s |\n",
                r->phi0, r->dt_ratio, r->steps, r->speed_theory,
                r->rise_theory / (r->phi0 * r->speed_theory / (phi_p - r->phi0)), r->speed_theory * r->dt_ratio * tau_p / dx, r->t_meet / tau_p, r->t0 / tau_p, r->t1 / tau_p,
                r->fit_points, r->speed_error, yes(column_speed_ok(r)), r->bed / dx, yes(column_bed_ok(r)),
                r->bed_theory / dx, r->below_worst, yes(column_packed_ok(r)), r->above_max, rest,
                yes(column_rest_ok(r)), r->ke_after, r->phi_max / phi_p - 1, yes(limit_ok(r->phi_max)),
                (r->count_sum - r->ledger) / r->ledger, yes(column_mass_ok(r)), r->suspension_dev, onset,
                column_ok(r) ? "pass" : "**FAIL**");
    }
    fprintf(md, "\n");
    for (int k = 0; k < count; ++k)
        if (!k || runs[k - 1].phi0 != runs[k].phi0)
            fprintf(md, "![phi against height, phi0 = %g](%s/dense-kynch-phi%03d.png)\n\n", runs[k].phi0, link,
                    (int)lround(100 * runs[k].phi0));
    fprintf(md, "The Kynch picture, one panel per dt: the mean phi of each row at 0, 1/4, 1/2, 3/4 and 1 "
                "t_meet and at the end of the run. Theory: a uniform suspension at phi0 between a clear "
                "layer above and the bed at Phi_p below. Data: `%s/dense-kynch-phi*.dat`.\n\n", link);
    fprintf(md, "![top fronts against time](%s/dense-fronts.png)\n\n", link);
    fprintf(md, "The top front h_1/2(phi0) of every run against time, with the Richardson-Zaki line "
                "H - dy/2 - v_s t up to t_meet (dashed). Data: `%s/dense-fronts.dat`.\n\n", link);

    /* ---- the fluidised bed ---- */
    const bed_result *b0 = &beds[0];
    fprintf(md, "### 2. Fluidised bed\n\n");
    fprintf(md, "%d cells a row, %d rows, a wall below, the top open (`boundary.%shi = open`); %d rows packed "
                "at Phi_p on the wall, at rest; a uniform upward fluid velocity u (`lpm_sim_set_fluid_velocity`). "
                "Theory: the bed expands to the voidage where v_t eps^n = u, phi = %s(1 - (u/v_t)^(1/n)), "
                "and to the height H = (solids per unit width) / phi = %d Phi_p dy / phi. The closure's "
                "smallest fluidising velocity is u_min = v_t (%s)^n = %.6f v_t (at phi = Phi_p); below it the bed "
                "must stay packed and at rest, above v_t it must be carried out through the open top. "
                "A monitor reads the top every 50 tau_p with the theory's phi (h_1/2(phi) + dy/2). The runs "
                "between u_min and v_t stop at equilibrium: from 2000 tau_p on, once the monitor moved less "
                "than 0.05 dy over the last 1000 tau_p (at most %.0f tau_p; 'steps' says when each stopped). "
                "The one at 0.5 u_min lasts %.0f tau_p; the one at 1.2 v_t stops when 0.9999 of the particles are out "
                "(at most %.0f tau_p).\n\n",
            cols, b0->ny, up_name(), b0->rows, dim == 3 ? "" : "(3/2)", b0->rows, voidage_text(), u_min_ratio,
            max_duration / tau_p, (double)b0->steps * b0->dt_ratio,
            out_duration / tau_p);
    fprintf(md, "- **top**: h_1/2(phi_in) + dy/2 at the end, with phi_in the mean phi of the rows from the "
                "second to three below the top (the top first read with the theory's phi); tolerance 2 %% "
                "of H. 'from phi_in' is the solids per unit width / phi_in, the height a uniform bed at the "
                "interior's phi would have. **phi_in** against the theory's phi: tolerance 2 %%. 'drift' is "
                "how far the monitor moved over the last 1000 tau_p (in dy); a run that did not reach "
                "equilibrium (|drift| >= 0.05 dy at the end) fails. 'rise' is the monitor's mean speed "
                "(least squares) over the first 1000 tau_p, in v_t: how fast the top leaves the packed "
                "height (a packed lump lifted whole by the drag would rise at u - u_min). 'c dt/dy' is the "
                "Courant number of the kinematic waves of the expanded bed, c = d/dphi [phi (u - v_t eps^n)] "
                "= %sn phi v_t eps^(n-1) at the theory's phi.\n"
                "- at 0.5 u_min: the bed must stay exactly as placed (top = %d dy, largest total kinetic energy "
                "0 after every step).\n"
                "- at 1.2 v_t: `particles_out` / `particles_added` at the end, at least 0.999.\n"
                "- every run: the largest `volume_fraction` after any step, phi_max/Phi_p - 1 <= 1e-12.\n\n",
            dim == 3 ? "" : "(2/3) ", b0->rows);
    fprintf(md, "| u/v_t | dt/tau_p | steps | top (dy) | theory H (dy) | top/H - 1 | from phi_in (dy) | phi_in | "
                "theory phi | phi_in/phi - 1 | drift (dy) | rise (v_t) | c dt/dy | phi_max/Phi_p - 1 | out / added | result |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int k = 0; k < nbeds; ++k) {
        const bed_result *r = &beds[k];
        const int ok = bed_ok(r);
        char from_phi[32] = "-", courant[32] = "-";
        if (r->kind == 1)
            snprintf(courant, sizeof courant, "%.3f", wave_speed(r->phi_theory) * r->dt_ratio * tau_p / dx);
        if (isfinite(r->height_from_phi)) snprintf(from_phi, sizeof from_phi, "%.4f", r->height_from_phi / dx);
        if (r->kind == 2)
            fprintf(md, "| %g | %g | %d | - | - | - | - | - | - | - | - | %+.4f | - | %+.1e | %.6f | %s |\n", r->u_ratio,
                    r->dt_ratio, r->steps, r->rise / v_t, r->phi_max / phi_p - 1, r->out / r->added,
                    ok ? "pass" : "**FAIL**");
        else
            fprintf(md, "| %.6g%s | %g | %d | %.4f | %.4f | %+.2e | %s | %.6f | %.6f | %+.2e | %+.3f | %+.4f | %s | %+.1e | "
                        "%.6f | %s |\n",
                    r->u_ratio, r->kind == 0 ? " (0.5 u_min)" : "", r->dt_ratio, r->steps, r->top / dx,
                    r->height_theory / dx, r->top / r->height_theory - 1, from_phi, r->phi_interior,
                    r->phi_theory, r->phi_interior / r->phi_theory - 1, r->drift / dx, r->rise / v_t, courant,
                    r->phi_max / phi_p - 1, r->out / r->added, ok ? "pass" : "**FAIL**");
    }
    fprintf(md, "\n");
    for (int k = 0; k < nbeds; ++k)
        if (beds[k].kind == 0)
            fprintf(md, "At 0.5 u_min, dt = %g tau_p: largest total kinetic energy %.3e J, largest |velocity_%s| "
                        "%.3e m/s over the run.\n\n", beds[k].dt_ratio, beds[k].ke_max, up_name(), beds[k].vy_max);
    fprintf(md, "![expanded height against u](%s/dense-fluidised.png)\n\n", link);
    fprintf(md, "The expanded height against u/v_t with the theory's curve (flat at the packed height below "
                "u_min). Data: `%s/dense-fluidised.dat`.\n\n", link);
    fprintf(md, "![the top against time](%s/dense-fluidised-history.png)\n\n"
                "![phi against height at the end](%s/dense-fluidised-profiles.png)\n\n"
                "For each dt: the monitor's top against time, and the mean phi of each row at the end of "
                "each run, with the theory's phi up to its H (dashed). Data: `%s/dense-fluidised-history.dat`, "
                "`%s/dense-fluidised-profiles.dat`.\n\n", link, link, link, link);
    fprintf(md, "### Summary\n\n");
    if (!failures) fprintf(md, "Every check above passed.\n\n");
    else {
        fprintf(md, "**%d run%s failed a check:**\n\n", failures, failures == 1 ? "" : "s");
        for (int k = 0; k < count; ++k)
            if (!column_ok(&runs[k]))
                fprintf(md, "- settling column, phi0 = %g, dt = %g tau_p (see its row)\n", runs[k].phi0, runs[k].dt_ratio);
        for (int k = 0; k < nbeds; ++k)
            if (!bed_ok(&beds[k]))
                fprintf(md, "- fluidised bed, u = %.6g v_t, dt = %g tau_p: top %.4f dy against %.4f, phi_in %.6f "
                            "against %.6f, %.6f of the particles out%s\n",
                        beds[k].u_ratio, beds[k].dt_ratio, beds[k].top / dx, beds[k].height_theory / dx,
                        beds[k].phi_interior, beds[k].phi_theory, beds[k].out / beds[k].added,
                        beds[k].kind == 1 && !beds[k].settled ? "; no equilibrium within the run" : "");
        fprintf(md, "\n");
    }
    fprintf(md, "%s\n", end_marker);
}

static void write_docs(const char *docs, const char *dir, const column_result *runs, int count, const bed_result *beds,
                       int nbeds, double u_min_ratio, int failures, double seconds) {
    char *old = read_all(docs);
    const char *b = old ? strstr(old, begin_marker) : NULL, *e = b ? strstr(b, end_marker) : NULL;
    FILE *md = fopen(docs, "w");
    if (!md) {
        fprintf(stderr, "dense_beds: cannot write %s\n", docs);
        exit(1);
    }
    if (b && e) {
        fwrite(old, 1, (size_t)(b - old), md);
        write_results(md, docs, dir, runs, count, beds, nbeds, u_min_ratio, failures, seconds);
        fputs(e + strlen(end_marker) + (e[strlen(end_marker)] == '\n'), md);
    } else {
        fprintf(md, "# Dense beds (`packing = on`)\n\n"
                    "With `packing = on` no cell's `volume_fraction` exceeds the packing limit Phi_p "
                    "(`packing.limit`, by default `collision.max_packing` = 0.64); see "
                    "[docs/model.md](model.md) for the model and [docs/parameters.md](parameters.md) for the "
                    "parameters. This page checks the limit in two dense "
                    "scenes, a settling column and a fluidised bed.\n\n"
                    "## The method\n\n(written by the lead; see src/model/packing.hpp)\n\n");
        write_results(md, docs, dir, runs, count, beds, nbeds, u_min_ratio, failures, seconds);
    }
    fclose(md);
    free(old);
    printf("wrote %s\n", docs);
}

/* ------------------------------------------------------------------------------------------------ */
int main(int argc, char **argv) {
    const char *docs = NULL, *dir = NULL;
    const char *part = NULL;
    double only_dt = 0, only_phi = 0;
    int quick = 0;
    program_options o = options_start(argc, argv, "dense_beds", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--quick")) quick = 1;
        else if (!strcmp(arg, "--docs")) docs = options_value(&o);
        else if (!strcmp(arg, "--out")) dir = options_value(&o);
        else if (!strcmp(arg, "--part")) part = options_value(&o);
        else if (!strcmp(arg, "--dim")) {
            dim = atoi(options_value(&o));
            if (dim != 2 && dim != 3) options_fail(&o, "--dim is 2 or 3");
        }
        else if (!strcmp(arg, "--dt")) only_dt = atof(options_value(&o));
        else if (!strcmp(arg, "--phi0")) only_phi = atof(options_value(&o));
        else options_unknown(&o);
    }
    if (docs && !dir) options_fail(&o, "--docs needs --out DIR for its plots");
    if (docs && quick) options_fail(&o, "--docs is for the full run, not --quick");
    if (docs && (part || only_dt > 0 || only_phi > 0)) options_fail(&o, "--docs is for the full run, not --part, --dt or --phi0");
    cols = dim == 3 ? NX_3D * NX_3D : NX;
    physics();
    const clock_t start = clock();
    const double u_min_ratio = pow(voidage(phi_p), exponent);
    printf("lumped %s: dense beds with packing = on (docs/dense-beds.md)\n", lpm_version_string());
    printf("d = %g m, rho_p = %g, rho_f = %g, mu = %g: tau_p = %.6g s, v_t = %.6g m/s; dx = dy = 10 v_t tau_p = %.6g m; "
           "n = %g, Phi_p = %g, u_min/v_t = %.6f\n",
           diameter, rho_p, rho_f, mu, tau_p, v_t, dx, exponent, phi_p, u_min_ratio);

    /* 1. the settling column */
    static const double phis[] = {0.1, 0.3};
    static const double full_dts[] = {0.01, 0.1, 1, 10}, quick_dts[] = {1, 10};
    const double *dts = quick ? quick_dts : full_dts;
    const int ndt = quick ? 2 : 4, ny_column = quick ? 32 : 128;
    column_result runs[8];
    int count = 0, failures = 0;
    printf("\nsettling column (%d-D): %d cells a row, %d rows, walls below and above\n", dim, cols, ny_column);
    printf("%-5s %-7s %7s %10s %10s %8s %9s %9s %10s %9s %11s %9s %5s %7s\n", "phi0", "dt/tau", "steps",
           "v/v_RZ-1", "bed/dy", "theory", "below", "above", "phi_max-1", "rest", "KE after", "mass", "ok", "s");
    for (int p = 0; p < 2; ++p)
        for (int d = 0; d < ndt; ++d) {
            if ((part && strcmp(part, "column")) || (only_dt > 0 && dts[d] != only_dt) ||
                (only_phi > 0 && phis[p] != only_phi))
                continue;
            column_result *r = &runs[count++];
            settle(phis[p], dts[d], ny_column, r);
            const int ok = column_ok(r);
            failures += !ok;
            printf("%-5g %-7g %7d %+10.2e %10.4f %8.4f %9.2e %9.2e %+10.1e %9d %11.3e %9.2e %5s %7.2f  "
                   "suspension %.2e, > 1 %% from t/tau_p = %.1f (-1: never)\n", r->phi0,
                   r->dt_ratio, r->steps, r->speed_error, r->bed / dx, r->bed_theory / dx, r->below_worst,
                   r->above_max, r->phi_max / phi_p - 1, r->ke_rest_step, r->ke_after,
                   (r->count_sum - r->ledger) / r->ledger, ok ? "pass" : "FAIL", r->seconds, r->suspension_dev,
                   r->onset < 0 ? -1 : r->onset / tau_p);
            fflush(stdout);
        }

    /* 2. the fluidised bed */
    /* 3-D beds expand further (eps = 1 - phi): 12 packed rows keep the one at 0.7 v_t in the box */
    const int bed_ny = quick ? 48 : 128, bed_rows = quick ? 8 : dim == 3 ? 12 : 16;
    static const double full_bed_dts[] = {1, 0.1, 10}, quick_bed_dts[] = {1};
    const double *bed_dts = quick ? quick_bed_dts : full_bed_dts;
    const int nbed_dt = quick ? 1 : 3;
    static const double full_us[] = {0.15, 0.3, 0.5, 0.7}, quick_us[] = {0.3};
    const double *us = quick ? quick_us : full_us;
    const int nu = quick ? 1 : 4;
    bed_result beds[MAX_BEDS];
    int nbeds = 0;
    const double duration = (quick ? 3000 : 30000) * tau_p; /* at most: the runs stop at equilibrium */
    max_duration = duration;
    out_duration = (quick ? 3000 : 20000) * tau_p;
    printf("\nfluidised bed (%d-D): %d cells a row, %d rows, %d packed rows, wall below, open top\n", dim, cols,
           bed_ny, bed_rows);
    printf("%-8s %-6s %6s %10s %10s %10s %10s %10s %9s %9s %10s %9s %5s %6s\n", "u/v_t", "dt/tau", "steps", "top/dy",
           "theory/dy", "top err", "phi_in", "phi theory", "phi err", "drift/dy", "phi_max-1", "out", "ok", "s");
    printf("(rise: the top's mean speed over the first 1000 tau_p, in v_t)\n");
    for (int d = 0; d < nbed_dt; ++d) {
        if ((part && strcmp(part, "bed")) || (only_dt > 0 && bed_dts[d] != only_dt)) continue;
        const int first = nbeds;
        fluidise(0.5 * u_min_ratio, 0, bed_ny, bed_rows, bed_dts[d], (quick ? 200 : 1000) * tau_p, &beds[nbeds++]);
        for (int k = 0; k < nu; ++k) fluidise(us[k], 1, bed_ny, bed_rows, bed_dts[d], duration, &beds[nbeds++]);
        fluidise(1.2, 2, bed_ny, bed_rows, bed_dts[d], out_duration, &beds[nbeds++]);
        for (int k = first; k < nbeds; ++k) {
            const bed_result *r = &beds[k];
            const int ok = bed_ok(r);
            failures += !ok;
            if (r->kind == 2)
                printf("%-8.5g %-6g %6d carried out (the run stops at 0.9999 out)      %10s %9s %9s %+10.1e %9.6f %5s %6.2f\n",
                       r->u_ratio, r->dt_ratio, r->steps, "", "", "", r->phi_max / phi_p - 1, r->out / r->added, yes(ok),
                       r->seconds);
            else
                printf("%-8.5g %-6g %6d %10.4f %10.4f %+10.5f %10.6f %10.6f %+9.5f %+9.4f %+10.1e %9.6f %5s %6.2f rise %+.5f%s\n",
                       r->u_ratio, r->dt_ratio, r->steps, r->top / dx, r->height_theory / dx,
                       r->top / r->height_theory - 1, r->phi_interior, r->phi_theory,
                       r->phi_interior / r->phi_theory - 1, r->drift / dx, r->phi_max / phi_p - 1,
                       r->out / r->added, yes(ok), r->seconds, r->rise / v_t, r->kind == 0 ? "  (0.5 u_min)" : "");
            if (r->kind == 0)
                printf("         at 0.5 u_min: largest total KE %.3e J/m, largest |vertical velocity| %.3e m/s\n", r->ke_max,
                       r->vy_max);
        }
        fflush(stdout);
    }
    const double seconds = (double)(clock() - start) / CLOCKS_PER_SEC;
    printf("\n%d check%s failed; %.1f s of CPU\n", failures, failures == 1 ? "" : "s", seconds);

    if (dir) {
        make_directory(dir);
        const int plot = have_gnuplot();
        if (!plot) fprintf(stderr, "dense_beds: gnuplot not found, no PNGs (apt-get install gnuplot-nox)\n");
        for (int p = 0; p < 2; ++p) plot_kynch(dir, runs, count, phis[p], plot);
        plot_fronts(dir, runs, count, plot);
        plot_fluidised(dir, beds, nbeds, u_min_ratio, plot);
        plot_fluidised_runs(dir, beds, nbeds, plot);
    }
    if (docs) write_docs(docs, dir, runs, count, beds, nbeds, u_min_ratio, failures, seconds);
    for (int k = 0; k < count; ++k) { free(runs[k].ts); free(runs[k].hs); free(runs[k].profile); }
    return failures ? 1 : 0;
}
