// What the bit-for-bit tests of a cell's sums share (unit_core.cpp, unit_diffusion.cpp).
#pragma once

#include "model/piece_sums.hpp"

#include <cstring>

// The first entry whose bits differ between two cells' sums, its name and both values; nullptr
// where every entry has the same bits.
template <int D>
const char* first_differing_entry(const lpm::PieceSums<D>& got, const lpm::PieceSums<D>& want, double& x, double& y) {
    const char* what = nullptr;
    const auto same = [&](double a, double b, const char* name) {
        if (what || std::memcmp(&a, &b, sizeof a) == 0) return;
        what = name;
        x = a;
        y = b;
    };
    same(got.count, want.count, "N");
    for (int a = 0; a < D; ++a) {
        same(got.reference_velocity[a], want.reference_velocity[a], "reference velocity");
        same(got.reference_offset[a], want.reference_offset[a], "reference offset");
        same(got.velocity[a], want.velocity[a], "velocity sum");
        same(got.offset[a], want.offset[a], "offset sum");
        for (int b = 0; b < D; ++b) same(got.velocity_square(a, b), want.velocity_square(a, b), "square sum");
    }
    return what;
}
