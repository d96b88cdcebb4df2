/* A coupling example: an analytic fluid field (a decaying Taylor-Green vortex array with a mean
 * stream), particles injected at the inlet every step, the particle fields written as VTK image
 * data (.vti, for ParaView) every k steps, and a PNG snapshot of the volume fraction at the end.
 *
 *   coupling_vtk [--steps N] [--every K] [--out DIR]      (default 400, 40, coupling-out) */
#include "options.h"
#include "vti.h"

#include <lpm/lpm.h>

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define CHECK(call)                                                                                \
    do {                                                                                           \
        lpm_status status_ = (call);                                                               \
        if (status_ != LPM_OK) {                                                                   \
            fprintf(stderr, "coupling_vtk: %s: %s (%s)\n", #call, lpm_status_name(status_), lpm_last_error()); \
            exit(1);                                                                               \
        }                                                                                          \
    } while (0)

enum { NX = 120, NY = 60 };
static const double DX = 0.01, DT = 0.005;

/* --- a PNG writer with stored (uncompressed) deflate blocks: no zlib needed ---------------- */
static uint32_t crc_table[256];
static void crc_init(void) {
    for (uint32_t n = 0; n < 256; ++n) {
        uint32_t c = n;
        for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc_table[n] = c;
    }
}
static uint32_t crc(uint32_t c, const unsigned char *data, size_t n) {
    for (size_t i = 0; data && i < n; ++i) c = crc_table[(c ^ data[i]) & 0xff] ^ (c >> 8);
    return c;
}
static void put32(unsigned char *p, uint32_t v) { p[0] = v >> 24; p[1] = v >> 16; p[2] = v >> 8; p[3] = (unsigned char)v; }
static void chunk(FILE *f, const char *type, const unsigned char *data, size_t n) {
    unsigned char head[8];
    put32(head, (uint32_t)n);
    memcpy(head + 4, type, 4);
    fwrite(head, 1, 8, f);
    if (n) fwrite(data, 1, n, f);
    uint32_t c = crc(crc(0xffffffffu, head + 4, 4), data, n) ^ 0xffffffffu;
    unsigned char tail[4];
    put32(tail, c);
    fwrite(tail, 1, 4, f);
}
static void write_png(const char *path, const unsigned char *rgb, int width, int height) {
    const size_t row = 1 + 3 * (size_t)width, raw = row * height;
    const size_t blocks = (raw + 65534) / 65535;
    unsigned char *z = malloc(2 + raw + 5 * blocks + 4), *scan = malloc(raw);
    if (!z || !scan) exit(1);
    for (int y = 0; y < height; ++y) {
        scan[y * row] = 0; /* filter: none */
        memcpy(scan + y * row + 1, rgb + (size_t)y * 3 * width, 3 * (size_t)width);
    }
    size_t at = 0;
    z[at++] = 0x78; z[at++] = 0x01;
    uint32_t a = 1, b = 0;
    for (size_t done = 0; done < raw;) {
        const size_t n = raw - done < 65535 ? raw - done : 65535;
        z[at++] = done + n == raw; /* BFINAL, stored */
        z[at++] = n & 0xff; z[at++] = n >> 8; z[at++] = ~n & 0xff; z[at++] = (~n >> 8) & 0xff;
        memcpy(z + at, scan + done, n);
        for (size_t i = 0; i < n; ++i) { a = (a + scan[done + i]) % 65521; b = (b + a) % 65521; }
        at += n;
        done += n;
    }
    put32(z + at, (b << 16) | a);
    at += 4;
    FILE *f = fopen(path, "wb");
    if (!f) { perror(path); exit(1); }
    static const unsigned char signature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    fwrite(signature, 1, 8, f);
    unsigned char header[13];
    put32(header, (uint32_t)width);
    put32(header + 4, (uint32_t)height);
    header[8] = 8; header[9] = 2; header[10] = header[11] = header[12] = 0; /* 8-bit RGB */
    chunk(f, "IHDR", header, 13);
    chunk(f, "IDAT", z, at);
    chunk(f, "IEND", NULL, 0);
    if (fclose(f) != 0) { perror(path); exit(1); }
    free(z);
    free(scan);
}

/* The volume fraction as an image, 4 pixels per cell, white (0) to dark blue (max). */
static void snapshot_png(const char *path, const double *phi) {
    enum { S = 4 };
    static unsigned char rgb[NX * S * NY * S * 3];
    double top = 1e-30;
    for (int c = 0; c < NX * NY; ++c) if (phi[c] > top) top = phi[c];
    for (int y = 0; y < NY * S; ++y)
        for (int x = 0; x < NX * S; ++x) {
            const double t = phi[x / S + NX * (NY - 1 - y / S)] / top; /* y up */
            unsigned char *p = rgb + 3 * ((size_t)y * NX * S + x);
            p[0] = (unsigned char)(255 * (1 - t)); p[1] = (unsigned char)(255 * (1 - 0.8 * t)); p[2] = (unsigned char)(255 * (1 - 0.4 * t));
        }
    write_png(path, rgb, NX * S, NY * S);
}

static const char usage[] =
    "usage: coupling_vtk [--steps N] [--every K] [--out DIR]\n"
    "\n"
    "Particles injected at the inlet of a decaying Taylor-Green vortex array with a mean stream,\n"
    "stepped with Schiller-Naumann drag, gravity and collisions. Writes the particle fields as VTK\n"
    "image data (DIR/particles_NNNNN.vti, for ParaView) every K steps and after the last, and a\n"
    "picture of the volume fraction at the end (DIR/volume_fraction.png).\n"
    "\n"
    "  --steps N  steps of 0.005 s (default 400)\n"
    "  --every K  steps between two .vti files (default 40)\n"
    "  --out DIR  where the files go, created if need be (default coupling-out)\n";

int main(int argc, char **argv) {
    int steps = 400, every = 40;
    const char *dir = "coupling-out";
    program_options o = options_start(argc, argv, "coupling_vtk", usage);
    for (const char *arg; (arg = options_next(&o));) {
        if (!strcmp(arg, "--steps")) steps = (int)options_long(&o, 1, 99999);
        else if (!strcmp(arg, "--every")) every = (int)options_long(&o, 1, 99999);
        else if (!strcmp(arg, "--out")) dir = options_value(&o);
        else options_unknown(&o);
    }
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) { perror(dir); return 1; }
    crc_init();
    lpm_scene *scene = NULL;
    lpm_sim *sim = NULL;
    CHECK(lpm_scene_create(&scene));
    CHECK(lpm_scene_set_real(scene, "lattice.nx", NX));
    CHECK(lpm_scene_set_real(scene, "lattice.ny", NY));
    CHECK(lpm_scene_set_real(scene, "lattice.dx", DX));
    CHECK(lpm_scene_set_real(scene, "lattice.dy", DX));
    CHECK(lpm_scene_set_real(scene, "time.dt", DT));
    CHECK(lpm_scene_set_real(scene, "particle.diameter", 3e-4));
    CHECK(lpm_scene_set_real(scene, "particle.density", 2500));
    CHECK(lpm_scene_set(scene, "drag", "schiller-naumann"));
    CHECK(lpm_scene_set(scene, "gravity", "on"));
    CHECK(lpm_scene_set(scene, "collisions", "on"));
    CHECK(lpm_scene_set(scene, "boundary.ylo", "wall"));
    CHECK(lpm_scene_set(scene, "boundary.yhi", "wall"));
    CHECK(lpm_sim_create(scene, &sim));
    lpm_scene_destroy(scene);

    static double ux[NX * NY], uy[NX * NY];
    static double fields[6][NX * NY];
    const char *names[6] = {"count", "volume_fraction", "velocity_x", "velocity_y", "granular_temperature",
                            "fluid_force_y"};
    const double *pointers[6];
    for (int k = 0; k < 6; ++k) pointers[k] = fields[k];
    uint64_t seed = 3;
    for (int step = 0; step < steps; ++step) {
        const double t = step * DT, k = 2 * M_PI / (0.3), decay = exp(-0.5 * t), U = 0.15;
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i) {
                const double x = (i + 0.5) * DX, y = (j + 0.5) * DX;
                ux[i + NX * j] = U + 0.3 * decay * sin(k * x) * cos(k * y);
                uy[i + NX * j] = -0.3 * decay * cos(k * x) * sin(k * y);
            }
        CHECK(lpm_sim_set_fluid_velocity(sim, NX * NY, ux, uy, NULL));
        enum { INJECT = 50 };
        double px[INJECT], py[INJECT], pvx[INJECT], pvy[INJECT];
        for (int p = 0; p < INJECT; ++p) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            px[p] = 0.02 * (double)(seed >> 11) * 0x1.0p-53;
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            py[p] = 0.15 + 0.3 * (double)(seed >> 11) * 0x1.0p-53;
            pvx[p] = U;
            pvy[p] = 0;
        }
        CHECK(lpm_sim_add_particles(sim, INJECT, px, py, NULL, pvx, pvy, NULL));
        CHECK(lpm_sim_step(sim, 1));
        if ((step + 1) % every == 0 || step + 1 == steps) {
            for (int f = 0; f < 6; ++f) CHECK(lpm_sim_get_field(sim, names[f], NX * NY, fields[f]));
            char path[1024];
            snprintf(path, sizeof path, "%s/particles_%05d.vti", dir, step + 1);
            static const double spacing[3] = {DX, DX, 1}, origin[3] = {0, 0, 0};
            if (write_vti(path, NX, NY, 0, spacing, origin, names, pointers, 6) != 0) {
                perror(path);
                return 1;
            }
        }
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/volume_fraction.png", dir);
    snapshot_png(path, fields[1]);
    double in = 0, out = 0, added = 0;
    CHECK(lpm_sim_get_real(sim, "particles", &in));
    CHECK(lpm_sim_get_real(sim, "particles_out", &out));
    CHECK(lpm_sim_get_real(sim, "particles_added", &added));
    printf("coupling_vtk: %d steps; %.0f added, %.3f in the lattice, %.3f out; files in %s/\n", steps, added, in, out, dir);
    lpm_sim_destroy(sim);
    return fabs(in + out - added) <= 1e-9 * added ? 0 : 1;
}
