// The [scene], [domain] and [time] tables (docs/scenes.md).
#include <algorithm>
#include <cctype>
#include <limits>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

// At most this many steps, snapshots and series rows (docs/scenes.md, [time]).
constexpr double kMaxSteps = 1e12, kMaxSnapshots = 1e6, kMaxSeriesRows = 1e8;

}  // namespace

void read_scene_table(TableReader& top, Scene& s) {
  TableReader r = *top.table("scene", true);
  s.name = r.string("name", std::nullopt);
  for (char c : s.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      r.fail("name", "may contain only letters, digits, '_', '-' and '.' (it names the output file)");
  s.dimension = static_cast<int>(r.integer("dimension", std::nullopt, 2, 3));
  s.duration = r.number("duration", std::nullopt, 0.0, 1e6, true, "s");
  s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<long>::max()));
  r.finish();
}

void read_domain(TableReader& top, Scene& s) {
  TableReader r = *top.table("domain", true);
  DomainSpec& d = s.domain;
  d.width = r.number("width", std::nullopt, 0.0, 1e3, true, "m");
  d.height = r.number("height", std::nullopt, 0.0, 1e3, true, "m");
  if (s.dimension == 3) {
    d.depth = r.number("depth", std::nullopt, 0.0, 1e3, true, "m");
  } else if (r.has("depth")) {
    d.depth = r.number("depth", 0.0, 0.0, 1e3, false, "m");
    if (d.depth != 0.0)
      r.fail("depth", "a 2-D scene has no depth: remove the key (or set it to 0) or make scene.dimension = 3");
  }
  r.finish();
}

long read_time(TableReader& top, Scene& s) {
  TableReader r = *top.table("time", true);
  TimeSpec& t = s.time;
  t.dt = r.number("dt", std::nullopt, 0.0, 1.0, true, "s");
  t.contact_substeps = static_cast<int>(r.integer("contact_substeps", 10, 1, 1000000));
  t.output_interval = r.number("output_interval", s.duration / 10.0, 0.0, 1e6, true, "s");
  t.series_interval = r.number("series_interval", std::min(t.output_interval, s.duration) / 10.0, 0.0, 1e6, true, "s");
  t.checkpoint_interval = r.number("checkpoint_interval", 0.0, 0.0, 1e6, false, "s");
  t.integrator = r.choice<Integrator>("integrator", Integrator::Verlet);
  t.iteration_tolerance = r.number("iteration_tolerance", 1e-10, 1e-15, 1e-3, false, "");
  t.max_iterations = static_cast<int>(r.integer("max_iterations", 30, 2, 10000));
  if (t.dt > s.duration) r.fail("dt", "is longer than scene.duration (" + fmt(s.duration) + " s)");
  // the step and record counts a run keeps in integers and the output file
  // allocates at its creation (docs/output.md)
  if (s.duration / t.dt > kMaxSteps)
    r.fail("dt", "scene.duration / dt = " + fmt(s.duration / t.dt) + " steps, more than " + fmt(kMaxSteps));
  if (s.duration / t.output_interval > kMaxSnapshots)
    r.fail("output_interval", "scene.duration / output_interval = " + fmt(s.duration / t.output_interval) +
                                  " snapshots, more than " + fmt(kMaxSnapshots));
  if (s.duration / t.series_interval > kMaxSeriesRows)
    r.fail("series_interval", "scene.duration / series_interval = " + fmt(s.duration / t.series_interval) +
                                  " rows of the time series, more than " + fmt(kMaxSeriesRows));
  r.finish();
  return r.line_of("dt");
}

}  // namespace dpm
