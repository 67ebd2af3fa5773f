// The check of an initial state (core/placement/particles.hpp): every
// particle inside the box and no overlapping pair, beyond what a restart
// file's soft-sphere contacts may carry.
#include <cmath>

#include "core/common/format.hpp"
#include "core/placement/particles.hpp"
#include "core/placement/placement_grid.hpp"

namespace dpm {

void check_initial_state(const Scene& s, const HostParticles& p) {
  const int D = s.dimension;
  const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
  const char* axis[3] = {"x", "y", "z"};
  double dmax = 0.0;
  for (long i = 0; i < p.size(); ++i) dmax = std::max(dmax, 2.0 * p.radius[i]);
  // Particles restored from a file (a soft-sphere state) may carry the
  // contact overlaps they had, up to the limit a run tolerates.
  auto tolerance = [&](long i) {
    return s.particles.species[p.species[i]].placement.kind == PlacementKind::File ? s.soft_sphere.max_overlap : 0.0;
  };
  for (long i = 0; i < p.size(); ++i) {
    const double allow = tolerance(i) * 2.0 * p.radius[i];
    for (int k = 0; k < D; ++k) {
      const double x = p.position[i * D + k];
      if (!std::isfinite(x) || x - p.radius[i] < -1e-12 * L[k] - allow || x + p.radius[i] > L[k] * (1 + 1e-12) + allow)
        throw SceneError(placement_where(s, static_cast<size_t>(p.species[i])) + ": key 'particles.species[" +
                         std::to_string(p.species[i]) + "].placement': particle " + std::to_string(p.id[i]) + " at " +
                         axis[k] + " = " + fmt(x) + " m (radius " + fmt(p.radius[i]) +
                         " m) lies outside the domain [0, " + fmt(L[k]) + "] m");
    }
  }
  PlacementGrid grid(s, std::max(dmax, 1e-300), p.size());
  for (long i = 0; i < p.size(); ++i) {
    const double* xi = &p.position[i * D];
    long bad = -1;
    double ov = 0.0;
    grid.any_near(xi, 1, [&](int j) {
      const double d2 = distance2(xi, &p.position[j * D], D);
      const double rs = p.radius[i] + p.radius[j];
      const double allow = std::min(tolerance(i), tolerance(j)) * 2.0 * std::min(p.radius[i], p.radius[j]);
      const double lim = rs - allow;
      if (d2 < lim * lim * (1.0 - 1e-9)) {
        bad = j;
        ov = rs - std::sqrt(d2);
        return true;
      }
      return false;
    });
    if (bad >= 0)
      throw SceneError(placement_where(s, static_cast<size_t>(p.species[i])) + ": key 'particles.species[" +
                       std::to_string(p.species[i]) + "].placement': particles " + std::to_string(p.id[bad]) + " and " +
                       std::to_string(p.id[i]) + " overlap at t = 0 by " + fmt(ov) +
                       " m; increase the lattice spacing or the region, "
                       "or use kind = \"random\"");
    grid.cells[grid.index_of(xi)].push_back(static_cast<int>(i));
  }
}

}  // namespace dpm
