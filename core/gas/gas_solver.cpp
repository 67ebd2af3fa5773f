// Gas-phase solver (core/gas_solver.hpp): staggered grid, cell flags,
// explicit convection and viscous terms, pressure correction with Eigen.
#include "core/gas/gas_solver.hpp"

#include "kernels/laws/void_fraction.hpp"

#include <Kokkos_Core.hpp>

// GCC 12 reports false "may be used uninitialized" warnings inside its own
// AVX-512 intrinsics when Eigen is instantiated with -march=native.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "kernels/laws/gas.hpp"

namespace dpm {

namespace {

using Clock = std::chrono::steady_clock;
using SpRow = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
using SpCol = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using Vector = Eigen::VectorXd;

// What a normal face (one with an interior cell on at least one side) is.
enum class FaceKind : unsigned char {
  None,     // not a normal face of an interior cell: a ghost-layer value
  Active,   // velocity from the momentum equation (interior-interior or interior-pressure)
  Wall,     // impermeable: zero
  Influx,   // prescribed (segment velocity / void fraction)
  Outflow,  // continuous outflow: equal to the next face inside
};

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// a > b, where a NaN is worse than anything (and stays the worst)
inline bool worse(double a, double b) { return !std::isnan(b) && (std::isnan(a) || a > b); }

// rows j0..j1-1 of a cell loop: in parallel on Kokkos' default host space, or
// in order on the calling thread; each row is written by one thread either way
template <class F>
void for_rows_in(bool parallel, const char* label, int j0, int j1, const F& f) {
  if (!parallel) {
    for (int j = j0; j < j1; ++j) f(j);
    return;
  }
  Kokkos::parallel_for(label, Kokkos::RangePolicy<Kokkos::DefaultHostExecutionSpace>(j0, j1), f);
}

// Convected value at a control-volume face between phi0 (lower index side)
// and phi1, for the outward-positive mass flow `flow` through it (positive
// from phi0 towards phi1); phim1 and phi2 are the values one further out on
// either side, used by the TVD scheme when they exist.
inline double face_value(bool tvd, double flow, double phim1, bool has_m1, double phi0, double phi1, double phi2,
                         bool has_2) {
  if (flow >= 0.0) return (tvd && has_m1) ? van_leer_face_value(phim1, phi0, phi1) : phi0;
  return (tvd && has_2) ? van_leer_face_value(phi2, phi1, phi0) : phi1;
}

}  // namespace

// Grids with fewer cells run their loops on the calling thread.
constexpr long kGasParallelCells = 4096;

struct GasSolver::Impl {
  GasSpec spec;
  int nx, ny;
  double width, height, dx, dy, dt, g, psi, mu;
  bool tvd;
  bool parallel;
  double time = 0.0;
  long steps = 0;

  // cells (i, j), i = 0..nx+1, j = 0..ny+1
  std::vector<CellFlag> flag;
  std::vector<int> seg;  // boundary segment of a ghost cell, -1 for the default wall / interior
  // p holds the gauge pressure p - pref: differences of it, which drive the
  // flow, keep their precision where they are many orders below p itself
  double pref;
  std::vector<double> eps, beta, sx, sy, p, rho, er, er_n, resid;
  std::vector<int> unknown;  // row of the interior cell in the linear system, -1 otherwise
  // u faces (i, j), i = -1..nx+1, j = 0..ny+1; v faces (i, j), i = 0..nx+1, j = -1..ny+1
  std::vector<double> u, u_old, Fu, Fu_old, Ru, ku, uin;
  std::vector<double> v, v_old, Fv, Fv_old, Rv, kv, vin;
  // The upwind side of each face's mass flux in this step (1: the lower
  // cell, the flow is along +x / +y; 0: the upper) and how often it changed
  // between the corrections of the step (upwind_side, kernels/laws/gas.hpp:
  // held after two reversals, which ended the hard-sphere bubble run at
  // t = 0.26-0.28 s with a stalled residual by the wall at the bed surface).
  std::vector<int> uside, vside, uflip,
      vflip;           // int: stores through a char type may alias anything and cost the loops their optimisation
  int flips_last = 0;  // faces whose flow reversed in the last correction
  // particle side, per face: implicit exchange coefficient and explicit source
  std::vector<double> fbu, fsu, fbv, fsv;
  std::vector<FaceKind> ukind, vkind;
  std::vector<int> usrc, vsrc;  // outflow face: the face it copies
  // viscous stresses: normal at cells, shear at nodes (I, J), I = 0..nx, J = 0..ny
  std::vector<double> txx, tyy, txy;
  std::vector<double> p_prev;    // gauge pressure of the previous level, for the predictor
  std::vector<double> history_;  // the step's residual after each pressure correction
  bool have_prev = false;
  std::vector<double> row_max, row_courant;
  std::vector<int> row_flips, row_held;
  int held_step = 0;        // faces held upwind in this step
  long reversals_step = 0;  // flow reversals between the corrections of this step
  std::vector<int> row_arg;

  // linear system
  int n_unknown = 0;
  bool symmetric = true;
  SpRow A;
  SpCol A_col;
  struct Pos {
    int d = -1, w = -1, e = -1, s = -1, n = -1;
  };
  std::vector<Pos> pos;
  Vector rhs, dp;
  std::unique_ptr<Eigen::ConjugateGradient<SpRow, Eigen::Lower | Eigen::Upper,
                                           Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>>
      cg;
  std::unique_ptr<Eigen::BiCGSTAB<SpRow, Eigen::IncompleteLUT<double>>> bicg;
  std::unique_ptr<Eigen::SimplicialLDLT<SpCol>> ldlt;
  std::unique_ptr<Eigen::SparseLU<SpCol>> lu;

  GasStepStats last;
  GasTotals totals;
  // the factorisation or preconditioner is refreshed only when the one in use
  // no longer serves: a correction with it reduced the residual less than 10x
  // (direct), or the iterations grew to twice those after the last refresh
  bool need_factor = true;
  long iterations_after_refresh = 0;

  int C(int i, int j) const { return j * (nx + 2) + i; }
  int U(int i, int j) const { return j * (nx + 3) + (i + 1); }
  int V(int i, int j) const { return (j + 1) * (nx + 2) + i; }
  int N(int i, int j) const { return j * (nx + 1) + i; }
  bool interior(int i, int j) const { return i >= 1 && i <= nx && j >= 1 && j <= ny; }

  template <class F>
  void for_rows(const char* label, int j0, int j1, const F& f) const {
    for_rows_in(parallel, label, j0, j1, f);
  }

