// The momentum equations of the gas (thesis eq 3.2) on the faces of the
// staggered grid, one code path for the u faces (axis 0) and the v faces
// (axis 1): the viscous stresses (eq 3.4), the explicit terms of the old
// time level (convection, first-order upwind or van Leer, and viscous
// stress), the face velocities as functions of the new pressures, and the
// upwind mass fluxes of the pressure correction.
#include "core/gas/gas_state.hpp"
#include "kernels/laws/gas.hpp"

namespace dpm {

namespace {

// (along, across) -> (i, j) for the faces normal to `axis`.
inline void at(int axis, int along, int across, int& i, int& j) {
  i = axis == 0 ? along : across;
  j = axis == 0 ? across : along;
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

// The convective fluxes through the two faces of a face's control volume
// that are normal to one axis, and the convected values there.
struct AxisFlux {
  double plus, minus;    // mass flows through the + and - faces, kg/(m s)
  double vplus, vminus;  // the convected velocity there
};

}  // namespace

// mass fluxes (eps rho)_upwind velocity per area on every face of the arrays
void GasSolver::Impl::mass_fluxes_all(const std::vector<double>& u, const std::vector<double>& v,
                                      const std::vector<double>& er, std::vector<double>& fu,
                                      std::vector<double>& fv) const {
  const std::vector<double>* w[2] = {&u, &v};
  std::vector<double>* F[2] = {&fu, &fv};
  for (int d = 0; d < 2; ++d) {
    const std::vector<double>& q = *w[d];
    std::vector<double>& f = *F[d];
    const int e = 1 - d, n = grid.n(d), ne = grid.n(e), step = grid.cell_step(d);
    // the normal faces, along 0..n, across 0..ne+1, in rows j
    const int jmax = d == 0 ? ne + 1 : n, imax = d == 0 ? n : ne + 1;
    rows("dpm::gas::mass_flux", 0, jmax + 1, [&](int j) {
      for (int i = 0; i <= imax; ++i) {
        const int k = grid.face(d, i, j), c = C(i, j);
        f[k] = (q[k] >= 0.0 ? er[c] : er[c + step]) * q[k];
      }
    });
    // beyond the ends along the axis: the boundary face's flux
    for (int m = 0; m <= ne + 1; ++m) {
      int i, j, i2, j2;
      at(d, -1, m, i, j);
      at(d, 0, m, i2, j2);
      f[grid.face(d, i, j)] = f[grid.face(d, i2, j2)];
      at(d, n + 1, m, i, j);
      at(d, n, m, i2, j2);
      f[grid.face(d, i, j)] = f[grid.face(d, i2, j2)];
    }
  }
}

// The viscous stresses of eq 3.4 with zero bulk viscosity, times eps, from
// the old velocities: normal stresses at the cells, shear at the nodes.
void GasSolver::Impl::viscous_stresses() {
  const std::vector<double>& uo = face[0].velocity_old;
  const std::vector<double>& vo = face[1].velocity_old;
  const int nx = grid.nx, ny = grid.ny;
  const double dx = grid.dx, dy = grid.dy, mu = viscosity;
  const double two3 = 2.0 / 3.0;
  rows("dpm::gas::stress", 0, ny + 2, [&](int j) {
    for (int i = 0; i <= nx + 1; ++i) {
      const int c = C(i, j);
      const double dudx = (uo[U(i, j)] - uo[U(i - 1, j)]) / dx, dvdy = (vo[V(i, j)] - vo[V(i, j - 1)]) / dy;
      const double div = dudx + dvdy;
      normal_stress[0][c] = void_fraction[c] * mu * (2.0 * dudx - two3 * div);
      normal_stress[1][c] = void_fraction[c] * mu * (2.0 * dvdy - two3 * div);
    }
    if (j <= ny)
      for (int i = 0; i <= nx; ++i) {
        const double en = 0.25 * (void_fraction[C(i, j)] + void_fraction[C(i + 1, j)] + void_fraction[C(i, j + 1)] +
                                  void_fraction[C(i + 1, j + 1)]);
        shear_stress[N(i, j)] = en * mu * ((uo[U(i, j + 1)] - uo[U(i, j)]) / dy + (vo[V(i + 1, j)] - vo[V(i, j)]) / dx);
      }
  });
}

// The explicit terms R of the active faces normal to `axis` (old time
// level): R = -convection + viscous stress + the sources of the cells and
// of the particles (per face). The face's control volume spans its two
// cells a (lower) and b (upper); along the axis its faces carry the mean
// mass flux of the neighbouring normal faces, across it the mean of the
// cross faces of a and b.
template <int d>
void GasSolver::Impl::explicit_terms() {
  constexpr int e = 1 - d;
  const FaceField& along = face[d];
  const FaceField& across = face[e];
  const std::vector<double>& q = along.velocity_old;
  FaceField& out = face[d];
  const double vol = grid.dx * grid.dy;
  const int jlo = d == 0 ? 1 : 0, jhi = grid.ny, ilo = d == 0 ? 0 : 1, ihi = grid.nx;
  rows("dpm::gas::explicit", jlo, jhi + 1, [&](int j) {
    for (int i = ilo; i <= ihi; ++i) {
      const int f = grid.face(d, i, j);
      if (out.kind[f] != FaceKind::Active) continue;
      const int ia = i, ja = j, ib = i + (d == 0), jb = j + (d == 1);  // the cells a and b
      const int pos[2] = {i, j};                                       // the face's index along each axis
      const double up = q[f];
      AxisFlux flux[2];
      // along the axis: the neighbouring normal faces
      {
        const int s = grid.face_step(d, d), a = pos[d], hi = grid.n(d) + 1;
        AxisFlux& x = flux[d];
        x.plus = 0.5 * (along.mass_flux_old[f] + along.mass_flux_old[f + s]) * grid.h(e);
        x.minus = 0.5 * (along.mass_flux_old[f - s] + along.mass_flux_old[f]) * grid.h(e);
        x.vplus = face_value(tvd, x.plus, q[f - s], true, up, q[f + s], a + 2 <= hi ? q[f + 2 * s] : 0.0, a + 2 <= hi);
        x.vminus =
            face_value(tvd, x.minus, a - 2 >= -1 ? q[f - 2 * s] : 0.0, a - 2 >= -1, q[f - s], up, q[f + s], true);
      }
      // across it: the cross faces of the cells a and b
      {
        const int s = grid.face_step(d, e), a = pos[e], hi = grid.n(e) + 1;
        const int fa = grid.face(e, ia, ja), fb = grid.face(e, ib, jb), se = grid.face_step(e, e);
        AxisFlux& x = flux[e];
        x.plus = 0.5 * (across.mass_flux_old[fa] + across.mass_flux_old[fb]) * grid.h(d);
        x.minus = 0.5 * (across.mass_flux_old[fa - se] + across.mass_flux_old[fb - se]) * grid.h(d);
        x.vplus = face_value(tvd, x.plus, q[f - s], true, up, q[f + s], a + 2 <= hi ? q[f + 2 * s] : 0.0, a + 2 <= hi);
        x.vminus = face_value(tvd, x.minus, a - 2 >= 0 ? q[f - 2 * s] : 0.0, a - 2 >= 0, q[f - s], up, q[f + s], true);
      }
      const double conv = (flux[0].plus * (flux[0].vplus - up) - flux[0].minus * (flux[0].vminus - up) +
                           flux[1].plus * (flux[1].vplus - up) - flux[1].minus * (flux[1].vminus - up)) /
                          vol;
      // viscous: the normal stress along the axis, the shear across it
      const int ca = C(ia, ja), cb = C(ib, jb), node = N(i, j);
      const double normal = (normal_stress[d][cb] - normal_stress[d][ca]) / grid.h(d);
      const double shear = (shear_stress[node] - shear_stress[node - grid.node_step(e)]) / grid.h(e);
      const double visc = d == 0 ? normal + shear : shear + normal;
      const double src = 0.5 * (source[d][ca] + source[d][cb]) + out.source[f];
      out.explicit_terms[f] = -conv + visc + src;
    }
  });
}

// Face velocities from the momentum equation at the current pressures:
// (eps rho)_f (w - w_old) / dt = R - beta_f w - eps_f dp/dh (- (eps rho)_f g
// on the v faces); the prescribed faces take their values. Then the
// continuous-outflow faces repeat the face behind them.
template <int d>
void GasSolver::Impl::face_velocities() {
  FaceField& F = face[d];
  const double h = grid.h(d);
  const int step = grid.cell_step(d);
  const int jlo = d == 0 ? 1 : 0, jhi = grid.ny, ilo = d == 0 ? 0 : 1, ihi = grid.nx;
  rows("dpm::gas::momentum", jlo, jhi + 1, [&](int j) {
    for (int i = ilo; i <= ihi; ++i) {
      const int f = grid.face(d, i, j), a = C(i, j), b = a + step;
      switch (F.kind[f]) {
        case FaceKind::Active: {
          const double erf = 0.5 * (mass_density[a] + mass_density[b]);
          const double ef = 0.5 * (void_fraction[a] + void_fraction[b]);
          const double den = erf + dt * (0.5 * (exchange[a] + exchange[b]) + F.exchange[f]);
          const double rhs = d == 1 ? F.explicit_terms[f] - erf * gravity : F.explicit_terms[f];
          F.velocity[f] = (erf * F.velocity_old[f] + dt * rhs - dt * ef * (pressure[b] - pressure[a]) / h) / den;
          F.pressure_slope[f] = dt * ef / (h * den);
          break;
        }
        case FaceKind::Influx: F.velocity[f] = F.prescribed[f]; break;
        case FaceKind::Wall: F.velocity[f] = 0.0; break;
        default: break;
      }
    }
  });
  const int n = grid.n(d);
  for (int m = 1; m <= grid.n(1 - d); ++m)
    for (const int along : {0, n}) {
      int i, j;
      at(d, along, m, i, j);
      const int f = grid.face(d, i, j);
      if (F.kind[f] == FaceKind::Outflow) F.velocity[f] = F.velocity[F.copy_from[f]];
    }
}

// The mass fluxes of the normal faces of interior cells, upwind by each
// face's side (set from the velocities when `first`, the first iterate of
// the step; later iterates follow upwind_side, kernels/laws/gas.hpp).
// Adds the faces whose flow reversed to flips_last and those held from now
// on to held_step.
template <int d>
void GasSolver::Impl::upwind_mass_fluxes(bool first) {
  FaceField& F = face[d];
  const int step = grid.cell_step(d);
  const int jlo = d == 0 ? 1 : 0, jhi = grid.ny, ilo = d == 0 ? 0 : 1, ihi = grid.nx;
  rows("dpm::gas::mass_flux", jlo, jhi + 1, [&](int j) {
    // op(face, lower cell) on every normal face of the row
    auto each_face = [&](auto&& op) {
      for (int i = ilo; i <= ihi; ++i) op(grid.face(d, i, j), C(i, j));
    };
    if (first) each_face([&](int f, int) { upwind_side(true, F.velocity[f], F.upwind_lower[f], F.reversals[f]); });
    // the fluxes by the sides in use, and whether a face's flow now runs
    // against its side (rare): only then are the row's sides updated and
    // its fluxes computed again
    int against = 0;
    auto fluxes = [&](int f, int c) {
      const double w = F.velocity[f];
      against |= (w >= 0.0) != (F.upwind_lower[f] != 0);
      F.mass_flux[f] = (F.upwind_lower[f] ? mass_density[c] : mass_density[c + step]) * w;
    };
    each_face(fluxes);
    int flips = 0, held = 0;
    if (against) {
      each_face([&](int f, int) {
        const int before = F.reversals[f];
        flips += upwind_side(false, F.velocity[f], F.upwind_lower[f], F.reversals[f]) ? 1 : 0;
        held += (before < 2 && F.reversals[f] == 2) ? 1 : 0;  // held from now on
      });
      each_face(fluxes);
    }
    row_flips[j] = flips;
    row_held[j] = held;
  });
  for (int j = jlo; j <= jhi; ++j) {
    flips_last += row_flips[j];
    held_step += row_held[j];
  }
}

template void GasSolver::Impl::explicit_terms<0>();
template void GasSolver::Impl::explicit_terms<1>();
template void GasSolver::Impl::face_velocities<0>();
template void GasSolver::Impl::face_velocities<1>();
template void GasSolver::Impl::upwind_mass_fluxes<0>(bool);
template void GasSolver::Impl::upwind_mass_fluxes<1>(bool);

}  // namespace dpm
