// Diffusion [MODEL §5] as passes over the collected sums (docs/diffusion.md): after stage 3's
// pieces are in their cells' sums and before the recombination, one pass per axis replaces
// every cell's sums by the stencil's weighted merge of the sums of the cells along that axis
// that reach it (PieceSums::merge), written into a second set of sums that is then swapped in.
// A target takes its sources by ascending global index, then reflections, then shift: an order
// the lattice alone fixes. A pass writes only its own targets, so threads take bands of cells
// and any thread count gives the same bits; work and memory are D (2K+1) per cell, not the
// (2K+1)^D pieces per piece of a tensor-product spread.
//
// On a box of a distributed lattice the sources of a target may lie in other boxes: before each
// pass the box asks their owners for their sums (two exchanges) and reads them from a sorted
// list, so every box gathers the bits one box would.
#pragma once

#include "base/bytes.hpp"
#include "base/error.hpp"
#include "engine/box.hpp"
#include "engine/host_fields.hpp"
#include "engine/recombiner.hpp"
#include "engine/sums_record.hpp"
#include "engine/totals.hpp"
#include "engine/transport.hpp"
#include "model/diffusion.hpp"
#include "model/lattice.hpp"
#include "model/recombination.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace lpm {

template <int D>
class DiffusionPasses {
public:
    // The per-band scratch list's header (its entries count with the diffusion's own term of the
    // memory bound).
    static constexpr std::size_t band_bytes() { return sizeof(Padded<std::vector<Entry>>); }

    // `bands`: the schedule's (one scratch list each).
    DiffusionPasses(const Config& config, const Lattice<D>& lattice, const Box<D>& box, const HostFields<D>& host,
                    bool track_normal, int bands)
        : on_(config.diffusion), lattice_(lattice), box_(box), host_(host), track_normal_(track_normal) {
        if (!on_) return;
        for (int a = 0; a < D; ++a) {
            stencil_[a] = axis_stencil(config, lattice.spacing[a]);
            const Line line = box_.line(a);
            const int reach = stencil_[a].reach;
            for (int k = 0; k <= 2 * reach; ++k)
                sources_[a].push_back({(k - reach) * line.local_stride, stencil_[a].weight[static_cast<std::size_t>(k)]});
        }
        const std::size_t cells = static_cast<std::size_t>(box.size());
        // zero pages (base/cell_array.hpp): a pass touches only the cells that receive sums
        sums_ = SumsArray<D>(cells);
        if (track_normal_) normal_sums_ = CellArray<NormalSums<D>>(cells);
        reached_ = CellArray<std::uint64_t>((cells + 63) / 64);
        int widest = 0;
        for (int a = 0; a < D; ++a) widest = std::max(widest, stencil_[a].reach);
        scratch_.resize(static_cast<std::size_t>(bands));
        for (auto& s : scratch_) s.value.reserve(static_cast<std::size_t>(2 * widest + 1));
    }

    bool on() const { return on_; }

    // Distributed: the sums of the cells of other boxes that pass `axis` reads, from their
    // owners. Collective; a failure on one box fails on every box.
    void fetch(int axis, Recombiner<D>& recombiner, Transport<D>& transport) {
        const int ranks = transport.ranks();
        std::vector<std::vector<std::uint8_t>> requests(static_cast<std::size_t>(ranks)), asked, replies, answers;
        std::vector<std::vector<std::size_t>> slots(static_cast<std::size_t>(ranks));  // where each answer goes
        collectively(transport, [&] {
            fetched_cells_.clear();
            list_needed(axis, fetched_cells_);
            std::sort(fetched_cells_.begin(), fetched_cells_.end());
            fetched_cells_.erase(std::unique(fetched_cells_.begin(), fetched_cells_.end()), fetched_cells_.end());
            fetched_ = SumsArray<D>(fetched_cells_.size());
            if (track_normal_) fetched_normal_.assign(fetched_cells_.size(), NormalSums<D>{});
            for (std::size_t i = 0; i < fetched_cells_.size(); ++i) {
                const std::size_t r = static_cast<std::size_t>(transport.owner(fetched_cells_[i]));
                put(requests[r], fetched_cells_[i]);
                slots[r].push_back(i);
            }
        });
        collectively(transport, [&] {
            transport.exchange_bytes(requests, asked);
            const auto in = recombiner.collected();
            replies.assign(static_cast<std::size_t>(ranks), {});
            for (std::size_t r = 0; r < asked.size(); ++r) {
                const std::size_t count = asked[r].size() / sizeof(long);
                replies[r].reserve(count * record_doubles() * sizeof(double));
                const std::uint8_t* request = asked[r].data();
                for (std::size_t i = 0; i < count; ++i) {
                    const long local = box_.local_index(take<long>(request));
                    if (local < 0) fail(Errc::internal, "diffusion: asked for a cell this box does not hold");
                    const bool held = is_marked(in.reached, local);
                    pack_sums(replies[r], held ? in.sums.get(local) : PieceSums<D>{},
                              held && track_normal_ ? in.normal_sums[static_cast<std::size_t>(local)] : NormalSums<D>{},
                              track_normal_);
                }
            }
        });
        collectively(transport, [&] {
            transport.exchange_bytes(replies, answers);
            for (std::size_t r = 0; r < slots.size(); ++r) {
                if (answers[r].size() != slots[r].size() * record_doubles() * sizeof(double))
                    fail(Errc::internal, "diffusion: a box answered with the wrong number of cells");
                for (std::size_t i = 0; i < slots[r].size(); ++i) unpack(answers[r], i, slots[r][i]);
            }
        });
    }

