// packing = on, on a box of a distributed lattice: the cells of other boxes within two cells of
// this one (a side's contact looks one cell past its face neighbour, model/packing.hpp), with
// the values the packing stages read of them (count, mean velocity, fluid velocity), refreshed
// from their owners before each use. Which of this box's cells each other box needs is fixed by
// the tiling, so it is worked out once.
#pragma once

#include "base/error.hpp"
#include "engine/box.hpp"
#include "engine/host_fields.hpp"
#include "engine/lump_state.hpp"
#include "engine/transport.hpp"
#include "model/lattice.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <exception>
#include <vector>

namespace lpm {

template <int D>
class Halo {
public:
    static constexpr int kDepth = 2;
    static constexpr int kValues = 1 + 2 * D;  // count, mean velocity, fluid velocity

    // Which of `box`'s cells lie within kDepth cells (per axis, across periodic sides) of each
    // other box.
    void setup(const Lattice<D>& lattice, const Box<D>& box, const Transport<D>& transport) {
        active_ = true;
        box_ = box;
        send_.assign(static_cast<std::size_t>(transport.ranks()), {});
        const int me = transport.rank();
        std::vector<int> added;  // the ranks this cell was listed for (at most 5^D - 1)
        for (long local = 0; local < box.size(); ++local) {
            const std::array<long, D> at = box.global_coordinates(local);
            bool near_face = false;
            for (int a = 0; a < D; ++a)
                near_face = near_face || at[a] - box.lo[a] < kDepth || box.lo[a] + box.extent[a] - 1 - at[a] < kDepth;
            if (!near_face) continue;
            added.clear();
            std::array<int, D> shift;
            shift.fill(-kDepth);
            for (;;) {
                std::array<long, D> there = at;
                bool inside = true;
                for (int a = 0; a < D && inside; ++a) {
                    there[a] += shift[a];
                    if (there[a] < 0 || there[a] >= lattice.cells[a]) {
                        const Side side = lattice.side[a][there[a] < 0 ? 0 : 1];
                        if (side != Side::Periodic) inside = false;
                        else there[a] = ((there[a] % lattice.cells[a]) + lattice.cells[a]) % lattice.cells[a];
                    }
                }
                if (inside) {
                    const int r = transport.owner(lattice.index(there));
                    if (r != me && std::find(added.begin(), added.end(), r) == added.end()) {
                        send_[static_cast<std::size_t>(r)].push_back(local);
                        added.push_back(r);
                    }
                }
                int a = 0;
                while (a < D && ++shift[a] > kDepth) {
                    shift[a] = -kDepth;
                    ++a;
                }
                if (a == D) break;
            }
        }
    }
    bool active() const { return active_; }

    // Collective: this box's values to the boxes that need them, theirs into this halo. A failure
    // may be this rank's only: callers agree on it (engine/transport.hpp, collectively).
    void refresh(const LumpState<D>& state, const HostFields<D>& host, Transport<D>& transport) {
        std::exception_ptr failed;  // must not keep this rank out of the exchange
        try {
            pack_outgoing(state, host);
        } catch (...) {
            failed = std::current_exception();
            outgoing_.assign(send_.size(), {});
        }
        transport.exchange_bytes(outgoing_, incoming_);
        if (failed) std::rethrow_exception(failed);
        entries_.clear();
        for (const auto& message : incoming_) {
            for (std::size_t at = 0; at + sizeof(Entry) <= message.size(); at += sizeof(Entry)) {
                Entry entry;
                std::memcpy(&entry, message.data() + at, sizeof entry);
                entries_.push_back(entry);
            }
        }
        std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.cell < b.cell; });
    }

    // The value `k` (0: count, 1 + a: mean velocity, 1 + D + a: fluid velocity) of global cell
    // `cell` of another box within the halo.
    double value(long cell, int k) const {
        auto found = std::lower_bound(entries_.begin(), entries_.end(), cell,
                                      [](const Entry& e, long c) { return e.cell < c; });
        if (found == entries_.end() || found->cell != cell)
            fail(Errc::internal, "cell ", cell, " is not in the packing halo");
        return found->values[k];
    }

private:
    void pack_outgoing(const LumpState<D>& state, const HostFields<D>& host) {
        outgoing_.assign(send_.size(), {});
        for (std::size_t r = 0; r < send_.size(); ++r) {
            std::vector<std::uint8_t>& out = outgoing_[r];
            for (long local : send_[r]) {
                double record[1 + kValues];
                const long global = box_.global_index(local);
                std::memcpy(&record[0], &global, sizeof global);
                record[1] = state.count[static_cast<std::size_t>(local)];
                for (int a = 0; a < D; ++a) {
                    record[2 + a] = state.mean_velocity[a][static_cast<std::size_t>(local)];
                    record[2 + D + a] = host.fluid_velocity[a][static_cast<std::size_t>(local)];
                }
                const auto* bytes = reinterpret_cast<const std::uint8_t*>(record);
                out.insert(out.end(), bytes, bytes + sizeof record);
            }
        }
    }

    struct Entry {
        long cell;
        double values[kValues];
    };
    static_assert(sizeof(Entry) == sizeof(double) * (1 + kValues), "a halo record is its doubles");

    bool active_ = false;
    Box<D> box_;
    std::vector<std::vector<long>> send_;  // [rank]: this box's cells it needs
    std::vector<std::vector<std::uint8_t>> outgoing_, incoming_;
    std::vector<Entry> entries_;  // sorted by cell
};

// The neighbour values the packing stages read: the state's own where the box holds the cell,
// else the halo's. On a whole lattice the two numberings agree and the halo is never asked.
template <int D>
struct CellView {
    const Box<D>* box;
    const Halo<D>* halo;

    double count(const LumpState<D>& state, long cell) const {
        const long local = box->local_index(cell);
        return local >= 0 ? state.count[static_cast<std::size_t>(local)] : halo->value(cell, 0);
    }
    double mean_velocity(const LumpState<D>& state, int axis, long cell) const {
        const long local = box->local_index(cell);
        return local >= 0 ? state.mean_velocity[axis][static_cast<std::size_t>(local)] : halo->value(cell, 1 + axis);
    }
    Vec<D> fluid(const HostFields<D>& host, long cell) const {
        const long local = box->local_index(cell);
        Vec<D> u;
        for (int a = 0; a < D; ++a)
            u[a] = local >= 0 ? host.fluid_velocity[a][static_cast<std::size_t>(local)] : halo->value(cell, 1 + D + a);
        return u;
    }
};

}  // namespace lpm
