// The time-series table (core/output/series.hpp).
#include "core/output/series.hpp"

#include <cmath>
#include <ostream>

#include "core/gas/gas_solver.hpp"

namespace dpm {

namespace {

double d(long v) { return static_cast<double>(v); }

// The feeds' cross-sections together, m^2 (0 without feeds).
double feed_area(const Scene& s) {
  double a = 0.0;
  for (const FeedSpec& f : s.particles.feeds) a += f.cross_section;
  return a;
}
// Mass through a boundary per second over the interval since the previous
// row (0 in the first row).
double rate_since(const SeriesRow& r, double now, double SeriesMemory::*then) {
  if (!r.previous || !(r.ledger.time > r.previous->time)) return 0.0;
  return (now - r.previous->*then) / (r.ledger.time - r.previous->time);
}

bool in_scene(SeriesGroup g, const Scene& s) {
  switch (g) {
    case SeriesGroup::Always: return true;
    case SeriesGroup::ParallelHardSphere:
      return s.hard_sphere_model() && s.hard_sphere.processor == EventProcessor::Parallel;
    case SeriesGroup::Gas: return s.gas.enabled;
    case SeriesGroup::Coupled: return s.coupled();
    case SeriesGroup::Open: return s.particles.open();
    case SeriesGroup::Probes: return !s.probes.empty();
    case SeriesGroup::Segregation:
      for (const StatisticsSpec& st : s.statistics)
        if (st.kind == StatisticsKind::Segregation) return true;
      return false;
  }
  return false;
}

// The probes' columns (one per [[probes]] entry, named by ProbeSpec::column).
const std::vector<SeriesColumn>& probe_columns() {
  static const std::vector<SeriesColumn> c = {
      {"p_<name>", "Pa", SeriesGroup::Probes,
       R"md(`kind = "pressure"`: the gas pressure at the probe's position at the row's time)md", nullptr},
      {"d_<name>", "m", SeriesGroup::Probes,
       R"md(`kind = "bubble"`: equivalent diameter √(4 A / π) of a bubble (4-connected gas cells with void fraction above the probe's `threshold`). With `at = "position"` (default): the bubble that holds the probe's cell; 0 when that cell is not above the threshold. With `at = "largest"`: the largest bubble in the bed, leaving out the freeboard (every cell connected to the top row of cells); 0 when the bed holds none)md",
       nullptr}};
  return c;
}

// The segregation statistics' columns (one per [[statistics]] entry of kind
// = "segregation", named by StatisticsSpec::column).
const std::vector<SeriesColumn>& segregation_columns() {
  static const std::vector<SeriesColumn> c = {
      {"s_<name>", "–", SeriesGroup::Segregation,
       R"md(the degree of segregation s of the entry's jetsam and flotsam among the particles in its `region` at the row's time, whatever the entry's `start` and `interval` (kernels/statistics/segregation.hpp): 0 mixed, 1 completely segregated; NaN while either species has no particle in the region)md",
       nullptr}};
  return c;
}

const char* group_name(SeriesGroup g) {
  switch (g) {
    case SeriesGroup::Always: return "particles";
    case SeriesGroup::ParallelHardSphere: return "particles";  // one table with the columns before it
    case SeriesGroup::Gas: return "gas";
    case SeriesGroup::Coupled: return "coupled";
    case SeriesGroup::Open: return "open";
    case SeriesGroup::Probes: return "probes";
    case SeriesGroup::Segregation: return "segregation";
  }
  return "?";
}

// The fixed columns, in output order (docs/output.md).
const std::vector<SeriesColumn> kSeriesTable = {
    {"time", "s", SeriesGroup::Always, R"md(simulated time of the row)md",
     [](const SeriesRow& r) { return r.ledger.time; }},
    {"kinetic", "J", SeriesGroup::Always, R"md(translational kinetic energy, Σ ½ m v² (eq 4.8))md",
     [](const SeriesRow& r) { return r.ledger.kinetic; }},
    {"rotational", "J", SeriesGroup::Always, R"md(rotational kinetic energy, Σ ½ I ω² (eq 4.10))md",
     [](const SeriesRow& r) { return r.ledger.rotational; }},
    {"potential", "J", SeriesGroup::Always,
     R"md(gravitational potential energy Σ m g y, measured from the floor y = 0 (eq 4.9); 0 without gravity)md",
     [](const SeriesRow& r) { return r.ledger.potential; }},
    {"elastic", "J", SeriesGroup::Always,
     R"md(energy stored in the contact springs (normal and tangential) of the soft-sphere model)md",
     [](const SeriesRow& r) { return r.ledger.elastic; }},
    {"dissipated", "J", SeriesGroup::Always,
     R"md(energy dissipated in collisions since t = 0, cumulative and positive by definition)md",
     [](const SeriesRow& r) { return r.ledger.dissipated; }},
    {"total", "J", SeriesGroup::Always,
     R"md(kinetic + rotational + potential + elastic + dissipated; constant in a closed system (no gas), so its drift measures the integration error. Hard spheres: elastic is 0; without gravity the total is constant to round-off (~1e-14 relative); with gravity applied as one impulse per DT (thesis §2.3) kinetic + potential is that first-order scheme's, constant only to O(m g v DT))md",
     [](const SeriesRow& r) { return r.ledger.total; }},
    {"pair_contacts", "–", SeriesGroup::Always,
     R"md(number of particle–particle contacts at that moment (hard sphere: pairs closer than `hard_sphere.overlap_tolerance` to touching))md",
     [](const SeriesRow& r) { return r.ledger.pair_contacts; }},
    {"wall_contacts", "–", SeriesGroup::Always, R"md(number of particle–wall contacts at that moment)md",
     [](const SeriesRow& r) { return r.ledger.wall_contacts; }},
    {"max_overlap", "–", SeriesGroup::Always,
     R"md(largest overlap divided by the smaller diameter of the pair (or the particle's diameter at a wall); 0.01 = 1 %)md",
     [](const SeriesRow& r) { return r.ledger.max_overlap; }},
    {"list_rebuilds", "–", SeriesGroup::Always, R"md(neighbour-list rebuilds since the start (cumulative))md",
     [](const SeriesRow& r) { return d(r.ledger.list_rebuilds); }},
    {"substeps", "–", SeriesGroup::Always,
     R"md(contact sub-steps (`time.dt / contact_substeps`) taken since the start (cumulative))md",
     [](const SeriesRow& r) { return d(r.substeps); }},
    {"iterations", "–", SeriesGroup::Always,
     R"md(fixed-point iterations of the `"discrete-gradient"` integrator since the start (cumulative; 0 with the other integrators). Iterations per sub-step = Δ`iterations` / Δ`substeps`; each costs about one contact pass)md",
     [](const SeriesRow& r) { return d(r.ledger.iterations); }},
    {"collisions", "–", SeriesGroup::Always,
     R"md(hard sphere: particle–particle collisions processed since the start (cumulative; 0 for soft spheres, here and in the columns below))md",
     [](const SeriesRow& r) { return d(r.ledger.collisions); }},
    {"wall_collisions", "–", SeriesGroup::Always,
     R"md(hard sphere: particle–wall collisions since the start (cumulative))md",
     [](const SeriesRow& r) { return d(r.ledger.wall_collisions); }},
    {"sliding_collisions", "–", SeriesGroup::Always,
     R"md(hard sphere: collisions (pairs and walls) of the sliding type, eq 2.21 (cumulative))md",
     [](const SeriesRow& r) { return d(r.ledger.sliding_collisions); }},
    {"sticking_collisions", "–", SeriesGroup::Always,
     R"md(hard sphere: collisions of the sticking type, eq 2.22 (cumulative); sliding + sticking = collisions + wall_collisions except for round-off events without impulse. Fractions: Δsliding / Δ(collisions + wall_collisions) between rows)md",
     [](const SeriesRow& r) { return d(r.ledger.sticking_collisions); }},
    {"elastic_collisions", "–", SeriesGroup::Always,
     R"md(hard sphere: collisions with a normal impact velocity below `hard_sphere.elastic_below` (MINCO), treated with e = 1 (cumulative))md",
     [](const SeriesRow& r) { return d(r.ledger.elastic_collisions); }},
    {"dissipated_normal", "J", SeriesGroup::Always,
     R"md(hard sphere: energy dissipated by normal restitution, eq 2.27 (cumulative). Summed per step as a fixed-block sum of per-particle sums (each collision on its lower particle index, in that particle's event order), so that both event processors give the same bits)md",
     [](const SeriesRow& r) { return r.ledger.dissipated_normal; }},
    {"dissipated_tangential", "J", SeriesGroup::Always,
     R"md(hard sphere: energy dissipated by friction, eqs 2.28–2.29 (cumulative); `dissipated` = normal + tangential)md",
     [](const SeriesRow& r) { return r.ledger.dissipated_tangential; }},
    {"step_collisions", "–", SeriesGroup::Always,
     R"md(hard sphere: collisions (pairs + walls) in the last step DT before the row)md",
     [](const SeriesRow& r) { return d(r.ledger.step_collisions); }},
    {"step_max_per_particle", "–", SeriesGroup::Always,
     R"md(hard sphere: most collisions of one particle in that step (the run stops above `hard_sphere.max_collisions_per_particle`))md",
     [](const SeriesRow& r) { return d(r.ledger.step_max_per_particle); }},
    {"step_segments", "–", SeriesGroup::ParallelHardSphere,
     R"md(only with `hard_sphere.processor = "parallel"` (not with `"auto"`, whose choice depends on the thread count): segments of the last step, each a concurrent phase of the slabs followed by the serial border events (the "rounds" of the cell-parallel processor, kernels/hard_sphere/region_processor.hpp). Depends on `hard_sphere.regions`, not on the thread count)md",
     [](const SeriesRow& r) { return d(r.ledger.step_segments); }},
    {"step_border_events", "–", SeriesGroup::ParallelHardSphere,
     R"md(only with `hard_sphere.processor = "parallel"`: events of the last step that involved a particle with a list partner in another slab and were therefore processed serially (the "conflicts"). `step_border_events / step_collisions` is the serial fraction)md",
     [](const SeriesRow& r) { return d(r.ledger.step_border_events); }},
    {"gas_mass", "kg/m", SeriesGroup::Gas,
     R"md(Σ ε ρ_g dx dy over the interior cells (per metre of depth: the grid is 2-D))md",
     [](const SeriesRow& r) { return r.gas->gas_mass(); }},
    {"gas_inflow", "kg/m", SeriesGroup::Gas,
     R"md(mass that has entered through the boundary since t = 0 (cumulative). Global mass balance: Δ`gas_mass` = Δ`gas_inflow` − Δ`gas_outflow` to at most `gas.tolerance` × `gas_mass` per step)md",
     [](const SeriesRow& r) { return r.gas->totals().inflow_mass; }},
    {"gas_outflow", "kg/m", SeriesGroup::Gas, R"md(mass that has left through the boundary since t = 0 (cumulative))md",
     [](const SeriesRow& r) { return r.gas->totals().outflow_mass; }},
    {"gas_corrections", "–", SeriesGroup::Gas,
     R"md(pressure corrections (linear solves) since the start (cumulative); per step: the difference between rows divided by the steps between them)md",
     [](const SeriesRow& r) { return d(r.gas->totals().iterations); }},
    {"gas_linear_iterations", "–", SeriesGroup::Gas,
     R"md(iterations of the iterative linear solver since the start (cumulative; 0 with `"direct"`))md",
     [](const SeriesRow& r) { return d(r.gas->totals().linear_iterations); }},
    {"gas_residual", "–", SeriesGroup::Gas,
     R"md(largest relative mass residual of a cell at the end of the last step (≤ `gas.tolerance`))md",
     [](const SeriesRow& r) { return r.gas->last_step().residual; }},
    {"gas_courant", "–", SeriesGroup::Gas,
     R"md(largest Courant number \|u\| DT/dx + \|v\| DT/dy of a cell in the last step (the run stops above 1))md",
     [](const SeriesRow& r) { return r.gas->last_step().courant; }},
    {"from_gas", "J", SeriesGroup::Coupled,
     R"md(E_drag of eq 4.11: the work of the gas forces (drag and −V_p ∇p) on the particles since t = 0, cumulative; `total` then is eq 4.12, kinetic + rotational + potential + elastic + dissipated − `from_gas`. The gas force is applied as one impulse per DT and its work is booked as F·(v_before + v_after)/2 DT, which is the kinetic energy the impulse adds to round-off)md",
     [](const SeriesRow& r) { return r.ledger.from_gas; }},
    {"clipped_cells", "–", SeriesGroup::Coupled,
     R"md(gas cells whose deposited void fraction was below `gas.void_fraction_floor` and raised to it, in the last deposit before the row)md",
     [](const SeriesRow& r) { return d(r.ledger.clipped_cells); }},
    {"min_void_fraction", "–", SeriesGroup::Coupled,
     R"md(the smallest deposited void fraction of a cell in that deposit (after the floor))md",
     [](const SeriesRow& r) { return r.ledger.min_void_fraction; }},
    {"particles", "–", SeriesGroup::Open,
     R"md(particles in the domain at the row's time; at every row `particles` = N0 + `fed` − `removed` exactly, N0 the initial count)md",
     [](const SeriesRow& r) { return d(r.ledger.particles); }},
    {"fed", "–", SeriesGroup::Open, R"md(particles the feeds have inserted since t = 0 (cumulative))md",
     [](const SeriesRow& r) { return d(r.ledger.open.fed); }},
    {"removed", "–", SeriesGroup::Open,
     R"md(particles removed at the outlets since t = 0 (cumulative); the difference between rows is the interval's)md",
     [](const SeriesRow& r) { return d(r.ledger.open.removed); }},
    {"carried", "–", SeriesGroup::Open,
     R"md(particles the feeds owe and could not place without overlap at the row's time (`max_tries` random positions each), carried over to the next step)md",
     [](const SeriesRow& r) { return d(r.ledger.open.carried); }},
    {"fed_mass", "kg", SeriesGroup::Open, R"md(mass the feeds have inserted since t = 0 (cumulative))md",
     [](const SeriesRow& r) { return r.ledger.open.fed_mass; }},
    {"removed_mass", "kg", SeriesGroup::Open, R"md(mass removed at the outlets since t = 0 (cumulative))md",
     [](const SeriesRow& r) { return r.ledger.open.removed_mass; }},
    {"removed_momentum_y", "kg m/s", SeriesGroup::Open,
     R"md(vertical momentum Σ m v_y the removed particles carried out, since t = 0 (cumulative))md",
     [](const SeriesRow& r) { return r.ledger.open.removed_momentum[1]; }},
    {"feed_mass_flux", "kg/(m² s)", SeriesGroup::Open,
     R"md(mass fed per second in the interval since the previous row over the feeds' `cross_section` together: G_s while every owed particle finds a place (0 in the first row and without feeds))md",
     [](const SeriesRow& r) {
       const double a = feed_area(r.scene);
       return a > 0.0 ? rate_since(r, r.ledger.open.fed_mass, &SeriesMemory::fed_mass) / a : 0.0;
     }},
    {"outlet_mass_flux", "kg/(m² s)", SeriesGroup::Open,
     R"md(mass removed at the outlets per second in the interval since the previous row, over the feeds' `cross_section` together (the riser: the flux through its top in the units of G_s, thesis ch. 7 §2); the mass per second itself without feeds)md",
     [](const SeriesRow& r) {
       const double a = feed_area(r.scene);
       const double rate = rate_since(r, r.ledger.open.removed_mass, &SeriesMemory::removed_mass);
       return a > 0.0 ? rate / a : rate;
     }},
};

}  // namespace

const std::vector<SeriesColumn>& series_table() { return kSeriesTable; }

std::vector<std::string> series_columns(const Scene& s) {
  std::vector<std::string> c;
  for (const SeriesColumn& col : series_table())
    if (in_scene(col.group, s)) c.push_back(col.name);
  for (const ProbeSpec& p : s.probes) c.push_back(p.column());
  for (const StatisticsSpec& st : s.statistics)
    if (st.kind == StatisticsKind::Segregation) c.push_back(st.column());
  return c;
}

std::vector<double> series_row(const SeriesRow& r) {
  std::vector<double> row;
  for (const SeriesColumn& col : series_table())
    if (in_scene(col.group, r.scene)) row.push_back(col.value(r));
  for (std::size_t k = 0; k < r.scene.probes.size(); ++k)
    row.push_back(k < r.ledger.probe_values.size() ? r.ledger.probe_values[k] : 0.0);
  std::size_t k = 0;
  for (const StatisticsSpec& st : r.scene.statistics)
    if (st.kind == StatisticsKind::Segregation) {
      row.push_back(k < r.ledger.segregation_values.size() ? r.ledger.segregation_values[k] : std::nan(""));
      ++k;
    }
  return row;
}

void write_series_docs(std::ostream& out) {
  std::vector<SeriesColumn> all = series_table();
  all.insert(all.end(), probe_columns().begin(), probe_columns().end());
  all.insert(all.end(), segregation_columns().begin(), segregation_columns().end());
  const char* open = nullptr;
  for (const SeriesColumn& c : all) {
    const char* g = group_name(c.group);
    if (!open || std::string(open) != g) {
      if (open) out << "<!-- /series:" << open << " -->\n";
      out << "<!-- series:" << g << " -->\n| column | unit | meaning |\n|---|---|---|\n";
      open = g;
    }
    out << "| `" << c.name << "` | " << c.unit << " | " << c.meaning << " |\n";
  }
  if (open) out << "<!-- /series:" << open << " -->\n";
}

}  // namespace dpm
