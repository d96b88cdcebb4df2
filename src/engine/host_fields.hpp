// The fields the host gives: the fluid velocity and the solid mask.
#pragma once

#include "base/cell_array.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace lpm {

// Fields the host gives: the fluid velocity of the box's cells; the solid mask of the whole
// lattice (a piece's walk around solid cells beyond the box is the serial walk).
template <int D>
struct HostFields {
    std::array<CellValues, D> fluid_velocity;  // [axis][box cell]
    CellArray<std::uint8_t> solid;                    // [global cell]
    long solid_cells = 0;                               // in the whole lattice

    void resize(long cells, long lattice_cells) {
        for (auto& a : fluid_velocity) a = CellValues(static_cast<std::size_t>(cells));  // untouched pages
        solid = CellArray<std::uint8_t>(static_cast<std::size_t>(lattice_cells));
        solid_cells = 0;
    }
};

}  // namespace lpm
