#pragma once
// The gas phase (thesis ch. 3 §2-5): volume-averaged compressible
// Navier-Stokes equations (eqs 3.1-3.2) of an ideal gas (eq 3.3) with
// Newtonian stress (eq 3.4, zero bulk viscosity) and gravity, on a 2-D
// staggered grid with one ghost layer and a flag per cell (table 3.1).
//
// Grid (kernels/common/gas_grid.hpp). nx x ny interior cells of dx x dy on
// [0, width] x [0, height]; cell (i, j), i = 1..nx, j = 1..ny, has its
// centre at ((i - 1/2) dx, (j - 1/2) dy). Cells i = 0, nx + 1 and j = 0,
// ny + 1 are the ghost layer: their flags (walls, influx, pressure, outflow,
// corners) are the boundary conditions. p, rho and eps live at cell
// centres; u(i, j) on the vertical face x = i dx of row j (between cells i
// and i + 1), v(i, j) on the horizontal face y = j dy of column i (between
// cells j and j + 1). Velocities are interstitial gas velocities; the
// superficial velocity is eps u.
//
// Time step (in the spirit of Kuipers et al. 1992/1993). Convection (in the
// advective form, first-order upwind or van Leer TVD) and the viscous
// stresses are explicit, evaluated with the velocities of the old time
// level; the pressure gradient and the momentum exchange -beta u are
// implicit. So every active face velocity is an explicit function of the new
// pressures, u_f(p), and the continuity equation of every interior cell,
// with rho(p) by eq 3.3, becomes a nonlinear system for p. It is solved by
// pressure correction: linearise the mass residuals in p (a 5-point matrix,
// symmetric unless continuous-outflow cells exist), solve for the
// correction with Eigen (conjugate gradient with an incomplete Cholesky
// preconditioner, BiCGSTAB with incomplete LU, or a sparse direct solver;
// the matrix pattern and the symbolic analysis are set up once, the
// preconditioner or factorisation once per step), update p and the face
// velocities, repeat until the largest relative mass residual of a cell,
// |D_c| dt / (eps rho V)_c, is below `tolerance`.
//
// Coupling interface (for the particle side): per interior cell the void
// fraction eps, an implicit exchange coefficient beta (kg/(m^3 s); the gas
// feels -beta u) and an explicit momentum source (N/m^3, e.g. beta times
// the local particle velocity); face values are the averages of the two
// adjacent cells, plus the per-face values the particle coupling spreads.
// Out come u, v, p and grad p on faces and, for the area-weighted
// interpolation of eq 2.71, at the grid nodes. The stages of the step are
// described in core/gas/gas_state.hpp.
//
// All quantities are per unit depth (the gas grid is 2-D): masses in kg/m,
// mass flows in kg/(m s). Host code; cell loops run in parallel over rows
// (Kokkos' default host space), each row written by one thread, so the
// results are the same bits on any thread count.
#include <cstddef>
#include <memory>
#include <vector>

#include "core/common/errors.hpp"
#include "core/scene/gas_spec.hpp"
#include "kernels/common/gas_grid.hpp"

namespace dpm {

class StateWriter;
class StateReader;

struct GasStepStats {
  int iterations = 0;             // pressure corrections (linear solves) in the step
  long linear_iterations = 0;     // iterations of the iterative linear solver in the step
  double initial_residual = 0.0;  // largest relative mass residual before the first correction
  double residual = 0.0;          // largest relative mass residual of a cell at the end of the step
  double inflow = 0.0;            // mass flow into the domain through its boundary, kg/(m s)
  double outflow = 0.0;           // mass flow out of the domain, kg/(m s)
  double courant = 0.0;           // largest (|u| dt/dx + |v| dt/dy) of a cell at the end of the step
};

struct GasTotals {
  long steps = 0, iterations = 0, linear_iterations = 0;
  long factorizations = 0;                       // preconditioner set-ups or numeric factorisations
  double inflow_mass = 0.0, outflow_mass = 0.0;  // kg/m since the start
  double seconds = 0.0;                          // wall time in step()
  double linear_seconds = 0.0;                   // of which in the linear solver (set-up and solves)
  // faces whose mass flux kept its upwind side after two flow reversals
  // within a step's corrections (kernels/laws/gas.hpp, upwind_side), and the
  // steps with at least one
  long held_faces = 0, held_steps = 0;
  long reversals = 0;  // face flow reversals between the corrections of a step, summed over the steps
};

class GasSolver {
 public:
  // `gravity` is g along -y (m/s^2). `parallel`: cell loops on Kokkos'
  // default host space (else on the calling thread only; same results).
  // Throws std::invalid_argument for a time step beyond the explicit viscous
  // limit or an inconsistent spec (the scene parser reports those first).
  GasSolver(const GasSpec& spec, double width, double height, double dt, double gravity, bool parallel = true);
  ~GasSolver();
  GasSolver(const GasSolver&) = delete;
  GasSolver& operator=(const GasSolver&) = delete;

