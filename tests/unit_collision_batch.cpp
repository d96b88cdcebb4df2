// The kinetic collisions of a batch of cells (model/collision_batch.hpp) against kinetic_collisions
// (model/collisions.hpp) cell by cell: the same velocities, work and colliding particles (and the
// fractions untouched), bit for bit, in both compilations of the batch loop (AVX2 where the
// processor has it, and the baseline), in 2-D and 3-D, for every slot count, and on the cases where
// kinetic_collisions returns early or meets special values: no particles, no positive fraction,
// identical quasi-particles (theta = 0), a factor of exactly 1, a negative theta, -0 fractions and
// velocities, NaN and infinite velocities, counts and fractions. (Whole steps with the batch
// against the one-cell code: tests/unit_kick_batch.cpp.)
#include "model/collision_batch.hpp"
#include "model/collision_law.hpp"
#include "model/collisions.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>  // Debian's cmocka 1.1 header has no extern "C" of its own
}

using namespace lpm;

namespace {

void same(double batch, double cell, const char* what, int i, int k, int a) {
    if (std::memcmp(&batch, &cell, sizeof batch) != 0)
        fail_msg("cell %d, %s (slot %d, axis %d): %.17g (batch) vs %.17g (kinetic_collisions)", i, what, k, a, batch,
                 cell);
}

// Cell i of a batch by kind: 0-6 ordinary, the rest one special case each.
template <int D>
void fill_cell(KickBatch<D>& batch, int i, int kind, std::mt19937_64& random, double* radial) {
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    batch.count[i] = std::ldexp(1.0 + unit(random), 10);
    radial[i] = 1.0 + 2.0 * (1.0 + unit(random));
    for (int k = 0; k < batch.quasi; ++k) {
        batch.fraction[k][i] = (1.0 + unit(random)) / batch.quasi;
        for (int a = 0; a < D; ++a) batch.velocity[k][a][i] = 0.2 * unit(random) + (a == 0 ? 1.0 : 0.0);
    }
    const int last = batch.quasi - 1;
    switch (kind) {
        case 7: batch.count[i] = 0; break;
        case 8: batch.count[i] = -0.0; break;
        case 9:  // no positive fraction
            for (int k = 0; k < batch.quasi; ++k) batch.fraction[k][i] = k % 2 ? 0.0 : -0.0;
            break;
        case 10:  // the first slots empty: c-bar about a later one
            batch.fraction[0][i] = 0;
            if (batch.quasi > 2) batch.fraction[1][i] = -0.0;
            break;
        case 11:  // identical quasi-particles: theta = 0 exactly
            for (int k = 1; k < batch.quasi; ++k)
                for (int a = 0; a < D; ++a) batch.velocity[k][a][i] = batch.velocity[0][a][i];
            break;
        case 12:  // a factor of 1: the step too short to cool
            batch.count[i] = 1e-300;
            break;
        case 13:  // -0 velocities with an empty first slot
            batch.fraction[0][i] = 0;
            for (int k = 0; k < batch.quasi; ++k) batch.velocity[k][0][i] = -0.0;
            break;
        case 14: batch.velocity[last][D - 1][i] = NAN; break;
        case 15: batch.velocity[0][0][i] = INFINITY; break;
        case 16: batch.velocity[last][0][i] = -INFINITY; break;
        case 17: batch.count[i] = NAN; break;
        case 18: batch.count[i] = INFINITY; break;
        case 19: batch.fraction[last][i] = NAN; break;
        case 20: batch.fraction[0][i] = INFINITY; break;
        case 21: radial[i] = INFINITY; break;
        case 22:  // dense and hot: a factor well below 1
            radial[i] = 400;
            for (int k = 0; k < batch.quasi; ++k) batch.velocity[k][D - 1][i] *= 50.0;
            break;
        case 23:  // negative fractions after a positive one: theta < 0, whose root is NaN (factor not 1)
            for (int k = 1; k < batch.quasi; ++k) batch.fraction[k][i] = -2.0;
            for (int a = 0; a < D; ++a) batch.velocity[0][a][i] = batch.velocity[batch.quasi - 1][a][i];
            break;
        default: break;
    }
}

template <int D>
void check(BatchCode code) {
    Config config;
    config.collisions = true;
    config.collision_model = CollisionModel::Kinetic;
    config.diameter = 1e-3;
    config.dt = 0.01;
    config.particle_mass = 1.3e-6;
    const CollisionLaw law(0.8, 0.1, 0.1, D);
    const double cell_volume = D == 2 ? 1e-4 : 1e-6;
    const KineticCollisionParameters p = kinetic_collision_parameters(config, law, cell_volume);
    std::mt19937_64 random(7 + D);
    int collided = 0, early = 0;
    for (int round = 0; round < 3 * QuasiParticles<D>::kMax; ++round) {
        KickBatch<D> batch;
        batch.quasi = 1 + round % QuasiParticles<D>::kMax;
        batch.size = KickBatch<D>::kSize - round % 5;
        double radial[KickBatch<D>::kSize], work[KickBatch<D>::kSize], colliding[KickBatch<D>::kSize];
        for (int i = 0; i < batch.size; ++i) fill_cell<D>(batch, i, (i + round) % 24, random, radial);
        const KickBatch<D> before = batch;
        collide_kinetic_batch<D>(batch, radial, p, work, colliding, code);
        for (int i = 0; i < batch.size; ++i) {
            QuasiParticles<D> quasi;
            quasi.size = batch.quasi;
            for (int k = 0; k < batch.quasi; ++k) {
                quasi.fraction[k] = before.fraction[k][i];
                for (int a = 0; a < D; ++a) quasi.velocity[k][a] = before.velocity[k][a][i];
            }
            const Mat<D> covariance = Mat<D>::Zero();  // (the kinetic form does not read it)
            const CollisionCell<D> cell{before.count[i], before.count[i] / cell_volume, radial[i], Vec<D>::Zero(),
                                        &covariance};
            const CollisionOutcome outcome = kinetic_collisions<D>(quasi, cell, config, law);
            same(work[i], outcome.work, "W_c", i, -1, -1);
            same(colliding[i], outcome.colliding, "N_c", i, -1, -1);
            for (int k = 0; k < batch.quasi; ++k) {
                same(batch.fraction[k][i], quasi.fraction[k], "q", i, k, -1);
                for (int a = 0; a < D; ++a) same(batch.velocity[k][a][i], quasi.velocity[k][a], "c", i, k, a);
            }
            (outcome.colliding > 0 ? collided : early) += 1;
        }
    }
    // both arms were taken many times (each special kind returns early or collides)
    assert_true(collided > 200);
    assert_true(early > 100);
}

void test_kinetic_batch_keeps_the_bits(void**) {
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline}) {
        check<2>(code);
        check<3>(code);
    }
}

}  // namespace

