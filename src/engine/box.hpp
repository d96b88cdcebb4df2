// The box of a lattice that one simulation owns: cells lo <= index < lo + extent on each axis of
// the global lattice (all of it on a serial lattice). The box's cells are numbered x fastest
// within the box; since the box is a product of ranges, that numbering ascends with the global
// one, so "in cell order" means the same thing in both.
#pragma once

#include "model/lattice.hpp"

#include <algorithm>
#include <array>

namespace lpm {

template <int D>
struct Box {
    std::array<long, D> lo{};
    std::array<long, D> extent{};
    std::array<long, D> lattice{};  // the global lattice's cells per axis
    bool whole = true;              // the box is the whole lattice: both numberings agree

    static Box of_lattice(const Lattice<D>& global) {
        Box box;
        box.lattice = global.cells;
        box.extent = global.cells;
        return box;
    }
    static Box part_of(const Lattice<D>& global, const std::array<long, D>& lo, const std::array<long, D>& hi) {
        Box box;
        box.lattice = global.cells;
        box.lo = lo;
        for (int a = 0; a < D; ++a) {
            box.extent[a] = hi[a] - lo[a];
            box.whole = box.whole && lo[a] == 0 && hi[a] == global.cells[a];
        }
        return box;
    }

    long size() const {
        long count = 1;
        for (int a = 0; a < D; ++a) count *= extent[a];
        return count;
    }
    std::array<long, D> global_coordinates(long local) const {
        std::array<long, D> cell{};
        for (int a = 0; a < D; ++a) {
            cell[a] = lo[a] + local % extent[a];
            local /= extent[a];
        }
        return cell;
    }
    long global_index(long local) const {
        if (whole) return local;
        const std::array<long, D> cell = global_coordinates(local);
        long index = 0;
        for (int a = D - 1; a >= 0; --a) index = index * lattice[a] + cell[a];
        return index;
    }
    // The box's index of global cell `global`, or -1 where the box does not hold it.
    long local_index(long global) const {
        if (whole) return global;
        long index = 0, stride = 1;
        for (int a = 0; a < D; ++a) {
            const long c = global % lattice[a] - lo[a];
            global /= lattice[a];
            if (c < 0 || c >= extent[a]) return -1;
            index += c * stride;
            stride *= extent[a];
        }
        return index;
    }
    // One axis's geometry: the box's cells along it, and the strides of a step along it in the
    // box's and in the lattice's numbering.
    struct Line {
        int axis;
        long lo, hi;
        long local_stride, global_stride;
    };
    Line line(int axis) const {
        Line line{axis, lo[axis], lo[axis] + extent[axis], 1, 1};
        for (int b = 0; b < axis; ++b) {
            line.local_stride *= extent[b];
            line.global_stride *= lattice[b];
        }
        return line;
    }
    // From global cell `at` of the box (global index `global`) to the next cell of the box, x fastest.
    void advance(std::array<long, D>& at, long& global) const {
        ++global;
        if (++at[0] < lo[0] + extent[0]) return;
        at[0] = lo[0];
        for (int a = 1; a < D; ++a) {
            if (++at[a] < lo[a] + extent[a]) break;
            at[a] = lo[a];
        }
        global = 0;
        for (int a = D - 1; a >= 0; --a) global = global * lattice[a] + at[a];
    }
    // How many of the box's cells have a global index below `global` (0 <= global <= cells).
    long count_below(long global) const {
        long total_cells = 1;
        for (int a = 0; a < D; ++a) total_cells *= lattice[a];
        if (global >= total_cells) return size();
        std::array<long, D> cell{};
        for (int a = 0; a < D; ++a) {
            cell[a] = global % lattice[a];
            global /= lattice[a];
        }
        long count = 0;
        for (int a = D - 1; a >= 0; --a) {
            long layer = 1;  // the box's cells in one layer across axis a
            for (int b = 0; b < a; ++b) layer *= extent[b];
            count += std::min(std::max(cell[a] - lo[a], 0L), extent[a]) * layer;
            if (cell[a] < lo[a] || cell[a] >= lo[a] + extent[a]) break;
        }
        return count;
    }
};

}  // namespace lpm
