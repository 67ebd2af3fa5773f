// The default thread count of `dpm run` (core/app/thread_count.hpp).
#include "core/app/thread_count.hpp"

#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>

namespace dpm {
namespace {

// The aggregate "cpu" line of /proc/stat: all jiffies and the idle ones
// (idle + iowait); false when it cannot be read.
bool cpu_times(unsigned long long& total, unsigned long long& idle) {
  std::ifstream f("/proc/stat");
  std::string name;
  if (!(f >> name) || name != "cpu") return false;
  unsigned long long v[10] = {};
  int k = 0;
  while (k < 10 && f >> v[k]) ++k;
  if (k < 5) return false;
  total = 0;
  for (int q = 0; q < k && q < 8; ++q) total += v[q];  // user .. steal (guest is inside user)
  idle = v[3] + v[4];
  return true;
}

int online_cores() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

int affinity_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return online_cores();
  const int n = CPU_COUNT(&set);
  return n > 0 ? n : 1;
}

}  // namespace

int threads_for_idle_cores(double idle, int cores) {
  const int t = static_cast<int>(std::floor(idle + 0.5));
  return t < 1 ? 1 : (t > cores ? cores : t);
}

ThreadChoice choose_thread_count(double window_s) {
  ThreadChoice c;
  c.cores = affinity_cores();
  if (c.cores == 1) {  // nothing to choose: no sample
    c.threads = 1;
    c.idle = 1.0;
    return c;
  }
  unsigned long long t0 = 0, i0 = 0, t1 = 0, i1 = 0;
  if (!cpu_times(t0, i0)) return c;
  std::this_thread::sleep_for(std::chrono::duration<double>(window_s));
  if (!cpu_times(t1, i1) || t1 <= t0) return c;
  // the machine's idle cores; of those, the ones this process may use
  const double machine = static_cast<double>(i1 - i0) / static_cast<double>(t1 - t0) * online_cores();
  c.idle = machine;
  c.threads = threads_for_idle_cores(machine, c.cores);
  if (c.threads < c.cores) {
    std::ostringstream o;
    o.precision(2);
    o << "threads: " << c.threads << " of " << c.cores << " cores (" << machine
      << " idle at the start: a thread on a busy core would stall every parallel pass; "
      << "--threads " << c.cores << " uses them all)";
    c.note = o.str();
  }
  return c;
}

}  // namespace dpm
