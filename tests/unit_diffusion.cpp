// Unit tests of diffusion's parts (model/diffusion.hpp, PieceSums::merge and merge_lanes in
// model/piece_sums.hpp): merging a cell's sums with a weight gives what adding its pieces one
// by one gives (to round-off), exactly for identical pieces, and an empty target takes the
// other's reference; a run of targets merged as one loop keeps the bits of the one-cell merge; a mirror is the sums of the mirrored pieces; the impact normal's reference
// piece is the largest weighted one, the first of equals; and the walks from every target of a
// line (walls, open and periodic sides, solid cells) send each source's mass, with what leaves
// by open sides, to exactly 1.
#include "model/diffusion.hpp"
#include "model/recombination.hpp"
#include "unit_sums_support.hpp"

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstring>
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

// The merge as the Eigen expressions of the version before merge_entries computed it (Eigen
// splits `Q += A + P1 + P2`, P products, into one addition per term): PieceSums::merge keeps these bits.
template <int D>
static void merge_as_eigen(PieceSums<D>& sums, const PieceSums<D>& other, double weight) {
    const double n = weight * other.count;
    if (!(n > 0)) return;
    if (sums.count == 0) {
        sums.reference_velocity = other.reference_velocity;
        sums.reference_offset = other.reference_offset;
        sums.count = n;
        sums.velocity = weight * other.velocity;
        sums.offset = weight * other.offset;
        sums.velocity_square = weight * other.velocity_square;
        return;
    }
    const Vec<D> dv = other.reference_velocity - sums.reference_velocity;
    const Vec<D> weighted = weight * other.velocity;
    const Vec<D> half = weighted + (0.5 * n) * dv;
    sums.count += n;
    sums.velocity += weighted + n * dv;
    sums.offset += weight * other.offset + n * (other.reference_offset - sums.reference_offset);
    sums.velocity_square.noalias() += weight * other.velocity_square + dv * half.transpose() + half * dv.transpose();
}

template <int D>
static void assert_same_bits(const PieceSums<D>& got, const PieceSums<D>& want, const char* where, int at) {
    double x = 0, y = 0;
    if (const char* what = first_differing_entry(got, want, x, y))
        fail_msg("%s %d, %s: %.17g vs %.17g", where, at, what, x, y);
}

// Random sums of a few pieces (none for some cells).
template <int D>
static PieceSums<D> random_sums(std::mt19937_64& random, int pieces) {
    std::uniform_real_distribution<double> unit(-1, 1);
    PieceSums<D> sums;
    for (int p = 0; p < pieces; ++p) {
        Vec<D> v, ds;
        for (int a = 0; a < D; ++a) {
            v[a] = 3 * unit(random);
            ds[a] = 0.4 * unit(random);
        }
        sums.add(std::ldexp(1.5 + unit(random), p - 2), v, ds);
    }
    return sums;
}

