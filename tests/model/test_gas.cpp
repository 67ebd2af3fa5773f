// The gas-phase solver (core/gas/gas_solver.hpp, thesis ch. 3) against analytic
// solutions: plane Poiseuille flow, Brinkman flow between free-slip and
// no-slip walls, a fixed packed bed against Ergun, hydrostatics; then the
// global mass balance of a transient with a switched jet, continuous
// outflow, the linear-solver options, the coupling interface at the grid
// nodes, and the failure modes (exit code 3 in a run).
//
// Every reference value is computed here from the analytic solution, never
// taken from the solver. With DPM_TEST_REPORT set, the measured errors are
// printed.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/gas/gas_solver.hpp"
#include "kernels/laws/drag.hpp"
#include "kernels/laws/gas.hpp"

using namespace dpm;

namespace {

void report(const char* what, double value, double limit) {
  if (std::getenv("DPM_TEST_REPORT")) std::printf("  %-60s %.3e (limit %.1e)\n", what, value, limit);
}

GasSpec base_spec(int nx, int ny) {
  GasSpec s;
  s.enabled = true;
  s.nx = nx;
  s.ny = ny;
  return s;
}

GasBoundarySpec segment(GasSide side, CellFlag kind, double lo, double hi) {
  GasBoundarySpec b;
  b.side = side;
  b.kind = kind;
  b.lo = lo;
  b.hi = hi;
  b.pressure = 101325.0;
  return b;
}

GasBoundarySpec influx(GasSide side, double lo, double hi, double velocity, double eps = 0.4) {
  GasBoundarySpec b = segment(side, CellFlag::Influx, lo, hi);
  b.velocity = velocity;
  b.void_fraction = eps;
  return b;
}

double rho_air(double p) { return ideal_gas_density(p, 28.8e-3, 293.0); }

}  // namespace

TEST_CASE("plane Poiseuille flow between no-slip walls, 20 cells across", "[gas]") {
  // A vertical channel of width W between no-slip walls, driven by the
  // pressure difference of two pressure boundaries (bottom, top), no
  // gravity, eps = 1. Fully developed: v(x) = G / (2 mu) x (W - x) with
  // G = -dp/dy, centre-line velocity G W^2 / (8 mu).
  const int nx = 20, ny = 4;
  const double W = 0.02, L = 0.02, mu = 1.8e-5, vmax = 0.1;
  const double G = 8.0 * mu * vmax / (W * W);
  GasSpec s = base_spec(nx, ny);
  s.tolerance = 1e-10;
  s.boundaries = {segment(GasSide::Left, CellFlag::NoSlip, 0, L), segment(GasSide::Right, CellFlag::NoSlip, 0, L),
                  segment(GasSide::Bottom, CellFlag::Pressure, 0, W), segment(GasSide::Top, CellFlag::Pressure, 0, W)};
  // the ghost centres are (ny + 1) dy apart
  s.boundaries[2].pressure = 101325.0 + G * (ny + 1) * (L / ny);
  GasSolver gas(s, W, L, 0.01, 0.0);
  // slowest mode decays as exp(-pi^2 nu t / W^2), nu t / W^2 = 1.5 after 40 s
  for (int n = 0; n < 4000; ++n) gas.step();
  double profile = 0.0, asym = 0.0;
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) {
      const double x = (i - 0.5) * W / nx;
      const double exact = G / (2.0 * mu) * x * (W - x);
      profile = std::max(profile, std::fabs(gas.v(i, j) - exact) / vmax);
      asym = std::max(asym, std::fabs(gas.v(i, j) - gas.v(nx + 1 - i, j)) / vmax);
    }
  // the centre line x = W/2 lies between columns 10 and 11
  double centre = 0.0;
  for (int j = 0; j <= ny; ++j)
    centre = std::max(centre, std::fabs(0.5 * (gas.v(nx / 2, j) + gas.v(nx / 2 + 1, j)) / vmax - 1.0));
  double cross = 0.0;
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) cross = std::max(cross, std::fabs(gas.u(i, j)) / vmax);
  report("Poiseuille: largest profile error / v_max", profile, 0.01);
  report("Poiseuille: centre-line velocity error", centre, 0.01);
  CHECK(profile < 0.01);
  CHECK(centre < 0.01);
  CHECK(asym < 1e-9);
  CHECK(cross < 1e-9);
  // no-slip: the wall value (mean of ghost and first column) is zero
  for (int j = 1; j <= ny; ++j) CHECK(std::fabs(gas.v(0, j) + gas.v(1, j)) < 1e-15);
}

