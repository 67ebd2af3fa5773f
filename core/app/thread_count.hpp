#pragma once
// The default thread count of `dpm run` (docs/performance.md, "A busy
// machine"): the cores that the machine's other processes leave idle when
// the run starts, so that a run beside a CPU-bound process does not wait,
// at every fork-join of a step, for a thread that the scheduler has put
// behind that process.
#include <string>

namespace dpm {

struct ThreadChoice {
  int threads = 0;   // 0: unknown (no /proc/stat): the OpenMP default
  int cores = 0;     // the cores this process may run on
  double idle = 0;   // idle cores measured over the window
  std::string note;  // one line for the run's output when threads < cores, else empty
};

// Idle cores from two samples of /proc/stat `window_s` seconds apart, as a
// count of cores (the idle and I/O-wait share of all the machine's cores
// times their number); threads = that count rounded to the nearest core
// (a core more than half busy counts as busy), at least 1, at most the
// cores of this process' affinity mask (with one core there: 1, unsampled).
ThreadChoice choose_thread_count(double window_s = 0.1);

// The rule of choose_thread_count for given counts (tested on its own).
int threads_for_idle_cores(double idle, int cores);

}  // namespace dpm
