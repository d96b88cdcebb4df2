#include "io/checkpoint_state.hpp"

#include "base/error.hpp"
#include "scene/config.hpp"

#include <cmath>
#include <cstring>
#include <memory>
#include <type_traits>
#include <utility>

namespace lpm {

Scene read_checkpoint_scene(ByteReader& in, Config& config) {
    Scene scene;
    try {
        scene.apply_text(in.get_text(), "checkpoint scene");
    } catch (const Error& error) {
        fail(Errc::corrupt, "checkpoint holds an unreadable scene: ", error.what());
    }
    // the state holds well over 12 doubles per cell: refuse a short buffer before allocating a
    // lattice that a damaged scene text may make enormous
    config = make_config(scene);
    if (static_cast<double>(in.left()) < 12.0 * 8.0 * static_cast<double>(config.cell_count()))
        fail(Errc::corrupt, "checkpoint holds ", in.left(), " bytes of state, too few for its ",
             config.cell_count(), "-cell lattice");
    return scene;
}

namespace {

// Every per-cell array of a state and the host's fluid velocity, in the payload's order
// (`visit(array)`; an array holds `slots` or 1 entries per cell, or none where unused).
template <int D, class State, class Host, class Visit>
void for_each_cell_array(State& now, Host& host, Visit&& visit) {
    auto& lumps = now.lumps;
    visit(lumps.count);
    for (auto& a : lumps.offset) visit(a);
    for (auto& a : lumps.mean_velocity) visit(a);
    for (auto& a : lumps.velocity) visit(a);
    for (auto& a : lumps.covariance) visit(a);
    visit(lumps.fraction);
    for (auto& a : lumps.quasi_velocity) visit(a);
    visit(now.diagnostics.drag_work);
    visit(now.diagnostics.collision_work);
    visit(now.diagnostics.collision_count);
    for (auto& a : lumps.impact_normal) visit(a);
    for (auto& a : now.diagnostics.fluid_force) visit(a);
    visit(now.diagnostics.collision_work_excess);
    for (auto& a : host.fluid_velocity) visit(a);
}

// The whole lattice's state (`now` and `host` sized for it) as the checkpoint's payload.
template <int D>
void write_state(const SimulationState<D>& now, const HostFields<D>& host, ByteWriter& out) {
    const LumpState<D>& lumps = now.lumps;
    out.put<std::uint32_t>(D);
    out.put<std::uint64_t>(static_cast<std::uint64_t>(lumps.cells));
    out.put<std::uint32_t>(static_cast<std::uint32_t>(lumps.slots));
    out.put_array(lumps.count);
    for (const auto& a : lumps.offset) out.put_array(a);
    for (const auto& a : lumps.mean_velocity) out.put_array(a);
    for (const auto& a : lumps.velocity) out.put_array(a);
    for (const auto& a : lumps.covariance) out.put_array(a);
    out.put_array(lumps.fraction);
    for (const auto& a : lumps.quasi_velocity) out.put_array(a);
    out.put_array(now.diagnostics.drag_work);
    out.put_array(now.diagnostics.collision_work);
    out.put_array(now.diagnostics.collision_count);
    for (const auto& a : lumps.impact_normal) out.put_array(a);
    for (const auto& a : now.diagnostics.fluid_force) out.put_array(a);
    // only under collision_work.accounting = estimate (so every other checkpoint keeps its bytes)
    if (now.diagnostics.has_excess()) out.put_array(now.diagnostics.collision_work_excess);
    for (const auto& a : host.fluid_velocity) out.put_array(a);
    out.put_array(host.solid);
    out.put(now.totals);
}

// A state and host fields sized for `cells` cells like `like`'s (solid: the whole lattice's).
template <int D>
void size_like(const Simulation<D>& like, long cells, SimulationState<D>& state, HostFields<D>& host) {
    // from the configuration, not from `like`'s arrays (an empty box's are empty either way)
    state.lumps.resize(cells, like.state().lumps.slots, like.tracks_normal());
    state.diagnostics.resize(cells, like.config().tracks_work_excess());
    host.resize(cells, like.lattice().size());
}

// The arrays of for_each_cell_array, as a list.
template <int D, class State, class Host>
auto cell_arrays(State& now, Host& host) {
    using Array = std::remove_reference_t<decltype((now.lumps.count))>;  // const where the state is
    std::vector<Array*> list;
    for_each_cell_array<D>(now, host, [&](Array& a) { list.push_back(&a); });
    return list;
}

// The global index of each cell of `box`.
template <int D>
std::vector<long> global_cells(const Box<D>& box) {
    std::vector<long> global(static_cast<std::size_t>(box.size()));
    for (long c = 0; c < box.size(); ++c) global[static_cast<std::size_t>(c)] = box.global_index(c);
    return global;
}

// A box's cells of a lattice-sized state (`whole`) into a box-sized one (`part`).
template <int D>
void take_box(const Box<D>& box, const SimulationState<D>& whole, const HostFields<D>& whole_host,
              SimulationState<D>& part, HostFields<D>& part_host) {
    const auto from = cell_arrays<D>(whole, whole_host);
    const auto to = cell_arrays<D>(part, part_host);
    const std::vector<long> global = global_cells(box);
    const std::size_t cells = global.size(), lattice_cells = static_cast<std::size_t>(whole.lumps.cells);
    for (std::size_t i = 0; i < from.size(); ++i) {
        const std::size_t per_cell = from[i]->size() / lattice_cells;
        for (std::size_t k = 0; k < per_cell; ++k)
            for (std::size_t c = 0; c < cells; ++c)
                (*to[i])[k * cells + c] = (*from[i])[k * lattice_cells + static_cast<std::size_t>(global[c])];
    }
    part_host.solid = whole_host.solid;
    part_host.solid_cells = whole_host.solid_cells;
    part.totals = whole.totals;
}

// A box's state as bytes (every array's entries, in for_each_cell_array's order).
template <int D>
std::vector<std::uint8_t> box_bytes(const SimulationState<D>& part, const HostFields<D>& host) {
    std::vector<std::uint8_t> bytes;
    for (const CellValues* array : cell_arrays<D>(part, host)) {
        const auto* data = reinterpret_cast<const std::uint8_t*>(array->data());
        bytes.insert(bytes.end(), data, data + array->size() * sizeof(double));
    }
    return bytes;
}

// box_bytes of `box` into the cells it holds of a lattice-sized state.
template <int D>
void put_box_bytes(const Box<D>& box, const std::uint8_t* bytes, SimulationState<D>& whole, HostFields<D>& host) {
    const std::vector<long> global = global_cells(box);
    const std::size_t cells = global.size(), lattice_cells = static_cast<std::size_t>(whole.lumps.cells);
    for (CellValues* array : cell_arrays<D>(whole, host)) {
        const std::size_t per_cell = array->size() / lattice_cells;
        for (std::size_t k = 0; k < per_cell; ++k)
            for (std::size_t c = 0; c < cells; ++c) {
                std::memcpy(&(*array)[k * lattice_cells + static_cast<std::size_t>(global[c])], bytes, sizeof(double));
                bytes += sizeof(double);
            }
    }
}

}  // namespace

template <int D>
void read_state(Simulation<D>& simulation, ByteReader& in) {
    // the whole lattice's state, filled and checked, then (the box's part of it) taken
    SimulationState<D> state;
    HostFields<D> host;
    size_like(simulation, simulation.lattice().size(), state, host);
    if (in.get<std::uint32_t>() != static_cast<std::uint32_t>(D) ||
        in.get<std::uint64_t>() != static_cast<std::uint64_t>(state.lumps.cells) ||
        in.get<std::uint32_t>() != static_cast<std::uint32_t>(state.lumps.slots))
        fail(Errc::corrupt, "checkpoint state does not match its scene's lattice");
    LumpState<D>& lumps = state.lumps;
    in.get_array(lumps.count, "count");
    for (auto& a : lumps.offset) in.get_array(a, "offset");
    for (auto& a : lumps.mean_velocity) in.get_array(a, "mean_velocity");
    for (auto& a : lumps.velocity) in.get_array(a, "velocity");
    for (auto& a : lumps.covariance) in.get_array(a, "covariance");
    in.get_array(lumps.fraction, "fraction");
    for (auto& a : lumps.quasi_velocity) in.get_array(a, "quasi_velocity");
    in.get_array(state.diagnostics.drag_work, "drag_work");
    in.get_array(state.diagnostics.collision_work, "collision_work");
    in.get_array(state.diagnostics.collision_count, "collision_count");
    for (auto& a : lumps.impact_normal) in.get_array(a, "impact_normal");
    for (auto& a : state.diagnostics.fluid_force) in.get_array(a, "fluid_force");
    if (state.diagnostics.has_excess()) in.get_array(state.diagnostics.collision_work_excess, "collision_work_excess");
    for (auto& a : host.fluid_velocity) in.get_array(a, "fluid_velocity");
    in.get_array(host.solid, "solid");
    state.totals = in.get<Totals>();
    long solid_cells = 0;
    for (std::uint8_t flag : host.solid) {
        if (flag > 1) fail(Errc::corrupt, "checkpoint solid flag ", int(flag), " is not 0 or 1");
        solid_cells += flag;
    }
    // a sealed checkpoint can still hold values no step produces: refuse them, as a damaged one
    auto bad = [](const char* what, long cell) {
        fail(Errc::corrupt, "checkpoint holds an invalid ", what, " in cell ", cell);
    };
    auto all_finite = [](const CellValues& values) {
        for (double v : values)
            if (!std::isfinite(v)) return false;
        return true;
    };
    const Vec<D> half = 0.5 * simulation.lattice().spacing;
    for (long c = 0; c < lumps.cells; ++c) {
        if (!(lumps.count[c] >= 0) || !std::isfinite(lumps.count[c])) bad("particle count", c);
        if (lumps.count[c] > 0 && host.solid[c]) bad("particle count (a solid cell)", c);
        for (int a = 0; a < D; ++a)
            if (!(lumps.offset[a][c] >= -half[a] && lumps.offset[a][c] < half[a])) bad("offset", c);
        for (int a = 0; a < D; ++a)
            if (!(lumps.covariance[packed_index<D>(a, a)][c] >= 0)) bad("velocity variance", c);
        double total = 0;
        for (int k = 0; k < lumps.slots; ++k) {
            const double q = lumps.fraction[lumps.slot(c, k)];
            if (!(q >= 0 && q <= 1)) bad("quasi-particle fraction", c);
            total += q;
        }
        if (lumps.count[c] > 0 && !(std::fabs(total - 1) < 1e-9)) bad("set of quasi-particle fractions", c);
    }
    bool finite_arrays = true;
    for (const auto& a : lumps.mean_velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.covariance) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.quasi_velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : lumps.impact_normal) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : host.fluid_velocity) finite_arrays = finite_arrays && all_finite(a);
    for (const auto& a : state.diagnostics.fluid_force) finite_arrays = finite_arrays && all_finite(a);
    finite_arrays = finite_arrays && all_finite(state.diagnostics.drag_work) &&
                    all_finite(state.diagnostics.collision_work) && all_finite(state.diagnostics.collision_count);
    if (!finite_arrays) fail(Errc::corrupt, "checkpoint holds a non-finite velocity, field or diagnostic");
    for (double excess : state.diagnostics.collision_work_excess)
        if (!(excess >= 0) || !std::isfinite(excess)) fail(Errc::corrupt, "checkpoint holds an invalid collision_work_excess");
    const Totals& t = state.totals;
    bool totals_ok = std::isfinite(t.time) && std::isfinite(t.drag_work) && std::isfinite(t.collision_work) &&
                     t.steps >= 0 && t.steps <= 9007199254740992.0 && t.steps == std::floor(t.steps) &&
                     t.particles_added >= 0 && std::isfinite(t.particles_added);
    for (const auto& axis : t.particles_out)
        for (double v : axis) totals_ok = totals_ok && v >= 0 && std::isfinite(v);
    if (!totals_ok) fail(Errc::corrupt, "checkpoint holds invalid totals (time, steps, counts or work)");
    host.solid_cells = solid_cells;
    if (in.left() != 0) fail(Errc::corrupt, "checkpoint has ", in.left(), " unexpected bytes at its end");
    if (simulation.box().whole) return simulation.restore(std::move(state), std::move(host));
    SimulationState<D> part;
    HostFields<D> part_host;
    size_like(simulation, simulation.box().size(), part, part_host);
    take_box(simulation.box(), state, host, part, part_host);
    simulation.restore(std::move(part), std::move(part_host));
}

