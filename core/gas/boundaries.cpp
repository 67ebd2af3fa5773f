// The boundary conditions of the gas (thesis ch. 3 §5, table 3.1): the
// cell flags from the boundary segments, the kind of every normal face, the
// ghost layer's values and the influx velocities.
#include <algorithm>

#include "core/gas/gas_state.hpp"

namespace dpm {

namespace {

// (along, across) -> (i, j) for the faces normal to `axis`.
inline void at(int axis, int along, int across, int& i, int& j) {
  i = axis == 0 ? along : across;
  j = axis == 0 ? across : along;
}

}  // namespace

// Flags: interior, corners, then the segments (uncovered: no-slip wall).
void GasSolver::Impl::set_flags() {
  const int nx = grid.nx, ny = grid.ny;
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) flag[C(i, j)] = CellFlag::Interior;
  for (int c : {C(0, 0), C(nx + 1, 0), C(0, ny + 1), C(nx + 1, ny + 1)}) flag[c] = CellFlag::Corner;
  for (size_t k = 0; k < spec.boundaries.size(); ++k) {
    const GasBoundarySpec& b = spec.boundaries[k];
    const bool horizontal = b.side == GasSide::Bottom || b.side == GasSide::Top;
    const int n = horizontal ? nx : ny;
    const double hstep = horizontal ? grid.dx : grid.dy;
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
      segment[c] = static_cast<int>(k);
    }
  }
}

// The kind of every normal face (interior faces active, boundary faces by
// the ghost cell beyond them), the face a continuous-outflow face repeats,
// and whether the pressure system is symmetric.
void GasSolver::Impl::set_face_kinds() {
  auto kind_of = [&](int ghost) {
    switch (flag[ghost]) {
      case CellFlag::Pressure: return FaceKind::Active;
      case CellFlag::Influx: return FaceKind::Influx;
      case CellFlag::Outflow: return FaceKind::Outflow;
      default: return FaceKind::Wall;
    }
  };
  for (int d = 0; d < 2; ++d) {
    FaceField& F = face[d];
    const int e = 1 - d, n = grid.n(d);
    for (int m = 1; m <= grid.n(e); ++m) {
      int i, j;
      for (int a = 1; a < n; ++a) {
        at(d, a, m, i, j);
        F.kind[grid.face(d, i, j)] = FaceKind::Active;
      }
      for (const int a : {0, n}) {
        at(d, a, m, i, j);
        const int f = grid.face(d, i, j);
        int gi, gj, si, sj;
        at(d, a == 0 ? 0 : n + 1, m, gi, gj);  // the ghost cell beyond the face
        at(d, a == 0 ? 1 : n - 1, m, si, sj);  // the face behind it
        F.kind[f] = kind_of(C(gi, gj));
        F.copy_from[f] = grid.face(d, si, sj);
        if (flag[C(gi, gj)] == CellFlag::Outflow) symmetric = false;
      }
    }
  }
}

// eps, beta and the sources in the ghost layer: influx cells carry their
// segment's void fraction, all others copy the interior neighbour; corners
// the mean of their two neighbours' void fractions.
void GasSolver::Impl::ghost_scalars() {
  const int nx = grid.nx, ny = grid.ny;
  auto side = [&](int i, int j, int n1) {
    const int c = C(i, j);
    void_fraction[c] = flag[c] == CellFlag::Influx ? spec.boundaries[segment[c]].void_fraction : void_fraction[n1];
    exchange[c] = exchange[n1];
    source[0][c] = source[0][n1];
    source[1][c] = source[1][n1];
  };
  for (int j = 1; j <= ny; ++j) {
    side(0, j, C(1, j));
    side(nx + 1, j, C(nx, j));
  }
  for (int i = 1; i <= nx; ++i) {
    side(i, 0, C(i, 1));
    side(i, ny + 1, C(i, ny));
  }
  auto corner = [&](int i, int j, int a, int b) {
    const int c = C(i, j);
    void_fraction[c] = 0.5 * (void_fraction[a] + void_fraction[b]);
    exchange[c] = source[0][c] = source[1][c] = 0.0;
  };
  corner(0, 0, C(1, 0), C(0, 1));
  corner(nx + 1, 0, C(nx, 0), C(nx + 1, 1));
  corner(0, ny + 1, C(1, ny + 1), C(0, ny));
  corner(nx + 1, ny + 1, C(nx, ny + 1), C(nx + 1, ny));
}

