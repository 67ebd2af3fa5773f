// The memory of a run, estimated from its scene (core/steppers/memory_estimate.hpp).
#include "core/steppers/memory_estimate.hpp"

#include <sstream>

#include "core/common/format.hpp"
#include "core/common/machine_memory.hpp"

namespace dpm {

namespace {

// Doubles, so that an absurd scene (1e8 particles in each of many species)
// gives a large number, not a wrapped one.
double gas_estimate(const Scene& s) {
  // gas: about 30 doubles per cell of fields, the pressure matrix (10
  // entries per cell with its copy) and its sparse factor (measured with
  // GasSolver::bytes(): ~16 entries per cell on 39 x 60, ~34 on 200 x 400)
  const double cells = s.gas.enabled ? (s.gas.nx + 2.0) * (s.gas.ny + 2.0) : 0.0;
  return cells * (30.0 * sizeof(double) + 45.0 * (sizeof(double) + sizeof(int)));
}

double particle_estimate(const Scene& s) {
  const double n = static_cast<double>(s.particle_capacity(s.particle_count()));  // feeds: their bound
  const int D = s.dimension, R = D == 2 ? 1 : 3;
  if (s.hard_sphere_model()) {
    // state: x, v, f (D), w, t (R), radius, mass, work, t_ref, event time
    // (double), species, id, event partner, cell, slot (int), x at the build
    // (D); list entries: the particles of a dense packing in the square of
    // side D_nblist (about 0.9 D_nblist^2 in 2-D, 0.74 D_nblist^3 in 3-D)
    const double state = sizeof(double) * (4 * D + 2 * R + 5) + 5 * sizeof(int);
    const double L = s.hard_sphere.neighbor_list_size;
    const double entries = D == 2 ? 0.9 * L * L : 0.74 * L * L * L;
    return n * (state + 1.2 * entries * sizeof(int));
  }
  // state: x, v, f (D), w, t (R), radius, mass, work (double), species, id (int)
  const double state = sizeof(double) * (3 * D + 2 * R + 3) + 2 * sizeof(int);
  // per particle: x at the list build, list offset, cell index and slot in the cell list
  const double fixed = sizeof(double) * D + 4 * sizeof(int);
  // list entries per particle in a dense packing with the default skin
  // (measured: ~6 in 2-D, ~12 in 3-D): partner and slot (int); half of them
  // own a slot: history (D), sqrt(m_eff), force (D) and arm (R) doubles
  const double entries = D == 2 ? 6.0 : 12.0;
  const double per_entry = 2 * sizeof(int) + 0.5 * sizeof(double) * (2 * D + 1 + R);
  return n * (state + fixed + entries * per_entry);
}

// [[statistics]] (core/steppers/statistics_stage.hpp): the running sums per
// cell (eulerian, with the gas fields on the gas grid and a cell list) or
// per particle (particle: 2 D + 1 doubles; frame: 2 and their block sums,
// with `cells` a cell list and the histograms; segregation: 6; tracking: 6
// and a speed histogram per cell, and a cell list).
double statistics_estimate(const Scene& s) {
  const double n = static_cast<double>(s.particle_capacity(s.particle_count()));  // feeds: their bound
  double b = 0.0;
  for (const StatisticsSpec& st : s.statistics) {
    const double cells = static_cast<double>(st.nx) * st.ny;
    if (st.kind == StatisticsKind::Eulerian)
      b += cells * (7.0 + 3.0 * s.species_count() + 3.0) * sizeof(double) + (2.0 * n + cells) * sizeof(int);
    else if (st.kind == StatisticsKind::Particle) b += n * (2.0 * s.dimension + 1.0) * sizeof(double);
    else if (st.kind == StatisticsKind::Segregation) b += n * 6.0 * sizeof(double);
    else if (st.kind == StatisticsKind::Tracking)
      b += cells * (6.0 + st.bins) * sizeof(double) + (2.0 * n + cells) * sizeof(int) + st.ids.size() * sizeof(long);
    else if (st.per_cell)
      b += cells * (3.0 * sizeof(double) + st.bins * sizeof(long)) + (2.0 * n + cells) * sizeof(int);
    else b += n * 2.0 * sizeof(double);
  }
  return b;
}

// A double as a size_t, saturating.
std::size_t to_bytes(double b) {
  const double top = static_cast<double>(static_cast<std::size_t>(-1));
  return b >= top ? static_cast<std::size_t>(-1) : static_cast<std::size_t>(b);
}

}  // namespace

std::size_t gas_bytes(const Scene& s) { return to_bytes(gas_estimate(s)); }
std::size_t particle_bytes(const Scene& s) { return to_bytes(particle_estimate(s)); }
std::size_t estimate_bytes(const Scene& s) {
  return to_bytes(gas_estimate(s) + particle_estimate(s) + statistics_estimate(s));
}

void check_memory(const Scene& s) {
  const double machine = static_cast<double>(machine_memory_bytes());
  const double gas = gas_estimate(s), particles = particle_estimate(s), stats = statistics_estimate(s);
  const double need = gas + particles + stats;
  if (machine <= 0.0 || need <= machine) return;
  std::string key = "gas.cells";
  if (stats >= gas && stats >= particles) {
    key = "statistics";
  } else if (particles >= gas) {
    std::size_t largest = 0;
    for (std::size_t k = 1; k < s.particles.species.size(); ++k)
      if (s.particles.species[k].count > s.particles.species[largest].count) largest = k;
    key = "particles.species[" + std::to_string(largest) + "].count";
  }
  std::ostringstream o;
  o << s.path << ": key '" << key << "': the run would need about " << human_bytes(need) << " of memory ("
    << s.particle_count() << " particles: " << human_bytes(particles);
  if (s.gas.enabled) o << "; gas grid " << s.gas.nx << " x " << s.gas.ny << ": " << human_bytes(gas);
  if (stats > 0.0) o << "; [[statistics]]: " << human_bytes(stats);
  o << "; dpm check's estimate), more than this machine has (" << describe_machine_memory()
    << "): lower the particle counts, the gas cells or the statistics' cells, or run on a larger machine";
  throw SceneError(o.str());
}

}  // namespace dpm
