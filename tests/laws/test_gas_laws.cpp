// Pure gas-phase laws against hand values: the ideal-gas density (eq 3.3),
// the van Leer limiter and face value, and the momentum-exchange
// coefficients of Ergun (eq 2.67) and Wen & Yu (eqs 2.68-2.70).
#include <catch2/catch.hpp>

#include <cmath>

#include "kernels/laws/drag.hpp"
#include "kernels/laws/gas.hpp"

using namespace dpm;

TEST_CASE("ideal-gas density of air at the thesis conditions (eq 3.3)", "[gas][laws]") {
  // 101325 Pa * 0.0288 kg/mol / (8.314 J/(mol K) * 293 K) = 1.19797... kg/m^3
  const double rho = ideal_gas_density(101325.0, 28.8e-3, 293.0);
  CHECK(rho == Approx(101325.0 * 0.0288 / (8.314 * 293.0)).epsilon(1e-15));
  CHECK(rho == Approx(1.1980).epsilon(1e-4));
  // linear in p: the riser's 1.2 bar gives 1.2e5 / 101325 times more
  CHECK(ideal_gas_density(1.2e5, 28.8e-3, 293.0) / rho == Approx(1.2e5 / 101325.0).epsilon(1e-15));
  CHECK(gas_compressibility(28.8e-3, 293.0) == Approx(rho / 101325.0).epsilon(1e-15));
}

TEST_CASE("van Leer limiter and face value", "[gas][laws]") {
  CHECK(van_leer_limiter(-3.0) == 0.0);
  CHECK(van_leer_limiter(0.0) == 0.0);
  CHECK(van_leer_limiter(1.0) == 1.0);
  CHECK(van_leer_limiter(3.0) == Approx(1.5));  // (3 + 3) / 4
  CHECK(van_leer_limiter(1e12) == Approx(2.0).epsilon(1e-11));
  // a linear profile (r = 1) gives the central value, second order
  CHECK(van_leer_face_value(1.0, 2.0, 3.0) == Approx(2.5));
  // an extremum (r < 0) gives the upwind value
  CHECK(van_leer_face_value(3.0, 2.0, 3.0) == 2.0);
  // flat downwind: the upwind value, no division by zero
  CHECK(van_leer_face_value(1.0, 2.0, 2.0) == 2.0);
  // r = 3: phi_u + 1/2 * 1.5 * (phi_d - phi_u)
  CHECK(van_leer_face_value(-1.0, 2.0, 3.0) == Approx(2.0 + 0.75));
}

TEST_CASE("upwind side of a face: follows the flow, held after two reversals in a step", "[gas][laws]") {
  int side = 7, rev = 9;
  // the first iterate takes the velocity's side, whatever came before
  CHECK_FALSE(upwind_side(true, -0.2, side, rev));
  CHECK(side == 0);
  CHECK(rev == 0);
  CHECK_FALSE(upwind_side(false, -0.1, side, rev));  // no reversal
  CHECK(side == 0);
  CHECK(upwind_side(false, 1e-9, side, rev));  // first reversal: followed
  CHECK(side == 1);
  CHECK(upwind_side(false, -1e-9, side, rev));  // second: followed
  CHECK(side == 0);
  CHECK(rev == 2);
  // a third and later reversals are reported but the side is held
  CHECK(upwind_side(false, 1e-9, side, rev));
  CHECK(side == 0);
  CHECK(upwind_side(false, 0.3, side, rev));
  CHECK(side == 0);
  CHECK_FALSE(upwind_side(false, -0.3, side, rev));  // along the held side: no reversal
  // w = 0 counts as flow along +x / +y (the lower cell upwind), as before the rule existed
  CHECK_FALSE(upwind_side(true, 0.0, side, rev));
  CHECK(side == 1);
  // the next step starts free again
  CHECK_FALSE(upwind_side(true, -1.0, side, rev));
  CHECK(side == 0);
  CHECK(rev == 0);
}

TEST_CASE("Ergun momentum-exchange coefficient (eq 2.67)", "[gas][laws]") {
  const double eps = 0.4, d = 1e-3, rho = 1.2, mu = 1.8e-5, slip = 0.5;
  // 150 * 0.36 / 0.4 * 1.8e-5 / 1e-6 = 2430; 1.75 * 0.6 * 1.2 / 1e-3 * 0.5 = 630
  CHECK(ergun_beta(eps, slip, d, rho, mu) == Approx(2430.0 + 630.0).epsilon(1e-13));
  CHECK(ergun_beta(eps, 0.0, d, rho, mu) == Approx(2430.0).epsilon(1e-13));
  // with U = eps u, beta u / eps is Ergun's pressure drop per length:
  // 150 (1-e)^2/e^3 mu U/d^2 + 1.75 (1-e)/e^3 rho U^2/d
  const double U = eps * slip;
  const double ergun_dp =
      150.0 * 0.36 / (eps * eps * eps) * mu * U / (d * d) + 1.75 * 0.6 / (eps * eps * eps) * rho * U * U / d;
  CHECK(ergun_beta(eps, slip, d, rho, mu) * slip / eps == Approx(ergun_dp).epsilon(1e-13));
}

TEST_CASE("Wen-Yu momentum-exchange coefficient (eqs 2.68-2.70)", "[gas][laws]") {
  const double eps = 0.9, d = 1e-3, rho = 1.2, mu = 1.8e-5;
  // Re = 0.9 * 1.2 * 1.0 * 1e-3 / 1.8e-5 = 60; C_d = 24/60 (1 + 0.15 * 60^0.687)
  const double re = 60.0, cd = 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687));
  CHECK(drag_coefficient(re) == Approx(cd).epsilon(1e-14));
  CHECK(drag_coefficient(2000.0) == 0.44);
  const double beta = 0.75 * cd * eps * (1.0 - eps) / d * rho * 1.0 * std::pow(eps, -2.65);
  CHECK(wen_yu_beta(eps, 1.0, d, rho, mu) == Approx(beta).epsilon(1e-13));
  // zero slip: the Stokes limit C_d = 24 / Re, finite
  const double stokes = 0.75 * eps * (1.0 - eps) / d * std::pow(eps, -2.65) * 24.0 * mu / (eps * d);
  CHECK(wen_yu_beta(eps, 0.0, d, rho, mu) == Approx(stokes).epsilon(1e-13));
  // small slip: the Stokes value times the Schiller-Naumann factor (1 + 0.15 Re^0.687)
  const double re_small = eps * rho * 1e-9 * d / mu;
  CHECK(wen_yu_beta(eps, 1e-9, d, rho, mu) == Approx(stokes * (1.0 + 0.15 * std::pow(re_small, 0.687))).epsilon(1e-12));
  // the switch at eps = 0.8
  CHECK(ergun_wen_yu_beta(0.79, 1.0, d, rho, mu) == ergun_beta(0.79, 1.0, d, rho, mu));
  CHECK(ergun_wen_yu_beta(0.8, 1.0, d, rho, mu) == wen_yu_beta(0.8, 1.0, d, rho, mu));
}
