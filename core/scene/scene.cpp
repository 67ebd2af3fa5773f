// What a Scene derives from its tables (core/scene/scene.hpp).
#include "core/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/laws/soft_sphere_params.hpp"

namespace dpm {

long Scene::particle_count() const {
  long n = 0;
  for (const auto& s : particles.species) n += s.count;
  return n;
}
double Scene::feed_rate(std::size_t k) const {
  const FeedSpec& f = particles.feeds[k];
  const SpeciesSpec& sp = particles.species[f.species];
  return f.rate(sp.density, sp.diameter);
}
long Scene::particle_capacity(long initial) const {
  if (particles.feeds.empty()) return initial;
  if (particles.capacity > 0) return std::max(particles.capacity, initial);
  double n = static_cast<double>(initial);
  for (std::size_t k = 0; k < particles.feeds.size(); ++k) {
    const FeedSpec& f = particles.feeds[k];
    const double t = std::max(0.0, std::min(f.end, duration) - f.start);
    n += std::ceil(feed_rate(k) * t) + 1.0;
  }
  return static_cast<long>(std::min(n, 2e9));
}
double Scene::max_diameter() const {
  double d = 0.0;
  for (const auto& s : particles.species) d = std::max(d, s.max_diameter());
  return d;
}
double Scene::min_diameter() const {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& s : particles.species) d = std::min(d, s.min_diameter());
  return d;
}
int Scene::species_index(const std::string& n) const {
  for (size_t i = 0; i < particles.species.size(); ++i)
    if (particles.species[i].name == n) return static_cast<int>(i);
  return -1;
}

std::vector<PairContactTime> contact_times(const Scene& s) {
  const int S = s.species_count();
  const double kn = s.soft_sphere.normal_stiffness, kt = s.soft_sphere.tangential_stiffness_ratio * kn;
  auto mass_of = [](const SpeciesSpec& sp) { return sp.density * M_PI / 6.0 * std::pow(sp.min_diameter(), 3); };
  const std::vector<SpeciesSpec>& species = s.particles.species;
  std::vector<PairContactTime> out;
  for (int a = 0; a < S; ++a)
    for (int b = a; b <= S; ++b) {
      const bool wall = b == S;
      const CollisionSpec& c = wall ? s.collisions.wall[a] : s.collisions.pair[a * S + b];
      const double b2 = 1.0 / mass_of(species[a]) + (wall ? 0.0 : 1.0 / mass_of(species[b]));
      PairContactTime t;
      t.pair = species[a].name + "-" + (wall ? std::string("wall") : species[b].name);
      t.normal = normal_contact_time(c.restitution, b2, kn);
      t.tangential = kt > 0.0 ? tangential_contact_time(c.tangential_restitution, b2, kt)
                              : std::numeric_limits<double>::infinity();
      out.push_back(t);
    }
  return out;
}

}  // namespace dpm
