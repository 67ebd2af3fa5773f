#pragma once
// The validated [effects] table of a scene: gravity and the forces of the
// gas on the particles (thesis eq 2.66, ch. 7 §2.2; docs/scenes.md).
// Host-only, no Kokkos.

namespace dpm {

struct EffectsSpec {
  bool gravity = true;
  double gravity_acceleration = 9.81;  // m/s^2, along -y
  // the forces of the gas on the particles (coupled scenes only)
  bool drag = true;
  bool pressure_gradient = true;
  bool lift_saffman = false, lift_magnus = false, rotational_drag = false;  // ch. 7 §2.2, off by default
  // the gravitational acceleration that acts, m/s^2 (0 without gravity)
  double g() const { return gravity ? gravity_acceleration : 0.0; }
};

}  // namespace dpm