// Pressure in the ghost layer: prescribed in pressure cells, copied from the
// interior at influx and outflow cells, extrapolated linearly behind walls
// (so that grad p at a wall face continues the interior one); then rho
// (eq 3.3) and eps rho everywhere.
void GasSolver::Impl::ghost_pressure() {
  const int nx = grid.nx, ny = grid.ny;
  auto side = [&](int i, int j, int n1, int n2) {
    const int c = C(i, j);
    switch (flag[c]) {
      case CellFlag::Pressure: pressure[c] = spec.boundaries[segment[c]].pressure - reference_pressure; break;
      case CellFlag::Influx:
      case CellFlag::Outflow: pressure[c] = pressure[n1]; break;
      default: pressure[c] = 2.0 * pressure[n1] - pressure[n2]; break;
    }
  };
  for (int j = 1; j <= ny; ++j) {
    side(0, j, C(1, j), C(2, j));
    side(nx + 1, j, C(nx, j), C(nx - 1, j));
  }
  for (int i = 1; i <= nx; ++i) {
    side(i, 0, C(i, 1), C(i, 2));
    side(i, ny + 1, C(i, ny), C(i, ny - 1));
  }
  auto corner = [&](int i, int j, int a, int b) { pressure[C(i, j)] = 0.5 * (pressure[a] + pressure[b]); };
  corner(0, 0, C(1, 0), C(0, 1));
  corner(nx + 1, 0, C(nx, 0), C(nx + 1, 1));
  corner(0, ny + 1, C(1, ny + 1), C(0, ny));
  corner(nx + 1, ny + 1, C(nx, ny + 1), C(nx + 1, ny));
  const int NC = static_cast<int>(pressure.size());
  for (int c = 0; c < NC; ++c) {
    density[c] = compressibility * (reference_pressure + pressure[c]);
    mass_density[c] = void_fraction[c] * density[c];
  }
}

// The prescribed normal faces for the step that starts at `t`: the
// segment's superficial velocity over its void fraction, into the domain.
void GasSolver::Impl::set_influx(double t) {
  for (int d = 0; d < 2; ++d) {
    FaceField& F = face[d];
    const int n = grid.n(d);
    for (int m = 1; m <= grid.n(1 - d); ++m)
      for (const int a : {0, n}) {
        int i, j, gi, gj;
        at(d, a, m, i, j);
        at(d, a == 0 ? 0 : n + 1, m, gi, gj);
        const int f = grid.face(d, i, j);
        if (F.kind[f] != FaceKind::Influx) continue;
        const GasBoundarySpec& b = spec.boundaries[segment[C(gi, gj)]];
        const double sign = a == 0 ? 1.0 : -1.0;
        F.prescribed[f] = sign * b.influx_velocity(t, dt) / b.void_fraction;  // interstitial = superficial / eps
      }
  }
}

// Velocities outside the normal faces: faces beyond the ghost layer repeat
// the boundary face (zero gradient), tangential velocities in the ghost
// layer mirror the interior: -u (zero at the boundary) behind no-slip walls
// and influx cells, +u (no shear) behind free-slip walls, pressure and
// outflow cells. Where two ghost cells of different kinds meet, no-slip and
// influx win.
void GasSolver::Impl::ghost_velocities(std::vector<double>& u, std::vector<double>& v) const {
  auto sticks = [&](int c) { return flag[c] == CellFlag::NoSlip || flag[c] == CellFlag::Influx; };
  std::vector<double>* q[2] = {&u, &v};
  for (int d = 0; d < 2; ++d) {
    std::vector<double>& w = *q[d];
    const int e = 1 - d, n = grid.n(d), ne = grid.n(e);
    int i, j, i2, j2;
    for (int m = 1; m <= ne; ++m) {
      at(d, -1, m, i, j);
      at(d, 0, m, i2, j2);
      w[grid.face(d, i, j)] = w[grid.face(d, i2, j2)];
      at(d, n + 1, m, i, j);
      at(d, n, m, i2, j2);
      w[grid.face(d, i, j)] = w[grid.face(d, i2, j2)];
    }
    for (int a = -1; a <= n + 1; ++a) {
      // the two ghost cells the tangential face (a, ghost row) lies between
      const bool a_ok = a >= 1 && a <= n, b_ok = a + 1 >= 1 && a + 1 <= n;
      const int ca = std::max(0, std::min(n + 1, a)), cb = std::max(0, std::min(n + 1, a + 1));
      for (const int ghost : {0, ne + 1}) {
        int ai, aj, bi, bj, fi, fj, si, sj;
        at(d, ca, ghost, ai, aj);
        at(d, cb, ghost, bi, bj);
        at(d, a, ghost, fi, fj);
        at(d, a, ghost == 0 ? 1 : ne, si, sj);
        const double mirror = (a_ok && sticks(C(ai, aj))) || (b_ok && sticks(C(bi, bj))) ? -1.0 : 1.0;
        w[grid.face(d, fi, fj)] = mirror * w[grid.face(d, si, sj)];
      }
    }
  }
}

}  // namespace dpm
