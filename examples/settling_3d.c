/* A 3-D host: particles settling through a steady ABC (Arnold-Beltrami-Childress) flow in a box
 * periodic in x and y, with a wall below and the top open; Schiller-Naumann drag and gravity
 * (0, 0, -9.81). Writes the particle fields as VTK image data (.vti, for ParaView) every K steps
 * and after the last, and a picture of the volume fraction on the vertical slice through the
 * middle of the box (with gnuplot, when it is installed). The same scene is written in Fortran
 * (examples/fortran/settling_3d.f90) and Python (examples/python/settling_3d.py); with --fields
 * all three write the count and velocity_z fields after the last step as raw doubles, and a test
 * checks that they agree bit for bit.
 *
 *   settling_3d [--steps N] [--every K] [--out DIR] [--fields FILE] */
#include "options.h"
#include "vti.h"

#include <lpm/lpm.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define CHECK(call)                                                                                \
    do {                                                                                           \
        lpm_status status_ = (call);                                                               \
        if (status_ != LPM_OK) {                                                                   \
            fprintf(stderr, "settling_3d: %s: %s (%s)\n", #call, lpm_status_name(status_), lpm_last_error()); \
            exit(1);                                                                               \
        }                                                                                          \
    } while (0)

/* A cube of side 1 m, 16 cells a side; one period of the ABC flow across it. */
enum { N = 16, CELLS = N * N * N, PARTICLES = 4000 };
static const double SIDE = 1.0, DT = 0.05, AMPLITUDE = 0.05, WAVENUMBER = 6.283185307179586; /* 2 pi / SIDE */

static double frac(double a) { return a - floor(a); }

/* The ABC flow u = (A sin kz + C cos ky, B sin kx + A cos kz, C sin ky + B cos kx) at the cell
 * centres, A = B = C; from tables of sin and cos along one axis (the Fortran and Python hosts
 * build the same tables, so all three hand the library the same bits). */
static void abc_flow(double *ux, double *uy, double *uz) {
    const double h = SIDE / N;
    double s[N], c[N];
    for (int i = 0; i < N; ++i) {
        s[i] = sin(WAVENUMBER * ((i + 0.5) * h));
        c[i] = cos(WAVENUMBER * ((i + 0.5) * h));
    }
    for (int k = 0; k < N; ++k)
        for (int j = 0; j < N; ++j)
            for (int i = 0; i < N; ++i) {
                const int cell = i + N * (j + N * k);
                ux[cell] = AMPLITUDE * s[k] + AMPLITUDE * c[j];
                uy[cell] = AMPLITUDE * s[i] + AMPLITUDE * c[k];
                uz[cell] = AMPLITUDE * s[j] + AMPLITUDE * c[i];
            }
}

static lpm_sim *create(void) {
    const double h = SIDE / N;
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", N));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", N));
    CHECK(lpm_scene_set_real(scene, "lattice.nz", N));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", h));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", h));
    CHECK(lpm_scene_set_real(scene, "lattice.dz", h));
    CHECK(lpm_scene_set_real(scene, "time.dt", DT));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 5e-4));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set(scene, "drag", "schiller-naumann"));
    CHECK(lpm_scene_set(scene, "gravity", "on"));
    CHECK(lpm_scene_set(scene, "boundary.xlo", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.xhi", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.ylo", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.yhi", "periodic"));
    CHECK(lpm_scene_set(scene, "boundary.zlo", "wall"));
    CHECK(lpm_scene_set(scene, "boundary.zhi", "open"));
    CHECK(lpm_scene_set_real(scene, "boundary.restitution", 0.2));
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);
    return sim;
}

/* A cloud at rest in the upper half of the box, from golden-ratio sequences. */
static void add_cloud(lpm_sim *sim) {
    static double x[PARTICLES], y[PARTICLES], z[PARTICLES], v[PARTICLES];
    for (int p = 0; p < PARTICLES; ++p) {
        x[p] = SIDE * frac(p * 0.6180339887498949);
        y[p] = SIDE * frac(p * 0.7548776662466927);
        z[p] = SIDE * (0.5 + 0.45 * frac(p * 0.5698402909980532));
        v[p] = 0;
    }
    CHECK(lpm_sim_add_particles(sim, PARTICLES, x, y, z, v, v, v));
}

/* DIR/volume_fraction_slice.dat, .gp and (with gnuplot) .png: phi on the x-z plane through the
 * middle of the box, cell j = N/2. */
