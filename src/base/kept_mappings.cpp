#include "base/kept_mappings.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <mutex>

#include <sys/mman.h>
#include <unistd.h>

namespace lpm {
namespace {

struct Kept {
    void* base;
    std::size_t bytes;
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
    static KeptTable* kept = new KeptTable;  // never destroyed: arrays may be freed during exit
    return *kept;
}

std::size_t page_size() {
    static const std::size_t size = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    return size;
}

constexpr std::size_t kUnit = 4096;  // bytes tested at once (a divisor of every page size)

// Whether kUnit bytes at `at` are all zero, a cache line at a time (an OR of its eight words,
// which vectorises): a written page usually shows it in its first lines.
bool is_zero(const char* at) {
    const auto* words = reinterpret_cast<const std::uint64_t*>(at);
    for (std::size_t line = 0; line < kUnit / 64; ++line, words += 8) {
        std::uint64_t any = 0;
        for (int w = 0; w < 8; ++w) any |= words[w];
        if (any != 0) return false;
    }
    return true;
}

// Writes zeros over every page of the mapping that holds a non-zero byte. Only resident pages
// can (mincore); a resident page of zeros (read, or written with zeros) is left as it is, so
// that a page the step only read stays the shared zero page.
void zero_written_pages(void* base, std::size_t bytes) {
    const std::size_t page = page_size();
    constexpr std::size_t kChunk = 256;  // pages per mincore call
    unsigned char resident[kChunk];
    char* const start = static_cast<char*>(base);
    const std::size_t pages = (bytes + page - 1) / page;
    for (std::size_t first = 0; first < pages; first += kChunk) {
        const std::size_t n = std::min(kChunk, pages - first);
        if (mincore(start + first * page, n * page, resident) != 0) {  // cannot tell: zero them all
            std::memset(start + first * page, 0, std::min(n * page, bytes - first * page));
            continue;
        }
        for (std::size_t k = 0; k < n; ++k) {
            if (!(resident[k] & 1)) continue;
            char* at = start + (first + k) * page;
            for (std::size_t part = 0; part < page; part += kUnit)
                if (!is_zero(at + part)) std::memset(at + part, 0, kUnit);
        }
    }
}

}  // namespace

void* take_kept_mapping(std::size_t bytes) noexcept {
    if (bytes > kMaxKeptMapping) return nullptr;
    KeptTable& kept = table();
    std::lock_guard<std::mutex> hold(kept.lock);
    for (std::size_t i = kept.size; i-- > 0;)  // the newest of its size: its lines may still be cached
        if (kept.entries[i].bytes == bytes) {
            void* base = kept.entries[i].base;
            kept.erase(i);
            return base;
        }
    return nullptr;
}

bool keep_mapping(void* base, std::size_t bytes) noexcept {
    if (bytes > kMaxKeptMapping || bytes % page_size() != 0) return false;
    zero_written_pages(base, bytes);
    KeptTable& kept = table();
    std::lock_guard<std::mutex> hold(kept.lock);
    while (kept.size > 0 && (kept.size == kept.entries.size() || kept.bytes + bytes > kMaxKeptBytes)) {
        munmap(kept.entries[0].base, kept.entries[0].bytes);  // the oldest make room
        kept.erase(0);
    }
    kept.entries[kept.size++] = {base, bytes};
    kept.bytes += bytes;
    return true;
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
