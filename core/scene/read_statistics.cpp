// The [[statistics]] of a scene (docs/scenes.md, core/scene/statistics_spec.hpp).
#include <algorithm>
#include <cctype>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

// The mass of one particle of a species at its diameter (the median of a
// size distribution), up to the common factor pi / 6.
double particle_mass(const SpeciesSpec& sp) { return sp.density * sp.diameter * sp.diameter * sp.diameter; }

// The species that `key` names (frame: `species`; segregation: `jetsam`,
// `flotsam`; required).
int species_key(TableReader& r, const Scene& s, const char* key) {
  const std::string name = r.string(key, std::nullopt);
  const int k = s.species_index(name);
  if (k < 0) r.fail(key, "names no species of [particles] (\"" + name + "\")");
  return k;
}

// kind = "segregation": the jetsam (the species that sinks) and the flotsam;
// with two species they default to the heavier and the lighter particle.
void read_segregation_pair(TableReader& r, const Scene& s, StatisticsSpec& st) {
  const auto& species = s.particles.species;
  if (r.has("jetsam") || r.has("flotsam") || species.size() != 2) {
    if (species.size() < 2)
      r.fail("kind", "\"segregation\" measures the separation of two species; [particles] has one");
    for (const char* key : {"jetsam", "flotsam"})
      if (!r.has(key))
        r.fail(key, "is required" + std::string(species.size() > 2 ? " with more than two species" : "") +
                        ": name the species that sinks (jetsam) and the one that floats (flotsam)");
    st.jetsam = species_key(r, s, "jetsam");
    st.flotsam = species_key(r, s, "flotsam");
    if (st.jetsam == st.flotsam) r.fail("flotsam", "must name another species than jetsam");
    return;
  }
  const double m0 = particle_mass(species[0]), m1 = particle_mass(species[1]);
  if (m0 == m1)
    r.fail("jetsam",
           "is required: the two species' particles weigh the same, so neither is the jetsam by default; "
           "name the species that sinks (jetsam) and the one that floats (flotsam)");
  st.jetsam = m0 > m1 ? 0 : 1;
  st.flotsam = 1 - st.jetsam;
}

// `cells` = [nx, ny]: two whole numbers in [1, 1e5], at most `most` cells
// (`most_text` in words).
void read_cells(TableReader& r, StatisticsSpec& st, double most, const char* most_text) {
  const auto c = r.numbers("cells", 2, 2);
  for (double v : c)
    if (!(v >= 1.0 && v <= 100000.0 && v == static_cast<double>(static_cast<long>(v))))
      r.fail("cells", "must be two whole numbers in [1, 100000]");
  if (c[0] * c[1] > most) r.fail("cells", std::string("must hold at most ") + most_text + " cells");
  st.nx = static_cast<int>(c[0]);
  st.ny = static_cast<int>(c[1]);
}

// kind = "tracking": the speed histogram's `bins` over [0, `speed_max`] and
// the tracked particles' `ids` (every particle without it).
void read_tracking(TableReader& r, StatisticsSpec& st) {
  st.bins = static_cast<int>(r.integer("bins", 40, 1, 100000));
  st.speed_max = r.number("speed_max", 1.0, 0.0, 1e3, true, "m/s");
  if (!r.has("ids")) return;
  const std::size_t n = r.array_size("ids");
  if (n < 1 || n > 100000) r.fail("ids", "must be an array of 1 to 100000 particle ids");
  st.ids = r.integers("ids", n, 0, 2000000000);
  std::sort(st.ids.begin(), st.ids.end());
  if (std::adjacent_find(st.ids.begin(), st.ids.end()) != st.ids.end()) r.fail("ids", "names a particle twice");
}

