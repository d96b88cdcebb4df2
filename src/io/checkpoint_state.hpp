// What a checkpoint holds (io/checkpoint_format.hpp frames it): the scene as text, then the
// state of the simulation as arrays. Reading checks every value, so that a checkpoint that is
// correctly sealed but holds values no step produces is refused like a damaged one.
#pragma once

#include "engine/simulation.hpp"
#include "io/checkpoint_format.hpp"
#include "scene/config.hpp"
#include "scene/scene.hpp"

#include <cstdint>
#include <vector>

namespace lpm {

// The whole checkpoint of a simulation, framed.
template <int D>
std::vector<std::uint8_t> save_checkpoint(const Simulation<D>& simulation);

// The scene at the start of a checkpoint's payload, and its typed configuration; refuses
// (Errc::corrupt) a scene that does not read, or a payload too short for the scene's lattice,
// before anything is allocated for it.
Scene read_checkpoint_scene(ByteReader& in, Config& config);
// The rest of the payload into a simulation made from that scene: all or nothing.
template <int D>
void read_state(Simulation<D>& simulation, ByteReader& in);

}  // namespace lpm
