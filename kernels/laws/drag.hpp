#pragma once
// Inter-phase momentum-exchange coefficient beta, kg/(m^3 s) (thesis ch. 2
// §6): Ergun for dense beds (eq 2.67, eps < 0.8) and Wen & Yu for dilute
// ones (eqs 2.68-2.70, eps >= 0.8). The force on the gas per unit volume is
// -beta (u - v_p); on one particle V_p beta / (1 - eps) (u - v_p) (eq 2.66).
// `slip` is |u - v_p| with u the interstitial gas velocity.
#include <math.h>
#include <Kokkos_Macros.hpp>

namespace dpm {

// eq 2.67: beta = 150 (1-eps)^2 / eps  mu_g / D_p^2  +  1.75 (1-eps) rho_g / D_p |u - v_p|.
KOKKOS_INLINE_FUNCTION double ergun_beta(double eps, double slip, double diameter, double gas_density,
                                         double gas_viscosity) {
  const double s = 1.0 - eps;
  return 150.0 * s * s / eps * gas_viscosity / (diameter * diameter) + 1.75 * s * gas_density / diameter * slip;
}

// eq 2.69 with eq 2.70: C_d = 24 / Re (1 + 0.15 Re^0.687) below Re = 1000,
// 0.44 above; Re_p = eps rho_g |u - v_p| D_p / mu_g.
KOKKOS_INLINE_FUNCTION double drag_coefficient(double reynolds) {
  if (reynolds >= 1000.0) return 0.44;
  return 24.0 / reynolds * (1.0 + 0.15 * ::pow(reynolds, 0.687));
}

// eq 2.68: beta = 3/4 C_d eps (1-eps) / D_p rho_g |u - v_p| eps^-2.65. At zero
// slip the limit Re -> 0 is taken (C_d Re = 24), so beta stays finite.
KOKKOS_INLINE_FUNCTION double wen_yu_beta(double eps, double slip, double diameter, double gas_density,
                                          double gas_viscosity) {
  const double re = eps * gas_density * slip * diameter / gas_viscosity;
  const double pre = 0.75 * eps * (1.0 - eps) / diameter * ::pow(eps, -2.65);
  if (re <= 0.0) return pre * 24.0 * gas_viscosity / (eps * diameter);  // C_d rho_g slip -> 24 mu / (eps D)
  return pre * drag_coefficient(re) * gas_density * slip;
}

// The thesis' switch (ch. 2 §6): Ergun below eps = 0.8, Wen & Yu from 0.8 on.
KOKKOS_INLINE_FUNCTION double ergun_wen_yu_beta(double eps, double slip, double diameter, double gas_density,
                                                double gas_viscosity) {
  return eps < 0.8 ? ergun_beta(eps, slip, diameter, gas_density, gas_viscosity)
                   : wen_yu_beta(eps, slip, diameter, gas_density, gas_viscosity);
}

// The particle's drag factor beta / (1 - eps) of eq 2.66 (kg/(m^3 s)), so
// that the drag force on a particle of volume V_p is V_p beta/(1-eps) (u - v_p):
// the same switch as ergun_wen_yu_beta with the factor (1 - eps) divided out
// analytically, finite for eps -> 1 (a lone particle: Wen & Yu's single-sphere
// drag) and for any eps > 0.
KOKKOS_INLINE_FUNCTION double ergun_wen_yu_drag_factor(double eps, double slip, double diameter, double gas_density,
                                                       double gas_viscosity) {
  if (eps < 0.8) {
    const double s = 1.0 - eps;
    return 150.0 * s / eps * gas_viscosity / (diameter * diameter) + 1.75 * gas_density / diameter * slip;
  }
  const double re = eps * gas_density * slip * diameter / gas_viscosity;
  const double pre = 0.75 * eps / diameter * ::pow(eps, -2.65);
  if (re <= 0.0) return pre * 24.0 * gas_viscosity / (eps * diameter);
  return pre * drag_coefficient(re) * gas_density * slip;
}

// The riser drag of eq 7.2 (ch. 7 §2.2) as a factor of the same kind as
// ergun_wen_yu_drag_factor: F_drag = V_p K (u - v_p) with
//   F_drag = 1/8 pi D_p^2 C_d rho_g |u - v_p| (u - v_p) eps^-2.7      (eq 7.2)
//   K = 3/4 C_d rho_g |u - v_p| eps^-2.7 / D_p,
// the isolated-particle C_d of eq 7.3 (Rowe & Henwood 1961; the same
// expression as eq 2.69, drag_coefficient above) at Re_p = eps rho_g
// |u - v_p| D_p / mu_g (eq 7.4), and eps^-2.7 the Richardson & Zaki (1954)
// correction for the other particles. At zero slip the limit C_d Re_p = 24
// gives K = 18 mu_g / (eps D_p^2) eps^-2.7, finite. At eps = 1 it is the
// single-particle drag, as ergun_wen_yu_drag_factor is.
KOKKOS_INLINE_FUNCTION double riser_drag_factor(double eps, double slip, double diameter, double gas_density,
                                                double gas_viscosity) {
  const double re = eps * gas_density * slip * diameter / gas_viscosity;
  const double correction = ::pow(eps, -2.7);
  if (re <= 0.0) return 18.0 * gas_viscosity / (eps * diameter * diameter) * correction;
  return 0.75 * drag_coefficient(re) * gas_density * slip / diameter * correction;
}

// Wen & Yu's (1966) minimum-fluidisation velocity of a bed of spheres of
// diameter d and density rho_p in a gas of density rho_g and viscosity mu_g
// (the correlation behind eq 2.68): Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7
// with Ar = rho_g (rho_p - rho_g) g d^3 / mu_g^2 and u_mf = Re_mf mu_g /
// (rho_g d), m/s. For 4 mm particles of 2700, 1800 and 900 kg/m^3 in air it
// gives the 1.78, 1.42 and 0.98 m/s of thesis chapters 4 and 6.
KOKKOS_INLINE_FUNCTION double wen_yu_minimum_fluidisation_velocity(double diameter, double particle_density,
                                                                   double gas_density, double gas_viscosity,
                                                                   double gravity) {
  const double ar = gas_density * (particle_density - gas_density) * gravity * diameter * diameter * diameter /
                    (gas_viscosity * gas_viscosity);
  const double re = ::sqrt(33.7 * 33.7 + 0.0408 * ar) - 33.7;
  return re * gas_viscosity / (gas_density * diameter);
}

// The minimum-fluidisation velocity that Ergun's equation (eq 2.67 as a
// pressure drop) gives for a packing of void fraction eps: the superficial
// velocity U at which the bed's pressure gradient carries its weight,
//   150 (1 - eps)^2 mu U / (eps^3 d^2) + 1.75 (1 - eps) rho_g U^2 / (eps^3 d)
//     = (1 - eps) (rho_p - rho_g) g,
// the positive root of a U^2 + b U - c = 0 (divided by 1 - eps), written
// as 2 c / (b + sqrt(b^2 + 4 a c)) so that it stays exact in the viscous
// limit. The thesis starts its beds at u_mf (ch. 4 §3): the prepared
// packing's own u_mf, beside Wen & Yu's correlation above, which assumes a
// void fraction at minimum fluidisation.
KOKKOS_INLINE_FUNCTION double ergun_minimum_fluidisation_velocity(double eps, double diameter, double particle_density,
                                                                  double gas_density, double gas_viscosity,
                                                                  double gravity) {
  const double e3 = eps * eps * eps;
  const double a = 1.75 * gas_density / (e3 * diameter);
  const double b = 150.0 * (1.0 - eps) * gas_viscosity / (e3 * diameter * diameter);
  const double c = (particle_density - gas_density) * gravity;
  return 2.0 * c / (b + ::sqrt(b * b + 4.0 * a * c));
}

}  // namespace dpm
