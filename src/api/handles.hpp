// What the C API's opaque handles hold. Only the C boundary (and the fuzz targets, which drive
// internals next to it) see this.
#pragma once

#include "api/any_simulation.hpp"
#include "lpm/lpm.h"
#include "scene/scene.hpp"

#include <memory>

struct lpm_scene {
    lpm::Scene scene;
};

struct lpm_sim {
    std::unique_ptr<lpm::AnySimulation> impl;
};