static void plot_slice(const char *dir, const double *phi) {
    char path[1200];
    snprintf(path, sizeof path, "%s/volume_fraction_slice.dat", dir);
    FILE *f = fopen(path, "w");
    if (!f) { perror(path); exit(1); }
    const double h = SIDE / N;
    for (int k = 0; k < N; ++k) {
        for (int i = 0; i < N; ++i) fprintf(f, "%g %g %.9g\n", (i + 0.5) * h, (k + 0.5) * h, phi[i + N * (N / 2 + N * k)]);
        fprintf(f, "\n");
    }
    if (fclose(f) != 0) { perror(path); exit(1); }
    snprintf(path, sizeof path, "%s/volume_fraction_slice.gp", dir);
    f = fopen(path, "w");
    if (!f) { perror(path); exit(1); }
    fprintf(f, "set terminal pngcairo size 640,560\nset output 'volume_fraction_slice.png'\n"
               "set title 'volume fraction on the plane y = %g m (wall below, open above)'\n"
               "set xlabel 'x, m'\nset ylabel 'z, m'\nset size ratio -1\nset xrange [0:%g]\nset yrange [0:%g]\n"
               "set palette defined (0 'white', 1 '#3060c0', 2 '#102040')\nset cblabel '{/Symbol f}'\n"
               "plot 'volume_fraction_slice.dat' using 1:2:3 with image notitle\n",
            (N / 2 + 0.5) * h, SIDE, SIDE);
    if (fclose(f) != 0) { perror(path); exit(1); }
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        fprintf(stderr, "settling_3d: gnuplot not found, no PNG (apt-get install gnuplot-nox)\n");
        return;
    }
    char command[1300];
    snprintf(command, sizeof command, "cd '%s' && gnuplot volume_fraction_slice.gp", dir);
    if (system(command) != 0) fprintf(stderr, "settling_3d: gnuplot failed on %s/volume_fraction_slice.gp\n", dir);
}

static const char usage[] =
    "usage: settling_3d [--steps N] [--every K] [--out DIR] [--fields FILE]\n"
    "\n"
    "4000 particles settling from rest through a steady ABC flow in a 16^3 box, periodic in x and\n"
    "y, a wall below and open above, with Schiller-Naumann drag and gravity. Writes the particle\n"
    "fields as VTK image data (DIR/particles_NNNNN.vti, for ParaView) every K steps and after the\n"
    "last, and the volume fraction on the slice y = 0.53 m (DIR/volume_fraction_slice.dat, .gp\n"
    "and, with gnuplot, .png).\n"
    "\n"
    "  --steps N     steps of 0.05 s (default 160)\n"
    "  --every K     steps between two .vti files (default 20)\n"
    "  --out DIR     where the files go, created if need be (default settling-3d-out)\n"
    "  --fields FILE also the count and velocity_z fields after the last step, as raw doubles\n"
    "                (what settling_3d_f and settling_3d.py write)\n";

int main(int argc, char **argv) {
    int steps = 160, every = 20;
    const char *dir = "settling-3d-out", *fields_file = NULL;
    program_options o = options_start(argc, argv, "settling_3d", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--steps")) steps = (int)options_long(&o, 1, 99999);
        else if (!strcmp(arg, "--every")) every = (int)options_long(&o, 1, 99999);
        else if (!strcmp(arg, "--out")) dir = options_value(&o);
        else if (!strcmp(arg, "--fields")) fields_file = options_value(&o);
        else options_unknown(&o);
    }
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) { perror(dir); return 1; }
    lpm_sim *sim = create();
    static double ux[CELLS], uy[CELLS], uz[CELLS];
    abc_flow(ux, uy, uz);
    CHECK(lpm_sim_set_fluid_velocity(sim, CELLS, ux, uy, uz));
    add_cloud(sim);

    enum { FIELDS = 5 };
    const char *names[FIELDS] = {"count", "volume_fraction", "velocity_x", "velocity_y", "velocity_z"};
    static double fields[FIELDS][CELLS];
    const double *pointers[FIELDS];
    for (int f = 0; f < FIELDS; ++f) pointers[f] = fields[f];
    const double spacing[3] = {SIDE / N, SIDE / N, SIDE / N}, origin[3] = {0, 0, 0};
    for (int step = 1; step <= steps; ++step) {
        CHECK(lpm_sim_step(sim, 1));
        if (step % every && step != steps) continue;
        for (int f = 0; f < FIELDS; ++f) CHECK(lpm_sim_get_field(sim, names[f], CELLS, fields[f]));
        char path[1200];
        snprintf(path, sizeof path, "%s/particles_%05d.vti", dir, step);
        if (write_vti(path, N, N, N, spacing, origin, names, pointers, FIELDS) != 0) { perror(path); return 1; }
    }
    plot_slice(dir, fields[1]);
    if (fields_file) {
        FILE *out = fopen(fields_file, "wb");
        if (!out || fwrite(fields[0], sizeof fields[0], 1, out) != 1 || fwrite(fields[4], sizeof fields[4], 1, out) != 1 ||
            fclose(out) != 0) {
            fprintf(stderr, "settling_3d: cannot write %s\n", fields_file);
            return 1;
        }
    }
    double in = 0, out_top = 0, momentum_z = 0;
    CHECK(lpm_sim_get_real(sim, "particles", &in));
    CHECK(lpm_sim_get_real(sim, "particles_out_zhi", &out_top));
    CHECK(lpm_sim_get_real(sim, "momentum_z", &momentum_z));
    printf("settling_3d: %d steps; %.3f particles in the box, %.3f out through the top, momentum_z %.3g kg m/s; "
           "files in %s/\n", steps, in, out_top, momentum_z, dir);
    lpm_sim_destroy(sim);
    return fabs(in + out_top - PARTICLES) <= 1e-9 * PARTICLES ? 0 : 1;
}
