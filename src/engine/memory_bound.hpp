// An upper bound of the heap a step can use on one box, term by term (docs/memory.md lists the
// terms and the formula). The simulation checks it against memory.limit before it allocates the
// state, before particles are added and before every step, so a scene that could run out of
// memory is refused with Errc::out_of_memory instead of failing part way (or being killed).
//
// Every term is in bytes, as a double: the counts multiply to well beyond 2^64 on the lattices
// a host may ask for, and a bound only needs to be compared.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace lpm {

// What the bound depends on, for one box.
struct MemoryInputs {
    int dim = 2;
    double lattice_cells = 0;      // the global lattice's
    double box_cells = 0;          // this box's
    double halo_cells = 0;         // packing = on, distributed: the other boxes' cells the halo copies
    int slots = 0;                 // quasi-particle slots per cell
    double occupied = 0;           // this box's occupied cells: the step's sources
    double occupied_elsewhere = 0; // the other boxes' occupied cells (whose pieces may arrive here)
    int bands = 1;                 // the schedule's bands (bands_for_threads of its threads)
    std::array<int, 3> reach{};    // diffusion: shifts -K..K per axis (0: no diffusion)
    bool diffusion = false;
    std::array<double, 3> extent{};  // this box's cells along each axis
    bool distributed = false;
    bool packing = false;
    bool fans = false;             // packing with the hindered closure: a lump may also leave as fans
    bool slab_landing = false;     // landing = cell: a piece lands as up to 2^D slab parts
    bool track_normal = false;     // collision.normal = paper keeps the impact normal
    bool work_excess = false;      // collision_work.accounting = estimate keeps a field more
    double retained = 0;           // what the schedule's files and the messages keep from earlier steps
    // sizes of the records the step files (sizeof in the engine's types)
    double piece_bytes = 0, keyed_bytes = 0, sums_bytes = 0, normal_sums_bytes = 0;
    double transfer_bytes = 0, pending_bytes = 0;
    double band_bytes = 0;         // what the schedule and the passes keep per band (Schedule::band_bytes)
};

// The bound, by term. The fixed terms depend on the lattice and the scene only; the growth
// terms on the occupied cells.
struct MemoryBound {
    // fixed
    double state = 0;        // the three LumpState buffers (engine/rollback.hpp)
    double diagnostics = 0;  // the three diagnostics buffers
    double cell_lists = 0;   // the occupied and written lists of cells, and their copies while they grow
    double host = 0;         // the fluid velocity (box) and the solid mask (global lattice)
    double recombiner = 0;   // the recombiner's sums and a bit per cell
    double schedule = 0;     // the schedule's per-thread headers
    double packing = 0;      // packing = on: the packer's per-cell work and the halo
    double diffusion = 0;    // diffusion = on: the passes' second set of sums, scratch and fetched cells
    // growth
    double retained = 0;     // the files' and messages' storage kept from earlier steps
    double pieces = 0;       // the pieces filed across blocks
    double exchange = 0;     // distributed: the pieces that leave and arrive, and their order

    double fixed() const { return state + diagnostics + cell_lists + host + recombiner + schedule + packing + diffusion; }
    double growth() const { return retained + pieces + exchange; }
    double total() const { return fixed() + growth(); }
};

MemoryBound memory_bound_of(const MemoryInputs& in);

// Throws Errc::out_of_memory: `what` (e.g. "step 3 is refused"), the bound and its terms, and
// memory.limit = `limit`.
[[noreturn]] void refuse_memory(const MemoryBound& bound, double limit, const std::string& what);

// The limit memory.limit = 0 stands for: half of the smallest of the cgroup's limit, RLIMIT_AS
// and the physical memory, shared by `ranks` ranks.
double automatic_memory_limit(int ranks);

// "123456789 bytes (118 MiB)"
std::string bytes_text(double bytes);

}  // namespace lpm