  Impl(const GasSpec& s, double w, double h, double dt_, double grav, bool par)
      : spec(s), nx(s.nx), ny(s.ny), width(w), height(h), dx(w / s.nx), dy(h / s.ny), dt(dt_), g(grav),
        psi(gas_compressibility(s.molar_mass, s.temperature)), mu(s.viscosity),
        tvd(s.convection == GasConvection::VanLeer),
        // small grids run on the calling thread: a parallel launch per row loop
        // costs more than the loop (15 x 25 cells: 0.21 ms per step on 2
        // threads, 0.13 ms on one); the same bits either way
        parallel(par && static_cast<long>(s.nx) * s.ny >= kGasParallelCells), pref(s.pressure) {
    if (nx < 2 || ny < 2) throw std::invalid_argument("gas grid needs at least 2 x 2 cells");
    if (dt > gas_viscous_dt_limit(s, w, h))
      throw std::invalid_argument("gas: dt = " + fmt(dt) + " s exceeds the explicit viscous limit " +
                                  fmt(gas_viscous_dt_limit(s, w, h)) + " s");
    const int NC = (nx + 2) * (ny + 2), NU = (nx + 3) * (ny + 2), NV = (nx + 2) * (ny + 3);
    flag.assign(NC, CellFlag::NoSlip);
    seg.assign(NC, -1);
    eps.assign(NC, 1.0);
    beta.assign(NC, 0.0);
    sx.assign(NC, 0.0);
    sy.assign(NC, 0.0);
    p.assign(NC, 0.0);
    rho.assign(NC, 0.0);
    er.assign(NC, 0.0);
    er_n.assign(NC, 0.0);
    resid.assign(NC, 0.0);
    unknown.assign(NC, -1);
    for (auto* a : {&u, &u_old, &Fu, &Fu_old, &Ru, &ku, &uin, &fbu, &fsu}) a->assign(NU, 0.0);
    uside.assign(NU, 1);
    uflip.assign(NU, 0);
    for (auto* a : {&v, &v_old, &Fv, &Fv_old, &Rv, &kv, &vin, &fbv, &fsv}) a->assign(NV, 0.0);
    vside.assign(NV, 1);
    vflip.assign(NV, 0);
    ukind.assign(NU, FaceKind::None);
    vkind.assign(NV, FaceKind::None);
    usrc.assign(NU, -1);
    vsrc.assign(NV, -1);
    txx.assign(NC, 0.0);
    tyy.assign(NC, 0.0);
    txy.assign((nx + 1) * (ny + 1), 0.0);
    row_max.assign(ny + 2, 0.0);
    row_courant.assign(ny + 2, 0.0);
    row_flips.assign(ny + 2, 0);
    row_held.assign(ny + 2, 0);
    row_arg.assign(ny + 2, 0);

    // flags: interior, corners, then the segments (uncovered: no-slip wall)
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) flag[C(i, j)] = CellFlag::Interior;
    for (int c : {C(0, 0), C(nx + 1, 0), C(0, ny + 1), C(nx + 1, ny + 1)}) flag[c] = CellFlag::Corner;
    for (size_t k = 0; k < s.boundaries.size(); ++k) {
      const GasBoundarySpec& b = s.boundaries[k];
      const bool horizontal = b.side == GasSide::Bottom || b.side == GasSide::Top;
      const int n = horizontal ? nx : ny;
      const double hstep = horizontal ? dx : dy;
      for (int m = 1; m <= n; ++m) {
        const double centre = (m - 0.5) * hstep;
        if (centre < b.lo || centre > b.hi) continue;
        int c = 0;
        switch (b.side) {
          case GasSide::Left: c = C(0, m); break;
          case GasSide::Right: c = C(nx + 1, m); break;
          case GasSide::Bottom: c = C(m, 0); break;
          case GasSide::Top: c = C(m, ny + 1); break;
        }
        flag[c] = b.kind;
        seg[c] = static_cast<int>(k);
      }
    }
    // face kinds
    auto kind_of = [&](int ghost) {
      switch (flag[ghost]) {
        case CellFlag::Pressure: return FaceKind::Active;
        case CellFlag::Influx: return FaceKind::Influx;
        case CellFlag::Outflow: return FaceKind::Outflow;
        default: return FaceKind::Wall;
      }
    };
    for (int j = 1; j <= ny; ++j) {
      for (int i = 1; i < nx; ++i) ukind[U(i, j)] = FaceKind::Active;
      ukind[U(0, j)] = kind_of(C(0, j));
      ukind[U(nx, j)] = kind_of(C(nx + 1, j));
      usrc[U(0, j)] = U(1, j);
      usrc[U(nx, j)] = U(nx - 1, j);
    }
    for (int i = 1; i <= nx; ++i) {
      for (int j = 1; j < ny; ++j) vkind[V(i, j)] = FaceKind::Active;
      vkind[V(i, 0)] = kind_of(C(i, 0));
      vkind[V(i, ny)] = kind_of(C(i, ny + 1));
      vsrc[V(i, 0)] = V(i, 1);
      vsrc[V(i, ny)] = V(i, ny - 1);
    }
    for (int j = 1; j <= ny; ++j)
      for (int i : {0, nx + 1})
        if (flag[C(i, j)] == CellFlag::Outflow) symmetric = false;
    for (int i = 1; i <= nx; ++i)
      for (int j : {0, ny + 1})
        if (flag[C(i, j)] == CellFlag::Outflow) symmetric = false;
    build_system();
    initialize();
  }