TEST_CASE("plane Poiseuille flow along x: pressure cells on the left and right sides", "[gas]") {
  // the same channel turned by 90 degrees: no-slip floor and ceiling, the
  // pressure difference between the left and the right ghost columns
  const int nx = 4, ny = 20;
  const double W = 0.02, L = 0.02, mu = 1.8e-5, umax = 0.1;
  const double G = 8.0 * mu * umax / (W * W);
  GasSpec s = base_spec(nx, ny);
  s.tolerance = 1e-10;
  s.boundaries = {segment(GasSide::Bottom, CellFlag::NoSlip, 0, L), segment(GasSide::Top, CellFlag::NoSlip, 0, L),
                  segment(GasSide::Left, CellFlag::Pressure, 0, W), segment(GasSide::Right, CellFlag::Pressure, 0, W)};
  s.boundaries[2].pressure = 101325.0 + G * (nx + 1) * (L / nx);
  GasSolver gas(s, L, W, 0.01, 0.0);
  for (int n = 0; n < 4000; ++n) gas.step();
  double profile = 0.0, cross = 0.0;
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double y = (j - 0.5) * W / ny;
      profile = std::max(profile, std::fabs(gas.u(i, j) - G / (2.0 * mu) * y * (W - y)) / umax);
    }
  for (int j = 0; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) cross = std::max(cross, std::fabs(gas.v(i, j)) / umax);
  report("Poiseuille along x: largest profile error / u_max", profile, 0.01);
  CHECK(profile < 0.01);
  CHECK(cross < 1e-9);
  CHECK(0.5 * (gas.u(2, ny / 2) + gas.u(2, ny / 2 + 1)) == Approx(umax).epsilon(0.01));
}

TEST_CASE("free slip vs no slip side walls: Brinkman flow with implicit exchange and a source", "[gas]") {
  // mu v'' - beta v + G = 0 between walls at x = 0 and W, driven by the
  // explicit momentum source G (gravity off, equal pressures at both ends).
  // Free slip: plug flow v = G / beta, no wall shear. No slip:
  // v = G/beta (1 - cosh((x - W/2)/delta) / cosh(W/(2 delta))), delta = sqrt(mu / beta),
  // wall shear stress G delta tanh(W / (2 delta)).
  const int nx = 20, ny = 4;
  const double W = 0.02, L = 0.02, mu = 1.8e-5, delta = W / 4, beta = mu / (delta * delta);
  const double plug = 0.1, G = plug * beta;
  for (CellFlag wall : {CellFlag::FreeSlip, CellFlag::NoSlip}) {
    GasSpec s = base_spec(nx, ny);
    s.tolerance = 1e-10;
    s.boundaries = {segment(GasSide::Left, wall, 0, L), segment(GasSide::Right, wall, 0, L),
                    segment(GasSide::Bottom, CellFlag::Pressure, 0, W),
                    segment(GasSide::Top, CellFlag::Pressure, 0, W)};
    GasSolver gas(s, W, L, 0.01, 0.0);
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) {
        gas.exchange_coefficient(i, j) = beta;
        gas.source_y(i, j) = G;
      }
    for (int n = 0; n < 3000; ++n) gas.step();  // relaxation times rho/beta = 0.42 s, delta^2/nu = 1.7 s
    const double dx = W / nx;
    // wall velocity: the mean of the first column and its ghost; shear: mu dv/dx at the wall
    const double wall_v = 0.5 * (gas.v(0, 2) + gas.v(1, 2));
    const double shear = mu * (gas.v(1, 2) - gas.v(0, 2)) / dx;
    double integral = 0.0;
    for (int i = 1; i <= nx; ++i) integral += gas.v(i, 2) * dx;
    if (wall == CellFlag::FreeSlip) {
      double flat = 0.0;
      for (int j = 1; j <= ny; ++j)
        for (int i = 1; i <= nx; ++i) flat = std::max(flat, std::fabs(gas.v(i, j) / plug - 1.0));
      report("free slip: largest |v / (G/beta) - 1|", flat, 1e-6);
      CHECK(flat < 1e-6);
      CHECK(wall_v == Approx(plug).epsilon(1e-6));
      CHECK(std::fabs(shear) < 1e-12);
    } else {
      double profile = 0.0;
      for (int j = 1; j <= ny; ++j)
        for (int i = 1; i <= nx; ++i) {
          const double xi = (i - 0.5) * dx - 0.5 * W;
          const double exact = plug * (1.0 - std::cosh(xi / delta) / std::cosh(0.5 * W / delta));
          profile = std::max(profile, std::fabs(gas.v(i, j) - exact) / plug);
        }
      const double shear_exact = G * delta * std::tanh(0.5 * W / delta);
      report("no slip: largest profile error / (G/beta)", profile, 0.01);
      report("no slip: relative wall-shear error", std::fabs(shear / shear_exact - 1.0), 0.01);
      CHECK(profile < 0.01);
      CHECK(std::fabs(wall_v) < 1e-15);
      CHECK(shear == Approx(shear_exact).epsilon(0.01));
      // steady force balance of the channel: walls + exchange = source
      CHECK(2.0 * shear + beta * integral == Approx(G * W).epsilon(1e-7));
    }
  }
}

