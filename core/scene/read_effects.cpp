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
  // the equation of motion: its choice sets the defaults of the keys below
  if (r.has("forces")) {
    e.forces = r.choice<ForceSet>("forces", ForceSet::Bubbling);
    if (!s.coupled())
      r.fail("forces", "needs particles and an enabled [gas] (this scene has no gas-particle coupling)");
  }
  if (e.forces == ForceSet::Riser) {
    if (r.has("pressure_gradient") && r.boolean("pressure_gradient", false))
      r.fail("pressure_gradient",
             "is not a term of the riser's equation of motion (eq 7.1, forces = \"riser\"); leave it out, or take "
             "forces = \"bubbling\" (eq 2.66)");
    e.pressure_gradient = false;
    e.lift_shear = LiftShear::Thesis;
    e.lift_reaction = true;
  }
  // (the spec's members hold the defaults)
  const std::pair<const char*, bool*> gas_forces[] = {{"drag", &e.drag},
                                                      {"pressure_gradient", &e.pressure_gradient},
                                                      {"lift_saffman", &e.lift_saffman},
                                                      {"lift_magnus", &e.lift_magnus},
                                                      {"rotational_drag", &e.rotational_drag},
                                                      {"lift_reaction", &e.lift_reaction}};
  for (const auto& [key, value] : gas_forces) {
    if (!r.has(key)) continue;
    *value = r.boolean(key, *value);
    if (*value && !s.coupled())
      r.fail(key, "needs particles and an enabled [gas] (this scene has no gas-particle coupling)");
  }
  if (r.has("lift_shear")) {
    e.lift_shear = r.choice<LiftShear>("lift_shear", LiftShear::Vorticity);
    if (!e.lift_saffman) r.fail("lift_shear", "applies to the Saffman lift only: set lift_saffman = true");
  }
  if (r.has("lift_reaction") && e.lift_reaction) {
    if (!e.lift_saffman && !e.lift_magnus)
      r.fail("lift_reaction", "needs a lift force: set lift_saffman or lift_magnus = true");
    if (s.gas.coupling != CouplingMode::TwoWay)
      r.fail("lift_reaction", "needs the two-way coupling (gas.coupling = \"two-way\")");
    if (!e.drag) r.fail("lift_reaction", "is spread with the drag's weights: needs drag = true");
  }
  if (!(e.lift_saffman || e.lift_magnus) || s.gas.coupling != CouplingMode::TwoWay || !e.drag)
    e.lift_reaction = false;  // (the riser's default: nothing to react to, or a one-way run)
  r.finish();
}

}  // namespace dpm
