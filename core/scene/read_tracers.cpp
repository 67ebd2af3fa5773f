// The [tracers] table of a scene (docs/scenes.md, core/scene/tracer_spec.hpp).
#include <algorithm>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

void read_tracers(TableReader& top, Scene& s) {
  auto t = top.table("tracers", false);
  if (!t) return;
  TableReader& r = *t;
  if (!s.has_particles()) r.fail("ids", "names particles; this scene has no [particles]");
  if (s.particles.open())
    r.fail("ids",
           "names particles by id, and [[particles.feeds]] or [[particles.outlets]] add and remove particles "
           "during the run: [tracers] needs a fixed set of particles");
  const std::size_t n = r.array_size("ids");
  if (!r.has("ids")) r.fail("ids", "is required: the ids (/particles/id, docs/output.md) of the tracers");
  if (n < 1 || n > 1000) r.fail("ids", "must be an array of 1 to 1000 particle ids");
  s.tracers.ids = r.integers("ids", n, 0, 2000000000);
  std::sort(s.tracers.ids.begin(), s.tracers.ids.end());
  if (std::adjacent_find(s.tracers.ids.begin(), s.tracers.ids.end()) != s.tracers.ids.end())
    r.fail("ids", "names a particle twice");
  s.tracers.interval = r.number("interval", s.time.dt, 0.0, 1e6, true, "s");
  if (s.tracers.interval < s.time.dt * (1.0 - 1e-9))
    r.fail("interval", "must be at least time.dt = " + fmt(s.time.dt) + " s: a sample is taken at the end of a step");
  s.tracers.start = r.number("start", 0.0, 0.0, 1e6, false, "s");
  if (s.tracers.start > s.duration)
    r.fail("start", "lies after the run's end (scene.duration = " + fmt(s.duration) + " s)");
  r.finish();
}

}  // namespace dpm
