// Unit tests of diffusion's parts (model/diffusion.hpp, PieceSums::merge in
// model/recombination.hpp): merging a cell's sums with a weight gives what adding its pieces one
// by one gives (to round-off), exactly for identical pieces, and an empty target takes the
// other's reference; a mirror is the sums of the mirrored pieces; the impact normal's reference
// piece is the largest weighted one, the first of equals; and the walks from every target of a
// line (walls, open and periodic sides, solid cells) send each source's mass, with what leaves
// by open sides, to exactly 1.
#include "model/diffusion.hpp"
#include "model/recombination.hpp"

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
extern "C" {
#include <cmocka.h>
}

using namespace lpm;

namespace {

struct Piece2 {
    double n;
    Vec<2> v, ds;
};

std::vector<Piece2> random_pieces(std::mt19937_64& random, int count) {
    std::uniform_real_distribution<double> unit(-1, 1);
    std::vector<Piece2> pieces;
    for (int i = 0; i < count; ++i)
        pieces.push_back({1 + 3 * (unit(random) + 1), Vec<2>(3 + unit(random), -2 + unit(random)),
                          Vec<2>(0.4 * unit(random), 0.4 * unit(random))});
    return pieces;
}

void assert_close(const LumpMoments<2>& a, const LumpMoments<2>& b, double tolerance) {
    assert_true(std::fabs(a.count - b.count) <= tolerance * b.count);
    assert_true((a.mean - b.mean).norm() <= tolerance * (1 + b.mean.norm()));
    assert_true((a.covariance - b.covariance).norm() <= tolerance * (1 + b.covariance.norm()));
    assert_true((a.offset - b.offset).norm() <= tolerance);
    assert_true(std::fabs(a.rms_speed - b.rms_speed) <= tolerance * b.rms_speed);
}

const Vec<2> kHalf(0.5, 0.5);

}  // namespace

// Two cells' sums merged with weights = their pieces added one by one with the weights.
static void test_merge_is_adding_the_pieces(void**) {
    std::mt19937_64 random(11);
    for (int trial = 0; trial < 200; ++trial) {
        const std::vector<Piece2> a = random_pieces(random, 1 + trial % 5), b = random_pieces(random, 1 + trial % 3);
        const double wa = 0.3 + 0.001 * trial, wb = 0.05;
        PieceSums<2> sa, sb, merged, direct;
        for (const Piece2& p : a) sa.add(p.n, p.v, p.ds);
        for (const Piece2& p : b) sb.add(p.n, p.v, p.ds);
        merged.merge(sa, wa);
        merged.merge(sb, wb);
        for (const Piece2& p : a) direct.add(wa * p.n, p.v, p.ds);
        for (const Piece2& p : b) direct.add(wb * p.n, p.v, p.ds);
        assert_close(finish(merged, kHalf), finish(direct, kHalf), 1e-13);
    }
}

// Identical pieces: no spread and the very velocity and offset, whatever the weights.
static void test_merge_of_identical_pieces_is_exact(void**) {
    const Vec<2> v(0.3, -0.7), ds(0.01, -0.2);
    PieceSums<2> a, b, merged;
    for (int i = 0; i < 3; ++i) a.add(1.5, v, ds);
    b.add(0.7, v, ds);
    merged.merge(a, 0.25);
    merged.merge(b, 0.6);
    merged.merge(a, 0.15);
    const LumpMoments<2> lump = finish(merged, kHalf);
    assert_true(lump.mean == v);
    assert_true(lump.offset == ds);
    assert_true(lump.covariance == Mat<2>::Zero());
    assert_true(lump.rms_speed == v.norm());
}

// An empty target takes the other's reference; nothing (no particles or no weight) changes nothing.
static void test_merge_into_empty_takes_the_reference(void**) {
    PieceSums<2> a, merged;
    a.add(2, Vec<2>(1, 2), Vec<2>(0.1, 0.2));
    a.add(1, Vec<2>(-1, 0), Vec<2>(0, 0));
    merged.merge(PieceSums<2>{}, 1);
    merged.merge(a, 0);
    assert_true(merged.count == 0);
    merged.merge(a, 0.5);
    assert_true(merged.reference_velocity == a.reference_velocity && merged.reference_offset == a.reference_offset);
    assert_true(merged.count == 1.5 && merged.velocity == 0.5 * a.velocity);
}

