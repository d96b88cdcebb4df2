// Stage 6 (packing = on): the overflow of the packing limit (model/packing.hpp). After the
// recombination, what a cell holds above its capacity moves to its face neighbours, carrying
// the cell's own velocity moments (so momentum moves with the mass), in passes:
//  - a pass computes every overfull cell's transfers from the counts at the start of the pass
//    (so the result does not depend on the order cells are visited), then applies them, each
//    target summing its own lump and what arrives, by source cell;
//  - an overfull cell fills its neighbours' room most downstream first (along the drift of its
//    resting particles, model/packing.hpp; level neighbours share in proportion to their room);
//    what no neighbour has
//    room for goes to the neighbours closest to room (a breadth-first distance, computed only
//    in a pass that needs it), so each pass brings every excess one cell nearer to room.
// A pass reads only face neighbours (a halo of one cell). Most steps need no pass; a bed filling
// from above needs one. On a box of a distributed lattice, each pass first refreshes the halo
// (engine/halo.hpp), transfers into other boxes go to their owners, the distances are taken over
// the whole lattice's flags of room (gathered, only in a pass that needs them), and every box
// agrees on whether another pass is needed and on any failure; transfers are sorted by global
// cells, so the result is the serial one. The passes end when no cell is over its capacity (beyond round-off,
// model/packing.hpp), or the step fails (rolled back) when the packed region has no room left
// (sealed by walls and solid cells).
#pragma once

#include "base/error.hpp"
#include "base/vec.hpp"
#include "engine/box.hpp"
#include "engine/halo.hpp"
#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "engine/transport.hpp"
#include "model/dispersion.hpp"
#include "model/lattice.hpp"
#include "model/packing.hpp"
#include "model/recombination.hpp"
#include "scene/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace lpm {

template <int D>
class Packer {
public:
    Packer(const Config& config, const Lattice<D>& lattice, const Box<D>& box, Halo<D>& halo,
           const HostFields<D>& host)
        : config_(config), lattice_(lattice), box_(box), halo_(halo), view_{&box, &halo}, host_(host) {
        if (!config.packing) return;
        capacity_ = packing_capacity<D>(config.packing_limit, config.diameter, lattice.cell_volume());
        acceleration_ = acceleration_of<D>(config);
    }

    double capacity() const { return capacity_; }
    // what engine/memory_bound.hpp counts per transfer and per pending cell
    static constexpr std::size_t transfer_bytes() { return sizeof(Transfer); }
    static constexpr std::size_t pending_bytes() { return sizeof(Pending); }

    // Brings every cell of `next` to at most its capacity. Throws, having changed only `next`,
    // when a packed region has no room left. Collective on a distributed lattice.
    void pack(LumpState<D>& next, double step_number, Transport<D>& transport) {
        const bool distributed = !box_.whole;
        overfull_.clear();
        for (long cell : next.occupied)
            if (is_over(next.count[cell], capacity_)) overfull_.push_back(cell);
        const long cells = lattice_.size();
        const long max_passes = cells - host_.solid_cells + 16;
        for (long pass = 0; distributed ? anywhere(!overfull_.empty(), transport) : !overfull_.empty(); ++pass) {
            if (pass == max_passes)
                fail(Errc::internal, "the packing overflow did not settle in ", max_passes, " passes in step ",
                     step_number, " (the step was rolled back)");
            if (distributed) collectively(transport, [&] { halo_.refresh(next, host_, transport); });
            plan(next, step_number, transport);
            apply(next, transport);
        }
    }

private:
    struct Transfer {
        long to;    // global cells
        long from;
        int phase;  // 0: into room next to it, 1: towards the nearest room (a pass may have both)
        int order;  // the neighbour's place in the source's list: with phase, the canonical order
        LumpMoments<D> piece;
        Vec<D> normal;
    };
    struct Side {
        long cell = -1;  // -1: no neighbour (wall, open side, solid cell)
        int axis = 0;
        int dir = 0;
        double room = 0;
        double climb = 0;  // potential change of the move
    };
    // An overfull cell, what its neighbours had no room for, and its sides as plan() found them.
    struct Pending {
        long cell;  // this box's
        long global;
        double remaining;
        double margin;
        std::array<Side, 2 * D> sides;
    };