// radial_distribution_batch against radial_distribution, bit for bit, in every compilation, for
// every radial function: volume fractions across (0, 1), near and above the clamp at the packing
// limit, tiny and subnormal ones (the root's argument subnormal), zeros of both signs, negative,
// infinite and NaN values, in batches of every length up to 64 and beyond.
static void test_radial_batch_keeps_the_bits(void**) {
    std::mt19937_64 random(23);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double max_packing = 0.64;
    std::vector<double> phi;
    for (int i = 0; i < 20000; ++i) {
        const int kind = i % 10;
        phi.push_back(kind == 0   ? unit(random) * 1e-300 * 1e-10  // subnormal
                      : kind == 1 ? std::ldexp(unit(random), -static_cast<int>(random() % 1000))
                      : kind == 2 ? max_packing * (1.0 - 1e-6 * unit(random) * 2.0)
                      : kind == 3 ? max_packing * (1.0 + unit(random))
                                  : unit(random) * max_packing);
    }
    for (double x : {0.0, -0.0, -1e-3, double(INFINITY), -double(INFINITY), double(NAN), 0x1p-1074, 1.0}) phi.push_back(x);
    int compared = 0;
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline})
        for (Radial radial : {Radial::A, Radial::B, Radial::C, Radial::H, Radial::CS})
            for (std::size_t first = 0; first < phi.size();) {
                const int n = static_cast<int>(std::min<std::size_t>(1 + (first * 7) % 90, phi.size() - first));
                std::vector<double> g(static_cast<std::size_t>(n));
                radial_distribution_batch(radial, phi.data() + first, n, max_packing, g.data(), code);
                for (int i = 0; i < n; ++i) {
                    const double one = radial_distribution(radial, phi[first + static_cast<std::size_t>(i)], max_packing);
                    if (std::memcmp(&one, &g[static_cast<std::size_t>(i)], sizeof one) != 0)
                        fail_msg("%s code, phi %.17g: %.17g (batch) vs %.17g", batch_build_name(code),
                                 phi[first + static_cast<std::size_t>(i)], g[static_cast<std::size_t>(i)], one);
                    ++compared;
                }
                first += static_cast<std::size_t>(n);
            }
    assert_true(compared == 15 * static_cast<int>(phi.size()));
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kinetic_batch_keeps_the_bits),
        cmocka_unit_test(test_radial_batch_keeps_the_bits),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