TEST_CASE("fixed packed bed eps = 0.4 with the Ergun exchange coefficient", "[gas]") {
  // Gas enters through the bottom at superficial velocity U0 into a bed of
  // fixed 1 mm particles (eps = 0.4 everywhere, beta by eq 2.67 from the
  // local interstitial velocity, updated every step), free-slip side walls,
  // atmosphere at the top. The frictional pressure gradient -dp/dy - rho g
  // must equal Ergun's 150 (1-e)^2/e^3 mu U/d^2 + 1.75 (1-e)/e^3 rho U^2/d
  // with the local superficial velocity U = (mass flux) / rho.
  const int nx = 4, ny = 40;
  const double W = 0.01, H = 0.1, eps = 0.4, d = 1e-3, mu = 1.8e-5, U0 = 0.3, g = 9.81;
  GasSpec s = base_spec(nx, ny);
  s.tolerance = 1e-12;  // a steady state to this relative mass residual per cell and step
  s.boundaries = {segment(GasSide::Left, CellFlag::FreeSlip, 0, H), segment(GasSide::Right, CellFlag::FreeSlip, 0, H),
                  influx(GasSide::Bottom, 0, W, U0, eps), segment(GasSide::Top, CellFlag::Pressure, 0, W)};
  GasSolver gas(s, W, H, 1e-4, g);
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) gas.void_fraction(i, j) = eps;
  gas.initialize();
  auto set_beta = [&] {
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) {
        const double slip = std::hypot(gas.u_centre(i, j), gas.v_centre(i, j));
        gas.exchange_coefficient(i, j) = ergun_beta(eps, slip, d, gas.density(i, j), mu);
      }
  };
  for (int n = 0; n < 400; ++n) {
    set_beta();
    gas.step();
  }
  const double inflow = gas.last_step().inflow;  // kg/(m s), through the bottom
  // the inflowing gas has the density of the cell it enters (docs/scenes.md)
  double expected_inflow = 0.0;
  for (int i = 1; i <= nx; ++i) expected_inflow += gas.density(i, 1) * U0 * (W / nx);
  CHECK(inflow == Approx(expected_inflow).epsilon(1e-12));
  const double flux = inflow / W;  // kg/(m^2 s)
  auto ergun = [&](double rho, double U) {
    const double e3 = eps * eps * eps;
    return 150.0 * (1 - eps) * (1 - eps) / e3 * mu * U / (d * d) + 1.75 * (1 - eps) / e3 * rho * U * U / d;
  };
  double local = 0.0;
  for (int j = 1; j < ny; ++j) {
    const double rho_f = 0.5 * (gas.density(2, j) + gas.density(2, j + 1));
    const double friction = -gas.dpdy(2, j) - rho_f * g;
    local = std::max(local, std::fabs(friction / ergun(rho_f, flux / rho_f) - 1.0));
  }
  // the whole bed: pressure drop per length between the first and last cell
  double rho_mean = 0.0, U_mean = 0.0;
  for (int j = 1; j < ny; ++j) {
    const double rho_f = 0.5 * (gas.density(2, j) + gas.density(2, j + 1));
    rho_mean += rho_f / (ny - 1);
    U_mean += flux / rho_f / (ny - 1);
  }
  const double drop = (gas.pressure(2, 1) - gas.pressure(2, ny)) / ((ny - 1) * H / ny) - rho_mean * g;
  const double whole = std::fabs(drop / ergun(rho_mean, U_mean) - 1.0);
  report("packed bed: largest local error of dp/dy vs Ergun", local, 5e-3);
  report("packed bed: error of the bed's pressure drop per length", whole, 5e-3);
  CHECK(local < 5e-3);
  CHECK(whole < 5e-3);
  // steady mass flux through every face: eps rho_upwind v = rho_in U0 (the upwind cell is the one below)
  for (int j = 1; j < ny; ++j) CHECK(eps * gas.density(2, j) * gas.v(2, j) == Approx(flux).epsilon(1e-9));
}

