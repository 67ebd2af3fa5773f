#pragma once
// The validated [gas] table of a scene (docs/scenes.md): the gas grid, the
// gas properties, the boundary segments and the solver settings. Host-only,
// no Kokkos or Eigen, so that core/scene/parse_scene.cpp (toml++) compiles with the host
// compiler alone.
#include <limits>
#include <string>
#include <vector>

#include "core/scene/choices.hpp"
#include "kernels/coupling/drag_law.hpp"
#include "kernels/laws/gas.hpp"

namespace dpm {

// Cell flags fl(i,j) of thesis table 3.1; the values are the thesis' numbers.
enum class CellFlag : int {
  Interior = 1,  // no boundary condition
  FreeSlip = 2,  // impermeable wall, free slip
  NoSlip = 3,    // impermeable wall, no slip
  Influx = 4,    // velocities prescribed
  Pressure = 5,  // prescribed pressure, free slip
  Outflow = 6,   // continuous outflow, free slip
  Corner = 7,    // corner of the ghost layer, no condition
};
// The scene's spellings; the five boundary kinds first, in the order the
// parser lists them (gas.boundaries kind).
template <>
struct Choices<CellFlag> {
  static constexpr std::array<Choice<CellFlag>, 7> all{{{CellFlag::NoSlip, "no-slip"},
                                                        {CellFlag::FreeSlip, "free-slip"},
                                                        {CellFlag::Influx, "influx"},
                                                        {CellFlag::Pressure, "pressure"},
                                                        {CellFlag::Outflow, "outflow"},
                                                        {CellFlag::Interior, "interior"},
                                                        {CellFlag::Corner, "corner"}}};
};

enum class GasSide { Left = 0, Right = 1, Bottom = 2, Top = 3 };
template <>
struct Choices<GasSide> {
  static constexpr std::array<Choice<GasSide>, 4> all{
      {{GasSide::Left, "left"}, {GasSide::Right, "right"}, {GasSide::Bottom, "bottom"}, {GasSide::Top, "top"}}};
};

enum class GasConvection { Upwind, VanLeer };
template <>
struct Choices<GasConvection> {
  static constexpr std::array<Choice<GasConvection>, 2> all{
      {{GasConvection::Upwind, "upwind"}, {GasConvection::VanLeer, "van-leer"}}};
};

enum class GasLinearSolver { Iterative, Direct };
template <>
struct Choices<GasLinearSolver> {
  static constexpr std::array<Choice<GasLinearSolver>, 2> all{
      {{GasLinearSolver::Direct, "direct"}, {GasLinearSolver::Iterative, "iterative"}}};
};

template <>
struct Choices<DragLaw> {
  static constexpr std::array<Choice<DragLaw>, 2> all{
      {{DragLaw::ErgunWenYu, "ergun-wen-yu"}, {DragLaw::RichardsonZaki, "richardson-zaki"}}};
};

// gas.coupling: the particles' reaction enters the gas ("two-way") or not.
enum class CouplingMode { TwoWay, OneWay };
template <>
struct Choices<CouplingMode> {
  static constexpr std::array<Choice<CouplingMode>, 2> all{
      {{CouplingMode::TwoWay, "two-way"}, {CouplingMode::OneWay, "one-way"}}};
};

// One boundary segment: the ghost cells of `side` whose faces lie in [lo, hi]
// (x for bottom/top, y for left/right) get the flag `kind`.
struct GasBoundarySpec {
  GasSide side = GasSide::Bottom;
  CellFlag kind = CellFlag::NoSlip;
  double lo = 0.0, hi = 0.0;  // m, along the side; both on cell faces
  // influx: superficial velocity into the domain (volume flux per area),
  // `velocity` while from <= t < until, `inactive_velocity` otherwise
  double velocity = 0.0, inactive_velocity = 0.0;
  double from = 0.0, until = std::numeric_limits<double>::infinity();
  // a ramp: while active the velocity rises (or falls) linearly from
  // `velocity` at `from` to `ramp_to` at `until`
  bool ramp = false;
  double ramp_to = 0.0;
  double void_fraction = 0.4;  // influx cells (distributor plate, thesis ch. 3 §5)
  double pressure = 0.0;       // pressure cells, Pa
  std::string key;             // "gas.boundaries[k]", for messages
  // superficial influx velocity of a step that starts at time t
  double influx_velocity(double t, double dt) const {
    const double tol = 1e-9 * dt;
    if (!(t >= from - tol && t < until - tol)) return inactive_velocity;
    if (!ramp) return velocity;
    const double f = (t - from) / (until - from);
    return velocity + (ramp_to - velocity) * (f < 0.0 ? 0.0 : f);
  }
};

struct GasSpec {
  bool enabled = false;         // false: a dry scene, the solver is never built
  int nx = 0, ny = 0;           // cells across (x) and up (y)
  double molar_mass = 28.8e-3;  // M_g, kg/mol (eq 3.3)
  double temperature = 293.0;   // T, K
  double pressure =
      101325.0;  // reference pressure, Pa: at the top of the initial hydrostatic field, default of pressure cells
  double viscosity = 1.8e-5;  // mu_g, Pa s (eq 3.4)
  double tolerance = 1e-8;    // pressure correction: largest relative mass residual of a cell
  int max_iterations = 50;    // pressure-correction iterations per step
  GasLinearSolver linear_solver = GasLinearSolver::Direct;
  double linear_tolerance = 1e-6;    // iterative solver: relative residual of each linear solve
  int linear_max_iterations = 2000;  // iterative solver: iterations of one linear solve
  GasConvection convection = GasConvection::Upwind;
  std::vector<GasBoundarySpec> boundaries;  // as given; sides not covered are no-slip walls
  // particle-gas coupling (scenes with particles, docs/scenes.md)
  CouplingMode coupling = CouplingMode::TwoWay;
  DragLaw drag = DragLaw::ErgunWenYu;  // the drag law of eq 2.66
  double void_fraction_floor = 0.1;    // deposited void fractions below it are raised to it (counted per step)
  // rho_g at the reference pressure (eq 3.3), kg/m^3
  double reference_density() const { return ideal_gas_density(pressure, molar_mass, temperature); }
};

// The largest dt for which the explicit viscous term is stable on the grid
// of `spec` over width x height: dt mu / rho (2/dx^2 + 2/dy^2) <= 1, with rho
// at the reference pressure (the gas solver and the scene parser check it).
inline double gas_viscous_dt_limit(const GasSpec& spec, double width, double height) {
  const double dx = width / spec.nx, dy = height / spec.ny;
  const double nu = spec.viscosity / ideal_gas_density(spec.pressure, spec.molar_mass, spec.temperature);
  if (nu <= 0.0) return std::numeric_limits<double>::infinity();
  return 1.0 / (nu * (2.0 / (dx * dx) + 2.0 / (dy * dy)));
}

}  // namespace dpm
