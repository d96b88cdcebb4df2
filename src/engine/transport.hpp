// Everything that crosses the box of a lattice goes through a Transport: the pieces that leave
// the box, the step's totals, the agreement on whether a step succeeded, and the state gathered
// for a checkpoint. A serial lattice is the whole lattice, so SerialTransport hands nothing over
// and reduces in place; a distributed lattice (the MPI library) plugs in its own, and nothing
// else in the engine needs to know how many boxes there are.
#pragma once

#include "base/error.hpp"
#include "engine/piece.hpp"
#include "engine/totals.hpp"

#include <cstdint>
#include <vector>

namespace lpm {

template <int D>
class Transport {
public:
    virtual ~Transport() = default;
    // Hands over the pieces that left this box (`leaving`, in canonical order, target cells in
    // the global lattice's numbering) and fills `arriving` with the pieces other boxes sent here
    // (target cells in this box's numbering), in the canonical order of their sources.
    virtual void exchange_pieces(std::vector<Piece<D>>& leaving, std::vector<Piece<D>>& arriving) = 0;
    // Adds the step's per-block totals of every box to `totals`, block by block in the global
    // lattice's order, so the sum has the same bits for any tiling.
    virtual void reduce_totals(const std::vector<CellTotals<D>>& blocks, Totals& totals) = 0;
    // Whether every box's part of a phase of the step succeeded: returns the failure that every
    // box reports (that of the lowest cell of the global lattice), or nullptr.
    virtual const Error* agree(const Error* local) = 0;
    // Turns this box's checkpoint payload into the whole lattice's (on the box that writes it).
    virtual void gather(std::vector<std::uint8_t>& payload) = 0;
};

template <int D>
class SerialTransport final : public Transport<D> {
public:
    void exchange_pieces(std::vector<Piece<D>>& leaving, std::vector<Piece<D>>& arriving) override {
        // the boundaries keep every piece inside the one box (or count it out of an open side)
        if (!leaving.empty()) fail(Errc::internal, "a piece left a serial lattice's box");
        arriving.clear();
    }
    void reduce_totals(const std::vector<CellTotals<D>>& blocks, Totals& totals) override {
        for (const CellTotals<D>& block : blocks) accumulate(totals, block);
    }
    const Error* agree(const Error* local) override { return local; }
    void gather(std::vector<std::uint8_t>&) override {}
};

}  // namespace lpm
