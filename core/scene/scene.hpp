#pragma once
// Scene: the validated content of a scene file (TOML, docs/scenes.md).
//
// parse_scene() reads a file, applies --set overrides, checks every key
// (type, range, unknown keys) and returns a Scene whose values are all in SI
// units. Every failure is a SceneError naming the file, line and key; the CLI
// maps it to exit code 2.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/scene/gas_spec.hpp"

namespace dpm {

// hard_sphere.processor = "auto": the parallel processor from this many
// particles on, with two or more threads (docs/scenes.md: the crossover of
// the 2-D benchmark gas lies between 5,000 and 10,000 particles on 2 threads)
constexpr long kAutoParallelParticles = 10000;

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Integrator { Euler, Verlet, DiscreteGradient };
enum class SizeKind { Uniform, Lognormal };
enum class PlacementKind { Lattice, Random, File };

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

struct CollisionSpec {
  double restitution = 1.0;             // e
  double friction = 0.0;                // mu
  double tangential_restitution = 0.0;  // beta0
};

enum class ProbeKind { Pressure, Bubble };
// kind = "bubble", key `at`: the bubble that holds the probe's position
// ("position"), or the largest bubble in the bed, wherever it is, leaving
// out the freeboard ("largest"; find_bubbles in core/bubble.hpp)
enum class BubbleTarget { Position, Largest };

struct ProbeSpec {
  ProbeKind kind = ProbeKind::Pressure;
  std::string name;         // series column "p_<name>" (pressure) or "d_<name>" (bubble)
  double x = 0.0, y = 0.0;  // position; unused (0) with at = "largest"
  // kind = "bubble" (core/bubble.hpp): which bubble; cells with a void
  // fraction above `threshold` belong to a bubble; the summary prints the
  // diameter (with at = "largest" also the centre) at these times (s)
  BubbleTarget at = BubbleTarget::Position;
  double threshold = 0.8;
  std::vector<double> report_times;
  std::string column() const { return (kind == ProbeKind::Bubble ? "d_" : "p_") + name; }
};

struct Scene {
  std::string path;  // file it was read from
  std::string text;  // the scene as validated, overrides applied (TOML)
  std::string name;
  int dimension = 2;
  double duration = 0.0;
  std::uint64_t seed = 1;

  double width = 0.0, height = 0.0, depth = 0.0;

  double dt = 0.0;
  int contact_substeps = 10;
  double output_interval = 0.0;
  double series_interval = 0.0;
  Integrator integrator = Integrator::Verlet;
  double iteration_tolerance = 1e-10;  // discrete-gradient: relative velocity change
  int max_iterations = 30;             // discrete-gradient: per contact sub-step

  std::string model = "soft-sphere";
  std::vector<SpeciesSpec> species;

  // Resolved collision parameters: pair[a * S + b] and wall[a].
  std::vector<CollisionSpec> pair;
  std::vector<CollisionSpec> wall;

  double normal_stiffness = 0.0;                  // k_n, N/m
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_t / k_n
  double neighbor_skin = 0.25;                    // fraction of the largest diameter
  double max_overlap = 0.1;                       // fraction of the smaller diameter: beyond it the run stops (exit 3)

  // [hard_sphere] (thesis ch. 2 §2.3-2.4, docs/scenes.md)
  double hs_neighbor_list_size = 3.0;          // D_nblist: side of the neighbour square in units of R_a + R_b
  int hs_neighbor_list_interval = 0;           // dt_nblist in steps DT; 0: rebuilt only by displacement
  double hs_elastic_below = 1.0e-4;            // MINCO, m/s
  long hs_max_collisions_per_particle = 1000;  // per step DT: beyond it the run stops (exit 3)
  double hs_overlap_tolerance = 1.0e-6;        // fraction of the smaller diameter: beyond it the run stops (exit 3)
  std::string hs_event_search = "calendar";    // "calendar" (time buckets), "tree" (tournament tree) or "heap"
  std::string hs_processor = "auto";  // "serial" (reference), "parallel" (kernels/hard_sphere_regions.hpp) or "auto"
                                      // (parallel from 10,000 particles on 2+ threads)
  int hs_regions = 2;                 // parallel processor: slabs along x
  std::string hs_region_cuts =
      "balanced";  // parallel processor: slab borders at equal shares of the last step's collisions, or "equal" widths

  bool gravity = true;
  double gravity_acceleration = 9.81;  // m/s^2, along -y

  // [gas] (thesis ch. 3, docs/scenes.md); gas.enabled = false: a dry scene
  GasSpec gas;
  // [effects]: the forces of the gas on the particles (eq 2.66), coupled scenes only
  bool drag = true;
  bool pressure_gradient = true;
  bool lift_saffman = false, lift_magnus = false, rotational_drag = false;  // ch. 7 §2.2, off by default
  // [[probes]]: gas pressure at fixed points, the bubble holding a point or the largest bubble in the bed, a series
  // column each
  std::vector<ProbeSpec> probes;
  bool coupled() const { return gas.enabled && has_particles(); }

  double contact_dt() const { return dt / contact_substeps; }
  bool hard_sphere() const { return model == "hard-sphere"; }
  int species_count() const { return static_cast<int>(species.size()); }
  long particle_count() const;
  bool has_particles() const { return !species.empty(); }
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

// The scene spelling of an integrator ("euler", "verlet", "discrete-gradient").
const char* integrator_name(Integrator i);

// Reads and validates a scene. `overrides` are "key.path=value" strings
// (value in TOML syntax; bare words are taken as strings).
Scene parse_scene(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_text(const std::string& text, const std::string& label,
                       const std::vector<std::string>& overrides = {});

}  // namespace dpm