  // ---- the linear system: 5-point pattern, set up once ---------------------
  void build_system() {
    n_unknown = nx * ny;
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) unknown[C(i, j)] = (j - 1) * nx + (i - 1);
    std::vector<Eigen::Triplet<double, int>> t;
    t.reserve(5 * n_unknown);
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) {
        const int r = unknown[C(i, j)];
        t.emplace_back(r, r, 1.0);
        const int nb[4] = {C(i - 1, j), C(i + 1, j), C(i, j - 1), C(i, j + 1)};
        for (int c : nb)
          if (unknown[c] >= 0) t.emplace_back(r, unknown[c], 0.0);
      }
    A.resize(n_unknown, n_unknown);
    A.setFromTriplets(t.begin(), t.end());
    A.makeCompressed();
    pos.assign(n_unknown, Pos{});
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) {
        const int r = unknown[C(i, j)];
        Pos& q = pos[r];
        for (int k = A.outerIndexPtr()[r]; k < A.outerIndexPtr()[r + 1]; ++k) {
          const int col = A.innerIndexPtr()[k];
          if (col == r) q.d = k;
          else if (col == unknown[C(i - 1, j)]) q.w = k;
          else if (col == unknown[C(i + 1, j)]) q.e = k;
          else if (col == unknown[C(i, j - 1)]) q.s = k;
          else if (col == unknown[C(i, j + 1)]) q.n = k;
        }
      }
    rhs.setZero(n_unknown);
    dp.setZero(n_unknown);
    if (spec.linear_solver == GasLinearSolver::Iterative) {
      if (symmetric) {
        cg = std::make_unique<std::remove_reference_t<decltype(*cg)>>();
        cg->setTolerance(spec.linear_tolerance);
        cg->setMaxIterations(spec.linear_max_iterations);
        cg->analyzePattern(A);
      } else {
        bicg = std::make_unique<std::remove_reference_t<decltype(*bicg)>>();
        bicg->setTolerance(spec.linear_tolerance);
        bicg->setMaxIterations(spec.linear_max_iterations);
        bicg->analyzePattern(A);
      }
    } else {
      A_col = A;
      if (symmetric) {
        ldlt = std::make_unique<Eigen::SimplicialLDLT<SpCol>>();
        ldlt->analyzePattern(A_col);
      } else {
        lu = std::make_unique<Eigen::SparseLU<SpCol>>();
        lu->analyzePattern(A_col);
      }
    }
  }

  // ---- ghost layer --------------------------------------------------------
  // interior neighbour of a side ghost cell, and the one behind it
  void side_cells(int i, int j, int& n1, int& n2) const {
    if (i == 0) n1 = C(1, j), n2 = C(2, j);
    else if (i == nx + 1) n1 = C(nx, j), n2 = C(nx - 1, j);
    else if (j == 0) n1 = C(i, 1), n2 = C(i, 2);
    else n1 = C(i, ny), n2 = C(i, ny - 1);
  }
  template <class F>
  void for_side_ghosts(const F& f) const {
    for (int j = 1; j <= ny; ++j) {
      f(0, j);
      f(nx + 1, j);
    }
    for (int i = 1; i <= nx; ++i) {
      f(i, 0);
      f(i, ny + 1);
    }
  }
  template <class F>
  void for_corners(const F& f) const {
    f(0, 0, C(1, 0), C(0, 1));
    f(nx + 1, 0, C(nx, 0), C(nx + 1, 1));
    f(0, ny + 1, C(1, ny + 1), C(0, ny));
    f(nx + 1, ny + 1, C(nx, ny + 1), C(nx + 1, ny));
  }

  // eps, beta and the sources in the ghost layer: influx cells carry their
  // segment's void fraction, all others copy the interior neighbour
  void ghost_scalars() {
    for_side_ghosts([&](int i, int j) {
      int n1, n2;
      side_cells(i, j, n1, n2);
      const int c = C(i, j);
      eps[c] = flag[c] == CellFlag::Influx ? spec.boundaries[seg[c]].void_fraction : eps[n1];
      beta[c] = beta[n1];
      sx[c] = sx[n1];
      sy[c] = sy[n1];
    });
    for_corners([&](int i, int j, int a, int b) {
      const int c = C(i, j);
      eps[c] = 0.5 * (eps[a] + eps[b]);
      beta[c] = sx[c] = sy[c] = 0.0;
    });
  }

  // pressure in the ghost layer: prescribed in pressure cells, copied from the
  // interior at influx and outflow cells, extrapolated linearly behind walls
  // (so that grad p at a wall face continues the interior one); then rho (eq
  // 3.3) and eps rho everywhere
  void ghost_pressure() {
    for_side_ghosts([&](int i, int j) {
      int n1, n2;
      side_cells(i, j, n1, n2);
      const int c = C(i, j);
      switch (flag[c]) {
        case CellFlag::Pressure: p[c] = spec.boundaries[seg[c]].pressure - pref; break;
        case CellFlag::Influx:
        case CellFlag::Outflow: p[c] = p[n1]; break;
        default: p[c] = 2.0 * p[n1] - p[n2]; break;
      }
    });
    for_corners([&](int i, int j, int a, int b) { p[C(i, j)] = 0.5 * (p[a] + p[b]); });
    const int NC = static_cast<int>(p.size());
    for (int c = 0; c < NC; ++c) {
      rho[c] = psi * (pref + p[c]);
      er[c] = eps[c] * rho[c];
    }
  }

  // prescribed normal faces for the step that starts at `t`
  void set_influx(double t) {
    auto in = [&](int ghost, double sign) {
      const GasBoundarySpec& b = spec.boundaries[seg[ghost]];
      return sign * b.influx_velocity(t, dt) / b.void_fraction;  // interstitial = superficial / eps
    };
    for (int j = 1; j <= ny; ++j) {
      if (ukind[U(0, j)] == FaceKind::Influx) uin[U(0, j)] = in(C(0, j), 1.0);
      if (ukind[U(nx, j)] == FaceKind::Influx) uin[U(nx, j)] = in(C(nx + 1, j), -1.0);
    }
    for (int i = 1; i <= nx; ++i) {
      if (vkind[V(i, 0)] == FaceKind::Influx) vin[V(i, 0)] = in(C(i, 0), 1.0);
      if (vkind[V(i, ny)] == FaceKind::Influx) vin[V(i, ny)] = in(C(i, ny + 1), -1.0);
    }
  }

  // Velocities outside the normal faces: faces beyond the ghost layer repeat
  // the boundary face (zero gradient), tangential velocities in the ghost
  // layer mirror the interior: -u (zero at the boundary) behind no-slip walls
  // and influx cells, +u (no shear) behind free-slip walls, pressure and
  // outflow cells. Where two ghost cells of different kinds meet, no-slip and
  // influx win.
  void ghost_velocities(std::vector<double>& uu, std::vector<double>& vv) const {
    for (int j = 1; j <= ny; ++j) {
      uu[U(-1, j)] = uu[U(0, j)];
      uu[U(nx + 1, j)] = uu[U(nx, j)];
    }
    for (int i = 1; i <= nx; ++i) {
      vv[V(i, -1)] = vv[V(i, 0)];
      vv[V(i, ny + 1)] = vv[V(i, ny)];
    }
    auto mirror = [&](int ca, bool a_ok, int cb, bool b_ok) {
      auto sticks = [&](int c) { return flag[c] == CellFlag::NoSlip || flag[c] == CellFlag::Influx; };
      return (a_ok && sticks(ca)) || (b_ok && sticks(cb)) ? -1.0 : 1.0;
    };
    for (int i = -1; i <= nx + 1; ++i) {
      const bool a_ok = i >= 1 && i <= nx, b_ok = i + 1 >= 1 && i + 1 <= nx;
      const int ia = std::max(0, std::min(nx + 1, i)), ib = std::max(0, std::min(nx + 1, i + 1));
      uu[U(i, 0)] = mirror(C(ia, 0), a_ok, C(ib, 0), b_ok) * uu[U(i, 1)];
      uu[U(i, ny + 1)] = mirror(C(ia, ny + 1), a_ok, C(ib, ny + 1), b_ok) * uu[U(i, ny)];
    }
    for (int j = -1; j <= ny + 1; ++j) {
      const bool a_ok = j >= 1 && j <= ny, b_ok = j + 1 >= 1 && j + 1 <= ny;
      const int ja = std::max(0, std::min(ny + 1, j)), jb = std::max(0, std::min(ny + 1, j + 1));
      vv[V(0, j)] = mirror(C(0, ja), a_ok, C(0, jb), b_ok) * vv[V(1, j)];
      vv[V(nx + 1, j)] = mirror(C(nx + 1, ja), a_ok, C(nx + 1, jb), b_ok) * vv[V(nx, j)];
    }
  }

  // ---- initial state ------------------------------------------------------
  void initialize() {
    have_prev = false;
    need_factor = true;
    time = 0.0;
    steps = 0;
    totals = GasTotals{};
    last = GasStepStats{};
    ghost_scalars();
    // discrete hydrostatic balance of the v equation at rest,
    // eps_f (p_j+1 - p_j) / dy = -g (eps rho)_f with (eps rho)_f the mean of
    // the two cells, from p = reference in a (virtual) ghost row above the
    // top; in gauge pressures q = p - pref:
    // q_j (eps_f - a eps_j) = q_j+1 (eps_f + a eps_j+1) + a pref (eps_j + eps_j+1), a = psi g dy / 2
    const double a = 0.5 * psi * g * dy;
    for (int i = 1; i <= nx; ++i) {
      double above = 0.0;
      double eps_above = eps[C(i, ny)];
      for (int j = ny; j >= 1; --j) {
        const double e = eps[C(i, j)], ef = 0.5 * (e + eps_above);
        above = (above * (ef + a * eps_above) + a * pref * (e + eps_above)) / (ef - a * e);
        p[C(i, j)] = above;
        eps_above = e;
      }
    }
    ghost_pressure();
    er_n = er;
    std::fill(u.begin(), u.end(), 0.0);
    std::fill(v.begin(), v.end(), 0.0);
    set_influx(0.0);
    for (size_t f = 0; f < u.size(); ++f)
      if (ukind[f] == FaceKind::Influx) u[f] = uin[f];
    for (size_t f = 0; f < v.size(); ++f)
      if (vkind[f] == FaceKind::Influx) v[f] = vin[f];
    ghost_velocities(u, v);
    mass_fluxes_all(u, v, er, Fu, Fv);
  }

  // mass fluxes (eps rho)_upwind u per area on every face of the arrays
  void mass_fluxes_all(const std::vector<double>& uu, const std::vector<double>& vv, const std::vector<double>& e,
                       std::vector<double>& fu, std::vector<double>& fv) const {
    for_rows("dpm::gas::mass_flux", 0, ny + 2, [&](int j) {
      for (int i = 0; i <= nx; ++i) {
        const double w = uu[U(i, j)];
        fu[U(i, j)] = (w >= 0.0 ? e[C(i, j)] : e[C(i + 1, j)]) * w;
      }
      fu[U(-1, j)] = fu[U(0, j)];
      fu[U(nx + 1, j)] = fu[U(nx, j)];
      if (j <= ny)
        for (int i = 0; i <= nx + 1; ++i) {
          const double w = vv[V(i, j)];
          fv[V(i, j)] = (w >= 0.0 ? e[C(i, j)] : e[C(i, j + 1)]) * w;
        }
    });
    for (int i = 0; i <= nx + 1; ++i) {
      fv[V(i, -1)] = fv[V(i, 0)];
      fv[V(i, ny + 1)] = fv[V(i, ny)];
    }
  }

  // ---- explicit terms (old time level) ------------------------------------
  void explicit_terms() {
    const std::vector<double>& uo = u_old;
    const std::vector<double>& vo = v_old;
    // viscous stresses of eq 3.4 with zero bulk viscosity, times eps
    const double two3 = 2.0 / 3.0;
    for_rows("dpm::gas::stress", 0, ny + 2, [&](int j) {
      for (int i = 0; i <= nx + 1; ++i) {
        const int c = C(i, j);
        const double dudx = (uo[U(i, j)] - uo[U(i - 1, j)]) / dx, dvdy = (vo[V(i, j)] - vo[V(i, j - 1)]) / dy;
        const double div = dudx + dvdy;
        txx[c] = eps[c] * mu * (2.0 * dudx - two3 * div);
        tyy[c] = eps[c] * mu * (2.0 * dvdy - two3 * div);
      }
      if (j <= ny)
        for (int i = 0; i <= nx; ++i) {
          const double en = 0.25 * (eps[C(i, j)] + eps[C(i + 1, j)] + eps[C(i, j + 1)] + eps[C(i + 1, j + 1)]);
          txy[N(i, j)] = en * mu * ((uo[U(i, j + 1)] - uo[U(i, j)]) / dy + (vo[V(i + 1, j)] - vo[V(i, j)]) / dx);
        }
    });
    const double vol = dx * dy;
    const bool t = tvd;
    for_rows("dpm::gas::explicit", 0, ny + 1, [&](int j) {
      // u faces of row j
      if (j >= 1)
        for (int i = 0; i <= nx; ++i) {
          const int f = U(i, j);
          if (ukind[f] != FaceKind::Active) continue;
          const double up = uo[f];
          const double fe = 0.5 * (Fu_old[f] + Fu_old[U(i + 1, j)]) * dy;
          const double fw = 0.5 * (Fu_old[U(i - 1, j)] + Fu_old[f]) * dy;
          const double fn = 0.5 * (Fv_old[V(i, j)] + Fv_old[V(i + 1, j)]) * dx;
          const double fs = 0.5 * (Fv_old[V(i, j - 1)] + Fv_old[V(i + 1, j - 1)]) * dx;
          const double ve = face_value(t, fe, uo[U(i - 1, j)], true, up, uo[U(i + 1, j)],
                                       i + 2 <= nx + 1 ? uo[U(i + 2, j)] : 0.0, i + 2 <= nx + 1);
          const double vw = face_value(t, fw, i - 2 >= -1 ? uo[U(i - 2, j)] : 0.0, i - 2 >= -1, uo[U(i - 1, j)], up,
                                       uo[U(i + 1, j)], true);
          const double vn = face_value(t, fn, uo[U(i, j - 1)], true, up, uo[U(i, j + 1)],
                                       j + 2 <= ny + 1 ? uo[U(i, j + 2)] : 0.0, j + 2 <= ny + 1);
          const double vs = face_value(t, fs, j - 2 >= 0 ? uo[U(i, j - 2)] : 0.0, j - 2 >= 0, uo[U(i, j - 1)], up,
                                       uo[U(i, j + 1)], true);
          const double conv = (fe * (ve - up) - fw * (vw - up) + fn * (vn - up) - fs * (vs - up)) / vol;
          const double visc = (txx[C(i + 1, j)] - txx[C(i, j)]) / dx + (txy[N(i, j)] - txy[N(i, j - 1)]) / dy;
          const double src = 0.5 * (sx[C(i, j)] + sx[C(i + 1, j)]) + fsu[f];
          Ru[f] = -conv + visc + src;
        }
      // v faces of row j
      for (int i = 1; i <= nx; ++i) {
        const int f = V(i, j);
        if (vkind[f] != FaceKind::Active) continue;
        const double vp = vo[f];
        const double fn = 0.5 * (Fv_old[f] + Fv_old[V(i, j + 1)]) * dx;
        const double fs = 0.5 * (Fv_old[V(i, j - 1)] + Fv_old[f]) * dx;
        const double fe = 0.5 * (Fu_old[U(i, j)] + Fu_old[U(i, j + 1)]) * dy;
        const double fw = 0.5 * (Fu_old[U(i - 1, j)] + Fu_old[U(i - 1, j + 1)]) * dy;
        const double vn = face_value(t, fn, vo[V(i, j - 1)], true, vp, vo[V(i, j + 1)],
                                     j + 2 <= ny + 1 ? vo[V(i, j + 2)] : 0.0, j + 2 <= ny + 1);
        const double vs = face_value(t, fs, j - 2 >= -1 ? vo[V(i, j - 2)] : 0.0, j - 2 >= -1, vo[V(i, j - 1)], vp,
                                     vo[V(i, j + 1)], true);
        const double ve = face_value(t, fe, vo[V(i - 1, j)], true, vp, vo[V(i + 1, j)],
                                     i + 2 <= nx + 1 ? vo[V(i + 2, j)] : 0.0, i + 2 <= nx + 1);
        const double vw = face_value(t, fw, i - 2 >= 0 ? vo[V(i - 2, j)] : 0.0, i - 2 >= 0, vo[V(i - 1, j)], vp,
                                     vo[V(i + 1, j)], true);
        const double conv = (fe * (ve - vp) - fw * (vw - vp) + fn * (vn - vp) - fs * (vs - vp)) / vol;
        const double visc = (txy[N(i, j)] - txy[N(i - 1, j)]) / dx + (tyy[C(i, j + 1)] - tyy[C(i, j)]) / dy;
        const double src = 0.5 * (sy[C(i, j)] + sy[C(i, j + 1)]) + fsv[f];
        Rv[f] = -conv + visc + src;
      }
    });
  }

  // ---- one pressure-correction iterate ------------------------------------
  // Face velocities from the momentum equations at the current pressures:
  // (eps rho)_f (u - u_old) / dt = R - beta_f u - eps_f dp/dx (+ (eps rho)_f g),
  // then the mass fluxes of the normal faces of interior cells, upwind by
  // each face's side (uside, vside: set from the velocities when `first`,
  // the first iterate of the step).
  void face_velocities(bool first) {
    for_rows("dpm::gas::momentum", 0, ny + 1, [&](int j) {
      if (j >= 1)
        for (int i = 0; i <= nx; ++i) {
          const int f = U(i, j), a = C(i, j), b = C(i + 1, j);
          switch (ukind[f]) {
            case FaceKind::Active: {
              const double erf = 0.5 * (er[a] + er[b]), ef = 0.5 * (eps[a] + eps[b]);
              const double den = erf + dt * (0.5 * (beta[a] + beta[b]) + fbu[f]);
              u[f] = (erf * u_old[f] + dt * Ru[f] - dt * ef * (p[b] - p[a]) / dx) / den;
              ku[f] = dt * ef / (dx * den);
              break;
            }
            case FaceKind::Influx: u[f] = uin[f]; break;
            case FaceKind::Wall: u[f] = 0.0; break;
            default: break;
          }
        }
      for (int i = 1; i <= nx; ++i) {
        const int f = V(i, j), a = C(i, j), b = C(i, j + 1);
        switch (vkind[f]) {
          case FaceKind::Active: {
            const double erf = 0.5 * (er[a] + er[b]), ef = 0.5 * (eps[a] + eps[b]);
            const double den = erf + dt * (0.5 * (beta[a] + beta[b]) + fbv[f]);
            v[f] = (erf * v_old[f] + dt * (Rv[f] - erf * g) - dt * ef * (p[b] - p[a]) / dy) / den;
            kv[f] = dt * ef / (dy * den);
            break;
          }
          case FaceKind::Influx: v[f] = vin[f]; break;
          case FaceKind::Wall: v[f] = 0.0; break;
          default: break;
        }
      }
    });
    // continuous outflow: the boundary face repeats the face behind it
    for (int j = 1; j <= ny; ++j)
      for (int f : {U(0, j), U(nx, j)})
        if (ukind[f] == FaceKind::Outflow) u[f] = u[usrc[f]];
    for (int i = 1; i <= nx; ++i)
      for (int f : {V(i, 0), V(i, ny)})
        if (vkind[f] == FaceKind::Outflow) v[f] = v[vsrc[f]];
    for_rows("dpm::gas::mass_flux", 0, ny + 1, [&](int j) {
      // op(w, F, side, reversals, er of the lower cell, er of the upper) on
      // every normal face of row j: the u faces of the row, the v faces above it
      auto each_face = [&](auto&& op) {
        if (j >= 1)
          for (int i = 0; i <= nx; ++i) {
            const int f = U(i, j);
            op(u[f], Fu[f], uside[f], uflip[f], er[C(i, j)], er[C(i + 1, j)]);
          }
        for (int i = 1; i <= nx; ++i) {
          const int f = V(i, j);
          op(v[f], Fv[f], vside[f], vflip[f], er[C(i, j)], er[C(i, j + 1)]);
        }
      };
      if (first)
        each_face([](double w, double&, int& side, int& rev, double, double) { upwind_side(true, w, side, rev); });
      // the fluxes by the sides in use, and whether a face's flow now runs
      // against its side (rare): only then are the row's sides updated
      // (upwind_side) and its fluxes computed again
      int against = 0;
      auto fluxes = [&](double w, double& F, int& side, int&, double lower, double upper) {
        against |= (w >= 0.0) != (side != 0);
        F = (side ? lower : upper) * w;
      };
      each_face(fluxes);
      int flips = 0, held = 0;
      if (against) {
        each_face([&](double w, double&, int& side, int& rev, double, double) {
          const int before = rev;
          flips += upwind_side(false, w, side, rev) ? 1 : 0;  // kernels/laws/gas.hpp
          held += (before < 2 && rev == 2) ? 1 : 0;           // held from now on
        });
        each_face(fluxes);
      }
      row_flips[j] = flips;
      row_held[j] = held;
    });
    flips_last = 0;
    for (int j = 0; j <= ny; ++j) {
      flips_last += row_flips[j];
      held_step += row_held[j];
    }
    reversals_step += flips_last;
  }

  // Mass residual of each interior cell (eq 3.1 integrated over the cell and
  // the step, kg/(m s)); returns the largest relative one and its cell.
  double residuals(int& arg) {
    const double vol = dx * dy;
    for_rows("dpm::gas::residual", 1, ny + 1, [&](int j) {
      double worst = -1.0;
      int at = 0;
      for (int i = 1; i <= nx; ++i) {
        const int c = C(i, j);
        const double d =
            (er[c] - er_n[c]) * vol / dt + (Fu[U(i, j)] - Fu[U(i - 1, j)]) * dy + (Fv[V(i, j)] - Fv[V(i, j - 1)]) * dx;
        resid[c] = d;
        const double rel = std::fabs(d) * dt / (er[c] * vol);
        if (worse(rel, worst)) {
          worst = rel;
          at = i;
        }
      }
      row_max[j] = worst;
      row_arg[j] = at;
    });
    double worst = -1.0;
    arg = 0;
    for (int j = 1; j <= ny; ++j)
      if (worse(row_max[j], worst)) {
        worst = row_max[j];
        arg = C(row_arg[j], j);
      }
    return worst;
  }

  // Jacobian of the residuals in p, with the flux derivatives through the
  // face velocities (the density dependence of the fluxes is left out: it is
  // O(u / c^2) smaller); right-hand side -D. With `matrix` false only the
  // right-hand side (a direct solver that reuses its factorisation does not
  // need the current matrix).
  void assemble(bool matrix) {
    if (!matrix) {
      for_rows("dpm::gas::rhs", 1, ny + 1, [&](int j) {
        for (int i = 1; i <= nx; ++i) rhs[unknown[C(i, j)]] = -resid[C(i, j)];
      });
      return;
    }
    double* val = A.valuePtr();
    const double vol = dx * dy;
    for_rows("dpm::gas::assemble", 1, ny + 1, [&](int j) {
      for (int i = 1; i <= nx; ++i) {
        const int c = C(i, j), r = unknown[c];
        const Pos& q = pos[r];
        double diag = eps[c] * psi * vol / dt;
        double off_w = 0.0, off_e = 0.0, off_s = 0.0, off_n = 0.0;
        // the four faces: index, its two cells, area, sign (+1: c is the lower cell)
        struct Face {
          FaceKind kind;
          int f;
          bool is_u;
          double sigma;
        };
        const Face faces[4] = {{ukind[U(i, j)], U(i, j), true, 1.0},
                               {ukind[U(i - 1, j)], U(i - 1, j), true, -1.0},
                               {vkind[V(i, j)], V(i, j), false, 1.0},
                               {vkind[V(i, j - 1)], V(i, j - 1), false, -1.0}};
        for (const Face& fc : faces) {
          if (fc.kind == FaceKind::Active) {
            const bool low = fc.is_u ? uside[fc.f] : vside[fc.f];  // the flux's upwind side (face_velocities)
            const int up = fc.is_u ? (low ? (fc.sigma > 0 ? c : C(i - 1, j)) : (fc.sigma > 0 ? C(i + 1, j) : c))
                                   : (low ? (fc.sigma > 0 ? c : C(i, j - 1)) : (fc.sigma > 0 ? C(i, j + 1) : c));
            const double K = er[up] * (fc.is_u ? dy * ku[fc.f] : dx * kv[fc.f]);
            diag += K;
            if (fc.is_u) (fc.sigma > 0 ? off_e : off_w) -= K;
            else (fc.sigma > 0 ? off_n : off_s) -= K;
          } else if (fc.kind == FaceKind::Outflow) {
            // D_c holds sigma er_b A u_src; u_src depends on the pressures of its
            // two cells: +k on the lower, -k on the upper
            const int src = fc.is_u ? usrc[fc.f] : vsrc[fc.f];
            const FaceKind sk = fc.is_u ? ukind[src] : vkind[src];
            if (sk != FaceKind::Active) continue;
            // upwind of the boundary face (its side, as in face_velocities): c
            // when leaving, the ghost when entering
            const int ghost =
                fc.is_u ? (fc.sigma > 0 ? C(i + 1, j) : C(i - 1, j)) : (fc.sigma > 0 ? C(i, j + 1) : C(i, j - 1));
            const bool low = fc.is_u ? uside[fc.f] : vside[fc.f];
            const bool leaving = fc.sigma > 0 ? low : !low;
            const double erb = leaving ? er[c] : er[ghost];
            const double k = fc.is_u ? ku[src] : kv[src];
            const double coef = fc.sigma * erb * (fc.is_u ? dy : dx) * k;
            // the source face lies on the opposite side of c: c is its upper
            // cell when fc.sigma > 0 (the boundary is c's east/north face)
            if (fc.sigma > 0) {  // src between (opposite neighbour, c): lower = neighbour, upper = c
              diag -= coef;
              if (fc.is_u) off_w += coef;
              else off_s += coef;
            } else {  // src between (c, opposite neighbour): lower = c
              diag += coef;
              if (fc.is_u) off_e -= coef;
              else off_n -= coef;
            }
          }
        }
        val[q.d] = diag;
        if (q.w >= 0) val[q.w] = off_w;
        if (q.e >= 0) val[q.e] = off_e;
        if (q.s >= 0) val[q.s] = off_s;
        if (q.n >= 0) val[q.n] = off_n;
        rhs[r] = -resid[c];
      }
    });
  }

  [[noreturn]] void fail_linear(const char* name, double error, long its) const {
    std::ostringstream o;
    o << "gas: the linear solver (" << name << ") did not converge in the step from t = " << time << " s: relative "
      << "residual " << error << " after " << its << " iterations (gas.linear_tolerance = " << spec.linear_tolerance
      << ", gas.linear_max_iterations = " << spec.linear_max_iterations
      << "); raise gas.linear_max_iterations, or set gas.linear_solver = \"direct\"";
    throw NumericalError(o.str());
  }

  // solves A dp = rhs with the current matrix; the preconditioner (or
  // factorisation) is recomputed only when need_factor is set. Returns the
  // iterations; `fresh` tells whether it was recomputed.
  long solve(bool& fresh) {
    long its = 0;
    const bool first = need_factor;
    fresh = first;
    if (first) ++totals.factorizations;
    need_factor = false;
    if (cg) {
      if (first) cg->factorize(A);
      dp = cg->solve(rhs);
      its = cg->iterations();
      if (cg->info() != Eigen::Success || !dp.allFinite()) fail_linear("conjugate gradient", cg->error(), its);
    } else if (bicg) {
      if (first) bicg->factorize(A);
      dp = bicg->solve(rhs);
      its = bicg->iterations();
      if (bicg->info() != Eigen::Success || !dp.allFinite()) fail_linear("BiCGSTAB", bicg->error(), its);
    } else {
      if (first) {
        A_col = A;
        if (ldlt) ldlt->factorize(A_col);
        else lu->factorize(A_col);
      }
      const bool ok = ldlt ? ldlt->info() == Eigen::Success : lu->info() == Eigen::Success;
      if (!ok) throw NumericalError("gas: the sparse direct factorisation failed at t = " + fmt(time) + " s");
      dp = ldlt ? Vector(ldlt->solve(rhs)) : Vector(lu->solve(rhs));
      if (!dp.allFinite())
        throw NumericalError("gas: the sparse direct solve gave non-finite values at t = " + fmt(time) + " s");
    }
    if (first) iterations_after_refresh = its;
    else if (its > 2 * iterations_after_refresh + 2) need_factor = true;
    return its;
  }

  void step() {
    const auto t0 = Clock::now();
    double linear_s = 0.0;
    ghost_scalars();
    u_old = u;
    v_old = v;
    ghost_velocities(u_old, v_old);
    mass_fluxes_all(u_old, v_old, er_n, Fu_old, Fv_old);
    explicit_terms();
    set_influx(time);
    // predictor: the pressure extrapolated from the last two levels
    if (have_prev) {
      for_rows("dpm::gas::predict", 1, ny + 1, [&](int j) {
        for (int i = 1; i <= nx; ++i) {
          const int c = C(i, j);
          const double now = p[c];
          p[c] = 2.0 * now - p_prev[c];
          p_prev[c] = now;
        }
      });
    } else {
      p_prev = p;
      have_prev = true;
    }
    GasStepStats st;
    int arg = 0;
    double before = 0.0;
    bool fresh = true;
    history_.clear();  // the residual after each correction, for the failure message
    held_step = 0;
    reversals_step = 0;
    for (int k = 0;; ++k) {
      ghost_pressure();
      face_velocities(k == 0);
      const double worst = residuals(arg);
      st.residual = worst;
      history_.push_back(worst);
      if (k == 0) st.initial_residual = worst;
      // a correction with an old factorisation that gained less than 10x: refresh it
      if (k > 0 && !fresh && worst > 0.1 * before) need_factor = true;
      before = worst;
      if (!std::isfinite(worst)) {
        const int i = arg % (nx + 2), j = arg / (nx + 2);
        throw NumericalError("gas: the state became non-finite in the step from t = " + fmt(time) + " s (cell (" +
                             std::to_string(i) + ", " + std::to_string(j) + ")); lower time.dt");
      }
      if (worst <= spec.tolerance) break;
      if (k >= spec.max_iterations) {
        const int i = arg % (nx + 2), j = arg / (nx + 2);
        std::ostringstream o;
        o << "gas: the pressure correction did not converge in " << spec.max_iterations
          << " iterations (gas.max_iterations) in the step from t = " << time << " s: the largest relative mass "
          << "residual is " << worst << " in cell (" << i << ", " << j << ") at x = " << (i - 0.5) * dx
          << " m, y = " << (j - 0.5) * dy << " m (gas.tolerance = " << spec.tolerance << ")";
        // stalled: the last kStall corrections did not halve the best
        // residual of those before them (a slowly converging step still does)
        constexpr int kStall = 10;
        const int h = static_cast<int>(history_.size());
        double recent = HUGE_VAL, earlier = HUGE_VAL;
        for (int q = 0; q < h; ++q) {
          double& best = q >= h - kStall ? recent : earlier;
          best = std::min(best, history_[q]);
        }
        if (flips_last > 0 || held_step > 0)
          o << "; the flow reversed on " << flips_last << " faces in the last correction (" << held_step
            << " faces held upwind after two reversals in this step)";
        if (h > kStall && !(recent < 0.5 * earlier))
          o << "; the residual has stopped falling (at best " << recent << " in the last " << kStall << " corrections, "
            << earlier << " before them): more iterations will not help. Lower time.dt, or "
            << "raise gas.tolerance if " << recent << " is near round-off";
        else o << "; raise gas.max_iterations or lower time.dt";
        throw NumericalError(o.str());
      }
      assemble(need_factor || spec.linear_solver == GasLinearSolver::Iterative);
      const auto l0 = Clock::now();
      st.linear_iterations += solve(fresh);
      linear_s += std::chrono::duration<double>(Clock::now() - l0).count();
      for_rows("dpm::gas::correct", 1, ny + 1, [&](int j) {
        for (int i = 1; i <= nx; ++i) p[C(i, j)] += dp[unknown[C(i, j)]];
      });
      ++st.iterations;
    }
    // the new level: ghost values for output and the next step
    ghost_velocities(u, v);
    er_n = er;
    for (int j = 1; j <= ny; ++j) {
      const double l = Fu[U(0, j)] * dy, r = -Fu[U(nx, j)] * dy;
      st.inflow += std::max(l, 0.0) + std::max(r, 0.0);
      st.outflow += std::max(-l, 0.0) + std::max(-r, 0.0);
    }
    for (int i = 1; i <= nx; ++i) {
      const double b = Fv[V(i, 0)] * dx, t = -Fv[V(i, ny)] * dx;
      st.inflow += std::max(b, 0.0) + std::max(t, 0.0);
      st.outflow += std::max(-b, 0.0) + std::max(-t, 0.0);
    }
    for_rows("dpm::gas::courant", 1, ny + 1, [&](int j) {
      double worst = 0.0;
      for (int i = 1; i <= nx; ++i) {
        const double cu = std::max(std::fabs(u[U(i - 1, j)]), std::fabs(u[U(i, j)])) * dt / dx;
        const double cv = std::max(std::fabs(v[V(i, j - 1)]), std::fabs(v[V(i, j)])) * dt / dy;
        worst = std::max(worst, cu + cv);
      }
      row_courant[j] = worst;
    });
    for (int j = 1; j <= ny; ++j) st.courant = std::max(st.courant, row_courant[j]);
    time = (steps + 1) * dt;
    ++steps;
    totals.steps = steps;
    totals.iterations += st.iterations;
    totals.linear_iterations += st.linear_iterations;
    totals.held_faces += held_step;
    totals.reversals += reversals_step;
    totals.held_steps += held_step > 0 ? 1 : 0;
    totals.inflow_mass += st.inflow * dt;
    totals.outflow_mass += st.outflow * dt;
    totals.linear_seconds += linear_s;
    totals.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    last = st;
    if (st.courant > 1.0)
      throw NumericalError("gas: the Courant number (|u| dt/dx + |v| dt/dy of a cell) reached " + fmt(st.courant) +
                           " at t = " + fmt(time) + " s; the explicit convection needs at most 1: lower time.dt");
  }

  double mass() const {
    double m = 0.0;
    for (int j = 1; j <= ny; ++j)
      for (int i = 1; i <= nx; ++i) m += er[C(i, j)];
    return m * dx * dy;
  }
};

