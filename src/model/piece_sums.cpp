// A run of pieces into consecutive cells' sums (model/piece_sums.hpp, add_lanes), and diffusion's
// merge of a run of cells' sources (merge_lanes): the loops the compiler vectorises. Compiled, like model/recombination.cpp, with -fno-math-errno
// -fno-trapping-math (CMakeLists.txt): the first piece's reference, a selection, is then a vector
// blend; no value changes.
#include "model/piece_sums.hpp"

#include <algorithm>

namespace lpm {

namespace {
template <int D>
LPM_HOT_INLINE void add_lanes_loop(SumsBlock<D>& block, int lane, int count, const PieceLanes& pieces) {
    // locals: a pointer loaded from `pieces` in the loop would be loaded again after each store
    const double* particles = pieces.particles;
    const double* velocities = pieces.velocity;
    const double* offsets = pieces.offset;
    const long stride = pieces.stride;
    LPM_SIMD
    for (int i = 0; i < count; ++i) {
        double velocity[D], offset[D];
        LPM_UNROLL
        for (int a = 0; a < D; ++a) {
            velocity[a] = velocities[a * stride + i];
            offset[a] = offsets[a * stride + i];
        }
        block.add_piece(lane + i, particles[i], velocity, offset);
    }
}

// Lanes [start, end) of the run into `into` from `lane`: the source run's cells from lane
// `from_lane` of block `from`, held where their bit of the block's marks `held` is set. The run's
// first source (kIntoEmpty) is merged into empty sums and writes every entry, so the run needs no
// clearing first and its old entries are not read.
template <int D, bool kIntoEmpty>
LPM_HOT_INLINE void merge_part(SumsBlock<D>& into, int lane, int start, int end, const SumsBlock<D>& from,
                               int from_lane, std::uint64_t held, double weight) {
    LPM_IVDEP
    for (int i = start; i < end; ++i) {
        const int t = lane + i, s = from_lane + (i - start);
        // a source without the mark counts no particles (its entries may be old)
        const bool is_held = (held >> s) & 1;
        const double other_count = is_held ? from.count[s] : 0.0;
        const auto other = [&](SumsEntry kind, int a) { return from.entry(kind, a, s); };
        const auto other_square = [&](int a, int b) { return from.velocity_square[a][b][s]; };
        if constexpr (kIntoEmpty) {
            double count = 0, entries[4][D] = {}, square[D][D] = {};  // [SumsEntry][axis]
            merge_entries<D>(
                count, [&](SumsEntry kind, int a) -> double& { return entries[static_cast<int>(kind)][a]; },
                [&](int a, int b) -> double& { return square[a][b]; }, other_count, other, other_square, weight);
            into.count[t] = count;
            for (int a = 0; a < D; ++a) {
                for (SumsEntry kind : {SumsEntry::reference_velocity, SumsEntry::reference_offset, SumsEntry::velocity,
                                       SumsEntry::offset})
                    into.entry(kind, a, t) = entries[static_cast<int>(kind)][a];
                for (int b = 0; b < D; ++b) into.velocity_square[a][b][t] = square[a][b];
            }
        } else {
            merge_entries<D>(
                into.count[t], [&](SumsEntry kind, int a) -> double& { return into.entry(kind, a, t); },
                [&](int a, int b) -> double& { return into.velocity_square[a][b][t]; }, other_count, other,
                other_square, weight);
        }
    }
}

template <int D>
LPM_HOT_INLINE std::uint64_t merge_lanes_loop(SumsBlock<D>& block, int lane, int count, long first,
                                              std::uint64_t marked, const SumsArray<D>& from,
                                              const std::uint64_t* from_marks, const MergeSource* sources,
                                              int nsources) {
    std::uint64_t any = marked;
    for (int k = 0; k < nsources; ++k) any |= marks_of(from_marks, first + sources[k].offset, count);
    if (!any) return 0;  // the scalar pass writes nothing here either
    for (int k = 0; k < nsources; ++k) {
        // the source run lies in one block or straddles two
        const long source = first + sources[k].offset;
        const std::size_t word = static_cast<std::size_t>(source) >> 6;
        const int from_lane = static_cast<int>(source & 63);
        const int split = std::min(count, 64 - from_lane);
        const SumsBlock<D>& here = from.block(word);
        const double weight = sources[k].weight;
        if (k == 0) merge_part<D, true>(block, lane, 0, split, here, from_lane, from_marks[word], weight);
        else merge_part<D, false>(block, lane, 0, split, here, from_lane, from_marks[word], weight);
        if (split == count) continue;
        const SumsBlock<D>& next = from.block(word + 1);
        if (k == 0) merge_part<D, true>(block, lane, split, count, next, 0, from_marks[word + 1], weight);
        else merge_part<D, false>(block, lane, split, count, next, 0, from_marks[word + 1], weight);
    }
    std::uint64_t reached = 0;
    LPM_SIMD_OR(reached)
    for (int i = 0; i < count; ++i) reached |= static_cast<std::uint64_t>(block.count[lane + i] > 0) << i;
    return reached;
}

template <int D>
LPM_TARGET_AVX512 std::uint64_t merge_lanes_avx512(SumsBlock<D>& block, int lane, int count, long first,
                                                   std::uint64_t marked, const SumsArray<D>& from,
                                                   const std::uint64_t* from_marks, const MergeSource* sources,
                                                   int nsources) {
    return merge_lanes_loop(block, lane, count, first, marked, from, from_marks, sources, nsources);
}

template <int D>
LPM_TARGET_AVX2 std::uint64_t merge_lanes_avx2(SumsBlock<D>& block, int lane, int count, long first,
                                               std::uint64_t marked, const SumsArray<D>& from,
                                               const std::uint64_t* from_marks, const MergeSource* sources,
                                               int nsources) {
    return merge_lanes_loop(block, lane, count, first, marked, from, from_marks, sources, nsources);
}

template <int D>
std::uint64_t merge_lanes_baseline(SumsBlock<D>& block, int lane, int count, long first, std::uint64_t marked,
                                   const SumsArray<D>& from, const std::uint64_t* from_marks,
                                   const MergeSource* sources, int nsources) {
    return merge_lanes_loop(block, lane, count, first, marked, from, from_marks, sources, nsources);
}

template <int D>
LPM_TARGET_AVX512 void add_lanes_avx512(SumsBlock<D>& block, int lane, int count, const PieceLanes& pieces) {
    add_lanes_loop(block, lane, count, pieces);
}

template <int D>
LPM_TARGET_AVX2 void add_lanes_avx2(SumsBlock<D>& block, int lane, int count, const PieceLanes& pieces) {
    add_lanes_loop(block, lane, count, pieces);
}

template <int D>
void add_lanes_baseline(SumsBlock<D>& block, int lane, int count, const PieceLanes& pieces) {
    add_lanes_loop(block, lane, count, pieces);
}
}  // namespace

template <int D>
void add_lanes(SumsBlock<D>& block, int lane, int count, const PieceLanes& pieces, BatchCode code) {
    switch (batch_build(code)) {
        case BatchBuild::avx512: return add_lanes_avx512(block, lane, count, pieces);
        case BatchBuild::avx2: return add_lanes_avx2(block, lane, count, pieces);
        default: return add_lanes_baseline(block, lane, count, pieces);
    }
}

template <int D>
std::uint64_t merge_lanes(SumsBlock<D>& block, int lane, int count, long first, std::uint64_t marked,
                          const SumsArray<D>& from, const std::uint64_t* from_marks, const MergeSource* sources,
                          int nsources, BatchCode code) {
    switch (batch_build(code)) {
        case BatchBuild::avx512:
            return merge_lanes_avx512(block, lane, count, first, marked, from, from_marks, sources, nsources);
        case BatchBuild::avx2:
            return merge_lanes_avx2(block, lane, count, first, marked, from, from_marks, sources, nsources);
        default: return merge_lanes_baseline(block, lane, count, first, marked, from, from_marks, sources, nsources);
    }
}

template std::uint64_t merge_lanes<2>(SumsBlock<2>&, int, int, long, std::uint64_t, const SumsArray<2>&,
                                      const std::uint64_t*, const MergeSource*, int, BatchCode);
template std::uint64_t merge_lanes<3>(SumsBlock<3>&, int, int, long, std::uint64_t, const SumsArray<3>&,
                                      const std::uint64_t*, const MergeSource*, int, BatchCode);
template void add_lanes<2>(SumsBlock<2>&, int, int, const PieceLanes&, BatchCode);
template void add_lanes<3>(SumsBlock<3>&, int, int, const PieceLanes&, BatchCode);

}  // namespace lpm
