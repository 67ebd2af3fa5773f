// One time step of the gas (core/gas/gas_solver.hpp): the explicit terms,
// then pressure corrections until every cell's mass balance (thesis eq 3.1)
// holds to gas.tolerance: face velocities from the momentum equations at
// the current pressures (core/gas/momentum.cpp), the mass residuals, the
// linearised pressure equation (core/gas/pressure_system.hpp), a pressure
// update.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/common/errors.hpp"
#include "core/common/format.hpp"
#include "core/gas/gas_state.hpp"

namespace dpm {

namespace {

using Clock = std::chrono::steady_clock;

// a > b, where a NaN is worse than anything (and stays the worst)
inline bool worse(double a, double b) { return !std::isnan(b) && (std::isnan(a) || a > b); }

}  // namespace

// Mass residual of each interior cell (eq 3.1 integrated over the cell and
// the step, kg/(m s)); returns the largest relative one and its cell.
double GasSolver::Impl::residuals(int& worst_cell) {
  const int nx = grid.nx, ny = grid.ny;
  const double dx = grid.dx, dy = grid.dy, vol = dx * dy;
  const std::vector<double>&Fu = face[0].mass_flux, &Fv = face[1].mass_flux;
  rows("dpm::gas::residual", 1, ny + 1, [&](int j) {
    double worst = -1.0;
    int at = 0;
    for (int i = 1; i <= nx; ++i) {
      const int c = C(i, j);
      const double d = (mass_density[c] - mass_density_old[c]) * vol / dt + (Fu[U(i, j)] - Fu[U(i - 1, j)]) * dy +
                       (Fv[V(i, j)] - Fv[V(i, j - 1)]) * dx;
      mass_residual[c] = d;
      const double rel = std::fabs(d) * dt / (mass_density[c] * vol);
      if (worse(rel, worst)) {
        worst = rel;
        at = i;
      }
    }
    row_worst[j] = worst;
    row_worst_at[j] = at;
  });
  double worst = -1.0;
  worst_cell = 0;
  for (int j = 1; j <= ny; ++j)
    if (worse(row_worst[j], worst)) {
      worst = row_worst[j];
      worst_cell = C(row_worst_at[j], j);
    }
  return worst;
}

// Jacobian of the residuals in p, with the flux derivatives through the
// face velocities (the density dependence of the fluxes is left out: it is
// O(u / c^2) smaller); right-hand side -D. With `matrix` false only the
// right-hand side (a direct solver that reuses its factorisation does not
// need the current matrix).
void GasSolver::Impl::assemble(bool matrix) {
  const int nx = grid.nx, ny = grid.ny;
  double* rhs = system->rhs();
  if (!matrix) {
    rows("dpm::gas::rhs", 1, ny + 1, [&](int j) {
      for (int i = 1; i <= nx; ++i) rhs[unknown[C(i, j)]] = -mass_residual[C(i, j)];
    });
    return;
  }
  double* val = system->values();
  const double vol = grid.dx * grid.dy;
  rows("dpm::gas::assemble", 1, ny + 1, [&](int j) {
    for (int i = 1; i <= nx; ++i) {
      const int c = C(i, j), r = unknown[c];
      const PressureSystem::Row& q = system->row(r);
      double diag = void_fraction[c] * compressibility * vol / dt;
      // the four faces, east, west, north, south: the axis, the face, sigma
      // (+1: c is its lower cell), and the off-diagonal entry it adds to
      struct Face {
        int axis;
        int f;
        double sigma;
      };
      const Face faces[4] = {{0, U(i, j), 1.0}, {0, U(i - 1, j), -1.0}, {1, V(i, j), 1.0}, {1, V(i, j - 1), -1.0}};
      double off_w = 0.0, off_e = 0.0, off_s = 0.0, off_n = 0.0;
      auto off = [&](int axis, bool upper) -> double& {
        return axis == 0 ? (upper ? off_e : off_w) : (upper ? off_n : off_s);
      };
      for (const Face& fc : faces) {
        const FaceField& F = face[fc.axis];
        const int step = grid.cell_step(fc.axis);
        const double area = grid.h(1 - fc.axis);
        if (F.kind[fc.f] == FaceKind::Active) {
          const bool low = F.upwind_lower[fc.f];  // the flux's upwind side (upwind_mass_fluxes)
          const int lower = fc.sigma > 0 ? c : c - step, upper = fc.sigma > 0 ? c + step : c;
          const double K = mass_density[low ? lower : upper] * (area * F.pressure_slope[fc.f]);
          diag += K;
          off(fc.axis, fc.sigma > 0) -= K;
        } else if (F.kind[fc.f] == FaceKind::Outflow) {
          // D_c holds sigma er_b A w_src; w_src depends on the pressures of
          // its two cells: +k on the lower, -k on the upper
          const int src = F.copy_from[fc.f];
          if (F.kind[src] != FaceKind::Active) continue;
          // upwind of the boundary face (its side, as in
          // upwind_mass_fluxes): c when leaving, the ghost when entering
          const int ghost = fc.sigma > 0 ? c + step : c - step;
          const bool low = F.upwind_lower[fc.f];
          const bool leaving = fc.sigma > 0 ? low : !low;
          const double erb = leaving ? mass_density[c] : mass_density[ghost];
          const double coef = fc.sigma * erb * area * F.pressure_slope[src];
          // the source face lies on the opposite side of c: c is its upper
          // cell when sigma > 0 (the boundary is c's east/north face)
          if (fc.sigma > 0) {
            diag -= coef;
            off(fc.axis, false) += coef;
          } else {
            diag += coef;
            off(fc.axis, true) -= coef;
          }
        }
      }
      val[q.d] = diag;
      if (q.w >= 0) val[q.w] = off_w;
      if (q.e >= 0) val[q.e] = off_e;
      if (q.s >= 0) val[q.s] = off_s;
      if (q.n >= 0) val[q.n] = off_n;
      rhs[r] = -mass_residual[c];
    }
  });
}

namespace {

// The message of a pressure correction that did not converge: where, how
// far, and what to change; a stalled residual (the last kStall corrections
// did not halve the best residual of those before them) is said to be one.
std::string no_convergence(const GasSolver::Impl& m, double worst, int cell) {
  const int i = cell % (m.grid.nx + 2), j = cell / (m.grid.nx + 2);
  std::ostringstream o;
  o << "gas: the pressure correction did not converge in " << m.spec.max_iterations
    << " iterations (gas.max_iterations) in the step from t = " << m.time << " s: the largest relative mass "
    << "residual is " << worst << " in cell (" << i << ", " << j << ") at x = " << (i - 0.5) * m.grid.dx
    << " m, y = " << (j - 0.5) * m.grid.dy << " m (gas.tolerance = " << m.spec.tolerance << ")";
  constexpr int kStall = 10;
  const std::vector<double>& h = m.residual_history;
  const int n = static_cast<int>(h.size());
  double recent = HUGE_VAL, earlier = HUGE_VAL;
  for (int q = 0; q < n; ++q) {
    double& best = q >= n - kStall ? recent : earlier;
    best = std::min(best, h[q]);
  }
  if (m.flips_last > 0 || m.held_step > 0)
    o << "; the flow reversed on " << m.flips_last << " faces in the last correction (" << m.held_step
      << " faces held upwind after two reversals in this step)";
  if (n > kStall && !(recent < 0.5 * earlier))
    o << "; the residual has stopped falling (at best " << recent << " in the last " << kStall << " corrections, "
      << earlier << " before them): more iterations will not help. Lower time.dt, or "
      << "raise gas.tolerance if " << recent << " is near round-off";
  else o << "; raise gas.max_iterations or lower time.dt";
  return o.str();
}

// The step's mass flows through the boundary, into st.inflow and st.outflow.
void boundary_flows(const GasSolver::Impl& m, GasStepStats& st) {
  const int nx = m.grid.nx, ny = m.grid.ny;
  const std::vector<double>&Fu = m.face[0].mass_flux, &Fv = m.face[1].mass_flux;
  for (int j = 1; j <= ny; ++j) {
    const double l = Fu[m.U(0, j)] * m.grid.dy, r = -Fu[m.U(nx, j)] * m.grid.dy;
    st.inflow += std::max(l, 0.0) + std::max(r, 0.0);
    st.outflow += std::max(-l, 0.0) + std::max(-r, 0.0);
  }
  for (int i = 1; i <= nx; ++i) {
    const double b = Fv[m.V(i, 0)] * m.grid.dx, t = -Fv[m.V(i, ny)] * m.grid.dx;
    st.inflow += std::max(b, 0.0) + std::max(t, 0.0);
    st.outflow += std::max(-b, 0.0) + std::max(-t, 0.0);
  }
}

// The largest Courant number of a cell at the new level.
double courant(GasSolver::Impl& m) {
  const int nx = m.grid.nx, ny = m.grid.ny;
  const std::vector<double>&u = m.face[0].velocity, &v = m.face[1].velocity;
  m.rows("dpm::gas::courant", 1, ny + 1, [&](int j) {
    double worst = 0.0;
    for (int i = 1; i <= nx; ++i) {
      const double cu = std::max(std::fabs(u[m.U(i - 1, j)]), std::fabs(u[m.U(i, j)])) * m.dt / m.grid.dx;
      const double cv = std::max(std::fabs(v[m.V(i, j - 1)]), std::fabs(v[m.V(i, j)])) * m.dt / m.grid.dy;
      worst = std::max(worst, cu + cv);
    }
    m.row_courant[j] = worst;
  });
  double c = 0.0;
  for (int j = 1; j <= ny; ++j) c = std::max(c, m.row_courant[j]);
  return c;
}

// The old level of a step: ghost values, old velocities and fluxes, the
// explicit terms, the influx of this step, and the pressure predicted from
// the last two levels.
void begin_step(GasSolver::Impl& m) {
  m.ghost_scalars();
  for (int d = 0; d < 2; ++d) m.face[d].velocity_old = m.face[d].velocity;
  m.ghost_velocities(m.face[0].velocity_old, m.face[1].velocity_old);
  m.mass_fluxes_all(m.face[0].velocity_old, m.face[1].velocity_old, m.mass_density_old, m.face[0].mass_flux_old,
                    m.face[1].mass_flux_old);
  m.viscous_stresses();
  m.explicit_terms<0>();
  m.explicit_terms<1>();
  m.set_influx(m.time);
  if (!m.have_previous) {
    m.pressure_previous = m.pressure;
    m.have_previous = true;
    return;
  }
  m.rows("dpm::gas::predict", 1, m.grid.ny + 1, [&](int j) {
    for (int i = 1; i <= m.grid.nx; ++i) {
      const int c = m.C(i, j);
      const double now = m.pressure[c];
      m.pressure[c] = 2.0 * now - m.pressure_previous[c];
      m.pressure_previous[c] = now;
    }
  });
}

// The new level: ghost values, the step's statistics and totals.
void end_step(GasSolver::Impl& m, GasStepStats& st, double linear_s, Clock::time_point t0) {
  m.ghost_velocities(m.face[0].velocity, m.face[1].velocity);
  m.mass_density_old = m.mass_density;
  boundary_flows(m, st);
  st.courant = courant(m);
  m.time = (m.steps + 1) * m.dt;
  ++m.steps;
  GasTotals& t = m.totals;
  t.steps = m.steps;
  t.iterations += st.iterations;
  t.linear_iterations += st.linear_iterations;
  t.held_faces += m.held_step;
  t.reversals += m.reversals_step;
  t.held_steps += m.held_step > 0 ? 1 : 0;
  t.inflow_mass += st.inflow * m.dt;
  t.outflow_mass += st.outflow * m.dt;
  t.linear_seconds += linear_s;
  t.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  m.last = st;
  if (st.courant > 1.0)
    throw NumericalError("gas: the Courant number (|u| dt/dx + |v| dt/dy of a cell) reached " + fmt(st.courant) +
                         " at t = " + fmt(m.time) + " s; the explicit convection needs at most 1: lower time.dt");
}

}  // namespace

void GasSolver::Impl::step() {
  const auto t0 = Clock::now();
  double linear_s = 0.0;
  begin_step(*this);
  GasStepStats st;
  int arg = 0;
  double before = 0.0;
  bool fresh = true;
  residual_history.clear();  // the residual after each pressure correction, for the failure message
  held_step = 0;
  reversals_step = 0;
  for (int k = 0;; ++k) {
    ghost_pressure();
    face_velocities<0>();
    face_velocities<1>();
    flips_last = 0;
    upwind_mass_fluxes<0>(k == 0);
    upwind_mass_fluxes<1>(k == 0);
    reversals_step += flips_last;
    const double worst = residuals(arg);
    st.residual = worst;
    residual_history.push_back(worst);
    if (k == 0) st.initial_residual = worst;
    // a correction with an old factorisation that gained less than 10x: refresh it
    if (k > 0 && !fresh && worst > 0.1 * before) system->refresh();
    before = worst;
    if (!std::isfinite(worst)) {
      const int i = arg % (grid.nx + 2), j = arg / (grid.nx + 2);
      throw NumericalError("gas: the state became non-finite in the step from t = " + fmt(time) + " s (cell (" +
                           std::to_string(i) + ", " + std::to_string(j) + ")); lower time.dt");
    }
    if (worst <= spec.tolerance) break;
    if (k >= spec.max_iterations) throw NumericalError(no_convergence(*this, worst, arg));
    assemble(system->needs_matrix());
    const auto l0 = Clock::now();
    st.linear_iterations += system->solve(time, fresh, totals);
    linear_s += std::chrono::duration<double>(Clock::now() - l0).count();
    const double* dp = system->correction();
    rows("dpm::gas::correct", 1, grid.ny + 1, [&](int j) {
      for (int i = 1; i <= grid.nx; ++i) pressure[C(i, j)] += dp[unknown[C(i, j)]];
    });
    ++st.iterations;
  }
  end_step(*this, st, linear_s, t0);
}

}  // namespace dpm