    // Pass `axis` for the box's cells [begin, end) (begin a multiple of 64: a band writes whole
    // words of the marks); what a cell's sums send out of an open side goes to `totals`.
    void gather(int axis, long begin, long end, int band, Recombiner<D>& recombiner, StepSums<D>& totals) {
        if (begin >= end) return;
        const auto in = recombiner.collected();
        const DiffusionStencil& stencil = stencil_[axis];
        const int reach = stencil.reach;
        const long n = lattice_.cells[axis];
        const bool plain = host_.solid_cells == 0;
        const Line line = box_.line(axis);
        std::vector<Entry>& entries = scratch_[static_cast<std::size_t>(band)].value;
        std::array<long, D> at = box_.global_coordinates(begin);
        long global = box_.global_index(begin);
        for (long word = begin >> 6; (word << 6) < end; ++word) {
            std::uint64_t bits = 0;
            const long last = std::min(end, (word + 1) << 6);
            // a target's sums into the pass's output, and its mark
            const auto store = [&](long cell, const PieceSums<D>& sums, const NormalSums<D>& normal) {
                const bool reached = sums.count > 0;
                if (reached || is_marked(reached_, cell)) {
                    sums_.set(cell, sums);
                    if (track_normal_) normal_sums_[static_cast<std::size_t>(cell)] = normal;
                }
                if (reached) bits |= std::uint64_t{1} << (cell & 63);
                box_.advance(at, global);
            };
            for (long cell = word << 6; cell < last;) {
                const long x = at[axis];
                // every source in the box and the lattice, no solid cell to meet
                const bool inside = plain && x - reach >= 0 && x + reach < n &&
                                    (box_.whole || (x - reach >= line.lo && x + reach < line.hi));
                if (inside && !track_normal_) {
                    // the common case without [3.19]'s reference piece: the run of targets along
                    // the row whose sources are all in the box, merged as one vectorised loop
                    long run = std::min(last - cell, box_.lo[0] + box_.extent[0] - at[0]);
                    if (axis == 0) run = std::min(run, (box_.whole ? n : line.hi) - reach - x);
                    const int lane = static_cast<int>(cell & 63), count = static_cast<int>(run);
                    const std::uint64_t marked = marks_of(reached_.data(), cell, count);
                    bits |= merge_lanes(sums_.block(static_cast<std::size_t>(word)), lane, count, cell, marked, in.sums,
                                        in.reached.data(), sources_[axis].data(),
                                        static_cast<int>(sources_[axis].size()))
                            << lane;
                    at[0] += run - 1;  // the run stays in its row
                    global += run - 1;
                    box_.advance(at, global);
                    cell += run;
                    continue;
                }
                if (inside) {
                    // all in the box, with [3.19]'s reference piece: across x (axis > 0) a run of
                    // targets at once, so that a source row's entries serve all of them in L1
                    const long row_left = box_.lo[0] + box_.extent[0] - at[0];
                    const int run = axis == 0 ? 1 : static_cast<int>(std::min<long>({kRun, last - cell, row_left}));
                    PieceSums<D> sums[kRun];
                    NormalSums<D> normal[kRun];
                    own_lines(in, line, cell, run, stencil, sums, normal);
                    for (int i = 0; i < run; ++i) store(cell + i, sums[i], normal[i]);
                    cell += run;
                    continue;
                }
                PieceSums<D> sums;
                NormalSums<D> normal;
                if (plain && x - reach >= 0 && x + reach < n) {  // nothing to meet: the plain stencil
                    for (int m = -reach; m <= reach; ++m) {
                        const Held held = source(in, line, cell, global, x, x + m);
                        if (held.sums) add(sums, normal, held.load(), held.normal, stencil.weight[m + reach]);
                    }
                } else if (plain || !host_.solid[static_cast<std::size_t>(global)]) {
                    walked(axis, in, line, cell, global, x, entries, sums, normal, totals);
                }
                store(cell, sums, normal);
                ++cell;
            }
            reached_[static_cast<std::size_t>(word)] = bits;
        }
    }