  int nx() const;
  int ny() const;
  double dx() const;
  double dy() const;
  double dt() const;
  double gravity() const;
  const GasSpec& spec() const;
  CellFlag flag(int i, int j) const;  // i = 0..nx+1, j = 0..ny+1

  // Particle-side inputs of the next step, interior cells i = 1..nx, j = 1..ny.
  double& void_fraction(int i, int j);
  double& exchange_coefficient(int i, int j);  // beta, kg/(m^3 s), implicit
  double& source_x(int i, int j);              // explicit momentum source, N/m^3
  double& source_y(int i, int j);

  // Whole fields in the index space of grid() (kernels/common/gas_grid.hpp),
  // for the particle coupling's copies to and from its memory space
  // (core/steppers/coupling_stage.hpp): the void fraction (cells; the
  // ghost layer is set at the start of each step), and per face normal to
  // `axis` (0: u, 1: v) the particles' implicit exchange coefficient
  // (kg/(m^3 s)) and explicit source (N/m^3), added to the face averages of
  // the cell fields (values on faces whose velocity is prescribed, walls and
  // influx, have no effect); the density (cells), the velocities with their
  // ghost values (faces), and the gauge pressure p - gas.pressure (cells:
  // its differences keep their precision).
  const GasGrid& grid() const;
  double* void_fraction_field();
  double* face_exchange_field(int axis);
  double* face_source_field(int axis);
  const double* density_field() const;
  const double* velocity_field(int axis) const;
  const double* gauge_pressure_field() const;

  // Resets the state to rest: hydrostatic pressure for the current void
  // fractions with the reference pressure at the top (y = height), zero
  // velocities except at influx faces. The constructor calls it with eps = 1;
  // call it again after setting an initial void-fraction field.
  void initialize();

  // Advances by dt. Throws NumericalError when the pressure correction or a
  // linear solve does not converge, the state is not finite, or the Courant
  // number exceeds 1.
  void step();
  double time() const;
  long step_count() const;

  // State. Cells (centres) i = 0..nx+1, j = 0..ny+1 (ghosts hold the
  // boundary values); u faces i = 0..nx, j = 0..ny+1 (rows 0 and ny+1 are
  // ghost values); v faces i = 0..nx+1, j = 0..ny.
  double pressure(int i, int j) const;
  double density(int i, int j) const;
  double void_fraction_at(int i, int j) const;
  double u(int i, int j) const;
  double v(int i, int j) const;
  double dpdx(int i, int j) const;  // (p(i+1,j) - p(i,j)) / dx on u face (i, j)
  double dpdy(int i, int j) const;  // (p(i,j+1) - p(i,j)) / dy on v face (i, j)
  // Cell-centred velocity of an interior cell (average of its two faces).
  double u_centre(int i, int j) const;
  double v_centre(int i, int j) const;
  // Grid nodes x = i dx, y = j dy, i = 0..nx, j = 0..ny: the four points of
  // the area-weighted interpolation (eq 2.71) around any particle.
  double node_u(int i, int j) const;
  double node_v(int i, int j) const;
  double node_dpdx(int i, int j) const;
  double node_dpdy(int i, int j) const;
  double node_void_fraction(int i, int j) const;

  // Test and restart hooks: set a pressure or face velocity of the current
  // state (the old time level of the next step).
  void set_pressure(int i, int j, double p);
  void set_u(int i, int j, double value);
  void set_v(int i, int j, double value);

  // Pressure at a point of the domain, area-weighted from the four
  // surrounding cell centres (eq 2.71 on the cell grid; the pressure probes).
  double pressure_at(double x, double y) const;

  double gas_mass() const;  // sum of eps rho dx dy over interior cells, kg/m
  const GasStepStats& last_step() const;
  const GasTotals& totals() const;
  std::size_t bytes() const;  // memory of the fields and the linear system

  // The checkpoint (docs/output.md): every field the next step reads, the
  // previous pressure level of the predictor, the clock and counters, and
  // the pressure system's refresh state with the matrix its factorisation
  // or preconditioner was made from (refactorised on restore: the same
  // factor, so the same bits). The flags and face kinds follow from the
  // scene.
  void save_state(StateWriter& w) const;
  void restore_state(const StateReader& r);

  // The superficial influx velocity into the domain of segment k for a step
  // that starts at time t (the rule used by step(): from <= t < until).
  double influx_velocity(std::size_t segment, double t) const;

  // The solver's state and the stages of its step (core/gas/gas_state.hpp).
  struct Impl;

 private:
  std::unique_ptr<Impl> m_;
};

}  // namespace dpm
