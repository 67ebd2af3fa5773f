#pragma once
// What the particle steppers (core/steppers/soft_sphere_stepper.hpp,
// hard_sphere_stepper.hpp) share: the stage timer behind the run summary's
// "stages" line, and the pieces of their failure messages.
#include <Kokkos_Core.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <sstream>
#include <string>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

// Wall time per stage of the step (the summary's "stages"), each measured
// up to a fence, so that a stage's kernels count in its own time.
class StageTimer {
 public:
  template <class F>
  void operator()(const char* stage, F&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    Kokkos::fence();
    StageStat& st = stages_[stage];
    st.calls += 1;
    st.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const std::map<std::string, StageStat>& stages() const { return stages_; }

 private:
  std::map<std::string, StageStat> stages_;
};

// "particle ID (species "NAME") at (x, y) m" for failure messages.
inline std::string particle_where(const Scene& s, const HostParticles& hp, long i, int precision) {
  const int D = hp.dimension;
  std::ostringstream o;
  o.precision(precision);
  o << "particle " << hp.id[i] << " (species \"" << s.particles.species[hp.species[i]].name << "\") at (";
  for (int k = 0; k < D; ++k) o << (k ? ", " : "") << hp.position[i * D + k];
  o << ") m";
  return o.str();
}

// The first particle with a non-finite position or velocity, -1 when none.
inline long first_nonfinite(const HostParticles& hp) {
  const int D = hp.dimension;
  for (long i = 0; i < hp.size(); ++i)
    for (int k = 0; k < D; ++k)
      if (!std::isfinite(hp.position[i * D + k]) || !std::isfinite(hp.velocity[i * D + k])) return i;
  return -1;
}

}  // namespace dpm
