#pragma once
// Explicit time integration of the particle equations of motion (eqs
// 2.34-2.38) and external forces. Label family: dpm::integrate.
//
// "euler" is the thesis' first-order scheme: v += a dt (eq 2.36-2.37), then
// x += v dt with the new velocity (eq 2.38), with the external forces applied
// as one impulse at the start of each DT (thesis §3.1). "verlet" splits each
// velocity update into two half kicks around the drift (kick-drift-kick) and
// applies the external acceleration, evaluated once per DT, in every contact
// sub-step: second order for position-dependent forces and exact for
// constant ones (free flight under gravity conserves energy to round-off).
// The dash-pot sees the half-step velocity, so for velocity-dependent
// forces both schemes are first order (as in LAMMPS' granular styles);
// without external forces the two give the same trajectories.
//
// Each kernel also accumulates the work of the contact forces over the
// particle's actual displacement (energy ledger: E_dissipated = -W - E_elastic).
#include <Kokkos_Core.hpp>

#include "kernels/common/particle_views.hpp"
#include "kernels/laws/motion.hpp"

namespace dpm {

// ---- kernels over all particles -------------------------------------------

// Kick (kick_one), then x += v dt_drift; returns the largest squared
// displacement since the list build (for the rebuild test).
// Work: work += weight * (F.u + T.u_w) * dt_drift, with u as in kick_one
// (verlet: the half-step velocity that drives the drift; euler, with
// `midpoint`: then the kick's kinetic-energy change equals the booked work).
template <class Space, int D, class Layout, class XB>
double kick_drift(const ParticleViews<Space, D, Layout>& p, const XB& x_build, double h, double dt_drift,
                  double work_weight, bool midpoint, double g) {
  constexpr int R = SpinDim<D>::value;
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  auto mass = p.mass;
  auto work = p.work;
  double max_d2 = 0.0;
  Kokkos::parallel_reduce(
      "dpm::integrate::kick_drift", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long i, double& m) {
        Vec<D> vi = load<D>(v, i);
        Spin<D> wi = load<R>(w, i);
        const double pw = kick_one<D>(load<D>(f, i), load<R>(t, i), 1.0 / mass(i), inverse_inertia(mass(i), rad(i)), g,
                                      h, midpoint, vi, wi);
        store<D>(v, i, vi);
        store<R>(w, i, wi);
        work(i) += work_weight * pw * dt_drift;
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) {
          const double xk = x(i, k) + vi[k] * dt_drift;
          x(i, k) = xk;
          const double d = xk - x_build(i, k);
          d2 += d * d;
        }
        if (d2 > m) m = d2;
      },
      Kokkos::Max<double>(max_d2));
  return max_d2;
}

// Second half kick of the verlet scheme: work += (F.v_half) work_dt first,
// then the kick.
template <class Space, int D, class Layout>
void kick(const ParticleViews<Space, D, Layout>& p, double h, double work_dt, double g) {
  constexpr int R = SpinDim<D>::value;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  auto mass = p.mass;
  auto work = p.work;
  Kokkos::parallel_for(
      "dpm::integrate::kick", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long i) {
        const Vec<D> F = load<D>(f, i);
        const Spin<D> T = load<R>(t, i);
        Vec<D> vi = load<D>(v, i);
        Spin<D> wi = load<R>(w, i);
        work(i) += power<D>(F, T, vi, wi) * work_dt;
        kick_one<D>(F, T, 1.0 / mass(i), inverse_inertia(mass(i), rad(i)), g, h, false, vi, wi);
        store<D>(v, i, vi);
        store<R>(w, i, wi);
      });
}

// External body force: gravity along -y, v_y -= g h.
template <class Space, int D, class Layout>
void gravity_kick(const ParticleViews<Space, D, Layout>& p, double g, double h) {
  auto v = p.v;
  Kokkos::parallel_for(
      "dpm::integrate::gravity", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long i) { v(i, 1) -= g * h; });
}

}  // namespace dpm
