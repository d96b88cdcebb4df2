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
#include <cstdint>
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

// `weight` times another cell's sums (count `other_count`, entries `other(kind, a)` and
// `other_square(a, b)`) merged into a cell's sums (as add_piece_entries), taken about this cell's
// reference; an empty cell takes the other's. With d = v_ref' - v_ref: V += w (V' + N' d),
// Q += w (Q' + d V'^T + V' d^T + N' d d^T), likewise the offsets' V. The one formula of
// PieceSums::merge and of merge_lanes (diffusion's passes, engine/diffusion_passes.hpp); a source
// with no particles (w N' not > 0) changes nothing. Both cases are selections, not branches, so that
// a loop of it over lanes vectorises; each entry gets the operations, in the order, of the Eigen
// expressions that computed it before (tests/unit_diffusion.cpp keeps them: merge_as_eigen).
template <int D, class Entry, class Square, class Other, class OtherSquare>
LPM_HOT_INLINE void merge_entries(double& count, Entry&& entry, Square&& square, double other_count, Other&& other,
                                  OtherSquare&& other_square, double weight) {
    const double n = weight * other_count;
    const bool take = n > 0, first = count == 0, takes_reference = take & first;
    double dv[D], half[D];
    for (int a = 0; a < D; ++a) {
        double& reference_velocity = entry(SumsEntry::reference_velocity, a);
        double& reference_offset = entry(SumsEntry::reference_offset, a);
        double& velocity = entry(SumsEntry::velocity, a);
        double& offset = entry(SumsEntry::offset, a);
        const double other_reference_velocity = other(SumsEntry::reference_velocity, a);
        const double other_reference_offset = other(SumsEntry::reference_offset, a);
        dv[a] = other_reference_velocity - reference_velocity;
        const double weighted = weight * other(SumsEntry::velocity, a);
        const double weighted_offset = weight * other(SumsEntry::offset, a);
        half[a] = weighted + (0.5 * n) * dv[a];  // d V'^T + V' d^T + N' d d^T = d h^T + h d^T
        const double merged_velocity = velocity + (weighted + n * dv[a]);
        const double merged_offset = offset + (weighted_offset + n * (other_reference_offset - reference_offset));
        velocity = take ? (first ? weighted : merged_velocity) : velocity;
        offset = take ? (first ? weighted_offset : merged_offset) : offset;
        reference_velocity = takes_reference ? other_reference_velocity : reference_velocity;
        reference_offset = takes_reference ? other_reference_offset : reference_offset;
    }
    for (int b = 0; b < D; ++b)
        for (int a = 0; a < D; ++a) {
            const double weighted = weight * other_square(a, b);
            // Eigen's `Q += w Q' + d h^T + h d^T` adds its terms one by one (an assignment of a sum
            // with a product is split into one per term)
            const double merged = ((square(a, b) + weighted) + dv[a] * half[b]) + half[a] * dv[b];
            square(a, b) = take ? (first ? weighted : merged) : square(a, b);
        }
    count = take ? (first ? n : count + n) : count;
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
            count, [&](SumsEntry entry, int a) -> double& { return this->entry(entry, a); },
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
        if (!(weight * other.count > 0)) return;
        merge_entries<D>(
            count, [&](SumsEntry entry, int a) -> double& { return this->entry(entry, a); },
            [&](int a, int b) -> double& { return velocity_square(a, b); }, other.count,
            [&](SumsEntry entry, int a) { return other.entry(entry, a); },
            [&](int a, int b) { return other.velocity_square(a, b); }, weight);
    }

