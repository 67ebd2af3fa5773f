// The [[statistics]] of a scene (docs/scenes.md, core/scene/statistics_spec.hpp).
#include <cctype>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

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
  if (st.kind != StatisticsKind::Eulerian) {
    for (const char* key : {"cells"})
      if (r.has(key)) r.fail(key, "is a key of kind = \"eulerian\" only");
    if (st.kind == StatisticsKind::Frame) {
      const std::string sp = r.string("species", std::nullopt);
      st.species = s.species_index(sp);
      if (st.species < 0) r.fail("species", "names no species of [particles] (\"" + sp + "\")");
      st.bins = static_cast<int>(r.integer("bins", 20, 1, 100000));
    } else if (r.has("region")) {
      r.fail("region", "is not a key of kind = \"particle\" (every particle is averaged)");
    }
    r.finish();
    return st;
  }
  for (const char* key : {"species", "bins"})
    if (r.has(key)) r.fail(key, "is a key of kind = \"frame\" only");
  if (r.has("cells")) {
    const auto c = r.numbers("cells", 2, 2);
    for (double v : c)
      if (!(v >= 1.0 && v <= 100000.0 && v == static_cast<double>(static_cast<long>(v))))
        r.fail("cells", "must be two whole numbers in [1, 100000]");
    if (c[0] * c[1] > 4.0e6) r.fail("cells", "must hold at most 4e6 cells");
    st.nx = static_cast<int>(c[0]);
    st.ny = static_cast<int>(c[1]);
  } else if (s.gas.enabled && whole) {
    st.nx = s.gas.nx;
    st.ny = s.gas.ny;
  } else {
    r.fail("cells", "is required: [nx, ny] (it defaults to the gas grid only in a scene with [gas] and no region)");
  }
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
