#include "engine/memory_bound.hpp"

#include "base/error.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <vector>

namespace lpm {
namespace {

constexpr double kDouble = sizeof(double);
constexpr double kLong = sizeof(long);
// A vector grown by push_back holds, while it moves to twice its storage, the old and the new
// buffer: at most 3 times what it ends up needing.
constexpr double kGrowth = 3;
// The schedule's per-thread entries are padded to a cache line; a vector's header fits in one.
constexpr double kCacheLine = 64;
constexpr double kVectorHeader = sizeof(std::vector<long>);

// A number from a cgroup file ("max" and anything unreadable: no limit). POSIX calls, not a
// stream: a stream's locale set-up cost more than the read.
double cgroup_limit(const char* path) {
    const int file = ::open(path, O_RDONLY | O_CLOEXEC);
    if (file < 0) return INFINITY;
    char text[64] = {};
    const ssize_t got = ::read(file, text, sizeof text - 1);
    ::close(file);
    if (got <= 0 || std::strncmp(text, "max", 3) == 0) return INFINITY;
    char* end = nullptr;
    const double value = std::strtod(text, &end);
    return end != text && value > 0 ? value : INFINITY;
}

// The smaller of the cgroup's limit and the physical memory, read at most once a second: a host
// that makes many small simulations (the reference experiment's realisations) opened two files
// in /sys for each (slow system calls in a virtual machine). A change to the cgroup's limit is
// seen within a second; RLIMIT_AS, which a process sets for itself, is read every time.
double machine_memory() {
    using Clock = std::chrono::steady_clock;
    static std::mutex mutex;
    static double smallest = 0;  // 0: not read yet
    static Clock::time_point read_at;
    const std::lock_guard<std::mutex> lock(mutex);
    const Clock::time_point now = Clock::now();
    if (smallest > 0 && now - read_at < std::chrono::seconds(1)) return smallest;
    double found = INFINITY;
    found = std::min(found, cgroup_limit("/sys/fs/cgroup/memory.max"));                    // cgroup v2
    found = std::min(found, cgroup_limit("/sys/fs/cgroup/memory/memory.limit_in_bytes"));  // cgroup v1
    const long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page_size > 0) found = std::min(found, static_cast<double>(pages) * static_cast<double>(page_size));
    smallest = found;
    read_at = now;
    return smallest;
}

}  // namespace

