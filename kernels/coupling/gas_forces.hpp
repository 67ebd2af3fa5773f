#pragma once
// The gas force on every particle (thesis eq 2.66: drag and pressure
// gradient) and the kick it gives. Label family: dpm::coupling.
#include <Kokkos_Core.hpp>

#include "kernels/common/binning.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/coupling/drag.hpp"
#include "kernels/coupling/fields.hpp"
#include "kernels/coupling/grid.hpp"

namespace dpm {
// The first kick of a step, fused into gas_forces when no other force is
// added to the gas force before it (no lift effect): gas_kick's update with
// the same h, g and booked work, applied as soon as the force is known.
template <class Space>
struct FusedKick {
  bool apply = false;
  double h = 0.0, g = 0.0;
  Kokkos::View<double*, typename Space::memory_space> work;  // gas_kick's gas_work
};

// Step 4: the gas force on every particle (eq 2.66 without gravity),
// F_a = K_a (u(x_a) - v_a) - V_p grad p(x_a), with the gas state after the
// gas step, into fext. Terms the scene switches off are not evaluated. With
// the drag on, the u and v weights are those drag_coefficients kept in fw
// for the same positions (the same bits as computing them again); with
// kick.apply the kick of gas_kick follows in the same pass.
template <class Space, int D, class Layout>
void gas_forces(const ParticleViews<Space, D, Layout>& p, const CellList<Space>& cl, const CouplingGrid& g,
                const GasLaws& laws, const GasFields<Space>& f,
                const Kokkos::View<double*, typename Space::memory_space>& K, const FaceWeights<Space>& fw,
                const Kokkos::View<double* [D], typename Space::memory_space>& fext,
                const FusedKick<Space>& kick = {}) {
  auto sorted = cl.sorted;
  auto x = p.x;
  auto vel = p.v;
  auto rad = p.radius;
  auto mass = p.mass;
  auto u = f.u;
  auto v = f.v;
  auto pg = f.p;
  auto wk = fw.k;
  auto wf = fw.f;
  auto work = kick.work;
  const CouplingGrid G = g;
  const bool drag = laws.drag, pressure = laws.pressure, apply = kick.apply;
  const double h = kick.h, gy = kick.g;
  Kokkos::parallel_for(
      "dpm::coupling::gas_forces", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long e) {
        // with the drag on, entry e of fw is particle sorted(e); else the
        // particles in their own order
        const int a = drag ? sorted(e) : static_cast<int>(e);
        GridWeights wu, wv;
        if (drag) {  // fw holds (u i, u j, v i, v j) and their fractions
          wu = grid_weights(AxisWeight{wk(e, 0), wf(e, 0)}, AxisWeight{wk(e, 1), wf(e, 1)});
          wv = grid_weights(AxisWeight{wk(e, 2), wf(e, 2)}, AxisWeight{wk(e, 3), wf(e, 3)});
        } else {
          const double px = x(a, 0), py = x(a, 1);
          wu = G.u_weights(px, py);
          wv = G.v_weights(px, py);
        }
        double F[D];
        for (int k = 0; k < D; ++k) F[k] = 0.0;
        if (drag) {
          const double Ka = K(a);
          F[0] = Ka * (interpolate(wu, [&](int i, int j) { return u(G.uface(i, j)); }) - vel(a, 0));
          F[1] = Ka * (interpolate(wv, [&](int i, int j) { return v(G.vface(i, j)); }) - vel(a, 1));
          if (D == 3) F[D - 1] = -Ka * vel(a, D - 1);
        }
        if (pressure) {
          const double vp = particle_volume(rad(a));
          // grad p on the faces, from the cells on either side
          F[0] -= vp * interpolate(wu, [&](int i, int j) { return (pg(G.cell(i + 1, j)) - pg(G.cell(i, j))) / G.dx; });
          F[1] -= vp * interpolate(wv, [&](int i, int j) { return (pg(G.cell(i, j + 1)) - pg(G.cell(i, j))) / G.dy; });
        }
        for (int k = 0; k < D; ++k) fext(a, k) = F[k];
        if (apply) {  // gas_kick without a torque
          const double inv_m = 1.0 / mass(a);
          double pw = 0.0;
          for (int k = 0; k < D; ++k) {
            const double v0 = vel(a, k);
            const double v1 = v0 + (F[k] * inv_m - (k == 1 ? gy : 0.0)) * h;
            vel(a, k) = v1;
            pw += F[k] * 0.5 * (v0 + v1);
          }
          work(a) += pw * h;
        }
      });
}

// The gas force, with gravity g along -y when the scheme applies gravity as
// impulses too, as one kick of length h: v += (F/m - g e_y) h, and the gas
// force's work F . (v_before + v_after)/2 h booked into gas_work (eq 4.11).
// One combined kick: with the velocity's midpoint over the whole kick the
// booked work and the change of kinetic energy agree to round-off, and
// gravity's share matches the change of potential energy over free flights
// between two half kicks exactly (a gas kick followed by a separate gravity
// kick would leave -m g a h^2 per step in the ledger).
// With a torque (rotational drag; text non-empty) the spin gets T/I h and
// the torque's work T . (w_before + w_after)/2 h is booked as well.
template <class Space, int D, class Layout>
void gas_kick(const ParticleViews<Space, D, Layout>& p,
              const Kokkos::View<double* [D], typename Space::memory_space>& fext, double h, double g,
              const Kokkos::View<double*, typename Space::memory_space>& gas_work,
              const Kokkos::View<double * [SpinDim<D>::value], typename Space::memory_space>& text = {}) {
  constexpr int R = SpinDim<D>::value;
  auto v = p.v;
  auto w = p.w;
  auto rad = p.radius;
  auto mass = p.mass;
  const bool torque = text.extent(0) > 0;
  Kokkos::parallel_for(
      "dpm::coupling::kick", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
        const double inv_m = 1.0 / mass(i);
        double pw = 0.0;
        for (int k = 0; k < D; ++k) {
          const double v0 = v(i, k), F = fext(i, k);
          const double v1 = v0 + (F * inv_m - (k == 1 ? g : 0.0)) * h;
          v(i, k) = v1;
          pw += F * 0.5 * (v0 + v1);
        }
        if (torque) {
          const double inv_i = 1.0 / (0.4 * mass(i) * rad(i) * rad(i));  // I = 2/5 m R^2 (eq 2.8)
          for (int k = 0; k < R; ++k) {
            const double w0 = w(i, k), T = text(i, k);
            const double w1 = w0 + T * inv_i * h;
            w(i, k) = w1;
            pw += T * 0.5 * (w0 + w1);
          }
        }
        gas_work(i) += pw * h;
      });
}

}  // namespace dpm
