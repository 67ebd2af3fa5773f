#pragma once
// The validated [effects] table of a scene: gravity and the forces of the
// gas on the particles (thesis eq 2.66, ch. 7 §2.2; docs/scenes.md).
// Host-only, no Kokkos.
#include <array>

#include "core/scene/choices.hpp"

namespace dpm {

// The equation of motion whose gas forces act (effects.forces): eq 2.66 of
// the bubbling beds (drag and -V_p grad p), or eq 7.1 of the riser (drag,
// the lift forces when switched on, no -V_p grad p), ch. 7 §2.2.
enum class ForceSet { Bubbling, Riser };
template <>
struct Choices<ForceSet> {
  static constexpr std::array<Choice<ForceSet>, 2> all{{{ForceSet::Bubbling, "bubbling"}, {ForceSet::Riser, "riser"}}};
};
// The shear rate of the Saffman lift (effects.lift_shear): the gas
// vorticity dv/dx - du/dy in Saffman's vector form, or eq 7.5 as the thesis
// prints it (after Tanaka et al. 1996): chi = d(u_y - v_p,y)/dx = du_y/dx,
// the force along x only (kernels/laws/lift.hpp).
enum class LiftShear { Vorticity, Thesis };
template <>
struct Choices<LiftShear> {
  static constexpr std::array<Choice<LiftShear>, 2> all{
      {{LiftShear::Vorticity, "vorticity"}, {LiftShear::Thesis, "thesis"}}};
};

struct EffectsSpec {
  bool gravity = true;
  double gravity_acceleration = 9.81;  // m/s^2, along -y
  // the forces of the gas on the particles (coupled scenes only)
  bool drag = true;
  bool pressure_gradient = true;
  bool lift_saffman = false, lift_magnus = false, rotational_drag = false;  // ch. 7 §2.2, off by default
  ForceSet forces = ForceSet::Bubbling;
  LiftShear lift_shear = LiftShear::Vorticity;  // "riser": Thesis
  bool lift_reaction = false;                   // the lift forces' reaction on the gas ("riser": true)
  // the gravitational acceleration that acts, m/s^2 (0 without gravity)
  double g() const { return gravity ? gravity_acceleration : 0.0; }
};

}  // namespace dpm
