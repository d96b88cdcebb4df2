// A run of pieces into consecutive cells' sums (model/piece_sums.hpp, add_lanes): the loop the
// compiler vectorises. Compiled, like model/recombination.cpp, with -fno-math-errno
// -fno-trapping-math (CMakeLists.txt): the first piece's reference, a selection, is then a vector
// blend; no value changes.
#include "model/piece_sums.hpp"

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

template void add_lanes<2>(SumsBlock<2>&, int, int, const PieceLanes&, BatchCode);
template void add_lanes<3>(SumsBlock<3>&, int, int, const PieceLanes&, BatchCode);

}  // namespace lpm
