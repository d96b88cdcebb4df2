// A cell's sums as bytes for another box (diffusion's fetch, engine/diffusion_passes.hpp): the
// count, reference velocity and offset, the three sums, and the impact normal's data where it is
// kept (collision.normal = paper), as doubles in that order.
#pragma once

#include "base/bytes.hpp"
#include "model/piece_sums.hpp"
#include "model/recombination.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lpm {

template <int D>
constexpr std::size_t sums_record_doubles(bool track_normal) {
    return 1 + 4 * D + D * D + (track_normal ? 1 + D : 0);
}

template <int D>
void pack_sums(std::vector<std::uint8_t>& bytes, const PieceSums<D>& sums, const NormalSums<D>& normal,
               bool track_normal) {
    put(bytes, sums.count);
    for (int a = 0; a < D; ++a) {
        put(bytes, sums.reference_velocity[a]);
        put(bytes, sums.reference_offset[a]);
        put(bytes, sums.velocity[a]);
        put(bytes, sums.offset[a]);
        for (int b = 0; b < D; ++b) put(bytes, sums.velocity_square(a, b));
    }
    if (!track_normal) return;
    put(bytes, normal.largest);
    for (int a = 0; a < D; ++a) put(bytes, normal.largest_offset[a]);
}

// The record at `in` (advanced past it); `normal` is read only where it is kept.
template <int D>
void unpack_sums(const std::uint8_t*& in, PieceSums<D>& sums, NormalSums<D>& normal, bool track_normal) {
    sums.count = take<double>(in);
    for (int a = 0; a < D; ++a) {
        sums.reference_velocity[a] = take<double>(in);
        sums.reference_offset[a] = take<double>(in);
        sums.velocity[a] = take<double>(in);
        sums.offset[a] = take<double>(in);
        for (int b = 0; b < D; ++b) sums.velocity_square(a, b) = take<double>(in);
    }
    if (!track_normal) return;
    normal.largest = take<double>(in);
    for (int a = 0; a < D; ++a) normal.largest_offset[a] = take<double>(in);
}

}  // namespace lpm
