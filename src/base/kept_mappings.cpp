#include "base/kept_mappings.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>

#include <sys/mman.h>
#include <sys/sysinfo.h>
#include <unistd.h>

namespace lpm {
namespace {

struct Kept {
    void* base;
    std::size_t bytes;
    bool zeros;  // all zero (for take_kept_mapping), or a scratch mapping's leftovers
};

// Oldest first. A fixed table: keeping and taking never allocate (they run in deallocate).
struct KeptTable {
    std::mutex lock;
    std::array<Kept, 512> entries;
    std::size_t size = 0;
    std::size_t bytes = 0;

    void erase(std::size_t i) {
        bytes -= entries[i].bytes;
        std::copy(entries.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                  entries.begin() + static_cast<std::ptrdiff_t>(size), entries.begin() + static_cast<std::ptrdiff_t>(i));
        --size;
    }
};

KeptTable& table() {
    // never destroyed (arrays may be freed during exit), and not on the heap (this runs in
    // deallocate, which cannot fail)
    alignas(KeptTable) static unsigned char storage[sizeof(KeptTable)];
    static KeptTable* kept = new (storage) KeptTable;
    return *kept;
}

// Whether the system has swap (zram included): then a written page may be out of memory, which
// mincore reports as not resident, and its bytes would come back on the next touch.
bool swap_configured() {
    struct sysinfo info;
    return sysinfo(&info) != 0 || info.totalswap > 0;
}

std::size_t page_size() {
    static const std::size_t size = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    return size;
}

constexpr std::size_t kUnit = 4096;  // bytes tested at once (a divisor of every page size)

// Whether kUnit bytes at `at` are all zero, a cache line at a time (an OR of its eight words,
// which vectorises): a written page usually shows it in its first lines.
#if defined(__GNUC__) || defined(__clang__)
typedef std::uint64_t __attribute__((may_alias)) Word;  // the pages hold doubles, structs, bits
#else
typedef std::uint64_t Word;
#endif

bool is_zero(const char* at) {
    const auto* words = reinterpret_cast<const Word*>(at);
    for (std::size_t line = 0; line < kUnit / 64; ++line, words += 8) {
        std::uint64_t any = 0;
        for (int w = 0; w < 8; ++w) any |= words[w];
        if (any != 0) return false;
    }
    return true;
}

// Writes zeros over every page of the mapping that holds a non-zero byte. Only resident pages
// can (mincore); a resident page of zeros (read, or written with zeros) is left as it is, so
// that a page the step only read stays the shared zero page. With swap, the pages that are not
// resident are dropped (MADV_DONTNEED: a swapped-out page is discarded, an untouched one stays
// untouched), so that the mapping holds zeros there too.
void zero_written_pages(void* base, std::size_t bytes) {
    const std::size_t page = page_size();
    constexpr std::size_t kChunk = 256;  // pages per mincore call
    unsigned char resident[kChunk];
    char* const start = static_cast<char*>(base);
    const std::size_t pages = bytes / page;  // (keep_mapping takes whole pages only)
    const bool swap = swap_configured();
    for (std::size_t first = 0; first < pages; first += kChunk) {
        const std::size_t n = std::min(kChunk, pages - first);
        if (mincore(start + first * page, n * page, resident) != 0) {  // cannot tell: zero them all
            std::memset(start + first * page, 0, n * page);
            continue;
        }
        for (std::size_t k = 0, end = 0; k < n; k = end) {  // runs of pages alike
            const bool here = resident[k] & 1;
            for (end = k + 1; end < n && static_cast<bool>(resident[end] & 1) == here;) ++end;
            char* const run = start + (first + k) * page;
            char* const run_end = start + (first + end) * page;
            if (!here) {
                if (swap) madvise(run, static_cast<std::size_t>(run_end - run), MADV_DONTNEED);
                continue;
            }
            for (char* at = run; at < run_end; at += kUnit)
                if (!is_zero(at)) std::memset(at, 0, kUnit);
        }
    }
}

// Keeps a mapping (zeros: it holds zeros only), the oldest making room.
bool keep_entry(void* base, std::size_t bytes, bool zeros) noexcept {
    KeptTable& kept = table();
    std::lock_guard<std::mutex> hold(kept.lock);
    while (kept.size > 0 && (kept.size == kept.entries.size() || kept.bytes + bytes > kMaxKeptBytes)) {
        munmap(kept.entries[0].base, kept.entries[0].bytes);  // the oldest make room
        kept.erase(0);
    }
    kept.entries[kept.size++] = {base, bytes, zeros};
    kept.bytes += bytes;
    return true;
}

bool keepable(std::size_t bytes) { return bytes <= kMaxKeptMapping && bytes % page_size() == 0; }

// The newest kept mapping of `bytes` (its lines may still be cached) whose `zeros` is `zeros`,
// or nullptr.
void* take_entry(std::size_t bytes, bool zeros) noexcept {
    if (bytes > kMaxKeptMapping) return nullptr;
    KeptTable& kept = table();
    std::lock_guard<std::mutex> hold(kept.lock);
    for (std::size_t i = kept.size; i-- > 0;)
        if (kept.entries[i].bytes == bytes && kept.entries[i].zeros == zeros) {
            void* base = kept.entries[i].base;
            kept.erase(i);
            return base;
        }
    return nullptr;
}

}  // namespace

void* take_kept_mapping(std::size_t bytes) noexcept { return take_entry(bytes, true); }

// a scratch mapping first, so that the zeroed ones stay for per-cell arrays
void* take_kept_scratch(std::size_t bytes) noexcept {
    void* scratch = take_entry(bytes, false);
    return scratch ? scratch : take_entry(bytes, true);
}

bool keep_scratch_mapping(void* base, std::size_t bytes) noexcept {
    return keepable(bytes) && keep_entry(base, bytes, false);
}

bool keep_mapping(void* base, std::size_t bytes) noexcept {
    if (!keepable(bytes)) return false;
    zero_written_pages(base, bytes);
    return keep_entry(base, bytes, true);
}

bool keep_zero_mapping(void* base, std::size_t bytes) noexcept {
    if (!keepable(bytes)) return false;
#ifdef LPM_CHECK_VOUCHED_ZEROS
    const char* const start = static_cast<const char*>(base);
    for (std::size_t at = 0; at < bytes; at += kUnit)
        if (!is_zero(start + at)) {
            std::fprintf(stderr, "lpm: a per-cell array vouched to be zero holds a nonzero byte near offset %zu of %zu\n",
                         at, bytes);
            std::abort();
        }
#endif
    return keep_entry(base, bytes, true);
}

void release_kept_mappings() noexcept {
    KeptTable& kept = table();
    std::lock_guard<std::mutex> hold(kept.lock);
    for (std::size_t i = 0; i < kept.size; ++i) munmap(kept.entries[i].base, kept.entries[i].bytes);
    kept.size = 0;
    kept.bytes = 0;
}

std::size_t kept_mapping_bytes() noexcept {
    KeptTable& kept = table();
    std::lock_guard<std::mutex> hold(kept.lock);
    return kept.bytes;
}

}  // namespace lpm
