#pragma once
// The memory a run of a scene will hold, estimated from the scene alone
// (dpm check prints it), and the refusal of a scene that needs more than the
// machine has (docs/scenes.md, Validation), made before anything is
// allocated. Host-only arithmetic on the validated scene, no Kokkos.
#include <cstddef>

#include "core/scene/scene.hpp"

namespace dpm {

// Memory the run will hold: the particle state and lists plus the gas solver.
std::size_t estimate_bytes(const Scene& scene);
std::size_t particle_bytes(const Scene& scene);  // the particles' part
std::size_t gas_bytes(const Scene& scene);       // the gas solver's part

// Throws SceneError when estimate_bytes(scene) exceeds machine_memory_bytes()
// (core/common/machine_memory.hpp), naming the larger of the two parts' keys
// (the largest species' count, or gas.cells), the estimate and the memory.
void check_memory(const Scene& scene);

}  // namespace dpm
