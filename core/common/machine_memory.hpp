#pragma once
// The memory of the machine, against which a scene's estimated memory and a
// restart file's size are checked before anything is allocated
// (docs/scenes.md, Validation).
#include <cstddef>
#include <string>

namespace dpm {

// Bytes of physical memory (sysconf), lowered to the limit of the process'
// cgroup (v2 memory.max, v1 memory.limit_in_bytes) when one is set; 0 when
// neither is known.
std::size_t machine_memory_bytes();

// "23.5 GiB of physical memory" or "an unknown amount of memory", for messages.
std::string describe_machine_memory();

}  // namespace dpm
