// The sums of the pieces that enter one cell [2.11-2.15], from which recombination makes its lump
// (model/recombination.hpp). Sums are taken about a reference (the first piece's velocity and
// offset), so identical pieces give sigma = 0 and v-bar = v exactly, and no large moment cancels
// against another [MODEL §3]. A lattice's sums are kept entry by entry in blocks of 64 cells (a
// word of the recombiner's marks), so that a run of pieces into consecutive cells is one loop the
// compiler vectorises, and recombination reads a full word's sums where they are.
#pragma once

#include "base/batch_loops.hpp"
#include "base/cell_array.hpp"
#include "base/vec.hpp"

#include <cstddef>
#include <cstring>

namespace lpm {

// The entries of a cell's sums but N and the squares, per axis (add_piece_entries).
enum class SumsEntry { reference_velocity, reference_offset, velocity, offset };

// One piece of n > 0 particles at velocity v and offset ds into a cell's sums, whose entries
// `entry(kind, a)` and `square(a, b)` give: the one formula of PieceSums::add_piece and of a
// SumsBlock's lane, in plain doubles, so that a loop of it over lanes vectorises (add_lanes).
// The first piece sets the reference by a selection, not a branch.
template <int D, class Entry, class Square>
LPM_HOT_INLINE void add_piece_entries(double& count, Entry&& entry, Square&& square, double n, const double (&v)[D],
                                      const double (&ds)[D]) {
    const bool first = count == 0;
    double dv[D], dds[D];
    for (int a = 0; a < D; ++a) {
        double& reference_velocity = entry(SumsEntry::reference_velocity, a);
        double& reference_offset = entry(SumsEntry::reference_offset, a);
        reference_velocity = first ? v[a] : reference_velocity;
        reference_offset = first ? ds[a] : reference_offset;
        dv[a] = v[a] - reference_velocity;
        dds[a] = ds[a] - reference_offset;
    }
    count += n;
    for (int a = 0; a < D; ++a) {
        entry(SumsEntry::velocity, a) += n * dv[a];
        entry(SumsEntry::offset, a) += n * dds[a];
    }
    // (n dv_a) dv_b entry by entry: the products Eigen's outer product forms (the same bits)
    for (int b = 0; b < D; ++b)
        for (int a = 0; a < D; ++a) square(a, b) += (n * dv[a]) * dv[b];
}

template <int D>
struct PieceSums {
    double count = 0;           // N = sum N^i
    Vec<D> reference_velocity = Vec<D>::Zero();
    Vec<D> reference_offset = Vec<D>::Zero();
    Vec<D> velocity = Vec<D>::Zero();   // sum N^i (v_i - v_ref)
    Vec<D> offset = Vec<D>::Zero();     // sum N^i (ds_i - ds_ref)
    Mat<D> velocity_square = Mat<D>::Zero();  // sum N^i (v_i - v_ref)(v_i - v_ref)^T

    // Pieces must arrive in the canonical order (source cell, then quasi-particle; binning:
    // input order). A piece with no particles is no piece: it sets no reference.
    LPM_HOT_INLINE void add(double n, const Vec<D>& v, const Vec<D>& ds) {
        if (n > 0) add_piece(n, v, ds);
    }
    // add() of a piece known to have particles (n > 0).
    LPM_HOT_INLINE void add_piece(double n, const Vec<D>& v, const Vec<D>& ds) {
        double velocity_of[D], offset_of[D];
        for (int a = 0; a < D; ++a) {
            velocity_of[a] = v[a];
            offset_of[a] = ds[a];
        }
        add_piece_entries<D>(
            count,
            [&](SumsEntry entry, int a) -> double& {
                switch (entry) {
                    case SumsEntry::reference_velocity: return reference_velocity[a];
                    case SumsEntry::reference_offset: return reference_offset[a];
                    case SumsEntry::velocity: return velocity[a];
                    default: return offset[a];
                }
            },
            [&](int a, int b) -> double& { return velocity_square(a, b); }, n, velocity_of, offset_of);
    }
    // A whole lump of n particles with mean v, covariance `spread` and offset ds: the same sums
    // as its particles would give one by one (the packing overflow moves lumps, not pieces).
    void add_lump(double n, const Vec<D>& v, const Mat<D>& spread, const Vec<D>& ds) {
        if (!(n > 0)) return;
        add(n, v, ds);
        velocity_square.noalias() += n * spread;
    }
    // `weight` times another cell's sums (diffusion's passes, engine/diffusion_passes.hpp), taken
    // about this reference (an empty one takes the other's): with d = v_ref' - v_ref,
    // V += w (V' + N' d), Q += w (Q' + d V'^T + V' d^T + N' d d^T), likewise the offsets' V.
    LPM_HOT_INLINE void merge(const PieceSums& other, double weight) {
        const double n = weight * other.count;
        if (!(n > 0)) return;
        if (count == 0) {
            reference_velocity = other.reference_velocity;
            reference_offset = other.reference_offset;
            count = n;
            velocity = weight * other.velocity;
            offset = weight * other.offset;
            velocity_square = weight * other.velocity_square;
            return;
        }
        const Vec<D> dv = other.reference_velocity - reference_velocity;
        const Vec<D> weighted = weight * other.velocity;
        const Vec<D> half = weighted + (0.5 * n) * dv;  // d V'^T + V' d^T + N' d d^T = d h^T + h d^T
        count += n;
        velocity += weighted + n * dv;
        offset += weight * other.offset + n * (other.reference_offset - reference_offset);
        velocity_square.noalias() += weight * other.velocity_square + dv * half.transpose() + half * dv.transpose();
    }
};

// A PieceSums of zero bytes is the empty one.
template <int D>
struct ZeroBytesAreValue<PieceSums<D>> : std::true_type {};

// The sums of 64 consecutive cells, entry by entry (structure of arrays): the entries of
// PieceSums, lane i for the block's i-th cell.
template <int D>
struct SumsBlock {
    static constexpr int kLanes = 64;
    double count[kLanes];
    double reference_velocity[D][kLanes], reference_offset[D][kLanes], velocity[D][kLanes], offset[D][kLanes];
    double velocity_square[D][D][kLanes];  // [a][b]: entry (a, b)