    // After every band's pass: the new sums become the recombiner's (the old ones are kept, with
    // their marks, to be overwritten by the next pass).
    void swap(Recombiner<D>& recombiner) {
        auto in = recombiner.collected();
        in.sums.swap(sums_);
        in.normal_sums.swap(normal_sums_);
        in.reached.swap(reached_);
    }

    // After a failed step.
    void reset() {
        sums_.reset();
        std::fill(normal_sums_.begin(), normal_sums_.end(), NormalSums<D>{});
        std::fill(reached_.begin(), reached_.end(), std::uint64_t{0});
    }

private:
    static constexpr long kRun = 8;  // targets gathered at once across x (a cache line of a sum's entry)
    struct Entry {  // a source of the walked gather
        long x;
        int reflections;
        int shift;
        bool operator<(const Entry& o) const {
            if (x != o.x) return x < o.x;
            if (reflections != o.reflections) return reflections < o.reflections;
            return shift < o.shift;
        }
    };
    using Line = typename Box<D>::Line;
    struct Held {  // where a source's sums are, if it holds any
        const SumsArray<D>* sums = nullptr;
        long at = 0;
        const NormalSums<D>* normal = nullptr;
        PieceSums<D> load() const { return sums->get(at); }
    };
    template <class T>
    struct alignas(64) Padded {
        T value;
    };

    // The sums of cell xs on the line of `cell` (at x, global index `global`): this box's own or
    // a fetched one; none where it holds nothing.
    template <class In>
    LPM_HOT_INLINE Held source(const In& in, const Line& line, long cell, long global, long x, long xs) const {
        Held held;
        if (box_.whole || (xs >= line.lo && xs < line.hi)) {
            const long local = cell + (xs - x) * line.local_stride;
            if (!is_marked(in.reached, local)) return held;
            held.sums = &in.sums;
            held.at = local;
            if (track_normal_) held.normal = &in.normal_sums[static_cast<std::size_t>(local)];
            return held;
        }
        const long wanted = global + (xs - x) * line.global_stride;
        const auto it = std::lower_bound(fetched_cells_.begin(), fetched_cells_.end(), wanted);
        if (it == fetched_cells_.end() || *it != wanted) return held;  // cannot happen: it was asked for
        const std::size_t i = static_cast<std::size_t>(it - fetched_cells_.begin());
        if (!(fetched_.count(static_cast<long>(i)) > 0)) return held;
        held.sums = &fetched_;
        held.at = static_cast<long>(i);
        if (track_normal_) held.normal = &fetched_normal_[i];
        return held;
    }

    // The plain stencil over this box's own cells, sources ascending, for the `run` consecutive
    // targets from `first` (each its sources in the same order as alone).
    template <class In>
    LPM_HOT_INLINE void own_lines(const In& in, const Line& line, long first, int run, const DiffusionStencil& stencil,
                                  PieceSums<D>* sums, NormalSums<D>* normal) const {
        const int reach = stencil.reach;
        const double* weight = stencil.weight.data();
        long source = first - reach * line.local_stride;
        for (int k = 0; k <= 2 * reach; ++k, source += line.local_stride)
            for (int i = 0; i < run; ++i) {
                const long from = source + i;
                if (!is_marked(in.reached, from)) continue;
                const std::size_t s = static_cast<std::size_t>(from);
                sums[i].merge(in.sums.get(from), weight[k]);
                if (track_normal_ && weight[k] > 0)
                    normal[i].add(weight[k] * in.normal_sums[s].largest, in.normal_sums[s].largest_offset);
            }
    }

    // [3.19] the reference piece: the contributor with the largest weighted `largest` (the
    // first of equals in the gather's order).
    LPM_HOT_INLINE void add(PieceSums<D>& sums, NormalSums<D>& normal, const PieceSums<D>& other,
                            const NormalSums<D>* other_normal, double weight) const {
        if (!(weight > 0)) return;
        sums.merge(other, weight);
        if (track_normal_) normal.add(weight * other_normal->largest, other_normal->largest_offset);
    }