TEST_CASE("void fraction from the particle side: a layered bed and gas displaced by a filling bed", "[gas]") {
  const int nx = 4, ny = 40;
  const double W = 0.01, H = 0.1, d = 1e-3, mu = 1.8e-5, g = 9.81;
  SECTION("a packed layer eps = 0.4 under free space: the superficial velocity is continuous") {
    const double U0 = 0.3;
    GasSpec s = base_spec(nx, ny);
    s.tolerance = 1e-12;
    s.boundaries = {segment(GasSide::Left, CellFlag::FreeSlip, 0, H), segment(GasSide::Right, CellFlag::FreeSlip, 0, H),
                    influx(GasSide::Bottom, 0, W, U0), segment(GasSide::Top, CellFlag::Pressure, 0, W)};
    GasSolver gas(s, W, H, 1e-4, g);
    for (int j = 1; j <= ny / 2; ++j)
      for (int i = 1; i <= nx; ++i) gas.void_fraction(i, j) = 0.4;
    gas.initialize();
    for (int n = 0; n < 400; ++n) {
      for (int j = 1; j <= ny / 2; ++j)
        for (int i = 1; i <= nx; ++i)
          gas.exchange_coefficient(i, j) = ergun_beta(0.4, std::fabs(gas.v_centre(i, j)), d, gas.density(i, j), mu);
      gas.step();
    }
    const double flux = gas.last_step().inflow / W;
    // eps rho v is the same mass flux on every face; v jumps by 1/0.4 at the layer's top
    for (int j = 1; j < ny; ++j)
      CHECK(gas.void_fraction_at(2, j) * gas.density(2, j) * gas.v(2, j) == Approx(flux).epsilon(1e-9));
    CHECK(gas.v(2, ny / 2 + 4) / gas.v(2, ny / 2 - 4) == Approx(0.4).epsilon(1e-3));
    // frictional gradient in the layer (Ergun), none above it (hydrostatic only)
    const double e3 = 0.064, U = flux / gas.density(2, 5);
    const double ergun = 150.0 * 0.36 / e3 * mu * U / (d * d) + 1.75 * 0.6 / e3 * gas.density(2, 5) * U * U / d;
    const double rho_f = 0.5 * (gas.density(2, 5) + gas.density(2, 6));
    CHECK(-gas.dpdy(2, 5) - rho_f * g == Approx(ergun).epsilon(1e-3));
    const double rho_t = 0.5 * (gas.density(2, 35) + gas.density(2, 36));
    CHECK(std::fabs(-gas.dpdy(2, 35) - rho_t * g) < 1e-3 * ergun);
  }
  SECTION("eps falling in time in the lower half pushes the gas out through the top") {
    // eps of rows 1..20 falls from 1 to 0.6 in 400 steps (particles filling
    // the lower half): the displaced volume leaves through the top at the
    // superficial velocity (-d eps/dt) * H/2 above the filling layer
    GasSpec s = base_spec(nx, ny);
    s.boundaries = {segment(GasSide::Left, CellFlag::FreeSlip, 0, H), segment(GasSide::Right, CellFlag::FreeSlip, 0, H),
                    segment(GasSide::Top, CellFlag::Pressure, 0, W)};
    const double dt = 1e-4, rate = 0.4 / (400 * dt);  // 1/s
    GasSolver gas(s, W, H, dt, g);
    const double m0 = gas.gas_mass();
    double out = 0.0;
    for (int n = 1; n <= 400; ++n) {
      for (int j = 1; j <= ny / 2; ++j)
        for (int i = 1; i <= nx; ++i) gas.void_fraction(i, j) = 1.0 - rate * n * dt;
      gas.step();
      out += (gas.last_step().outflow - gas.last_step().inflow) * dt;
      // once the pressure wave of the sudden start has died out (backward
      // Euler damps it within ~100 steps here)
      if (n > 150) CHECK(gas.v(2, 30) == Approx(rate * 0.5 * H).epsilon(1e-4));
    }
    CHECK(m0 - gas.gas_mass() == Approx(out).epsilon(1e-6));
    // 0.4 of the lower half's volume has left, at the density of the gas
    CHECK(out == Approx(0.4 * 0.5 * H * W * rho_air(101325.0)).epsilon(1e-3));
  }
}

