// The fields the host gives: the fluid velocity and the solid mask.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace lpm {

// Fields the host gives: the fluid velocity of the box's cells; the solid mask of the whole
// lattice (a piece's walk around solid cells beyond the box is the serial walk).
template <int D>
struct HostFields {
    std::array<std::vector<double>, D> fluid_velocity;  // [axis][box cell]
    std::vector<std::uint8_t> solid;                    // [global cell]
    long solid_cells = 0;                               // in the whole lattice

    void resize(long cells, long lattice_cells) {
        for (auto& a : fluid_velocity) a.assign(cells, 0.0);
        solid.assign(lattice_cells, 0);
        solid_cells = 0;
    }
};

}  // namespace lpm