    // Near a side or a solid cell: the walks from the cell both ways (model/diffusion.hpp) give
    // its sources, with the mirrors on the way, and where its own sums leave by an open side.
    template <class In>
    void walked(int axis, const In& in, const Line& line, long cell, long global, long x, std::vector<Entry>& entries,
                PieceSums<D>& sums, NormalSums<D>& normal, StepSums<D>& totals) const {
        const DiffusionStencil& stencil = stencil_[axis];
        const int reach = stencil.reach;
        const long n = lattice_.cells[axis];
        const bool own = is_marked(in.reached, cell);
        const double count = own ? in.sums.count(cell) : 0.0;
        auto solid = [&](long xs) {
            return host_.solid_cells > 0 && host_.solid[static_cast<std::size_t>(global + (xs - x) * line.global_stride)];
        };
        entries.clear();
        entries.push_back({x, 0, 0});
        for (int direction = -1; direction <= 1; direction += 2) {
            AxisWalk walk{x, direction};
            for (int m = 1; m <= reach; ++m) {
                walk.step(n, lattice_.side[axis], solid);
                if (walk.out) {  // shifts m.. of this cell's sums leave the lattice
                    for (int k = m; k <= reach; ++k)
                        totals.sum[2 + 2 * axis + walk.exit_end].add(count * stencil.weight[k + reach]);
                    break;
                }
                entries.push_back({walk.x, walk.reflections, m});
            }
        }
        std::sort(entries.begin(), entries.end());
        for (const Entry& entry : entries) {
            const Held held = source(in, line, cell, global, x, entry.x);
            if (!held.sums) continue;
            const double weight = stencil.weight[entry.shift + reach];
            if (entry.reflections == 0) {
                add(sums, normal, held.load(), held.normal, weight);
                continue;
            }
            PieceSums<D> mirrored = held.load();
            mirror(mirrored, axis, entry.reflections, lattice_.wall_restitution);
            NormalSums<D> mirrored_normal;
            if (track_normal_) {
                mirrored_normal = *held.normal;
                if (entry.reflections % 2) mirrored_normal.largest_offset[axis] = -mirrored_normal.largest_offset[axis];
            }
            add(sums, normal, mirrored, &mirrored_normal, weight);
        }
    }

    // Global cells outside the box that pass `axis` reads, with repeats.
    void list_needed(int axis, std::vector<long>& needed) {
        if (box_.size() == 0) return;  // an empty box reads nothing
        const int reach = stencil_[axis].reach;
        const long n = lattice_.cells[axis];
        const bool plain = host_.solid_cells == 0;
        const Line line = box_.line(axis);
        std::array<long, D> at = box_.global_coordinates(0);
        long global = box_.global_index(0);
        for (long cell = 0; cell < box_.size(); ++cell, box_.advance(at, global)) {
            const long x = at[axis];
            if (plain && x - reach >= line.lo && x + reach < line.hi) continue;  // all in the box
            if (plain && x - reach >= 0 && x + reach < n) {
                for (long xs = x - reach; xs <= x + reach; ++xs)
                    if (xs < line.lo || xs >= line.hi) needed.push_back(global + (xs - x) * line.global_stride);
                continue;
            }
            if (!plain && host_.solid[static_cast<std::size_t>(global)]) continue;
            auto solid = [&](long xs) {
                return !plain && host_.solid[static_cast<std::size_t>(global + (xs - x) * line.global_stride)];
            };
            for (int direction = -1; direction <= 1; direction += 2) {
                AxisWalk walk{x, direction};
                for (int m = 1; m <= reach; ++m) {
                    walk.step(n, lattice_.side[axis], solid);
                    if (walk.out) break;
                    if (walk.x < line.lo || walk.x >= line.hi) needed.push_back(global + (walk.x - x) * line.global_stride);
                }
            }
        }
    }

    std::size_t record_doubles() const { return sums_record_doubles<D>(track_normal_); }
    void unpack(const std::vector<std::uint8_t>& bytes, std::size_t record, std::size_t into) {
        const std::uint8_t* in = bytes.data() + record * record_doubles() * sizeof(double);
        PieceSums<D> sums;
        NormalSums<D> normal;
        unpack_sums(in, sums, normal, track_normal_);
        fetched_.set(static_cast<long>(into), sums);
        if (track_normal_) fetched_normal_[into] = normal;
    }

    bool on_;
    const Lattice<D>& lattice_;
    Box<D> box_;
    const HostFields<D>& host_;
    bool track_normal_;
    std::array<DiffusionStencil, D> stencil_;
    std::array<std::vector<MergeSource>, D> sources_;  // [axis]: the stencil's sources of a target
    // the pass's output (then, after the swap, the input it replaced, overwritten next pass)
    SumsArray<D> sums_;
    CellArray<NormalSums<D>> normal_sums_;
    CellArray<std::uint64_t> reached_;
    std::vector<Padded<std::vector<Entry>>> scratch_;  // [band]: the walked gather's sources
    // distributed: the other boxes' cells this pass reads, ascending, and their sums
    std::vector<long> fetched_cells_;
    SumsArray<D> fetched_;
    std::vector<NormalSums<D>> fetched_normal_;
};

}  // namespace lpm