TEST_CASE("hydrostatics: dp/dy = -rho_g g at rest", "[gas]") {
  // A column of air starting at uniform pressure must settle into
  // hydrostatic balance. Free-slip side walls keep the settling flow 1-D (an
  // isothermal gas column is neutrally stratified: a circulation started by
  // no-slip walls would decay only viscously, over minutes).
  const int nx = 6, ny = 30;
  const double W = 0.03, H = 0.3, g = 9.81;
  for (bool open_top : {false, true}) {
    GasSpec s = base_spec(nx, ny);
    s.tolerance = 1e-12;
    s.boundaries = {segment(GasSide::Top, open_top ? CellFlag::Pressure : CellFlag::NoSlip, 0, W),
                    segment(GasSide::Left, CellFlag::FreeSlip, 0, H),
                    segment(GasSide::Right, CellFlag::FreeSlip, 0, H)};
    GasSolver gas(s, W, H, 1e-4, g);
    // start from a uniform pressure: the column must settle into hydrostatic balance
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) gas.set_pressure(i, j, 101325.0);
    const double m0 = gas.gas_mass();
    for (int n = 0; n < 3000; ++n) gas.step();
    double worst = 0.0, speed = 0.0;
    for (int j = 1; j < ny; ++j)
      for (int i = 1; i <= nx; ++i) {
        const double rho_f = 0.5 * (gas.density(i, j) + gas.density(i, j + 1));
        worst = std::max(worst, std::fabs(gas.dpdy(i, j) / (-rho_f * g) - 1.0));
        speed = std::max(speed, std::fabs(gas.v(i, j)));
      }
    report(
        open_top ? "hydrostatics (open top): |dp/dy / (-rho g) - 1|" : "hydrostatics (closed): |dp/dy / (-rho g) - 1|",
        worst, 1e-6);
    CHECK(worst < 1e-6);
    CHECK(speed < 1e-8);
    // rho g = 11.75 Pa/m for air
    CHECK(-gas.dpdy(3, ny / 2) == Approx(rho_air(101325.0) * g).epsilon(1e-4));
    if (open_top) {
      // the pressure cells above the top hold the reference pressure
      CHECK(gas.pressure(3, ny + 1) == 101325.0);
      CHECK(gas.pressure(3, ny) - gas.pressure(3, ny + 1) == Approx(rho_air(101325.0) * g * H / ny).epsilon(1e-6));
    } else {
      CHECK(gas.gas_mass() == Approx(m0).epsilon(1e-9));  // closed: mass kept to the solver tolerance
    }
    // the coupling interface: the pressure gradient at a node
    CHECK(gas.node_dpdy(3, ny / 2) == Approx(gas.dpdy(3, ny / 2)).epsilon(1e-6));
    CHECK(std::fabs(gas.node_dpdx(3, ny / 2)) < 1e-6 * rho_air(101325.0) * g);
  }
}

namespace {

// 20 x 30 cells of 5 mm: background influx over the bottom, a 15 mm jet in
// the middle switched on at 0.02 s and off at 0.06 s, atmosphere at the top.
GasSpec jet_spec() {
  GasSpec s = base_spec(20, 30);
  const double W = 0.1;
  GasBoundarySpec jet = influx(GasSide::Bottom, 0.04, 0.055, 2.5);
  jet.from = 0.02;
  jet.until = 0.06;
  jet.inactive_velocity = 0.3;
  s.boundaries = {influx(GasSide::Bottom, 0.0, 0.04, 0.3), jet, influx(GasSide::Bottom, 0.055, W, 0.3),
                  segment(GasSide::Top, CellFlag::Pressure, 0, W)};
  return s;
}

}  // namespace

TEST_CASE("global mass balance over 1000 steps of a transient with a jet, and the jet's timing", "[gas]") {
  for (GasConvection scheme : {GasConvection::Upwind, GasConvection::VanLeer}) {
    GasSpec s = jet_spec();
    s.convection = scheme;
    const double W = 0.1, H = 0.15, dt = 1e-4;
    GasSolver gas(s, W, H, dt, 9.81);
    const double m0 = gas.gas_mass();
    double in = 0.0, out = 0.0, bound = 0.0;
    long on_steps = 0;
    for (int n = 0; n < 1000; ++n) {
      const double t = n * dt;
      const bool on = t >= 0.02 - 1e-12 && t < 0.06 - 1e-12;
      gas.step();
      in += gas.last_step().inflow * dt;
      out += gas.last_step().outflow * dt;
      bound += s.tolerance * gas.gas_mass();  // sum over cells of tol * (eps rho V)
      // the three jet cells (x in [0.04, 0.055]) carry 2.5 m/s while on, 0.3 m/s otherwise
      const double jet_u = (on ? 2.5 : 0.3) / 0.4;
      for (int i = 9; i <= 11; ++i) CHECK(gas.v(i, 0) == jet_u);
      CHECK(gas.v(8, 0) == 0.3 / 0.4);
      CHECK(gas.v(12, 0) == 0.3 / 0.4);
      // net mass flow of this step from the fields: through the bottom rho of
      // the cell entered times the superficial velocity, through the top the
      // upwind eps rho times v (gas may enter there too)
      double net = 0.0;
      for (int i = 1; i <= 20; ++i) {
        net += gas.density(i, 1) * 0.4 * gas.v(i, 0) * 0.005;
        const double vt = gas.v(i, 30);
        net -= (vt >= 0 ? gas.density(i, 30) * gas.void_fraction_at(i, 30)
                        : gas.density(i, 31) * gas.void_fraction_at(i, 31)) *
               vt * 0.005;
      }
      CHECK(gas.last_step().inflow - gas.last_step().outflow == Approx(net).margin(1e-12 * gas.last_step().inflow));
      on_steps += on;
    }
    CHECK(on_steps == 400);
    CHECK(gas.time() == Approx(0.1).epsilon(1e-12));
    const double imbalance = gas.gas_mass() - m0 - (in - out);
    report(scheme == GasConvection::Upwind ? "mass balance, upwind: |imbalance| / bound"
                                           : "mass balance, van Leer: |imbalance| / bound",
           std::fabs(imbalance) / bound, 1.0);
    CHECK(std::fabs(imbalance) <= bound);
    // a real transient: the jet has moved gas through the domain
    CHECK(out > 0.5 * in);
    CHECK(gas.totals().inflow_mass == Approx(in).epsilon(1e-12));
  }
}

