#pragma once
// Host-side initial particle set, built from the scene's species and
// placements before it is copied into Kokkos Views (core/steppers/particle_transfer.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"

namespace dpm {

// What separate_overlaps did (sweeps = 0: not asked for).
struct SeparationStats {
  long sweeps = 0;
  long moved = 0;                 // particles moved
  double max_overlap_before = 0;  // largest pair overlap at the start, m
  double max_displacement = 0;    // largest distance a particle moved, m
};
struct HostParticles {
  int dimension = 2;
  std::vector<double> position;          // N x D
  std::vector<double> velocity;          // N x D
  std::vector<double> angular_velocity;  // N x (1 in 2-D, 3 in 3-D)
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<int> species;
  std::vector<int> id;
  SeparationStats separated;  // placement.separate (place_particles)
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

// Pushes overlapping particles apart before a run (placement key
// `separate`, file placements: a soft-sphere state holds its contacts'
// overlaps, which the hard-sphere model cannot start from). Gauss-Seidel
// sweeps bottom-up (the particles in order of height) over the pairs of a
// cell grid: a pair closer than (R_a + R_b)(1 + 1e-9) moves apart along its
// line of centres, the upper particle by the share 1/2 + |n_y|/2 of the
// shortfall and the lower by the rest (one sweep lifts a column compressed
// by its weight); a particle reaching beyond a wall is put back inside. The sweeps end when no pair is closer than
// (R_a + R_b)(1 + 5e-10) and every particle lies inside the box. Serial, in
// a fixed order: the same bits on every run. Velocities and spins are kept.
// Throws SceneError when `max_sweeps` do not suffice (no room: the particles
// do not fit the box).
SeparationStats separate_overlaps(const Scene& scene, HostParticles& p, long max_sweeps = 100000);

// Brute-force-free overlap and containment check (cell grid); throws
// SceneError with the offending pair.
void check_initial_state(const Scene& scene, const HostParticles& p);

}  // namespace dpm
