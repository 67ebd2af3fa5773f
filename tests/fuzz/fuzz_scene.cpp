// libFuzzer target of the scene reader (docs/architecture.md, Testing): any
// input ends as a valid scene or a SceneError (exit code 2 at the CLI); any
// other exception escapes and is reported as a crash, as are sanitizer
// findings, hangs (-timeout) and large allocations (-rss_limit_mb).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/scene_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    dpm::fuzz::check_scene_input(data, size);
  } catch (const dpm::SceneError&) {
    // the expected refusal of an invalid scene
  }
  return 0;
}