GasSolver::GasSolver(const GasSpec& spec, double width, double height, double dt, double gravity, bool parallel)
    : m_(std::make_unique<Impl>(spec, width, height, dt, gravity, parallel)) {}
GasSolver::~GasSolver() = default;

int GasSolver::nx() const { return m_->nx; }
int GasSolver::ny() const { return m_->ny; }
double GasSolver::dx() const { return m_->dx; }
double GasSolver::dy() const { return m_->dy; }
double GasSolver::dt() const { return m_->dt; }
double GasSolver::gravity() const { return m_->g; }
const GasSpec& GasSolver::spec() const { return m_->spec; }
CellFlag GasSolver::flag(int i, int j) const { return m_->flag[m_->C(i, j)]; }

double& GasSolver::void_fraction(int i, int j) { return m_->eps[m_->C(i, j)]; }
double& GasSolver::exchange_coefficient(int i, int j) { return m_->beta[m_->C(i, j)]; }
double& GasSolver::source_x(int i, int j) { return m_->sx[m_->C(i, j)]; }
double& GasSolver::source_y(int i, int j) { return m_->sy[m_->C(i, j)]; }
double& GasSolver::face_exchange_u(int i, int j) { return m_->fbu[m_->U(i, j)]; }
double& GasSolver::face_source_u(int i, int j) { return m_->fsu[m_->U(i, j)]; }
double& GasSolver::face_exchange_v(int i, int j) { return m_->fbv[m_->V(i, j)]; }
double& GasSolver::face_source_v(int i, int j) { return m_->fsv[m_->V(i, j)]; }

