#pragma once
// Pure laws of the gas phase (thesis ch. 3): the ideal-gas density (eq 3.3),
// the face values of the convection scheme (first-order upwind, and the
// van Leer TVD limiter as the second-order option) and the upwind side of
// the mass fluxes in the pressure correction. No state, no loops;
// tested on the host against analytic values (tests/laws/test_gas_laws.cpp).
// Plain constexpr functions without Kokkos, so that host-only code
// (core/scene/) can use them; Kokkos' CUDA builds allow constexpr
// functions on the device.

namespace dpm {

// Universal gas constant as the thesis gives it (ch. 3 §3.1), J/(mol K).
constexpr double kGasConstant = 8.314;

// eq 3.3: rho_g = M_g p / (R T). `compressibility` is psi = M_g / (R T), the
// derivative d rho_g / d p, s^2/m^2.
constexpr double gas_compressibility(double molar_mass, double temperature) {
  return molar_mass / (kGasConstant * temperature);
}
constexpr double ideal_gas_density(double pressure, double molar_mass, double temperature) {
  return gas_compressibility(molar_mass, temperature) * pressure;
}

// van Leer's limiter psi(r) = (r + |r|) / (1 + |r|): 0 for r <= 0 (at an
// extremum the scheme falls back to upwind), psi(1) = 1 (central in smooth
// regions), bounded by 2 (TVD).
constexpr double van_leer_limiter(double r) {
  const double a = r < 0.0 ? -r : r;
  return (r + a) / (1.0 + a);
}

// Value of a convected quantity at a control-volume face, from the upwind
// value phi_u, the downwind value phi_d and the value one further upwind
// phi_uu: phi_u + 1/2 psi(r) (phi_d - phi_u), r = (phi_u - phi_uu) / (phi_d - phi_u).
// First-order upwind is psi = 0, i.e. phi_u.
constexpr double van_leer_face_value(double phi_uu, double phi_u, double phi_d) {
  const double down = phi_d - phi_u;
  if (down == 0.0) return phi_u;
  return phi_u + 0.5 * van_leer_limiter((phi_u - phi_uu) / down) * down;
}

// The upwind side of a face's mass flux (er_up w) in the pressure
// correction: 1 when the lower cell is upwind (w >= 0, flow along +x / +y),
// 0 for the upper. The first iterate of a step takes the side of its
// velocity; later iterates follow the velocity's sign until the flow has
// reversed twice in the step, after which the side is held for the rest of
// the step. Where er differs across the face (a bed surface, a bubble's
// roof) the flux has a kink at w = 0, and the Newton iterates of the
// pressure can jump across it back and forth without converging; a face
// that has reversed twice carries a velocity near 0, so holding its side
// moves little mass. `reversals` counts the reversals that changed the side
// (at most 2); the return value tells whether this iterate's flow reversed
// against the side in use, held or not.
constexpr bool upwind_side(bool first, double w, int& side, int& reversals) {
  const int now = w >= 0.0 ? 1 : 0;
  if (first) {
    side = now;
    reversals = 0;
    return false;
  }
  if (now == side) return false;
  if (reversals < 2) {
    side = now;
    ++reversals;
  }
  return true;
}

}  // namespace dpm
