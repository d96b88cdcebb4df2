// A piece: part of a quasi-particle on its way from the cell it left to the cell it landed in,
// where the recombination [2.11-2.18] adds it to the sums of the new lump.
#pragma once

#include "base/cell_array.hpp"
#include "base/vec.hpp"

#include <vector>

namespace lpm {

template <int D>
struct Piece {
    long cell;         // the target cell (this box's index; the global one while it travels)
    double particles;  // N of the piece
    Vec<D> velocity;   // after the forces (and walls)
    Vec<D> offset;     // ds in the target cell [2.10]
    long source;       // the global index of the cell it left (the canonical order's key)
};

// A step's list of pieces: a large one in a mapping kept for the next list of its size, not on
// the heap (base/cell_array.hpp, ScratchAllocator, says why).
template <int D>
using PieceList = std::vector<Piece<D>, ScratchAllocator<Piece<D>>>;

}  // namespace lpm
