#pragma once
// One input of the scene reader's fuzz target (tests/fuzz/fuzz_scene.cpp)
// and of its regression test (tests/fuzz/test_fuzz_corpus.cpp): the bytes as
// a scene file, taken through what `dpm check` does (docs/architecture.md,
// Testing) short of a run.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/app/commands.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"

namespace dpm::fuzz {

// Scenes with more particles than this are validated but not placed: a
// placement of many particles is slow, not wrong, and the memory check of
// the parser has refused any scene the machine cannot hold.
constexpr long kPlacementLimit = 2000;

// Parses and validates `text`, places its particles (up to kPlacementLimit)
// and prints what `dpm check` prints into a discarded stream. Returns when
// the scene is valid; throws SceneError when it is not. Anything else that
// escapes (another exception, a sanitizer report) is a bug.
inline void check_scene_input(const std::string& text) {
  const Scene s = parse_scene_text(text, "fuzz.toml");
  HostParticles p;
  p.dimension = s.dimension;
  if (s.particle_count() <= kPlacementLimit) p = place_particles(s);
  std::ostringstream out;
  print_check(s, p, out);
}

inline void check_scene_input(const std::uint8_t* data, std::size_t size) {
  check_scene_input(std::string(reinterpret_cast<const char*>(data), size));
}

}  // namespace dpm::fuzz