void GasSolver::initialize() { m_->initialize(); }
void GasSolver::step() { m_->step(); }
double GasSolver::time() const { return m_->time; }
long GasSolver::step_count() const { return m_->steps; }

double GasSolver::pressure(int i, int j) const { return m_->pref + m_->p[m_->C(i, j)]; }
double GasSolver::density(int i, int j) const { return m_->rho[m_->C(i, j)]; }
double GasSolver::void_fraction_at(int i, int j) const { return m_->eps[m_->C(i, j)]; }
double GasSolver::u(int i, int j) const { return m_->u[m_->U(i, j)]; }
double GasSolver::v(int i, int j) const { return m_->v[m_->V(i, j)]; }
double GasSolver::dpdx(int i, int j) const { return (m_->p[m_->C(i + 1, j)] - m_->p[m_->C(i, j)]) / m_->dx; }
double GasSolver::dpdy(int i, int j) const { return (m_->p[m_->C(i, j + 1)] - m_->p[m_->C(i, j)]) / m_->dy; }
double GasSolver::u_centre(int i, int j) const { return 0.5 * (u(i - 1, j) + u(i, j)); }
double GasSolver::v_centre(int i, int j) const { return 0.5 * (v(i, j - 1) + v(i, j)); }
double GasSolver::node_u(int i, int j) const { return 0.5 * (u(i, j) + u(i, j + 1)); }
double GasSolver::node_v(int i, int j) const { return 0.5 * (v(i, j) + v(i + 1, j)); }
double GasSolver::node_dpdx(int i, int j) const { return 0.5 * (dpdx(i, j) + dpdx(i, j + 1)); }
double GasSolver::node_dpdy(int i, int j) const { return 0.5 * (dpdy(i, j) + dpdy(i + 1, j)); }
double GasSolver::node_void_fraction(int i, int j) const {
  return 0.25 * (void_fraction_at(i, j) + void_fraction_at(i + 1, j) + void_fraction_at(i, j + 1) +
                 void_fraction_at(i + 1, j + 1));
}

