// libFuzzer target: lpm_sim_load. Inputs whose first byte is odd are loaded as they are (the
// header and checksum checks); for the others the harness rewrites the length field and the
// checksum first, so the fuzzer also reaches the parser behind them.
#include "lpm/lpm.h"
#include "io/checkpoint_format.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::uint8_t> bytes(data, data + size);
    if (size >= 32 && !(data[0] & 1)) {
        const std::uint64_t payload = size - 32;
        std::memcpy(bytes.data() + 16, &payload, 8);
        const std::uint64_t hash = lpm::fnv1a(bytes.data(), size - 8);
        std::memcpy(bytes.data() + size - 8, &hash, 8);
    }
    lpm_sim* sim = reinterpret_cast<lpm_sim*>(0x1);
    const lpm_status status = lpm_sim_load(bytes.data(), bytes.size(), &sim);
    if (status != LPM_OK) {
        if (sim != reinterpret_cast<lpm_sim*>(0x1)) std::abort();  // output touched on failure
        return 0;
    }
    // a loaded simulation must be usable
    double particles = 0;
    if (lpm_sim_get_real(sim, "particles", &particles) != LPM_OK) std::abort();
    lpm_sim_step(sim, 1);
    std::size_t length = 0;
    if (lpm_sim_save(sim, nullptr, 0, &length) != LPM_OK) std::abort();
    lpm_sim_destroy(sim);
    return 0;
}
