#pragma once
// The stepper behind `dpm run`: composes the enabled stages into a time step
// DT (docs/architecture.md). Host code sees this type-erased interface; the Kokkos
// implementation is templated on execution space and dimension
// (core/steppers/soft_sphere_stepper.hpp) and instantiated once per combination.
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/common/errors.hpp"
#include "core/output/state_file.hpp"
#include "core/output/statistics_result.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/memory_estimate.hpp"

namespace dpm {

class GasSolver;

// Cumulative counts of the open boundaries since t = 0 (the ledger's and the
// series' columns, docs/output.md).
struct OpenFlowCounts {
  long fed = 0, removed = 0;
  long carried = 0;                       // particles owed by the feeds and not yet placed (carried to the next step)
  long carried_total = 0;                 // sum over the steps of the particles carried over (each step counts its own)
  double fed_mass = 0, removed_mass = 0;  // kg
  double removed_momentum[3] = {0, 0, 0};     // kg m/s
  double fed_energy = 0, removed_energy = 0;  // J: kinetic + rotational + potential on insertion or removal
  double removed_work = 0;                    // J: the removed particles' accumulated contact work (soft sphere)
};

struct Ledger {
  double time = 0;
  double kinetic = 0, rotational = 0, potential = 0, elastic = 0, dissipated = 0, total = 0;
  double pair_contacts = 0, wall_contacts = 0, max_overlap = 0;
  long list_rebuilds = 0;
  long iterations = 0;  // discrete-gradient fixed-point iterations so far (0 for the other integrators)
  // hard-sphere model (0 for the soft-sphere model): cumulative counts since t = 0
  long collisions = 0, wall_collisions = 0;                 // particle-particle and particle-wall collisions processed
  long sliding_collisions = 0, sticking_collisions = 0;     // eqs 2.21-2.22, pairs and walls together
  long elastic_collisions = 0;                              // normal impact velocity below MINCO (e = 1 used)
  double dissipated_normal = 0, dissipated_tangential = 0;  // J, eqs 2.27-2.29 (dissipated = their sum)
  long step_collisions = 0;                                 // collisions (pairs + walls) in the last step DT
  long step_max_per_particle = 0;                           // most collisions of one particle in the last step DT
  // parallel hard-sphere processor (0 with the serial one)
  // hard sphere, parallel processor (kernels/hard_sphere/region_processor.hpp), last step DT and cumulative:
  long step_segments = 0, step_border_events = 0, step_undone = 0;  // segments, serial border events, undone events
  long segments = 0, border_events = 0, undone = 0;
  long rollbacks = 0;            // steps redone by the serial reference (collision limit, or no progress), cumulative
  long stalls = 0;               // of those: a segment of the parallel processor made no progress (a defect)
  int regions = 0, threads = 0;  // slabs and threads of the last step
  std::vector<double> region_cuts;  // the last step's slab borders along x, m (empty: equal widths)
  // particle-gas coupling (0 in dry scenes)
  double from_gas = 0;  // E_drag of eq 4.11: work of the gas forces on the particles since t = 0, J (total = eq 4.12)
  long clipped_cells = 0;        // gas cells raised to gas.void_fraction_floor in the last deposit
  double min_void_fraction = 1;  // smallest deposited void fraction of a cell in the last deposit
  // open particle boundaries ([[particles.feeds]], [[particles.outlets]]; zero without them)
  long particles = 0;  // particles in the domain
  OpenFlowCounts open;
  std::vector<double>
      probe_values;  // [[probes]] in scene order (also in gas-only scenes): pressure, Pa, or bubble diameter, m
  std::vector<double> segregation_values;  // the degree of segregation of each [[statistics]] entry of that kind
};

// Hard sphere: how the run's collisions spread over the particles (the run
// summary's "collisions by particle"). Where particles rest on each other
// (a static zone, thesis ch. 4 §1) a few of them collide at very high rates
// and take most of the event time.
struct CollisionSpread {
  long particles = 0;    // particles in the scene
  long collided = 0;     // particles with at least one collision
  long total = 0;        // collisions summed over the particles (a pair counts for both, a wall for one)
  long top = 0;          // the busiest 1 % of the particles (at least 1) ...
  double top_share = 0;  // ... and their share of `total`
  long busiest_id = -1;  // the busiest particle (its id), its collisions, its position now
  long busiest = 0;
  std::vector<double> busiest_position;
};

struct StageStat {
  long calls = 0;
  double seconds = 0.0;
};

class Simulation {
 public:
  virtual ~Simulation() = default;
  virtual void advance() = 0;  // one time step DT
  virtual double time() const = 0;
  virtual long step() const = 0;
  // Energy ledger (eqs 4.8-4.10 + elastic + dissipated); throws
  // NumericalError when the state is invalid (NaN, excessive overlap).
  virtual Ledger ledger() = 0;
  virtual HostParticles snapshot() const = 0;
  virtual const std::map<std::string, StageStat>& stages() const = 0;
  virtual long particle_count() const = 0;
  virtual long substeps_done() const = 0;
  // hard sphere: collisions processed so far (pairs + walls), 0 for soft spheres
  virtual long events_done() const { return 0; }
  // hard sphere: the collisions per particle since t = 0 (empty for soft spheres)
  virtual CollisionSpread collision_spread() const { return {}; }
  virtual std::size_t bytes() const = 0;  // device memory held by the state and lists
  virtual std::string backend() const = 0;
  // The hard-sphere event processor that runs (Serial or Parallel, as
  // hard_sphere.processor resolved; none for the soft-sphere model).
  virtual std::optional<EventProcessor> event_processor() const { return std::nullopt; }
  // The gas phase, or nullptr in a dry scene (which never builds one).
  virtual const GasSolver* gas() const { return nullptr; }
  // A checkpoint between two steps (docs/output.md): everything the next
  // steps depend on, so that a simulation built from the same scene and the
  // checkpoint's particles and then restored continues bit for bit as this
  // one would. restore_state throws std::runtime_error when the checkpoint
  // does not fit the scene.
  virtual void save_state(StateWriter& w) const = 0;
  // The running sums of the scene's [[statistics]] (empty without them).
  virtual std::vector<StatisticsResult> statistics() const { return {}; }
  // The scene's [tracers] now: per tracer (ascending id) its position and
  // velocity (2 D values, NaN when no particle carries the id); empty
  // without [tracers].
  virtual std::vector<double> tracer_state() const { return {}; }
  virtual void restore_state(const StateReader& r) = 0;
};

// Backends compiled into this build: "default" (Kokkos' default execution
// space: OpenMP here, CUDA for GPU builds) and "serial" when Kokkos has it.
std::vector<std::string> available_backends();
std::string backend_description(const std::string& backend);
int backend_concurrency(const std::string& backend);

std::unique_ptr<Simulation> make_simulation(const Scene& scene, const HostParticles& particles,
                                            const std::string& backend = "default");

}  // namespace dpm
