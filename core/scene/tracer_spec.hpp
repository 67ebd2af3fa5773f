#pragma once
// The validated [tracers] table of a scene (docs/scenes.md): chosen
// particles whose positions and velocities are written at a high rate, as a
// positron emission particle tracking camera sees its tracer (thesis ch. 8
// §3). Host-only, no Kokkos.
#include <vector>

namespace dpm {

struct TracerSpec {
  std::vector<long> ids;  // /particles/id of the tracers, ascending; empty: no [tracers]
  double interval = 0.0;  // s between samples (default time.dt)
  double start = 0.0;     // s: the first sample
  bool enabled() const { return !ids.empty(); }
};

}  // namespace dpm