StatisticsSpec read_statistic(TableReader& r, const Scene& s, std::size_t k) {
  StatisticsSpec st;
  st.kind = r.choice<StatisticsKind>("kind", StatisticsKind::Eulerian);
  if (st.kind != StatisticsKind::Eulerian && s.particles.open())
    r.fail("kind", "\"" + std::string(name_of(st.kind)) +
                       "\" averages over a fixed set of particles, and [[particles.feeds]] or [[particles.outlets]] "
                       "change it during the run: use kind = \"eulerian\"");
  st.name = r.string("name", "statistics" + std::to_string(k + 1));
  if (st.name.empty()) r.fail("name", "must not be empty");
  for (char c : st.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      r.fail("name", "may hold letters, digits and '_' only (it names the group /statistics/<name>)");
  for (const StatisticsSpec& o : s.statistics)
    if (o.name == st.name) r.fail("name", "duplicate statistics name \"" + st.name + "\"");
  st.start = r.number("start", 0.0, 0.0, 1e6, false, "s");
  st.interval = r.number("interval", s.time.dt, 0.0, 1e6, true, "s");
  if (st.interval < s.time.dt * (1.0 - 1e-9))
    r.fail("interval", "must be at least time.dt = " + fmt(s.time.dt) + " s: a sample is taken at the end of a step");
  const double w = s.domain.width, h = s.domain.height;
  st.x0 = 0.0;
  st.x1 = w;
  st.y0 = 0.0;
  st.y1 = h;
  if (r.has("region")) {
    const auto reg = r.numbers("region", 4, 4);
    if (!(reg[0] >= 0.0 && reg[1] <= w && reg[0] < reg[1] && reg[2] >= 0.0 && reg[3] <= h && reg[2] < reg[3]))
      r.fail("region",
             "must be [x0, x1, y0, y1] with 0 <= x0 < x1 <= " + fmt(w) + " and 0 <= y0 < y1 <= " + fmt(h) + " m");
    st.x0 = reg[0];
    st.x1 = reg[1];
    st.y0 = reg[2];
    st.y1 = reg[3];
  }
  const bool whole = st.x0 == 0.0 && st.x1 == w && st.y0 == 0.0 && st.y1 == h;
  const bool gridded = st.kind == StatisticsKind::Eulerian || st.kind == StatisticsKind::Tracking;
  if (!gridded) {
    if (st.kind != StatisticsKind::Frame && r.has("cells"))
      r.fail("cells", "is a key of kind = \"eulerian\", \"tracking\" and \"frame\" only");
    if (st.kind == StatisticsKind::Frame) {
      st.species = species_key(r, s, "species");
      st.bins = static_cast<int>(r.integer("bins", 20, 1, 100000));
      if (r.has("cells")) {
        read_cells(r, st, 1.0e5, "1e5");
        st.per_cell = true;
        if (static_cast<double>(st.nx) * st.ny * st.bins > 4.0e6)
          r.fail("bins", "times the cells' " + std::to_string(st.nx * st.ny) + " must be at most 4e6 histogram bins");
      }
    } else if (st.kind == StatisticsKind::Segregation) {
      if (r.has("species")) r.fail("species", "is a key of kind = \"frame\" only (segregation: jetsam and flotsam)");
      read_segregation_pair(r, s, st);
      st.bins = static_cast<int>(r.integer("bins", 20, 1, 100000));
    } else if (r.has("region")) {
      r.fail("region", "is not a key of kind = \"particle\" (every particle is averaged)");
    }
    r.finish();
    return st;
  }
  if (r.has("species")) r.fail("species", "is a key of kind = \"frame\" only");
  for (const char* key : {"jetsam", "flotsam"})
    if (r.has(key)) r.fail(key, "is a key of kind = \"segregation\" only");
  if (st.kind == StatisticsKind::Tracking) {
    read_tracking(r, st);
  } else {
    for (const char* key : {"bins", "speed_max", "ids"})
      if (r.has(key))
        r.fail(key, std::string("is not a key of kind = \"eulerian\"") +
                        (key[0] == 'b' ? " (bins: \"frame\", \"segregation\", \"tracking\")" : " (\"tracking\")"));
  }
  if (r.has("cells")) {
    read_cells(r, st, 4.0e6, "4e6");
  } else if (s.gas.enabled && whole) {
    st.nx = s.gas.nx;
    st.ny = s.gas.ny;
  } else {
    r.fail("cells", "is required: [nx, ny] (it defaults to the gas grid only in a scene with [gas] and no region)");
  }
  if (st.kind == StatisticsKind::Tracking && static_cast<double>(st.nx) * st.ny * (st.bins + 6.0) > 1.0e8)
    r.fail("bins", "plus 6, times the cells' " + std::to_string(static_cast<long>(st.nx) * st.ny) +
                       ", must be at most 1e8 sums (a speed histogram per cell)");
  st.gas_grid = s.gas.enabled && whole && st.nx == s.gas.nx && st.ny == s.gas.ny;
  r.finish();
  return st;
}

}  // namespace

void read_statistics(TableReader& top, Scene& s) {
  std::vector<TableReader> entries = top.tables("statistics", "must be an array of tables ([[statistics]])");
  if (entries.empty()) return;
  if (!s.has_particles())
    top.fail("statistics", "the statistics average particle quantities; this scene has no [particles]");
  if (entries.size() > 100) top.fail("statistics", "holds " + std::to_string(entries.size()) + " entries; at most 100");
  for (std::size_t k = 0; k < entries.size(); ++k) s.statistics.push_back(read_statistic(entries[k], s, k));
}

}  // namespace dpm
