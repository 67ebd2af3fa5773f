#pragma once
// Random non-overlapping particles (the scene's random placement) with
// velocity components uniform in [-speed, speed] and spin components
// uniform in [-spin, spin], drawn from Rng(seed): the start of the
// many-body hard-sphere tests.
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"

namespace dpm::test {

inline HostParticles random_gas(const Scene& s, double speed, double spin, unsigned seed) {
  HostParticles p = place_particles(s);
  Rng rng(seed);
  const int D = p.dimension, R = p.spin_dim();
  for (long i = 0; i < p.size(); ++i) {
    for (int k = 0; k < D; ++k) p.velocity[i * D + k] = speed * (2 * rng.uniform() - 1);
    for (int k = 0; k < R; ++k) p.angular_velocity[i * R + k] = spin * (2 * rng.uniform() - 1);
  }
  return p;
}

}  // namespace dpm::test
