// The [effects] table (docs/scenes.md): gravity and the forces of the gas
// on the particles (eq 2.66, ch. 7 §2.2), which exist only in a scene with
// particles and an enabled [gas].
#include <utility>

#include "core/scene/readers.hpp"

namespace dpm {

void read_effects(TableReader& top, Scene& s) {
  std::optional<TableReader> t = top.table("effects", false);
  if (!t) return;
  TableReader& r = *t;
  EffectsSpec& e = s.effects;
  e.gravity = r.boolean("gravity", true);
  e.gravity_acceleration = r.number("gravity_acceleration", 9.81, 0.0, 1e4, false, "m/s^2");
  // (the spec's members hold the defaults)
  const std::pair<const char*, bool*> gas_forces[] = {{"drag", &e.drag},
                                                      {"pressure_gradient", &e.pressure_gradient},
                                                      {"lift_saffman", &e.lift_saffman},
                                                      {"lift_magnus", &e.lift_magnus},
                                                      {"rotational_drag", &e.rotational_drag}};
  for (const auto& [key, value] : gas_forces) {
    if (!r.has(key)) continue;
    *value = r.boolean(key, *value);
    if (*value && !s.coupled())
      r.fail(key, "needs particles and an enabled [gas] (this scene has no gas-particle coupling)");
  }
  r.finish();
}

}  // namespace dpm