// Bit for bit: diffusion's merge of a run of targets (merge_lanes, model/piece_sums.cpp) against
// PieceSums::merge target by target, sources in order (as the pass's one-cell path), and that
// against the Eigen expressions of the version before, in each compilation of its loop: runs
// from any lane, sources whose runs straddle two blocks, unmarked sources holding old sums (NaN
// among them: never read as sums), empty sources, zero weights, targets holding old sums; a run
// that no source reaches and that holds no sums is left untouched.
template <int D>
static void check_merge_lanes(BatchCode code) {
    std::mt19937_64 random(29 + D);
    std::uniform_real_distribution<double> unit(0, 1);
    constexpr long kCells = 256;
    SumsArray<D> from(kCells);
    std::vector<std::uint64_t> marks(kCells / 64, 0);
    for (long c = 0; c < kCells; ++c) {
        const bool marked = random() % 5 != 0;
        PieceSums<D> sums = random_sums<D>(random, marked ? static_cast<int>(random() % 4) : 2);
        if (!marked && c % 7 == 0) sums.velocity[0] = std::nan("");  // old sums are not read
        from.set(c, sums);
        if (marked) marks[static_cast<std::size_t>(c / 64)] |= std::uint64_t{1} << (c % 64);
    }
    int runs = 0, untouched = 0, straddling = 0;
    for (int trial = 0; trial < 400; ++trial) {
        SumsArray<D> out(kCells);
        std::vector<PieceSums<D>> before(kCells);
        for (long c = 0; c < kCells; ++c) {
            before[static_cast<std::size_t>(c)] = random_sums<D>(random, 1);  // old sums everywhere
            out.set(c, before[static_cast<std::size_t>(c)]);
        }
        const long word = static_cast<long>(random() % (kCells / 64));
        const int lane = static_cast<int>(random() % 64), count = 1 + static_cast<int>(random() % (64 - lane));
        const long first = 64 * word + lane;
        const int nsources = 1 + static_cast<int>(random() % 5);
        std::vector<MergeSource> sources;
        for (int k = 0; k < nsources; ++k) {
            const long offset = static_cast<long>(random() % static_cast<unsigned long>(kCells - count + 1)) - first;
            const double weight = random() % 6 == 0 ? 0.0 : unit(random);
            sources.push_back({offset, weight});
            straddling += ((first + offset) % 64) + count > 64;
        }
        if (trial % 50 == 0) {  // no source holds sums
            for (MergeSource& source : sources) source.offset = 0;
            for (int i = 0; i < count; ++i) marks[static_cast<std::size_t>(word)] &= ~(std::uint64_t{1} << (lane + i));
        }
        // the run's lanes that hold old sums: none, all, or some
        const std::uint64_t all = ~std::uint64_t{0} >> (64 - count);
        const std::uint64_t marked = trial % 100 == 0 ? 0 : trial % 3 == 0 ? all & random() : all;
        std::vector<PieceSums<D>> want(static_cast<std::size_t>(count)), want_eigen(static_cast<std::size_t>(count));
        bool any = marked != 0;
        for (int i = 0; i < count; ++i)
            for (const MergeSource& source : sources) {
                const long s = first + i + source.offset;
                if (!((marks[static_cast<std::size_t>(s / 64)] >> (s % 64)) & 1)) continue;
                any = true;
                want[static_cast<std::size_t>(i)].merge(from.get(s), source.weight);
                merge_as_eigen(want_eigen[static_cast<std::size_t>(i)], from.get(s), source.weight);
            }
        const std::uint64_t reached = merge_lanes(out.block(static_cast<std::size_t>(word)), lane, count, first, marked,
                                                  from, marks.data(), sources.data(), nsources, code);
        for (long c = 0; c < kCells; ++c) {
            const long i = c - first;
            if (!any || i < 0 || i >= count) {  // outside the run, or a run with nothing to write
                assert_same_bits(out.get(c), before[static_cast<std::size_t>(c)], "untouched cell", static_cast<int>(c));
                continue;
            }
            assert_same_bits(out.get(c), want[static_cast<std::size_t>(i)], "target", static_cast<int>(i));
            assert_same_bits(want[static_cast<std::size_t>(i)], want_eigen[static_cast<std::size_t>(i)], "Eigen's", static_cast<int>(i));
            assert_true(((reached >> i) & 1) == (want[static_cast<std::size_t>(i)].count > 0));
        }
        if (!any) assert_true(reached == 0);
        runs += any;
        untouched += !any;
        if (trial % 50 == 0) {  // the marks back
            for (long c = 64 * word; c < 64 * word + 64; ++c)
                if (!(random() % 5 == 0)) marks[static_cast<std::size_t>(word)] |= std::uint64_t{1} << (c % 64);
        }
    }
    print_message("%d-D, %s code: %d runs the same bits, %d untouched, %d sources straddling blocks\n", D,
                  batch_build_name(code), runs, untouched, straddling);
    assert_true(untouched >= 2 && straddling > 100);
}

static void test_merge_lanes_keep_the_bits(void**) {
    for (BatchCode code : {BatchCode::best, BatchCode::avx2, BatchCode::baseline}) {
        check_merge_lanes<2>(code);
        check_merge_lanes<3>(code);
    }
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
        cmocka_unit_test(test_merge_lanes_keep_the_bits),
        cmocka_unit_test(test_mirror_is_the_mirrored_pieces),
        cmocka_unit_test(test_reference_piece_is_the_largest_weighted),
        cmocka_unit_test(test_walks_keep_mass),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
