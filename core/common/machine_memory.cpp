// The memory of the machine (core/common/machine_memory.hpp).
#include "core/common/machine_memory.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "core/common/format.hpp"

namespace dpm {

namespace {

// A cgroup limit in bytes from `path` (0: none, "max", or unreadable).
std::size_t cgroup_limit(const char* path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word.empty() || word.find_first_not_of("0123456789") != std::string::npos) return 0;
  try {
    return static_cast<std::size_t>(std::stoull(word));
  } catch (...) {
    return 0;
  }
}

}  // namespace

std::size_t machine_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  std::size_t mem = pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) : 0;
  for (const char* p : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const std::size_t limit = cgroup_limit(p);
    if (limit > 0) mem = mem > 0 ? std::min(mem, limit) : limit;
  }
  return mem;
}

std::string describe_machine_memory() {
  const std::size_t m = machine_memory_bytes();
  return m > 0 ? human_bytes(static_cast<double>(m)) + " of memory" : std::string("an unknown amount of memory");
}

}  // namespace dpm
