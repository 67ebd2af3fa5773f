#pragma once
// Lift forces and the rotational drag of the riser model (thesis ch. 7
// §2.2, eqs 7.5-7.8, table 7.1): shear (Saffman) lift, rotation (Magnus)
// lift and the fluid torque on a spinning particle. Pure functions: no
// Views, no loops; 2-D forms take an in-plane slip Vec<2> and a spin about z
// (Spin<2> = Vec<1>), 3-D forms a Vec<3> and a spin vector. Tested against
// the published forms in tests/laws/test_coupling_laws.cpp.
//
// Notation: V = u - v_p is the slip (gas minus particle velocity, u the
// interstitial gas velocity at the particle), D the particle diameter,
// rho and mu the gas density and viscosity.
//
// Reading of the thesis text (the OCR has lost most Greek letters)
// ------------------------------------------------------------------
// eq 7.5, shear lift. The thesis (after Tanaka et al. 1996) writes only the
//   x component, F_LG,x = pi/8 D^2 C_LG rho |V|^2 sign(chi), with chi =
//   d(u_y - v_p,y)/dx = du_y/dx. We code the vector form of Saffman (1965),
//       F_LG = pi/8 D^2 C_LG rho |V| (V x w) / |w|,
//   w the gas vorticity (curl u; in 2-D the scalar du_y/dx - du_x/dy, of
//   which Tanaka and the thesis keep du_y/dx: the caller chooses what it
//   passes). For a slip along y, V = (0, V_y) with V_y > 0 (a particle that
//   lags the gas, always the case in the thesis' riser) and w = chi this is
//   eq 7.5 exactly; for V_y < 0 Saffman's force changes sign with the slip,
//   which eq 7.5 as printed does not show.
// table 7.1, C_LG. Mei (1992)'s correction of Saffman's coefficient:
//       C_LG,Sa = 8.225 Re_s^(1/2) / Re_p                        (Saffman)
//       C_LG / C_LG,Sa = (1 - 0.3314 xi^(1/2)) exp(-Re_p/10) + 0.3314 xi^(1/2)
//                                                     Re_p <= 40
//                      = 0.0741 Re_s^(1/2)            Re_p >  40
//   with xi = D |w| / (2 |V|) and Re_s = rho |w| D^2 / (4 mu) (the thesis'
//   "Re_e"). With Re_p = rho |V| D / mu these are Saffman's force,
//   pi/8 D^2 C_LG,Sa rho |V|^2 = 1.615 D^2 (rho mu)^(1/2) |w|^(1/2) |V|
//   (Saffman: 6.46 mu a^2 V (kappa/nu)^(1/2), a = D/2; 8.225 = 16 1.615/pi),
//   and Mei's 0.0524 (xi Re_p)^(1/2) (xi Re_p = 2 Re_s, 0.0524 sqrt 2 =
//   0.0741). These identities hold only for the Reynolds number of an
//   isolated particle, Re_p = rho |V| D / mu, without the eps of eq 7.4: the
//   lift laws here use that one. Mei's two rows are not exactly continuous
//   at Re_p = 40: they differ by exp(-4) (1 - 0.3314 xi^(1/2)) (1.8% of
//   the Saffman value at xi -> 0).
// eq 7.6-7.7, Magnus lift: F_LM = pi/8 D^2 C_LM rho |V| (V x w_r) / |w_r|
//   with the relative spin w_r = w_p - 1/2 curl u (eq 7.7).
// table 7.1, C_LM = k(Re_p) gamma, gamma = D |w_r| / (2 |V|) (the OCR reads
//   |w_p|; the thesis' laws are for a fluid at rest, where w_p = w_r, and
//   eq 7.6 uses w_r, so we use |w_r|), with
//       k = 2                 Re_p < 10        (Rubinow & Keller 1961)
//       k = 3.8 Re_p^(-1/2)   10 <= Re_p < 500 (Oesterle 1994)
//       k = 0.40              Re_p >= 500      (Tsuji et al. 1985)
//   so that F_LM = pi/16 D^3 rho k (V x w_r): k = 2 is Rubinow & Keller's
//   F = pi a^3 rho (V x w_r). The three rows are coded as printed; they are
//   not continuous (at Re_p = 10, 2 vs 1.2017; at Re_p = 500, 0.16994 vs
//   0.40), and we could not check the middle row against Oesterle (1994).
// eq 7.8, rotational drag: T = -pi/64 D^5 C_m rho |w_r| w_r, with
//       C_m = (alpha Re_w^(-1/2) + beta Re_w^(-1)) / pi,
//       Re_w = rho |w_r| D^2 / (4 mu)     (= rho |w_r| a^2 / mu)
//   pi C_m is the torque coefficient C_M = T / (1/2 rho w^2 a^5) of Dennis,
//   Singh & Ingham (1980), whose fits table 7.1 lists: (alpha, beta) =
//   (5.32, 37.2) for 10 < Re_w <= 20, (6.44, 32.2) for 20 < Re_w <= 50,
//   (6.45, 32.1) above. The thesis gives nothing below Re_w = 10; there we
//   use the creeping-flow torque of a sphere, T = -8 pi mu a^3 w_r =
//   -pi mu D^3 w_r (C_M = 16 pi / Re_w, C_m = 16 / Re_w; Rubinow & Keller
//   1961), the limit that the Dennis et al. series starts from. It meets the
//   first row with a jump of 7.5% at Re_w = 10 (5.027 vs 5.402 for pi C_m);
//   the three Dennis rows meet within 1.5e-4 (Re_w = 20) and 3.8e-4
//   (Re_w = 50).
#include <math.h>