void GasSolver::set_pressure(int i, int j, double p) {
  m_->p[m_->C(i, j)] = p - m_->pref;
  m_->have_prev = false;
  m_->ghost_pressure();
  m_->er_n = m_->er;
}
void GasSolver::set_u(int i, int j, double value) { m_->u[m_->U(i, j)] = value; }
void GasSolver::set_v(int i, int j, double value) { m_->v[m_->V(i, j)] = value; }

double GasSolver::pressure_at(double x, double y) const {
  const Impl& m = *m_;
  const GridWeights w =
      grid_weights(centre_axis_weight(x, m.dx, 1.0 / m.dx, m.nx), centre_axis_weight(y, m.dy, 1.0 / m.dy, m.ny));
  return w.w[0][0] * pressure(w.i, w.j) + w.w[1][0] * pressure(w.i + 1, w.j) + w.w[1][1] * pressure(w.i + 1, w.j + 1) +
         w.w[0][1] * pressure(w.i, w.j + 1);
}
double GasSolver::gas_mass() const { return m_->mass(); }
const GasStepStats& GasSolver::last_step() const { return m_->last; }
const GasTotals& GasSolver::totals() const { return m_->totals; }
double GasSolver::influx_velocity(std::size_t segment, double t) const {
  return m_->spec.boundaries.at(segment).influx_velocity(t, m_->dt);
}