    // The face neighbours that can take particles, in a fixed order (axis, then lower/upper), and
    // how far each lies against the drift of the cell's particles (model/packing.hpp); `margin`:
    // differences smaller than this are level.
    std::array<Side, 2 * D> sides_of(long cell, const LumpState<D>& next, double& margin) const {
        std::array<Side, 2 * D> sides;
        const std::array<long, D> at = box_.global_coordinates(cell);
        const Vec<D> drift = resting_drift<D>(
            config_, next.get(host_.fluid_velocity, cell),
            volume_fraction<D>(std::min(next.count[cell], capacity_), config_.diameter, lattice_.cell_volume()),
            acceleration_);
        margin = 1e-9 * drift.norm() * lattice_.spacing.minCoeff();
        for (int a = 0; a < D; ++a)
            for (int end = 0; end < 2; ++end) {
                Side& side = sides[2 * a + end];
                side.axis = a;
                side.dir = end ? 1 : -1;
                const long n = lattice_.neighbour(at, a, side.dir);
                if (n < 0 || host_.solid[n]) continue;
                side.cell = n;
                side.room = std::max(capacity_ - view_.count(next, n), 0.0);
                std::array<int, D> step{};
                step[a] = side.dir;
                side.climb = potential_change<D>(drift, lattice_.spacing, step);
            }
        return sides;
    }

    // The excess piece of `cell` that crosses into the neighbour `side`: the cell's moments, at
    // the target's face towards the cell.
    Transfer transfer(long cell, int phase, int order, const Side& side, double particles,
                      const LumpState<D>& next) const {
        Transfer t;
        t.phase = phase;
        t.to = side.cell;
        t.from = box_.global_index(cell);
        t.order = order;
        t.piece.count = particles;
        t.piece.mean = next.get(next.mean_velocity, cell);
        t.piece.covariance = next.covariance_matrix(cell);
        t.piece.offset = next.get(next.offset, cell);
        const double half = 0.5 * lattice_.spacing[side.axis];
        t.piece.offset[side.axis] = side.dir > 0 ? -half : std::nextafter(half, 0.0);
        t.normal = next.has_normal() ? next.get(next.impact_normal, cell) : Vec<D>::Zero();
        return t;
    }

    void plan(const LumpState<D>& next, double step_number, Transport<D>& transport) {
        transfers_.clear();
        pending_.clear();
        for (long cell : overfull_) {
            double remaining = next.count[cell] - capacity_;
            double margin = 0;
            std::array<Side, 2 * D> sides = sides_of(cell, next, margin);
            std::array<int, 2 * D> order;
            for (int i = 0; i < 2 * D; ++i) order[i] = i;
            std::stable_sort(order.begin(), order.end(),
                             [&](int a, int b) { return sides[a].climb < sides[b].climb; });
            // fill the room most downstream first, level neighbours in proportion to their room
            for (int first = 0; first < 2 * D && remaining > 0;) {
                int last = first;
                double room = 0;
                for (; last < 2 * D && !(sides[order[first]].climb < sides[order[last]].climb - margin); ++last)
                    if (sides[order[last]].cell >= 0) room += sides[order[last]].room;
                if (room > 0) {
                    const double take = std::min(remaining, room);
                    for (int i = first; i < last; ++i) {
                        const Side& side = sides[order[i]];
                        if (side.cell >= 0 && side.room > 0)
                            transfers_.push_back(transfer(cell, 0, order[i], side, take * (side.room / room), next));
                    }
                    remaining -= take;
                }
                first = last;
            }
            if (remaining > 0) pending_.push_back({cell, box_.global_index(cell), remaining, margin, sides});
        }
        const bool distributed = !box_.whole;
        if (distributed ? !anywhere(!pending_.empty(), transport) : pending_.empty()) return;
        distances(next, transport);
        std::unique_ptr<Error> failure;
        long failed_at = 0;
        for (const Pending& left : pending_) {
            // the neighbours one cell nearer to room; of those, the most downstream share equally
            long nearest = kFar;
            for (const Side& side : left.sides)
                if (side.cell >= 0) nearest = std::min(nearest, distance_[side.cell]);
            if (nearest == kFar || nearest >= distance_[left.global]) {
                failure = std::make_unique<Error>(
                    Errc::invalid_value,
                    message("packing: cell ", left.global, " holds ", next.count[left.cell],
                            " particles, more than its capacity of ", capacity_,
                            ", and no cell connected to it has room (walls and solid cells enclose a full region); "
                            "step ", step_number, " was rolled back"));
                failed_at = left.global;
                break;
            }
            double lowest = INFINITY;
            for (const Side& side : left.sides)
                if (side.cell >= 0 && distance_[side.cell] == nearest) lowest = std::min(lowest, side.climb);
            auto shares = [&](const Side& side) {
                return side.cell >= 0 && distance_[side.cell] == nearest && side.climb <= lowest + left.margin;
            };
            const int sharing = static_cast<int>(std::count_if(left.sides.begin(), left.sides.end(), shares));
            for (int i = 0; i < 2 * D; ++i)
                if (shares(left.sides[i]))
                    transfers_.push_back(transfer(left.cell, 1, i, left.sides[i], left.remaining / sharing, next));
        }
        if (distributed) {
            if (const Error* agreed = transport.agree(failure.get(), failed_at)) throw Error(*agreed);
        } else if (failure) {
            throw Error(*failure);
        }
    }