    LPM_HOT_INLINE PieceSums<D> get(int lane) const {
        PieceSums<D> sums;
        sums.count = count[lane];
        for (int a = 0; a < D; ++a) {
            sums.reference_velocity[a] = reference_velocity[a][lane];
            sums.reference_offset[a] = reference_offset[a][lane];
            sums.velocity[a] = velocity[a][lane];
            sums.offset[a] = offset[a][lane];
            for (int b = 0; b < D; ++b) sums.velocity_square(a, b) = velocity_square[a][b][lane];
        }
        return sums;
    }
    LPM_HOT_INLINE void set(int lane, const PieceSums<D>& sums) {
        count[lane] = sums.count;
        for (int a = 0; a < D; ++a) {
            reference_velocity[a][lane] = sums.reference_velocity[a];
            reference_offset[a][lane] = sums.reference_offset[a];
            velocity[a][lane] = sums.velocity[a];
            offset[a][lane] = sums.offset[a];
            for (int b = 0; b < D; ++b) velocity_square[a][b][lane] = sums.velocity_square(a, b);
        }
    }
    // PieceSums::add_piece on lane `lane`.
    LPM_HOT_INLINE void add_piece(int lane, double n, const double (&v)[D], const double (&ds)[D]) {
        add_piece_entries<D>(
            count[lane],
            [&](SumsEntry entry, int a) -> double& {
                switch (entry) {
                    case SumsEntry::reference_velocity: return reference_velocity[a][lane];
                    case SumsEntry::reference_offset: return reference_offset[a][lane];
                    case SumsEntry::velocity: return velocity[a][lane];
                    default: return offset[a][lane];
                }
            },
            [&](int a, int b) -> double& { return velocity_square[a][b][lane]; }, n, v, ds);
    }
};

template <int D>
struct ZeroBytesAreValue<SumsBlock<D>> : std::true_type {};

// Pieces in arrays over lanes: lane i has particles[i] > 0, velocity component a at
// velocity[a * stride + i] and offset component a at offset[a * stride + i].
struct PieceLanes {
    const double* particles;
    const double* velocity;
    const double* offset;
    long stride;
};

// The pieces of lanes [0, count) into the consecutive cells lane, lane + 1, ... of `block`
// (lane + count <= 64), each as add_piece, so the same bits. Out of line (model/piece_sums.cpp),
// compiled there with the flags its vectorised loop needs.
template <int D>
void add_lanes(SumsBlock<D>& block, int lane, int count, const PieceLanes& pieces, BatchCode code = BatchCode::best);

// Every cell's sums of a lattice (or box): zero pages until a piece lands (base/cell_array.hpp).
template <int D>
class SumsArray {
public:
    static constexpr int kLanes = SumsBlock<D>::kLanes;
    // the storage per cell, for the memory bound (whole blocks: round the cells up to kLanes)
    static constexpr std::size_t cell_bytes() { return sizeof(SumsBlock<D>) / kLanes; }

    SumsArray() = default;
    explicit SumsArray(std::size_t cells) : blocks_((cells + kLanes - 1) / kLanes) {}

    PieceSums<D> get(long cell) const { return blocks_[block_of(cell)].get(lane_of(cell)); }
    double count(long cell) const { return blocks_[block_of(cell)].count[lane_of(cell)]; }
    void set(long cell, const PieceSums<D>& sums) { blocks_[block_of(cell)].set(lane_of(cell), sums); }
    void clear(long cell) { set(cell, PieceSums<D>{}); }
    LPM_HOT_INLINE void add(long cell, double n, const Vec<D>& v, const Vec<D>& ds) {
        if (!(n > 0)) return;
        double velocity[D], offset[D];
        for (int a = 0; a < D; ++a) {
            velocity[a] = v[a];
            offset[a] = ds[a];
        }
        blocks_[block_of(cell)].add_piece(lane_of(cell), n, velocity, offset);
    }
    // block w holds cells [64 w, 64 w + 64): the recombiner's word w
    SumsBlock<D>& block(std::size_t w) { return blocks_[w]; }
    const SumsBlock<D>& block(std::size_t w) const { return blocks_[w]; }
    void clear_block(std::size_t w) { std::memset(static_cast<void*>(&blocks_[w]), 0, sizeof(SumsBlock<D>)); }
    // every sum back to zero (a full pass: after a failed step)
    void reset() {
        for (std::size_t w = 0; w < blocks_.size(); ++w) clear_block(w);
    }
    void swap(SumsArray& other) noexcept { blocks_.swap(other.blocks_); }
    // freed without being read: the caller knows every sum is zero (base/cell_array.hpp)
    void release_zeroed() noexcept { free_zeroed(blocks_); }

private:
    static std::size_t block_of(long cell) { return static_cast<std::size_t>(cell) / kLanes; }
    static int lane_of(long cell) { return static_cast<int>(static_cast<std::size_t>(cell) % kLanes); }

    CellArray<SumsBlock<D>> blocks_;
};

}  // namespace lpm
