#pragma once
// The linear system of the pressure correction (core/gas/pressure_correction.cpp):
// the Jacobian of the cells' mass residuals in their pressures, a 5-point
// matrix (symmetric unless continuous-outflow cells exist) whose pattern is
// set up once, and its solution with Eigen: conjugate gradient with an
// incomplete Cholesky preconditioner, BiCGSTAB with incomplete LU, or a
// sparse direct solver. The preconditioner or factorisation is refreshed
// only when the one in use no longer serves. Only
// core/gas/pressure_system.cpp includes Eigen.
#include <cstddef>
#include <memory>
#include <vector>

#include "core/scene/gas_spec.hpp"

namespace dpm {

class StateWriter;
class StateReader;

struct GasTotals;

class PressureSystem {
 public:
  // The positions of one row's entries in values(): the diagonal and the
  // west, east, south and north neighbours (-1: none).
  struct Row {
    int d = -1, w = -1, e = -1, s = -1, n = -1;
  };

  // `unknown` gives the row of every interior cell of the (nx + 2) x (ny + 2)
  // cell array (-1 elsewhere), rows numbered (j - 1) nx + (i - 1).
  PressureSystem(const GasSpec& spec, int nx, int ny, const std::vector<int>& unknown, bool symmetric);
  ~PressureSystem();
  PressureSystem(const PressureSystem&) = delete;
  PressureSystem& operator=(const PressureSystem&) = delete;

  int rows() const;
  const Row& row(int r) const;
  double* values();                  // the matrix entries
  double* rhs();                     // the right-hand side
  const double* correction() const;  // the solution of the last solve

  // The matrix is needed by the next solve: a refresh is due, or the solver
  // is iterative (a direct solver reuses its factorisation's matrix).
  bool needs_matrix() const;
  // Asks for a refresh of the preconditioner or factorisation before the
  // next solve (a correction with the old one gained less than 10x).
  void refresh() { need_factor_ = true; }
  // Solves with the current matrix and right-hand side; returns the linear
  // iterations (0 for the direct solver) and tells whether the
  // preconditioner or factorisation was refreshed. Counts the refreshes and
  // the iterations in `totals`. Throws NumericalError (naming the step's
  // start `time`) when the solve fails.
  long solve(double time, bool& fresh, GasTotals& totals);
  // Resets the refresh schedule (a new initial state).
  void reset() { need_factor_ = true; }
  std::size_t bytes() const;
  // The refresh state and the matrix values of the factorisation or
  // preconditioner in use, for a checkpoint; restore() refactorises from
  // them (core/gas/gas_solver.hpp, save_state).
  void save(StateWriter& w) const;
  void restore(const StateReader& r);

 private:
  struct Eigen;
  std::unique_ptr<Eigen> m_;
  GasLinearSolver solver_;
  double tolerance_;  // iterative solvers: relative residual
  int max_iterations_;
  std::vector<Row> rows_;
  bool need_factor_ = true;
  long iterations_after_refresh_ = 0;
  std::vector<double> factored_;  // iterative solvers: the matrix values of the last refresh
};

}  // namespace dpm