namespace {

// Inviscid uniform upward flow V (influx at the bottom with eps = 1, free-slip
// side walls, atmosphere on top, no gravity) carrying a small divergence-free
// perturbation u = d psi/dy, v' = -d psi/dx, psi = A sin(pi x/W) sin^2(pi (y - y0)/L)
// on [y0, y0 + L]. Linearised, it is advected unchanged: after time t the
// exact u is the initial one shifted up by V t. Returns the rms error of u
// (relative to the rms of the exact u) after the pattern has moved by `shift`.
double advection_error(GasConvection scheme, int ny) {
  const int nx = 8;
  const double W = 0.02, H = 0.1, V = 1.0, A = 1e-5, y0 = 0.01, L = 0.04, shift = 0.03;
  GasSpec s = base_spec(nx, ny);
  s.viscosity = 0.0;
  s.tolerance = 1e-12;
  s.convection = scheme;
  s.boundaries = {segment(GasSide::Left, CellFlag::FreeSlip, 0, H), segment(GasSide::Right, CellFlag::FreeSlip, 0, H),
                  influx(GasSide::Bottom, 0, W, V, 1.0), segment(GasSide::Top, CellFlag::Pressure, 0, W)};
  const double dx = W / nx, dy = H / ny;
  const double dt = 0.1 * dy / V;  // Courant number 0.1
  GasSolver gas(s, W, H, dt, 0.0);
  auto psi = [&](double x, double y) {
    if (y <= y0 || y >= y0 + L) return 0.0;
    const double sy = std::sin(M_PI * (y - y0) / L);
    return A * std::sin(M_PI * x / W) * sy * sy;
  };
  // discretely divergence-free: face velocities from node values of psi
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i < nx; ++i) gas.set_u(i, j, (psi(i * dx, j * dy) - psi(i * dx, (j - 1) * dy)) / dy);
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i <= nx; ++i) gas.set_v(i, j, V - (psi(i * dx, j * dy) - psi((i - 1) * dx, j * dy)) / dx);
  const int steps = static_cast<int>(std::lround(shift / (V * dt)));
  for (int n = 0; n < steps; ++n) gas.step();
  double err = 0.0, norm = 0.0;
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i < nx; ++i) {
      const double exact = (psi(i * dx, j * dy - shift) - psi(i * dx, (j - 1) * dy - shift)) / dy;
      err += (gas.u(i, j) - exact) * (gas.u(i, j) - exact);
      norm += exact * exact;
    }
  return std::sqrt(err / norm);
}

}  // namespace

TEST_CASE("convection: upwind converges at first order, van Leer with a fraction of its error", "[gas]") {
  const double up128 = advection_error(GasConvection::Upwind, 128), up256 = advection_error(GasConvection::Upwind, 256);
  const double vl128 = advection_error(GasConvection::VanLeer, 128),
               vl256 = advection_error(GasConvection::VanLeer, 256);
  report("advection, upwind, 128 cells: rms error of u", up128, 1.0);
  report("advection, upwind, error ratio 128 / 256 cells (first order: 2)", up128 / up256, 2.0);
  report("advection, van Leer, 128 cells: rms error of u", vl128, 0.35 * up128);
  report("advection, van Leer, error ratio 128 / 256 cells", vl128 / vl256, 2.0);
  // upwind's numerical diffusion V dy/2 (1 - Courant) smears the pattern visibly, and halves with dy
  CHECK(up128 > 0.05);
  CHECK(up128 / up256 > 1.6);
  CHECK(up128 / up256 < 2.4);
  // van Leer: a fraction of upwind's error on both grids. It converges at
  // first order too here: the explicit (forward Euler) step is first order
  // in time at a fixed Courant number, and the limiter clips the extrema.
  CHECK(vl128 < 0.35 * up128);
  CHECK(vl256 < 0.35 * up256);
  CHECK(vl128 / vl256 > 1.6);
}

