#pragma once
// Soft-sphere contact sweep over the full neighbour list: each particle
// gathers the forces and torques of its own contacts (particles and walls) in
// list order, so the sums are deterministic without atomics. Label family:
// dpm::contact.
#include <Kokkos_Core.hpp>

#include "laws/soft_sphere.hpp"
#include "neighbor_list.hpp"
#include "particle_views.hpp"

namespace dpm {

template <class Space>
struct ContactTables {
  using mem = typename Space::memory_space;
  Kokkos::View<SoftSphereParams*, mem> pair;  // [S * S]
  Kokkos::View<SoftSphereParams*, mem> wall;  // [S]
  int species = 1;
};

// Unit normal from particle a into wall `w` (code 2*axis + side).
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> wall_normal(int w) {
  Vec<D> n = Vec<D>::zero();
  n[w / 2] = (w % 2 == 0) ? -1.0 : 1.0;
  return n;
}

// Computes f, t for every particle; advances the tangential displacement by
// dt (dt = 0 evaluates forces without advancing the history).
template <class Space, int D>
void contact_forces(const ParticleViews<Space, D>& p, const NeighborList<Space, D>& nl,
                    const ContactTables<Space>& tab, const BoxGeometry& box, double dt) {
  using SpinT = Spin<D>;
  constexpr int R = SpinDim<D>::value;
  const long n = p.size();
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  auto mass = p.mass;
  auto sp = p.species;
  auto off = nl.offset;
  auto partner = nl.partner;
  auto hist = nl.xi;
  auto pair = tab.pair;
  auto wall = tab.wall;
  const int S = tab.species;
  const BoxGeometry b = box;
  Kokkos::parallel_for(
      "dpm::contact::forces", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const Vec<D> xi_ = load<D>(x, i);
        const Vec<D> vi = load<D>(v, i);
        const SpinT wi = load<R>(w, i);
        const double ri = rad(i), mi = mass(i);
        const int si = sp(i);
        Vec<D> F = Vec<D>::zero();
        SpinT T = SpinT::zero();
        for (int k = off(i); k < off(i + 1); ++k) {
          const int j = partner(k);
          Vec<D> hk = load<D>(hist, k);
          if (j >= 0) {
            const Vec<D> d = load<D>(x, j) - xi_;
            const double d2 = dot(d, d);
            const double rs = ri + rad(j);
            if (d2 < rs * rs) {
              const double dist = sqrt_(d2);
              Vec<D> nrm;
              for (int q = 0; q < D; ++q) nrm[q] = d[q] / dist;  // eq 2.40, a -> b
              const SpinT wsum = ri * wi + rad(j) * load<R>(w, j);
              const Vec<D> vab = (vi - load<D>(v, j)) + cross(wsum, nrm);  // eq 2.41
              const double mj = mass(j);
              const double meff = mi * mj / (mi + mj);  // 1 / B2, eq 2.16
              const ContactForce<D> c =
                  soft_sphere_contact<D>(pair(si * S + sp(j)), nrm, rs - dist, vab, meff, ri, dt, hk);
              F = F + c.force;
              T = T + c.torque;
            } else {
              hk = Vec<D>::zero();
            }
          } else {
            const int wc = partner_wall(j);
            const int axis = wc / 2;
            const double gap = (wc % 2 == 0) ? xi_[axis] : b.length[axis] - xi_[axis];
            if (gap < ri) {
              const Vec<D> nrm = wall_normal<D>(wc);
              const Vec<D> vab = vi + cross(ri * wi, nrm);
              const ContactForce<D> c = soft_sphere_contact<D>(wall(si), nrm, ri - gap, vab, mi, ri, dt, hk);
              F = F + c.force;
              T = T + c.torque;
            } else {
              hk = Vec<D>::zero();
            }
          }
          store<D>(hist, k, hk);
        }
        store<D>(f, i, F);
        store<R>(t, i, T);
      });
}

}  // namespace dpm