private:
    LPM_HOT_INLINE double& entry(SumsEntry entry, int a) {
        switch (entry) {
            case SumsEntry::reference_velocity: return reference_velocity[a];
            case SumsEntry::reference_offset: return reference_offset[a];
            case SumsEntry::velocity: return velocity[a];
            default: return offset[a];
        }
    }
    LPM_HOT_INLINE double entry(SumsEntry entry, int a) const { return const_cast<PieceSums*>(this)->entry(entry, a); }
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
            count[lane], [&](SumsEntry kind, int a) -> double& { return entry(kind, a, lane); },
            [&](int a, int b) -> double& { return velocity_square[a][b][lane]; }, n, v, ds);
    }
    LPM_HOT_INLINE double& entry(SumsEntry kind, int a, int lane) {
        switch (kind) {
            case SumsEntry::reference_velocity: return reference_velocity[a][lane];
            case SumsEntry::reference_offset: return reference_offset[a][lane];
            case SumsEntry::velocity: return velocity[a][lane];
            default: return offset[a][lane];
        }
    }
    LPM_HOT_INLINE double entry(SumsEntry kind, int a, int lane) const {
        return const_cast<SumsBlock*>(this)->entry(kind, a, lane);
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

// Diffusion's merge (engine/diffusion_passes.hpp) for a run of consecutive target cells: source
// k of target cell c is cell c + offset of another set of sums, taken `weight` times.
struct MergeSource {
    long offset;
    double weight;
};

// Lanes [lane, lane + count) of `block` (lane + count <= 64; its cells from `first`) set to the
// merge of their sources in order (bit c of `from_marks` set where cell c of `from` holds sums;
// the others are not read), each as PieceSums::merge into empty sums, so the same bits. Where no
// source holds sums and `marked` (bit i for lane + i: the lane holds old sums) is zero, nothing
// is written. Returns bit i set for each lane + i that now holds particles. Out of line
// (model/piece_sums.cpp), like add_lanes.
template <int D>
class SumsArray;
template <int D>
std::uint64_t merge_lanes(SumsBlock<D>& block, int lane, int count, long first, std::uint64_t marked,
                          const SumsArray<D>& from, const std::uint64_t* from_marks, const MergeSource* sources,
                          int nsources, BatchCode code = BatchCode::best);

// Every cell's sums of a lattice (or box): zero pages until a piece lands (base/cell_array.hpp).
// While a window is open (engine/early_recombination.hpp) the sums of word w (cells 64 w to
// 64 w + 63) lie in the array's first words instead: those of the first `fixed` words after a ring
// of `ring` words (a power of two), every other word at w mod ring. A word's sums must be zero
// again (recombined) before a word `ring` further on is written; the rest of the array is not
// touched, and every sum is zero when the window closes.
template <int D>
class SumsArray {
public:
    static constexpr int kLanes = SumsBlock<D>::kLanes;
    // the storage per cell, for the memory bound (whole blocks: round the cells up to kLanes)
    static constexpr std::size_t cell_bytes() { return sizeof(SumsBlock<D>) / kLanes; }

    SumsArray() = default;
    explicit SumsArray(std::size_t cells) : blocks_((cells + kLanes - 1) / kLanes) {}

    LPM_HOT_INLINE PieceSums<D> get(long cell) const { return block(word_of(cell)).get(lane_of(cell)); }
    LPM_HOT_INLINE double count(long cell) const { return block(word_of(cell)).count[lane_of(cell)]; }
    LPM_HOT_INLINE void set(long cell, const PieceSums<D>& sums) { block(word_of(cell)).set(lane_of(cell), sums); }
    LPM_HOT_INLINE void clear(long cell) { set(cell, PieceSums<D>{}); }
    LPM_HOT_INLINE void add(long cell, double n, const Vec<D>& v, const Vec<D>& ds) {
        if (!(n > 0)) return;
        double velocity[D], offset[D];
        for (int a = 0; a < D; ++a) {
            velocity[a] = v[a];
            offset[a] = ds[a];
        }
        block(word_of(cell)).add_piece(lane_of(cell), n, velocity, offset);
    }
    // block w holds cells [64 w, 64 w + 64): the recombiner's word w
    LPM_HOT_INLINE SumsBlock<D>& block(std::size_t w) { return blocks_[slot(w)]; }
    LPM_HOT_INLINE const SumsBlock<D>& block(std::size_t w) const { return blocks_[slot(w)]; }
    void clear_block(std::size_t w) { std::memset(static_cast<void*>(&block(w)), 0, sizeof(SumsBlock<D>)); }
    // every sum back to zero (a full pass: after a failed step)
    void reset() {
        for (SumsBlock<D>& stored : blocks_) std::memset(static_cast<void*>(&stored), 0, sizeof(SumsBlock<D>));
    }
    // The window above; `fixed + ring` must not exceed words().
    void open_window(std::size_t fixed, std::size_t ring) {
        fixed_ = fixed;
        fixed_base_ = ring;
        ring_mask_ = ring - 1;
    }
    void close_window() {
        fixed_ = ~std::size_t{0};
        fixed_base_ = 0;
    }
    std::size_t words() const { return blocks_.size(); }
    void swap(SumsArray& other) noexcept { blocks_.swap(other.blocks_); }  // (no window open)
    // freed without being read: the caller knows every sum is zero (base/cell_array.hpp)
    void release_zeroed() noexcept { free_zeroed(blocks_); }

private:
    static std::size_t word_of(long cell) { return static_cast<std::size_t>(cell) / kLanes; }
    static int lane_of(long cell) { return static_cast<int>(static_cast<std::size_t>(cell) % kLanes); }
    // where word w's sums lie (w itself while no window is open)
    LPM_HOT_INLINE std::size_t slot(std::size_t w) const { return w < fixed_ ? w + fixed_base_ : (w & ring_mask_); }

    CellArray<SumsBlock<D>> blocks_;
    std::size_t fixed_ = ~std::size_t{0}, fixed_base_ = 0, ring_mask_ = 0;
};

}  // namespace lpm