TEST_CASE("the direct and the iterative linear solver give the same flow", "[gas]") {
  GasSpec a = jet_spec(), b = jet_spec();
  a.tolerance = b.tolerance = 1e-10;
  a.linear_solver = GasLinearSolver::Iterative;
  b.linear_solver = GasLinearSolver::Direct;
  GasSolver ga(a, 0.1, 0.15, 1e-4, 9.81), gb(b, 0.1, 0.15, 1e-4, 9.81);
  for (int n = 0; n < 300; ++n) {
    ga.step();
    gb.step();
  }
  double du = 0.0, vmax = 0.0;
  for (int j = 1; j <= 30; ++j)
    for (int i = 1; i <= 20; ++i) {
      du = std::max(du, std::fabs(ga.v(i, j) - gb.v(i, j)));
      vmax = std::max(vmax, std::fabs(ga.v(i, j)));
    }
  CHECK(vmax > 1.0);
  CHECK(du < 1e-6 * vmax);
}

TEST_CASE("continuous outflow cells on a side: horizontal plug flow", "[gas]") {
  // influx through the left side, continuous outflow through the right one
  const int nx = 20, ny = 4;
  const double W = 0.1, H = 0.02, U0 = 0.5;
  GasSpec s = base_spec(nx, ny);
  s.boundaries = {segment(GasSide::Bottom, CellFlag::FreeSlip, 0, W), segment(GasSide::Top, CellFlag::FreeSlip, 0, W),
                  influx(GasSide::Left, 0, H, U0, 1.0), segment(GasSide::Right, CellFlag::Outflow, 0, H)};
  GasSolver gas(s, W, H, 1e-4, 0.0);
  for (int n = 0; n < 300; ++n) gas.step();
  CHECK(gas.last_step().outflow == Approx(gas.last_step().inflow).epsilon(1e-6));
  for (int i = 0; i <= nx; ++i) CHECK(gas.u(i, 2) == Approx(U0).epsilon(1e-5));
  CHECK(gas.u(nx, 2) == gas.u(nx - 1, 2));
}

TEST_CASE("continuous outflow cells: plug flow through a channel", "[gas]") {
  // influx at the bottom, continuous outflow at the top (table 3.1 flag 6),
  // free-slip side walls, no gravity: a uniform plug whose mass flux leaves
  // through the top; the BiCGSTAB path of the non-symmetric matrix
  const int nx = 4, ny = 20;
  const double W = 0.02, H = 0.1, U0 = 0.5;
  for (GasLinearSolver ls : {GasLinearSolver::Iterative, GasLinearSolver::Direct}) {
    GasSpec s = base_spec(nx, ny);
    s.linear_solver = ls;
    s.boundaries = {segment(GasSide::Left, CellFlag::FreeSlip, 0, H), segment(GasSide::Right, CellFlag::FreeSlip, 0, H),
                    influx(GasSide::Bottom, 0, W, U0, 1.0), segment(GasSide::Top, CellFlag::Outflow, 0, W)};
    GasSolver gas(s, W, H, 1e-4, 0.0);
    CHECK(gas.flag(2, ny + 1) == CellFlag::Outflow);
    for (int n = 0; n < 300; ++n) gas.step();
    CHECK(gas.last_step().outflow == Approx(gas.last_step().inflow).epsilon(1e-6));
    for (int j = 0; j <= ny; ++j) CHECK(gas.v(2, j) == Approx(U0).epsilon(1e-5));
    CHECK(gas.v(2, ny) == gas.v(2, ny - 1));  // zero gradient at the outlet
    CHECK(gas.last_step().iterations <= 3);
  }
}

TEST_CASE("cell flags of the ghost layer (table 3.1)", "[gas]") {
  GasSpec s = jet_spec();
  s.boundaries.push_back(segment(GasSide::Left, CellFlag::FreeSlip, 0.0, 0.05));
  GasSolver gas(s, 0.1, 0.15, 1e-4, 9.81);
  CHECK(gas.flag(0, 0) == CellFlag::Corner);
  CHECK(gas.flag(21, 31) == CellFlag::Corner);
  CHECK(gas.flag(5, 5) == CellFlag::Interior);
  CHECK(gas.flag(5, 0) == CellFlag::Influx);
  CHECK(gas.flag(5, 31) == CellFlag::Pressure);
  CHECK(gas.flag(0, 10) == CellFlag::FreeSlip);  // y in [0, 0.05]: rows 1..10
  CHECK(gas.flag(0, 11) == CellFlag::NoSlip);    // not covered: a no-slip wall
  CHECK(gas.flag(21, 5) == CellFlag::NoSlip);
  CHECK(static_cast<int>(CellFlag::Outflow) == 6);  // the thesis' numbers
  // influx cells carry the segment's void fraction (0.4, the distributor plate)
  CHECK(gas.void_fraction_at(5, 0) == 0.4);
  CHECK(gas.void_fraction_at(5, 31) == 1.0);
}