#include "kernels/laws/vec.hpp"
#include "kernels/laws/void_fraction.hpp"  // kPi

namespace dpm {

// ---- helpers -------------------------------------------------------------

template <int N>
KOKKOS_INLINE_FUNCTION double magnitude(const Vec<N>& a) {
  return sqrt_(dot(a, a));
}

// V x w for an in-space slip V and an angular vector w (the lift direction
// of eqs 7.5-7.6): in 2-D (V_x, V_y, 0) x (0, 0, w) = (V_y w, -V_x w).
KOKKOS_INLINE_FUNCTION Vec<2> slip_cross_spin(const Vec<2>& v, const Vec<1>& w) { return -cross(w, v); }
KOKKOS_INLINE_FUNCTION Vec<3> slip_cross_spin(const Vec<3>& v, const Vec<3>& w) { return cross(v, w); }

// eq 7.7: the spin of the particle relative to the gas, w_r = w_p - 1/2 curl u.
template <int N>
KOKKOS_INLINE_FUNCTION Vec<N> relative_spin(const Vec<N>& particle_spin, const Vec<N>& gas_vorticity) {
  return particle_spin - 0.5 * gas_vorticity;
}

// ---- shear lift (eq 7.5, table 7.1) ----------------------------------------

// Saffman's coefficient C_LG,Sa = 8.225 Re_s^(1/2) / Re_p (table 7.1), Re_s =
// rho |w| D^2 / (4 mu), Re_p = rho |V| D / mu.
KOKKOS_INLINE_FUNCTION double saffman_lift_coefficient(double re_p, double re_shear) {
  return 8.225 * ::sqrt(re_shear) / re_p;
}

// Mei's ratio C_LG / C_LG,Sa (table 7.1) for xi = D |w| / (2 |V|); the
// second row's Re_s is xi Re_p / 2.
KOKKOS_INLINE_FUNCTION double mei_lift_ratio(double re_p, double xi) {
  if (re_p <= 40.0) {
    const double s = 0.3314 * ::sqrt(xi);
    return (1.0 - s) * ::exp(-0.1 * re_p) + s;
  }
  return 0.0741 * ::sqrt(0.5 * xi * re_p);
}

// C_LG of eq 7.5 (table 7.1) from Re_p and xi (Re_s = xi Re_p / 2).
KOKKOS_INLINE_FUNCTION double shear_lift_coefficient(double re_p, double xi) {
  return saffman_lift_coefficient(re_p, 0.5 * xi * re_p) * mei_lift_ratio(re_p, xi);
}

// eq 7.5 in vector form: F_LG = pi/8 D^2 C_LG rho |V| (V x w) / |w| (N), w
// the gas vorticity at the particle. Zero for zero slip or zero vorticity.
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> saffman_lift_force(const Vec<D>& slip, const Spin<D>& gas_vorticity, double diameter,
                                                 double gas_density, double gas_viscosity) {
  const double v = magnitude(slip), w = magnitude(gas_vorticity);
  if (!(v > 0.0) || !(w > 0.0)) return Vec<D>::zero();
  const double re_p = gas_density * v * diameter / gas_viscosity;
  const double xi = diameter * w / (2.0 * v);
  const double c = shear_lift_coefficient(re_p, xi);
  return (0.125 * kPi * diameter * diameter * c * gas_density * v / w) * slip_cross_spin(slip, gas_vorticity);
}

// eq 7.5 as the thesis prints it (effects.lift_shear = "thesis"): the x
// component only, F_LG,x = pi/8 D^2 C_LG rho |V|^2 sign(chi), with the shear
// rate chi = d(u_y - v_p,y)/dx = du_y/dx (the particle's own velocity has no
// gradient) and C_LG of table 7.1 from |chi|. Zero for zero slip or chi = 0.
// For a slip along +y it equals saffman_lift_force with w = chi.
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> thesis_shear_lift_force(const Vec<D>& slip, double chi, double diameter,
                                                      double gas_density, double gas_viscosity) {
  Vec<D> f = Vec<D>::zero();
  const double v = magnitude(slip), w = chi < 0.0 ? -chi : chi;
  if (!(v > 0.0) || !(w > 0.0)) return f;
  const double re_p = gas_density * v * diameter / gas_viscosity;
  const double c = shear_lift_coefficient(re_p, diameter * w / (2.0 * v));
  f[0] = (chi > 0.0 ? 1.0 : -1.0) * 0.125 * kPi * diameter * diameter * c * gas_density * v * v;
  return f;
}

// ---- Magnus lift (eqs 7.6-7.7, table 7.1) -----------------------------------

// k = C_LM / gamma (table 7.1), gamma = D |w_r| / (2 |V|).
KOKKOS_INLINE_FUNCTION double magnus_lift_slope(double re_p) {
  if (re_p < 10.0) return 2.0;                  // Rubinow & Keller (1961)
  if (re_p < 500.0) return 3.8 / ::sqrt(re_p);  // Oesterle (1994)
  return 0.40;                                  // Tsuji et al. (1985)
}
KOKKOS_INLINE_FUNCTION double magnus_lift_coefficient(double re_p, double gamma) {
  return magnus_lift_slope(re_p) * gamma;
}

// eq 7.6: F_LM = pi/8 D^2 C_LM rho |V| (V x w_r) / |w_r| = pi/16 D^3 rho k (V x w_r)
// (N), w_r the relative spin of eq 7.7 (relative_spin above).
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> magnus_lift_force(const Vec<D>& slip, const Spin<D>& spin_relative, double diameter,
                                                double gas_density, double gas_viscosity) {
  const double v = magnitude(slip);
  if (!(v > 0.0)) return Vec<D>::zero();
  const double re_p = gas_density * v * diameter / gas_viscosity;
  const double k = magnus_lift_slope(re_p);
  return (0.0625 * kPi * diameter * diameter * diameter * gas_density * k) * slip_cross_spin(slip, spin_relative);
}

// ---- rotational drag (eq 7.8, table 7.1) -------------------------------------

// C_m of eq 7.8 against Re_w = rho |w_r| D^2 / (4 mu): the Dennis et al.
// (1980) fits above Re_w = 10, the creeping-flow value 16 / Re_w below (see
// the header comment).
KOKKOS_INLINE_FUNCTION double rotational_drag_coefficient(double re_w) {
  if (re_w <= 10.0) return 16.0 / re_w;
  double alpha = 6.45, beta = 32.1;
  if (re_w <= 20.0) {
    alpha = 5.32;
    beta = 37.2;
  } else if (re_w <= 50.0) {
    alpha = 6.44;
    beta = 32.2;
  }
  return (alpha / ::sqrt(re_w) + beta / re_w) / kPi;
}

// eq 7.8: the torque of the gas on the particle, T = -pi/64 D^5 C_m rho |w_r| w_r
// (N m), w_r the relative spin (eq 7.7). At Re_w <= 10 it is coded as
// -pi mu D^3 w_r (the same value, finite at w_r -> 0). N = 1 (2-D, spin
// about z) or 3.
template <int N>
KOKKOS_INLINE_FUNCTION Vec<N> rotational_drag_torque(const Vec<N>& spin_relative, double diameter, double gas_density,
                                                     double gas_viscosity) {
  const double w = magnitude(spin_relative);
  const double d3 = diameter * diameter * diameter;
  const double re_w = gas_density * w * diameter * diameter / (4.0 * gas_viscosity);
  if (re_w <= 10.0) return (-kPi * gas_viscosity * d3) * spin_relative;
  const double c = rotational_drag_coefficient(re_w);
  return (-kPi / 64.0 * d3 * diameter * diameter * c * gas_density * w) * spin_relative;
}

}  // namespace dpm