template <int D>
std::vector<std::uint8_t> save_checkpoint(const Simulation<D>& simulation) {
    ByteWriter out;
    Scene kept = simulation.scene();
    kept.unset("memory.limit");  // the machine's, not the state's: resolved again at load
    out.put_text(kept.to_text());
    Transport<D>& transport = simulation.transport();
    if (!transport.distributed()) {
        write_state(simulation.state(), simulation.host(), out);
        return frame_checkpoint(out.bytes());
    }
    // an ordered gather: rank 0 puts every box's cells into the whole lattice's state and writes
    // it as the serial library would (the same bytes)
    std::vector<std::uint8_t> all;
    std::vector<std::size_t> sizes;
    transport.gather(box_bytes(simulation.state(), simulation.host()), all, &sizes);
    std::vector<std::uint8_t> framed;
    std::unique_ptr<Error> local;
    if (transport.rank() == 0) {
        try {
            SimulationState<D> whole;
            HostFields<D> host;
            size_like(simulation, simulation.lattice().size(), whole, host);
            const std::vector<Box<D>> boxes = simulation.boxes();
            std::size_t at = 0;
            for (std::size_t r = 0; r < boxes.size(); ++r) {
                put_box_bytes(boxes[r], all.data() + at, whole, host);
                at += sizes[r];
            }
            host.solid = simulation.host().solid;
            whole.totals = simulation.state().totals;
            write_state(whole, host, out);
            framed = frame_checkpoint(out.bytes());
        } catch (...) {
            local = current_failure();
        }
    }
    if (const Error* agreed = transport.agree(local.get(), 0)) throw Error(*agreed);
    return framed;
}

template std::vector<std::uint8_t> save_checkpoint<2>(const Simulation<2>&);
template void read_state<2>(Simulation<2>&, ByteReader&);
template std::vector<std::uint8_t> save_checkpoint<3>(const Simulation<3>&);
template void read_state<3>(Simulation<3>&, ByteReader&);

}  // namespace lpm