TEST_CASE("gas failure modes: no convergence, Courant number, viscous limit", "[gas]") {
  SECTION("pressure correction without convergence") {
    GasSpec s = jet_spec();
    s.max_iterations = 1;
    s.tolerance = 1e-14;
    s.linear_tolerance = 1e-2;
    GasSolver gas(s, 0.1, 0.15, 1e-4, 9.81);
    try {
      for (int n = 0; n < 10; ++n) gas.step();
      FAIL("no NumericalError");
    } catch (const NumericalError& e) {
      const std::string m = e.what();
      CHECK(m.find("did not converge in 1 iterations (gas.max_iterations)") != std::string::npos);
      CHECK(m.find("gas.tolerance") != std::string::npos);
      // still falling after its one correction: more iterations are the advice
      CHECK(m.find("raise gas.max_iterations") != std::string::npos);
      CHECK(m.find("stopped falling") == std::string::npos);
    }
  }
  SECTION("pressure correction stalled at round-off") {
    // a tolerance below round-off (the scene key does not allow it; set
    // here directly): the residual falls to round-off within a few
    // corrections and then only fluctuates, which more iterations cannot cure
    GasSpec s = jet_spec();
    s.max_iterations = 40;
    s.tolerance = 1e-300;
    GasSolver gas(s, 0.1, 0.15, 1e-4, 9.81);
    try {
      gas.step();
      FAIL("no NumericalError");
    } catch (const NumericalError& e) {
      const std::string m = e.what();
      INFO(m);
      CHECK(m.find("did not converge in 40 iterations (gas.max_iterations)") != std::string::npos);
      CHECK(m.find("the residual has stopped falling") != std::string::npos);
      CHECK(m.find("more iterations will not help") != std::string::npos);
      CHECK(m.find("raise gas.max_iterations") == std::string::npos);
    }
  }
  SECTION("linear solver without convergence") {
    GasSpec s = jet_spec();
    s.linear_solver = GasLinearSolver::Iterative;
    s.linear_max_iterations = 1;
    s.linear_tolerance = 1e-12;
    GasSolver gas(s, 0.1, 0.15, 1e-4, 9.81);
    CHECK_THROWS_WITH(gas.step(), Catch::Contains("gas.linear_max_iterations = 1"));
  }
  SECTION("Courant number above 1") {
    GasSpec s = jet_spec();
    s.boundaries[1].velocity = 40.0;  // 100 m/s through 5 mm cells at dt = 1e-4
    s.boundaries[1].from = 0.0;
    GasSolver gas(s, 0.1, 0.15, 1e-4, 9.81);
    CHECK_THROWS_WITH(gas.step(), Catch::Contains("Courant number"));
  }
  SECTION("time step beyond the explicit viscous limit") {
    GasSpec s = jet_spec();
    const double limit = gas_viscous_dt_limit(s, 0.1, 0.15);
    CHECK(limit == Approx(1.0 / (1.8e-5 / rho_air(101325.0) * 4.0 / (0.005 * 0.005))).epsilon(1e-12));
    CHECK_THROWS_AS(GasSolver(s, 0.1, 0.15, 1.01 * limit, 9.81), std::invalid_argument);
  }
}

TEST_CASE("coupling interface: node values for the area-weighted interpolation", "[gas]") {
  // a uniform upward flow through free-slip walls: node velocities equal the
  // face velocities, and eps at the nodes is the mean of the four cells
  GasSpec s = base_spec(4, 10);
  s.boundaries = {segment(GasSide::Left, CellFlag::FreeSlip, 0, 0.05),
                  segment(GasSide::Right, CellFlag::FreeSlip, 0, 0.05), influx(GasSide::Bottom, 0, 0.02, 0.2, 1.0),
                  segment(GasSide::Top, CellFlag::Pressure, 0, 0.02)};
  GasSolver gas(s, 0.02, 0.05, 1e-4, 0.0);
  for (int n = 0; n < 50; ++n) gas.step();
  CHECK(std::fabs(gas.node_u(1, 1)) < 1e-12);
  CHECK(gas.node_v(1, 1) == 0.5 * (gas.v(1, 1) + gas.v(2, 1)));
  CHECK(gas.node_v(1, 1) == Approx(0.2).epsilon(1e-5));
  CHECK(gas.node_v(0, 3) == gas.v(1, 3));  // free slip: the ghost column mirrors the interior
  gas.void_fraction(2, 5) = 0.6;
  gas.step();
  CHECK(gas.node_void_fraction(2, 5) == Approx(0.25 * (0.6 + 1.0 + 1.0 + 1.0)));
  CHECK(gas.node_void_fraction(0, 2) == 1.0);  // ghosts copy the interior
}