// The mirror of a cell's sums is the sums of its mirrored pieces (offset and velocity component
// reversed, the velocity times r per face).
static void test_mirror_is_the_mirrored_pieces(void**) {
    std::mt19937_64 random(3);
    const double r = 0.7;
    for (int reflections = 1; reflections <= 3; ++reflections)
        for (int axis = 0; axis < 2; ++axis) {
            const std::vector<Piece2> pieces = random_pieces(random, 4);
            PieceSums<2> sums, direct;
            const double position = reflections % 2 ? -1 : 1, velocity = position * std::pow(r, reflections);
            for (const Piece2& p : pieces) {
                sums.add(p.n, p.v, p.ds);
                Vec<2> v = p.v, ds = p.ds;
                v[axis] *= velocity;
                ds[axis] *= position;
                direct.add(p.n, v, ds);
            }
            mirror(sums, axis, reflections, r);
            assert_close(finish(sums, kHalf), finish(direct, kHalf), 1e-14);
        }
}

// [3.19] the reference piece carried through a pass: the largest weighted `largest`, ties to the
// first in the gather's order (NormalSums::add with the weighted count).
static void test_reference_piece_is_the_largest_weighted(void**) {
    NormalSums<2> target;
    const double weights[] = {0.2, 0.5, 0.2};
    const double largest[] = {4.0, 1.0, 4.0};
    const Vec<2> offsets[] = {Vec<2>(0.1, 0), Vec<2>(0.2, 0), Vec<2>(0.3, 0)};
    for (int i = 0; i < 3; ++i) target.add(weights[i] * largest[i], offsets[i]);
    assert_true(target.largest == 0.8 && target.largest_offset == offsets[0]);  // 0.8 > 0.5; the first 0.8
}

// Every target's walks both ways along a line give its sources and the weights; summed per
// source over all targets, with what the source's own walks send out of open sides, each
// source's weights make 1: mass is kept by the reversed walks. Walls, open and periodic sides,
// solid cells, and stencils wider than the gaps.
static void test_walks_keep_mass(void**) {
    const Side kinds[][2] = {{Side::Wall, Side::Wall}, {Side::Open, Side::Wall}, {Side::Periodic, Side::Periodic},
                             {Side::Open, Side::Open}};
    const double variances[] = {0.4, 1.0, 6.0, 40.0};
    const long n = 13;
    for (const auto& kind : kinds)
        for (double variance : variances)
            for (int with_solid = 0; with_solid < 2; ++with_solid) {
                const std::array<Side, 2> side{kind[0], kind[1]};
                std::vector<int> solid(static_cast<std::size_t>(n), 0);
                if (with_solid) solid[4] = solid[9] = 1;  // gaps of 4, 4 and 3 cells
                auto is_solid = [&](long x) { return solid[static_cast<std::size_t>(x)] != 0; };
                const DiffusionStencil stencil = diffusion_stencil(variance);
                const int reach = stencil.reach;
                std::vector<double> sent(static_cast<std::size_t>(n), 0.0);
                for (long t = 0; t < n; ++t) {
                    if (is_solid(t)) continue;
                    sent[static_cast<std::size_t>(t)] += stencil.at(0);
                    for (int direction = -1; direction <= 1; direction += 2) {
                        AxisWalk walk{t, direction};
                        for (int m = 1; m <= reach; ++m) {
                            walk.step(n, side, is_solid);
                            if (walk.out) {
                                for (int k = m; k <= reach; ++k) sent[static_cast<std::size_t>(t)] += stencil.at(k);
                                break;
                            }
                            assert_false(is_solid(walk.x));
                            sent[static_cast<std::size_t>(walk.x)] += stencil.at(m);  // from walk.x into t
                        }
                    }
                }
                for (long s = 0; s < n; ++s)
                    if (!is_solid(s)) assert_true(std::fabs(sent[static_cast<std::size_t>(s)] - 1.0) < 1e-14);
            }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_merge_is_adding_the_pieces),
        cmocka_unit_test(test_merge_of_identical_pieces_is_exact),
        cmocka_unit_test(test_merge_into_empty_takes_the_reference),
        cmocka_unit_test(test_mirror_is_the_mirrored_pieces),
        cmocka_unit_test(test_reference_piece_is_the_largest_weighted),
        cmocka_unit_test(test_walks_keep_mass),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
