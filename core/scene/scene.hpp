#pragma once
// Scene: the validated content of a scene file (TOML, docs/scenes.md), one
// spec per table, every value in SI units and every choice an enum.
//
// parse_scene() reads a file, applies --set overrides, checks every key
// (type, range, unknown keys) and returns the Scene. Every failure is a
// SceneError naming the file, line and key; the CLI maps it to exit code 2.
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/errors.hpp"
#include "core/scene/collision_spec.hpp"
#include "core/scene/effects_spec.hpp"
#include "core/scene/gas_spec.hpp"
#include "core/scene/hard_sphere_spec.hpp"
#include "core/scene/particles_spec.hpp"
#include "core/scene/probe_spec.hpp"
#include "core/scene/run_spec.hpp"
#include "core/scene/soft_sphere_spec.hpp"
#include "core/scene/statistics_spec.hpp"
#include "core/scene/tracer_spec.hpp"

namespace dpm {

struct Scene {
  std::string path;  // file it was read from
  std::string text;  // the scene as validated, overrides applied (TOML)
  // [scene]
  std::string name;
  int dimension = 2;
  double duration = 0.0;
  std::uint64_t seed = 1;

  DomainSpec domain;
  TimeSpec time;
  ParticlesSpec particles;
  CollisionTables collisions;
  SoftSphereSpec soft_sphere;
  HardSphereSpec hard_sphere;
  EffectsSpec effects;
  GasSpec gas;  // gas.enabled = false: a dry scene
  std::vector<ProbeSpec> probes;
  std::vector<StatisticsSpec> statistics;
  TracerSpec tracers;  // [tracers]: none when its ids are empty

  bool coupled() const { return gas.enabled && has_particles(); }
  bool hard_sphere_model() const { return particles.model == ParticleModel::HardSphere; }
  int species_count() const { return static_cast<int>(particles.species.size()); }
  long particle_count() const;
  // The most particles the domain holds at once, for a run that starts with
  // `initial` particles: particles.capacity when given, else `initial` plus
  // every particle the feeds can insert over the run (an upper bound).
  long particle_capacity(long initial) const;
  // The feed rate of [[particles.feeds]] entry k, particles/s.
  double feed_rate(std::size_t k) const;
  bool has_particles() const { return !particles.species.empty(); }
  double max_diameter() const;
  double min_diameter() const;
  int species_index(const std::string& name) const;  // -1 if absent
};

// Contact times of one pair kind (eqs 2.55 and 2.58, B2 = 1/m_a + 1/m_b, or
// 1/m_a against a wall) for the smallest particles of the species, which
// have the shortest contacts. tangential is infinite when k_t = 0.
struct PairContactTime {
  std::string pair;  // "a-b" or "a-wall"
  double normal = 0.0, tangential = 0.0;
  double shortest() const { return normal < tangential ? normal : tangential; }
};
// Every species pair and species-wall kind, in the order a <= b, wall last.
std::vector<PairContactTime> contact_times(const Scene& s);

// Reads and validates a scene. `overrides` are "key.path=value" strings
// (value in TOML syntax; bare words are taken as strings).
Scene parse_scene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_text(const std::string& text, const std::string& label,
                       const std::vector<std::string>& overrides = {});

}  // namespace dpm
