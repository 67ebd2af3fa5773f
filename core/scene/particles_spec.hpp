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

struct ParticlesSpec {
  ParticleModel model = ParticleModel::SoftSphere;
  std::vector<SpeciesSpec> species;  // empty: a single-phase gas scene
};

}  // namespace dpm
