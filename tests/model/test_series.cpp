// The time-series table (core/output/series.hpp): every column carries the
// value of the quantity it names, the columns of a scene follow its tables,
// and the header and a row have the same columns.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <set>

#include "core/output/series.hpp"
#include "core/scene/scene.hpp"

using namespace dpm;

namespace {

Scene scene_with(bool gas, bool particles, bool parallel, int probes) {
  Scene s;
  s.gas.enabled = gas;
  if (particles) s.particles.species.resize(1);
  if (parallel) {
    s.particles.model = ParticleModel::HardSphere;
    s.hard_sphere.processor = EventProcessor::Parallel;
  }
  for (int k = 0; k < probes; ++k) {
    ProbeSpec p;
    p.name = "q" + std::to_string(k);
    p.kind = k % 2 ? ProbeKind::Bubble : ProbeKind::Pressure;
    s.probes.push_back(p);
  }
  return s;
}

}  // namespace

TEST_CASE("series columns carry the ledger quantities they name", "[series]") {
  Ledger l;
  // distinct values, named after their fields
  std::map<std::string, double> want = {{"time", 1.5},
                                        {"kinetic", 2.5},
                                        {"rotational", 3.5},
                                        {"potential", 4.5},
                                        {"elastic", 5.5},
                                        {"dissipated", 6.5},
                                        {"total", 7.5},
                                        {"pair_contacts", 8},
                                        {"wall_contacts", 9},
                                        {"max_overlap", 0.125},
                                        {"list_rebuilds", 11},
                                        {"substeps", 12},
                                        {"iterations", 13},
                                        {"collisions", 14},
                                        {"wall_collisions", 15},
                                        {"sliding_collisions", 16},
                                        {"sticking_collisions", 17},
                                        {"elastic_collisions", 18},
                                        {"dissipated_normal", 19.5},
                                        {"dissipated_tangential", 20.5},
                                        {"step_collisions", 21},
                                        {"step_max_per_particle", 22},
                                        {"step_segments", 23},
                                        {"step_border_events", 24},
                                        {"from_gas", 25.5},
                                        {"clipped_cells", 26},
                                        {"min_void_fraction", 0.375}};
  l.time = want["time"];
  l.kinetic = want["kinetic"];
  l.rotational = want["rotational"];
  l.potential = want["potential"];
  l.elastic = want["elastic"];
  l.dissipated = want["dissipated"];
  l.total = want["total"];
  l.pair_contacts = want["pair_contacts"];
  l.wall_contacts = want["wall_contacts"];
  l.max_overlap = want["max_overlap"];
  l.list_rebuilds = 11;
  l.iterations = 13;
  l.collisions = 14;
  l.wall_collisions = 15;
  l.sliding_collisions = 16;
  l.sticking_collisions = 17;
  l.elastic_collisions = 18;
  l.dissipated_normal = want["dissipated_normal"];
  l.dissipated_tangential = want["dissipated_tangential"];
  l.step_collisions = 21;
  l.step_max_per_particle = 22;
  l.step_segments = 23;
  l.step_border_events = 24;
  l.from_gas = want["from_gas"];
  l.clipped_cells = 26;
  l.min_void_fraction = want["min_void_fraction"];
  l.probe_values = {101325.5, 0.25};
  const Scene s = scene_with(false, true, true, 2);  // (no gas: the gas columns need a solver)
  Scene coupled = s;
  coupled.gas.enabled = true;
  const std::vector<std::string> names = series_columns(s);
  const std::vector<double> row = series_row({s, l, 12, nullptr});
  REQUIRE(names.size() == row.size());
  std::set<std::string> seen;
  for (std::size_t k = 0; k < names.size(); ++k) {
    INFO(names[k]);
    CHECK(seen.insert(names[k]).second);  // each column once
    if (names[k] == "p_q0") CHECK(row[k] == 101325.5);
    else if (names[k] == "d_q1") CHECK(row[k] == 0.25);
    else CHECK(row[k] == want.at(names[k]));
  }
  CHECK(names.size() == 22 + 2 + 2);
}

TEST_CASE("series columns follow the scene's tables", "[series]") {
  auto has = [](const std::vector<std::string>& c, const char* name) {
    return std::find(c.begin(), c.end(), name) != c.end();
  };
  const auto dry = series_columns(scene_with(false, true, false, 0));
  CHECK(dry.size() == 22);
  CHECK(!has(dry, "step_segments"));
  CHECK(!has(dry, "gas_mass"));
  CHECK(!has(dry, "from_gas"));
  const auto parallel = series_columns(scene_with(false, true, true, 0));
  CHECK(has(parallel, "step_segments"));
  CHECK(has(parallel, "step_border_events"));
  const auto gas_only = series_columns(scene_with(true, false, false, 1));
  CHECK(has(gas_only, "gas_mass"));
  CHECK(has(gas_only, "gas_courant"));
  CHECK(!has(gas_only, "from_gas"));
  CHECK(gas_only.back() == "p_q0");
  const auto coupled = series_columns(scene_with(true, true, false, 2));
  CHECK(coupled.size() == 22 + 7 + 3 + 2);
  CHECK(has(coupled, "from_gas"));
  CHECK(has(coupled, "min_void_fraction"));
  CHECK(coupled[coupled.size() - 1] == "d_q1");
  // the documented order: particle columns, parallel, gas, coupling, probes
  const auto gas_at = std::find(coupled.begin(), coupled.end(), "gas_mass");
  const auto from_at = std::find(coupled.begin(), coupled.end(), "from_gas");
  CHECK(gas_at < from_at);
}
