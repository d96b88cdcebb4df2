// libFuzzer target: the scene-file parser (what lpm_scene_load reads), then lpm_sim_create on
// the scenes it accepts. Every input must either be applied whole or refused with the scene
// unchanged; nothing may crash, leak or trip a sanitizer.
#include "lpm/lpm.h"
#include "scene/scene.hpp"
#include "base/error.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    lpm::Scene scene;
    scene.set("lattice.nx", "4");
    const std::string before = scene.to_text();
    try {
        scene.apply_text(text, "fuzz");
    } catch (const lpm::Error&) {
        if (scene.to_text() != before) std::abort();  // a refused file changed the scene
        return 0;
    }
    lpm_fuzz::try_simulation(scene);
    return 0;
}
