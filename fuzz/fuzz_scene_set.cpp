// libFuzzer target: lpm_scene_set and lpm_scene_set_real by name and value, through the C API.
// Input: a sequence of records "name \0 value \0"; a name starting with '#' sets the next 8
// bytes as a double through lpm_scene_set_real. A refused call must leave the scene unchanged.
#include "lpm/lpm.h"
#include "scene/scene.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_support.hpp"

static std::string scene_text(const lpm_scene* scene) {
    std::string all;
    char buffer[64];
    for (const auto& spec : lpm::parameter_table()) {
        if (lpm_scene_get(scene, spec.name, buffer, sizeof buffer, nullptr) != LPM_OK) std::abort();
        all += buffer;
        all += '\n';
    }
    return all;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    lpm_scene* scene = nullptr;
    if (lpm_scene_create(&scene) != LPM_OK) std::abort();
    std::size_t at = 0;
    for (int record = 0; record < 16 && at < size; ++record) {
        const char* name = reinterpret_cast<const char*>(data + at);
        const std::size_t name_length = strnlen(name, size - at);
        if (at + name_length >= size) break;
        at += name_length + 1;
        const std::string before = scene_text(scene);
        lpm_status status;
        if (name[0] == '#') {
            double value;
            if (size - at < sizeof value) break;
            std::memcpy(&value, data + at, sizeof value);
            at += sizeof value;
            status = lpm_scene_set_real(scene, name + 1, value);
        } else {
            const char* value = reinterpret_cast<const char*>(data + at);
            const std::size_t value_length = strnlen(value, size - at);
            if (at + value_length >= size) break;
            at += value_length + 1;
            status = lpm_scene_set(scene, name, value);
        }
        if (status != LPM_OK) {
            if (lpm_last_error()[0] == '\0') std::abort();     // a refusal must say why
            if (scene_text(scene) != before) std::abort();     // and change nothing
        }
    }
    lpm_fuzz::try_simulation(scene->scene);
    lpm_scene_destroy(scene);
    return 0;
}