    template <class... Parts>
    static std::string message(const Parts&... parts) {
        std::ostringstream text;
        text.precision(17);
        (text << ... << parts);
        return text.str();
    }

    // Whether `mine` holds on any box (collective).
    static bool anywhere(bool mine, Transport<D>& transport) {
        std::vector<std::int64_t> flag{mine ? 0 : 1};
        transport.min_words(flag);
        return flag[0] == 0;
    }

    // Breadth-first distance, in face steps through cells that are not solid, to the nearest
    // cell with room, over the whole lattice (global cells).
    void distances(const LumpState<D>& next, Transport<D>& transport) {
        const long cells = lattice_.size();
        std::vector<std::uint8_t> mine(static_cast<std::size_t>(box_.size()));  // the box's flags of room
        for (long c = 0; c < box_.size(); ++c)
            mine[static_cast<std::size_t>(c)] = next.count[c] < capacity_ * (1.0 - kPackedTolerance);
        room_ = gather_lattice_bytes(transport, mine, cells);
        distance_.assign(static_cast<std::size_t>(cells), kFar);
        queue_.clear();
        for (long c = 0; c < cells; ++c)
            if (!host_.solid[c] && room_[static_cast<std::size_t>(c)]) {
                distance_[c] = 0;
                queue_.push_back(c);
            }
        for (std::size_t head = 0; head < queue_.size(); ++head) {
            const long c = queue_[head];
            const std::array<long, D> at = lattice_.coordinates(c);
            for (int a = 0; a < D; ++a)
                for (int dir = -1; dir <= 1; dir += 2) {
                    const long n = lattice_.neighbour(at, a, dir);
                    if (n < 0 || host_.solid[n] || distance_[n] != kFar) continue;
                    distance_[n] = distance_[c] + 1;
                    queue_.push_back(n);
                }
        }
    }

    // Transfers into other boxes to their owners; theirs into this box's list.
    void route(Transport<D>& transport) {
        constexpr std::size_t kDoubles = 4 + 1 + D + D * D + D + D;
        outgoing_.assign(static_cast<std::size_t>(transport.ranks()), {});
        std::size_t kept = 0;
        std::exception_ptr failed;  // must not keep this rank out of the exchange
        try {
            for (const Transfer& t : transfers_) {
                if (box_.local_index(t.to) >= 0) {
                    transfers_[kept++] = t;
                    continue;
                }
                double record[kDoubles];
                double* at = record;
                std::memcpy(at++, &t.to, sizeof(long));
                std::memcpy(at++, &t.from, sizeof(long));
                *at++ = t.phase;
                *at++ = t.order;
                *at++ = t.piece.count;
                for (int a = 0; a < D; ++a) *at++ = t.piece.mean[a];
                for (int a = 0; a < D; ++a)
                    for (int b = 0; b < D; ++b) *at++ = t.piece.covariance(a, b);
                for (int a = 0; a < D; ++a) *at++ = t.piece.offset[a];
                for (int a = 0; a < D; ++a) *at++ = t.normal[a];
                const auto* bytes = reinterpret_cast<const std::uint8_t*>(record);
                std::vector<std::uint8_t>& out = outgoing_[static_cast<std::size_t>(transport.owner(t.to))];
                out.insert(out.end(), bytes, bytes + sizeof record);
            }
        } catch (...) {
            failed = std::current_exception();
            outgoing_.assign(static_cast<std::size_t>(transport.ranks()), {});
        }
        transfers_.resize(kept);
        transport.exchange_bytes(outgoing_, incoming_);
        if (failed) std::rethrow_exception(failed);
        for (const auto& message : incoming_)
            for (std::size_t offset = 0; offset + kDoubles * sizeof(double) <= message.size();
                 offset += kDoubles * sizeof(double)) {
                double record[kDoubles];
                std::memcpy(record, message.data() + offset, sizeof record);
                const double* at = record;
                Transfer t;
                std::memcpy(&t.to, at++, sizeof(long));
                std::memcpy(&t.from, at++, sizeof(long));
                t.phase = static_cast<int>(*at++);
                t.order = static_cast<int>(*at++);
                t.piece.count = *at++;
                for (int a = 0; a < D; ++a) t.piece.mean[a] = *at++;
                for (int a = 0; a < D; ++a)
                    for (int b = 0; b < D; ++b) t.piece.covariance(a, b) = *at++;
                for (int a = 0; a < D; ++a) t.piece.offset[a] = *at++;
                for (int a = 0; a < D; ++a) t.normal[a] = *at++;
                transfers_.push_back(t);
            }
    }