std::size_t GasSolver::bytes() const {
  const Impl& m = *m_;
  std::size_t b = 0;
  for (auto* a : {&m.eps,   &m.beta, &m.sx,     &m.sy,    &m.p,  &m.rho,    &m.er,  &m.er_n, &m.resid, &m.txx,
                  &m.tyy,   &m.txy,  &m.u,      &m.u_old, &m.Fu, &m.Fu_old, &m.Ru,  &m.ku,   &m.uin,   &m.v,
                  &m.v_old, &m.Fv,   &m.Fv_old, &m.Rv,    &m.kv, &m.vin,    &m.fbu, &m.fsu,  &m.fbv,   &m.fsv})
    b += a->size() * sizeof(double);
  b += m.flag.size() * (sizeof(CellFlag) + 2 * sizeof(int)) + (m.ukind.size() + m.vkind.size()) * (1 + sizeof(int));
  // matrix (value + index), its column-major copy, and the factor or preconditioner
  const std::size_t entry = sizeof(double) + sizeof(int);
  b += static_cast<std::size_t>(m.A.nonZeros() + m.A_col.nonZeros()) * entry;
  if (m.ldlt) b += static_cast<std::size_t>(m.ldlt->matrixL().nestedExpression().nonZeros()) * entry;
  else if (m.lu) b += static_cast<std::size_t>(m.lu->nnzL() + m.lu->nnzU()) * entry;
  else b += 3 * static_cast<std::size_t>(m.A.nonZeros()) * entry;  // incomplete factor with its fill, about
  return b;
}

}  // namespace dpm
