#pragma once
// The validated [particles] table of a scene: the contact model and the
// species with their size distributions and placements (docs/scenes.md).
// Host-only, no Kokkos.
#include <array>
#include <string>
#include <vector>

#include "core/scene/choices.hpp"

namespace dpm {

enum class ParticleModel { SoftSphere, HardSphere };
template <>
struct Choices<ParticleModel> {
  static constexpr std::array<Choice<ParticleModel>, 2> all{
      {{ParticleModel::SoftSphere, "soft-sphere"}, {ParticleModel::HardSphere, "hard-sphere"}}};
};

enum class SizeKind { Uniform, Lognormal };
template <>
struct Choices<SizeKind> {
  static constexpr std::array<Choice<SizeKind>, 2> all{
      {{SizeKind::Uniform, "uniform"}, {SizeKind::Lognormal, "lognormal"}}};
};

enum class PlacementKind { Lattice, Random, File };
template <>
struct Choices<PlacementKind> {
  static constexpr std::array<Choice<PlacementKind>, 3> all{
      {{PlacementKind::Lattice, "lattice"}, {PlacementKind::Random, "random"}, {PlacementKind::File, "file"}}};
};

struct PlacementSpec {
  PlacementKind kind = PlacementKind::Random;
  std::vector<double> region;  // [x0,x1,y0,y1] (2-D) or [...,z0,z1] (3-D), m
  double spacing = 0.0;        // lattice pitch, m (0: 1.05 * largest diameter)
  std::string file;            // kind = file: an HDF5 file written by dpm
  long snapshot = -1;          // kind = file: snapshot index, -1 = last written
  bool separate = false;       // kind = file: push overlapping particles apart first (separate_overlaps)
  long line = 0;               // source line of the placement table (0: unknown), for messages
};

struct SpeciesSpec {
  std::string name;
  double density = 0.0;   // kg/m^3
  double diameter = 0.0;  // m; count median diameter with a distribution
  SizeKind size_kind = SizeKind::Uniform;
  double geometric_std = 0.0;  // m (thesis eq 4.13, ch. 4 §5: sieving at diameter +- this)
  long count = 0;
  PlacementSpec placement;
  std::array<double, 3> initial_velocity{0, 0, 0};
  std::array<double, 3> initial_angular_velocity{0, 0, 0};
  // derived
  double min_diameter() const { return size_kind == SizeKind::Lognormal ? diameter - geometric_std : diameter; }
  double max_diameter() const { return size_kind == SizeKind::Lognormal ? diameter + geometric_std : diameter; }
};

// [[particles.feeds]]: particles of one species inserted during the run at
// a mass flux G_s through a cross-section (thesis ch. 7 §2: the riser's
// particles fed at random in the bottom row of gas cells, without overlap,
// at 0.4 m/s upward; the cross-section of the flux is width x D_p).
// core/steppers/open_boundaries.hpp inserts them.
struct FeedSpec {
  int species = 0;
  std::vector<double> region;               // [x0,x1,y0,y1(,z0,z1)], m: where the centres go (inset by the radius)
  double mass_flux = 0.0;                   // G_s, kg/(m^2 s)
  double cross_section = 0.0;               // m^2: the area G_s refers to
  std::array<double, 3> velocity{0, 0, 0};  // m/s of every fed particle
  double start = 0.0;                       // s, the feed runs in [start, end)
  double end = 0.0;
  long max_tries = 0;  // random positions tried per particle and step before it is carried to the next step
  std::string key;     // "particles.feeds[k]", for messages
  // particles per second: G_s A / m_p, m_p of the count median diameter
  double rate(double density, double diameter) const;
};

// [[particles.outlets]]: a wall, or a segment of it, that particles leave
// through (thesis ch. 7 §2: the top of the riser). The wall does not act on
// a particle whose centre lies over the open segment, and a particle whose
// centre crosses the wall's plane is removed at the end of the step.
struct OutletSpec {
  int wall = 3;                 // wall code 2 axis + side (kernels/common/box.hpp)
  double from = 0.0, to = 0.0;  // m, the open segment along the wall's first tangential axis (x, or y for left/right)
  std::string key;
};

struct ParticlesSpec {
  ParticleModel model = ParticleModel::SoftSphere;
  std::vector<SpeciesSpec> species;  // empty: a single-phase gas scene
  std::vector<FeedSpec> feeds;
  std::vector<OutletSpec> outlets;
  // particles.capacity: the most particles in the domain at once (a scene
  // with feeds; sizes the output's particle datasets); 0: not given, the
  // default of Scene::particle_capacity
  long capacity = 0;
  bool open() const { return !feeds.empty() || !outlets.empty(); }
};

}  // namespace dpm
