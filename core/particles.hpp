#pragma once
// Host-side initial particle set, built from the scene's species and
// placements before it is copied into Kokkos Views (core/state.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "scene.hpp"

namespace dpm {

struct HostParticles {
  int dimension = 2;
  std::vector<double> position;          // N x D
  std::vector<double> velocity;          // N x D
  std::vector<double> angular_velocity;  // N x (1 in 2-D, 3 in 3-D)
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<int> species;
  std::vector<int> id;
  long size() const { return static_cast<long>(radius.size()); }
  int spin_dim() const { return dimension == 2 ? 1 : 3; }
};

// Reproducible random numbers: mt19937_64 with our own conversions, so that a
// seed gives the same draws with any standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  double uniform();  // [0, 1)
  double normal();   // N(0, 1), Box-Muller
 private:
  std::uint64_t s_[312];
  int i_;
  std::uint64_t next();
};

// Diameters of one species: uniform, or log-normal (eq 4.13) with sieving.
// The geometric standard deviation sigma is given as a length (thesis §4.4):
// ln(sigma_g) = ln(1 + sigma / D_cm), so that D_cm * sigma_g = D_cm + sigma,
// and draws outside [D_cm - sigma, D_cm + sigma] are rejected (sieving).
std::vector<double> draw_diameters(const SpeciesSpec& s, long count, Rng& rng);

// Places every species (lattice, random non-overlapping fill, or from an HDF5
// file written by dpm). Throws SceneError naming the placement key when the
// region lies outside the domain, the count does not fit, or particles
// overlap at t = 0.
HostParticles place_particles(const Scene& scene);

// Brute-force-free overlap and containment check (cell grid); throws
// SceneError with the offending pair.
void check_initial_state(const Scene& scene, const HostParticles& p);

}  // namespace dpm