    void apply(LumpState<D>& next, Transport<D>& transport) {
        // sources first: they keep their moments and exactly their capacity
        for (long cell : overfull_) next.count[cell] = capacity_;
        if (!box_.whole) collectively(transport, [&] { route(transport); });
        std::sort(transfers_.begin(), transfers_.end(), [](const Transfer& a, const Transfer& b) {
            if (a.to != b.to) return a.to < b.to;
            if (a.from != b.from) return a.from < b.from;
            if (a.phase != b.phase) return a.phase < b.phase;
            return a.order < b.order;
        });
        const Vec<D> half = 0.5 * lattice_.spacing;
        overfull_.clear();
        joined_.clear();
        for (std::size_t first = 0; first < transfers_.size();) {
            const long global = transfers_[first].to;
            const long cell = box_.local_index(global);
            PieceSums<D> sums;
            const bool held = next.count[cell] > 0;
            if (held) {  // what the cell holds, then what arrives, by source
                sums.add_lump(next.count[cell], next.get(next.mean_velocity, cell), next.covariance_matrix(cell),
                              next.get(next.offset, cell));
            }
            const Vec<D> normal = held && next.has_normal() ? next.get(next.impact_normal, cell)
                                                            : transfers_[first].normal;
            std::size_t last = first;
            for (; last < transfers_.size() && transfers_[last].to == global; ++last) {
                const LumpMoments<D>& piece = transfers_[last].piece;
                sums.add_lump(piece.count, piece.mean, piece.covariance, piece.offset);
            }
            const LumpMoments<D> lump = finish(sums, half);
            next.store(cell, lump, disperse(config_.dispersion, config_.sigma_axes, lump), normal);
            if (!held) joined_.push_back(cell);
            if (is_over(lump.count, capacity_)) overfull_.push_back(cell);
            first = last;
        }
        if (!joined_.empty()) {  // the newly reached cells join the occupied list, ascending
            const std::size_t before = next.occupied.size();
            next.occupied.insert(next.occupied.end(), joined_.begin(), joined_.end());
            std::inplace_merge(next.occupied.begin(), next.occupied.begin() + static_cast<long>(before),
                               next.occupied.end());
        }
    }

    static constexpr long kFar = std::numeric_limits<long>::max();

    const Config config_;
    const Lattice<D>& lattice_;
    const Box<D>& box_;
    Halo<D>& halo_;
    CellView<D> view_;
    const HostFields<D>& host_;
    double capacity_ = 0;
    Vec<D> acceleration_ = Vec<D>::Zero();
    std::vector<long> overfull_;
    std::vector<Transfer> transfers_;
    std::vector<Pending> pending_;
    std::vector<long> distance_;  // [global cell]
    std::vector<std::uint8_t> room_;  // [global cell]: has room
    std::vector<std::vector<std::uint8_t>> outgoing_, incoming_;
    std::vector<long> queue_;
    std::vector<long> joined_;
};

}  // namespace lpm