MemoryBound memory_bound_of(const MemoryInputs& in) {
    const double d = in.dim, box = in.box_cells, lattice = in.lattice_cells;
    MemoryBound bound;
    // count, offset, mean velocity, velocity, covariance, the slots' fractions and velocities
    const double lump_doubles = 1 + 3 * d + d * (d + 1) / 2 + in.slots * (1 + d) + (in.track_normal ? d : 0);
    bound.state = 3 * box * lump_doubles * kDouble;
    // drag work, collision work and count, fluid force (and the estimate's excess)
    bound.diagnostics = 3 * box * (3 + d + (in.work_excess ? 1 : 0)) * kDouble;
    // three occupied lists (up to twice the box once grown), three written lists, the bands'
    // next lists grown by doubling, place_lumps' merge, the old buffers while they move, and the
    // deferred blocks' list of an early recombination (at most half the box:
    // engine/early_recombination.hpp)
    bound.cell_lists = 17 * box * kLong;
    bound.host = box * d * kDouble + lattice;
    // the sums in whole blocks of 64 cells (model/piece_sums.hpp)
    const double sums_cells = std::ceil(box / 64) * 64;
    bound.recombiner = sums_cells * in.sums_bytes + box * (in.track_normal ? in.normal_sums_bytes : 0) + box / 8 + 8;
    const double bands = in.bands;
    // [source band][target band] files and the per-band entries (the band's exact step sums
    // among them); an early recombination's file per block (at most a block per 64 cells);
    // distributed: a flag per block
    bound.schedule = bands * bands * kCacheLine + bands * in.band_bytes + std::ceil(box / 64) * kVectorHeader +
                     (in.distributed ? lattice / 16 : 0);
    if (in.packing) {
        // packer (engine/packer.hpp): a pass files at most 4 D transfers per overfull cell (2 D into
        // room next to it, 2 D towards the nearest room), for this box's occupied cells (only they
        // can be overfull) and the halo's that send into it, and between boxes as many bytes of
        // messages each way; the overfull, pending and joined lists per box cell; the distances,
        // room flags and breadth-first queue per global cell, and the room flags' gather
        const double transfers = 4 * d * (std::min(in.occupied, box) + in.halo_cells);
        bound.packing = kGrowth * transfers * in.transfer_bytes * (in.distributed ? 3 : 1) +
                        kGrowth * box * (in.pending_bytes + 2 * kLong) +
                        lattice * (kDouble + 1 + kGrowth * kLong + 2) + box;
        if (in.distributed) {
            // halo (engine/halo.hpp): records of 2 + 2 D doubles for its cells, each way, and the
            // box's cells listed for up to 5^D - 1 neighbouring boxes
            const double record = (2 + 2 * d) * kDouble;
            const double listings = box * (std::pow(5.0, d) - 1);
            bound.packing += kGrowth * (2 * in.halo_cells * record + listings * (kLong + record));
        }
    }
    if (in.diffusion) {
        // engine/diffusion_passes.hpp: a second set of sums and marks for the box, one scratch
        // list of 2K + 1 sources per thread; distributed, the cells of other boxes a pass reads
        // (at most 2K layers of the box's cross-section across the axis, or the rest of the
        // lattice's line), each kept with its index and sums, and the requests (an index each)
        // and answers (index, count, 2D reference and sum doubles, D^2 square sums, [normal])
        // in flight on both sides
        const double normal = in.track_normal ? in.normal_sums_bytes : 0;
        int widest = 0;
        for (int a = 0; a < in.dim; ++a) widest = std::max(widest, in.reach[static_cast<std::size_t>(a)]);
        bound.diffusion = sums_cells * in.sums_bytes + box * normal + box / 8 + 8 + bands * (2.0 * widest + 1) * 2 * kDouble;
        if (in.distributed) {
            double fetched = 0, listed = 0;  // the largest pass's
            for (int a = 0; a < in.dim; ++a) {
                const double reach = in.reach[static_cast<std::size_t>(a)];
                const double extent = std::max(in.extent[static_cast<std::size_t>(a)], 1.0);
                const double layers = std::min(2.0 * reach, lattice / box * extent);
                fetched = std::max(fetched, layers * box / extent);
                // each target lists the outside cells it reads (2K at most) before the list is
                // made unique: at most K times the unique ones
                listed = std::max(listed, std::min(2.0 * reach * box, reach * layers * box / extent));
            }
            const double answer = (1 + 4 * d + d * d + (in.track_normal ? 1 + d : 0)) * kDouble;
            bound.diffusion += kGrowth * (listed * kLong + fetched * (kLong + in.sums_bytes + normal + 2 * (kLong + answer)));
        }
    }
    bound.retained = in.retained;
    // A piece that leaves its block (a run of 64 to 32768 cells of the canonical order) is filed
    // in the schedule; at worst every landed piece does. With packing or landing = cell, a
    // quasi-particle lands as up to 2^D slab parts, and with the hindered closure 2 D fans more.
    // Diffusion adds no pieces: its passes merge the sums.
    const double slab_parts = in.packing || in.slab_landing ? std::pow(2.0, d) : 1;
    const double parts = slab_parts + (in.fans ? 2 * d : 0);
    const double per_source = in.slots * parts;
    const double mine = in.occupied * per_source;
    bound.pieces = kGrowth * mine * in.piece_bytes;
    if (in.distributed) {
        // leaving: copied into one list and serialised; arriving: received, unpacked and, with the
        // band's filed pieces, keyed for the canonical order
        const double arriving = in.occupied_elsewhere * per_source;
        bound.exchange = kGrowth * (2 * mine + 2 * arriving) * in.piece_bytes +
                         kGrowth * (mine + arriving) * in.keyed_bytes;
    }
    return bound;
}

double automatic_memory_limit(int ranks) {
    double smallest = machine_memory();
    struct rlimit address_space {};
    if (getrlimit(RLIMIT_AS, &address_space) == 0 && address_space.rlim_cur != RLIM_INFINITY)
        smallest = std::min(smallest, static_cast<double>(address_space.rlim_cur));
    if (!std::isfinite(smallest)) smallest = std::pow(2.0, 40);  // nothing readable: 1 TiB
    return std::floor(0.5 * smallest / std::max(ranks, 1));
}

std::string bytes_text(double bytes) {
    char text[96];
    const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double scaled = bytes;
    int unit = 0;
    while (scaled >= 1024 && unit < 6) {
        scaled /= 1024;
        ++unit;
    }
    if (unit == 0) std::snprintf(text, sizeof text, "%.0f bytes", bytes);
    else std::snprintf(text, sizeof text, "%.0f bytes (%.3g %s)", bytes, scaled, units[unit]);
    return text;
}

}  // namespace lpm

namespace lpm {

void refuse_memory(const MemoryBound& bound, double limit, const std::string& what) {
    fail(Errc::out_of_memory, what, ": a step could need up to ", bytes_text(bound.total()), ", more than memory.limit = ",
         bytes_text(limit), " (the state and other per-cell arrays ", bytes_text(bound.fixed()),
         ", the pieces the step files ", bytes_text(bound.pieces + bound.exchange), ", kept from earlier steps ",
         bytes_text(bound.retained),
         "; docs/memory.md); raise memory.limit, or use fewer cells or fewer occupied cells");
}

}  // namespace lpm
