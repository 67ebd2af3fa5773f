#pragma once
// The lift forces and the rotational drag of the riser model (thesis ch. 7
// §2.2) on every particle. Label family: dpm::coupling.
#include <Kokkos_Core.hpp>

#include "kernels/common/particle_views.hpp"
#include "kernels/coupling/fields.hpp"
#include "kernels/coupling/grid.hpp"
#include "kernels/laws/lift.hpp"

namespace dpm {
// The lift effects of ch. 7 §2.2 (kernels/laws/lift.hpp), each only when
// the scene switches it on: Saffman (shear) lift with the gas vorticity
// (eq 7.5), Magnus (rotation) lift with the spin relative to the gas (eqs
// 7.6-7.7), both added to fext, and the rotational drag torque (eq 7.8) into
// text. The slip, rho_g and the vorticity are interpolated to the particle
// (vorticity at the grid nodes from the face velocities). The thesis spreads
// only the drag onto the gas (eq 3.11); `lift`, when not empty, receives
// each particle's lift force for its reaction on the gas in the next step
// (effects.lift_reaction, spread_lift_reaction in
// kernels/coupling/reaction.hpp). The torque has no reaction: the gas model
// carries no angular momentum.
struct LiftLaws {
  bool saffman = false, magnus = false, torque = false;
  bool thesis_shear = false;  // effects.lift_shear = "thesis": eq 7.5 as printed, chi = du_y/dx
  double viscosity = 1.8e-5;
  bool any() const { return saffman || magnus || torque; }
};
template <class Space, int D, class Layout>
void gas_lift(const ParticleViews<Space, D, Layout>& p, const CouplingGrid& g, const LiftLaws& laws,
              const GasFields<Space>& f, const Kokkos::View<double* [D], typename Space::memory_space>& fext,
              const Kokkos::View<double * [SpinDim<D>::value], typename Space::memory_space>& text,
              const Kokkos::View<double* [D], typename Space::memory_space>& lift = {}) {
  constexpr int R = SpinDim<D>::value;
  auto x = p.x;
  auto vel = p.v;
  auto spin = p.w;
  auto rad = p.radius;
  auto rho = f.rho;
  auto u = f.u;
  auto v = f.v;
  const CouplingGrid G = g;
  const LiftLaws L = laws;
  auto keep = lift;
  const bool react = lift.extent(0) > 0;
  Kokkos::parallel_for(
      "dpm::coupling::lift", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int a = static_cast<int>(ii);
        const double px = x(a, 0), py = x(a, 1), d = 2.0 * rad(a);
        const double ra = interpolate(G.cell_weights(px, py), [&](int i, int j) { return rho(G.cell(i, j)); });
        Vec<D> slip;
        slip[0] = interpolate(G.u_weights(px, py), [&](int i, int j) { return u(G.uface(i, j)); }) - vel(a, 0);
        slip[1] = interpolate(G.v_weights(px, py), [&](int i, int j) { return v(G.vface(i, j)); }) - vel(a, 1);
        if (D == 3) slip[D - 1] = -vel(a, D - 1);
        // the gas vorticity dv/dx - du/dy at the grid nodes (the ghost
        // velocities carry the wall conditions)
        const double wz = interpolate(G.node_weights(px, py), [&](int i, int j) {
          return (v(G.vface(i + 1, j)) - v(G.vface(i, j))) / G.dx - (u(G.uface(i, j + 1)) - u(G.uface(i, j))) / G.dy;
        });
        // eq 7.5's chi = du_y/dx at the nodes (its first term)
        const double chi =
            L.saffman && L.thesis_shear
                ? interpolate(G.node_weights(px, py),
                              [&](int i, int j) { return (v(G.vface(i + 1, j)) - v(G.vface(i, j))) / G.dx; })
                : 0.0;
        Spin<D> wg = Spin<D>::zero();  // the 2-D gas vorticity is along z
        wg[R - 1] = wz;
        Spin<D> wp;
        for (int k = 0; k < R; ++k) wp[k] = spin(a, k);
        const Spin<D> wr = relative_spin(wp, wg);
        Vec<D> F = Vec<D>::zero();
        if (L.saffman)
          F = F + (L.thesis_shear ? thesis_shear_lift_force<D>(slip, chi, d, ra, L.viscosity)
                                  : saffman_lift_force<D>(slip, wg, d, ra, L.viscosity));
        if (L.magnus) F = F + magnus_lift_force<D>(slip, wr, d, ra, L.viscosity);
        for (int k = 0; k < D; ++k) fext(a, k) += F[k];
        if (react)
          for (int k = 0; k < D; ++k) keep(a, k) = F[k];
        if (L.torque) {  // text exists only then
          const Spin<D> T = rotational_drag_torque(wr, d, ra, L.viscosity);
          for (int k = 0; k < R; ++k) text(a, k) = T[k];
        }
      });
}

}  // namespace dpm
