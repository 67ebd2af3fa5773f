#pragma once
// The state of the gas solver (core/gas/gas_solver.hpp) and the stages of
// its time step, shared by the solver's files:
//   core/gas/boundaries.cpp          flags, face kinds, the ghost layer, influx
//   core/gas/momentum.cpp            viscous stresses, explicit terms, face velocities, mass fluxes
//   core/gas/pressure_correction.cpp mass residuals, the pressure equation, the step
//   core/gas/gas_solver.cpp          set-up, the initial state, the public interface
// Host code. Index space: kernels/common/gas_grid.hpp.
#include <Kokkos_Core.hpp>
#include <memory>
#include <vector>

#include "core/gas/gas_solver.hpp"
#include "core/gas/pressure_system.hpp"
#include "kernels/common/gas_grid.hpp"

namespace dpm {

// What a normal face (one with an interior cell on at least one side) is.
enum class FaceKind : unsigned char {
  None,     // not a normal face of an interior cell: a ghost-layer value
  Active,   // velocity from the momentum equation (interior-interior or interior-pressure)
  Wall,     // impermeable: zero
  Influx,   // prescribed (segment velocity / void fraction)
  Outflow,  // continuous outflow: equal to the next face inside
};

// The faces normal to one axis (0: the u faces, 1: the v faces) and their
// fields, indexed by GasGrid::face(axis, i, j).
struct FaceField {
  std::vector<double> velocity, velocity_old;    // interstitial gas velocity, m/s
  std::vector<double> mass_flux, mass_flux_old;  // (eps rho)_upwind velocity, kg/(m^2 s)
  // the explicit terms of the momentum equation (old time level): -convection
  // + viscous stress + sources, N/m^3
  std::vector<double> explicit_terms;
  // d velocity / d (p_lower - p_upper): dt eps_f / (h (eps rho)_f + h dt beta_f)
  std::vector<double> pressure_slope;
  std::vector<double> prescribed;  // influx faces: the velocity of this step
  // the particles' reaction (core/steppers/coupling_stage.hpp): implicit
  // exchange coefficient, kg/(m^3 s), and explicit source, N/m^3
  std::vector<double> exchange, source;
  // The upwind side of each face's mass flux in this step (1: the lower
  // cell, the flow is along +x / +y; 0: the upper) and how often it changed
  // between the corrections of the step (upwind_side, kernels/laws/gas.hpp:
  // held after two reversals, which ended the hard-sphere bubble run at
  // t = 0.26-0.28 s with a stalled residual by the wall at the bed
  // surface). int: stores through a char type may alias anything and cost
  // the loops their optimisation.
  std::vector<int> upwind_lower, reversals;
  std::vector<FaceKind> kind;
  std::vector<int> copy_from;  // outflow faces: the face they repeat
  void allocate(int n);
};

// Grids with fewer cells run their loops on the calling thread: a parallel
// launch per row loop costs more than the loop (15 x 25 cells: 0.21 ms per
// step on 2 threads, 0.13 ms on one); the same bits either way.
constexpr long kGasParallelCells = 4096;

// Rows j0..j1-1 of a cell loop: in parallel on Kokkos' default host space,
// or in order on the calling thread; each row is written by one thread
// either way.
template <class F>
void for_rows(bool parallel, const char* label, int j0, int j1, const F& row) {
  if (!parallel) {
    for (int j = j0; j < j1; ++j) row(j);
    return;
  }
  Kokkos::parallel_for(label, Kokkos::RangePolicy<Kokkos::DefaultHostExecutionSpace>(j0, j1), row);
}

struct GasSolver::Impl {
  GasSpec spec;
  GasGrid grid;
  double width, height, dt, gravity;
  double compressibility;  // psi = M / (R T), eq 3.3
  double viscosity;
  bool tvd;       // van Leer convection
  bool parallel;  // row loops on the host threads
  double time = 0.0;
  long steps = 0;

  // cells: flags (table 3.1) and the boundary segment of a ghost cell (-1:
  // the default wall, or interior)
  std::vector<CellFlag> flag;
  std::vector<int> segment;
  // pressure holds the gauge pressure p - reference_pressure: differences of
  // it, which drive the flow, keep their precision where they are many
  // orders below p itself
  double reference_pressure;
  std::vector<double> void_fraction, exchange, pressure, density;
  std::vector<double> source[2];                       // explicit momentum source per cell, x and y, N/m^3
  std::vector<double> mass_density, mass_density_old;  // eps rho at the new and the old level
  std::vector<double> mass_residual;                   // D of eq 3.1 over the cell and the step, kg/(m s)
  std::vector<int> unknown;  // the row of an interior cell in the pressure system, -1 elsewhere
  bool symmetric = true;     // no continuous-outflow cell: the pressure system is symmetric
  FaceField face[2];
  // viscous stresses: normal ones at the cells (tau_xx, tau_yy), shear at the nodes
  std::vector<double> normal_stress[2], shear_stress;
  std::vector<double> pressure_previous;  // gauge pressure of the previous level, for the predictor
  bool have_previous = false;
  std::vector<double> residual_history;  // the step's residual after each pressure correction
  // per row: the worst relative residual and its column, the Courant number,
  // the faces that reversed and that were held
  std::vector<double> row_worst, row_courant;
  std::vector<int> row_worst_at, row_flips, row_held;
  int flips_last = 0;       // faces whose flow reversed in the last correction
  int held_step = 0;        // faces held upwind in this step
  long reversals_step = 0;  // flow reversals between the corrections of this step

  std::unique_ptr<PressureSystem> system;
  GasStepStats last;
  GasTotals totals;

  Impl(const GasSpec& s, double w, double h, double dt, double gravity, bool parallel);

  int C(int i, int j) const { return grid.cell(i, j); }
  int U(int i, int j) const { return grid.uface(i, j); }
  int V(int i, int j) const { return grid.vface(i, j); }
  int N(int i, int j) const { return grid.node(i, j); }
  bool interior(int i, int j) const { return i >= 1 && i <= grid.nx && j >= 1 && j <= grid.ny; }
  template <class F>
  void rows(const char* label, int j0, int j1, const F& row) const {
    for_rows(parallel, label, j0, j1, row);
  }

  // ---- boundaries.cpp ----
  void set_flags();
  void set_face_kinds();
  void ghost_scalars();
  void ghost_pressure();
  void set_influx(double t);
  void ghost_velocities(std::vector<double>& u, std::vector<double>& v) const;

  // ---- momentum.cpp ----
  void mass_fluxes_all(const std::vector<double>& u, const std::vector<double>& v, const std::vector<double>& er,
                       std::vector<double>& fu, std::vector<double>& fv) const;
  void viscous_stresses();
  template <int axis>
  void explicit_terms();
  template <int axis>
  void face_velocities();
  template <int axis>
  void upwind_mass_fluxes(bool first);

  // ---- pressure_correction.cpp ----
  double residuals(int& worst_cell);
  void assemble(bool matrix);
  void step();

  // ---- gas_solver.cpp ----
  void initialize();
  double mass() const;
};

}  // namespace dpm
