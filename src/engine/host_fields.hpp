// The fields the host gives: the fluid velocity and the solid mask.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace lpm {

// Fields the host gives.
template <int D>
struct HostFields {
    std::array<std::vector<double>, D> fluid_velocity;
    std::vector<std::uint8_t> solid;
    long solid_cells = 0;

    void resize(long cells) {
        for (auto& a : fluid_velocity) a.assign(cells, 0.0);
        solid.assign(cells, 0);
        solid_cells = 0;
    }
};

}  // namespace lpm
