#pragma once
// Soft-sphere contact sweep. Each particle gathers the forces and torques of
// its own contacts (particles and walls) in list order, so the sums are
// deterministic without atomics. Label family: dpm::contact.
//
// Two ways share one contact evaluation (ContactGather::entry):
// - contact_forces(): the full list, every pair evaluated from both sides
//   (the reference; euler integrator, tests);
// - contact_pairs() + contact_step(): the half list, every pair evaluated
//   once by its owner into a slot (pass 1, reads the state only), then each
//   particle gathers its slots and integrates itself in place (pass 2, reads
//   only its own state and the slots). No thread reads what another thread
//   writes in the same pass; the result is bit for bit that of the full list
//   followed by kick() and kick_drift() (tests/test_kernels.cpp). Measured
//   here: 1.7x faster than the fused full list on one thread, 1.2-1.65x on two
//   (docs/performance.md); not yet measured on a GPU.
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

// Evaluates the contacts of particle i. `entry(...)` evaluates one list
// entry k (partner particle or wall), advancing its tangential displacement
// by dt and returning the force on i and the arm n x F_t (the torque on i is
// R_i times the arm, on a partner particle R_j times the same arm); it
// returns false when the pair does not touch (history reset). The full-list
// gather sums every entry of i; the half-list pass evaluates only the
// entries i owns (walls and partners of larger index).
template <class Space, int D>
struct ContactGather {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  Kokkos::View<double* [D], mem> x, v;
  Kokkos::View<double* [R], mem> w;
  Kokkos::View<double*, mem> rad;
  Kokkos::View<int*, mem> sp;
  Kokkos::View<int*, mem> off, partner;
  Kokkos::View<double* [D], mem> hist;
  Kokkos::View<double*, mem> sqrt_meff;
  Kokkos::View<SoftSphereParams*, mem> pair, wall;
  int S;
  BoxGeometry box;

  ContactGather(const ParticleViews<Space, D>& p, const NeighborList<Space, D>& nl, const ContactTables<Space>& tab,
                const BoxGeometry& b)
      : x(p.x), v(p.v), w(p.w), rad(p.radius), sp(p.species), off(nl.offset), partner(nl.partner), hist(nl.xi),
        sqrt_meff(nl.sqrt_meff), pair(tab.pair), wall(tab.wall), S(tab.species), box(b) {}

  KOKKOS_FORCEINLINE_FUNCTION bool entry(const int k, const Vec<D>& xi_, const Vec<D>& vi, const Spin<D>& wi,
                                         const double ri, const int si, const double dt, Vec<D>& force,
                                         Spin<D>& arm) const {
    const int j = partner(k);
    if (j >= 0) {
      const Vec<D> d = load<D>(x, j) - xi_;
      const double d2 = dot(d, d);
      const double rs = ri + rad(j);
      if (d2 < rs * rs) {
        const double dist = sqrt_(d2);
        const double inv = 1.0 / dist;
        const Vec<D> nrm = inv * d;  // eq 2.40, a -> b
        const Spin<D> wsum = ri * wi + rad(j) * load<R>(w, j);
        const Vec<D> vab = (vi - load<D>(v, j)) + cross(wsum, nrm);  // eq 2.41
        Vec<D> hk = load<D>(hist, k);
        const ContactForce<D> c =
            soft_sphere_contact_sqrtm<D>(pair(si * S + sp(j)), nrm, rs - dist, vab, sqrt_meff(k), 1.0, dt, hk);
        store<D>(hist, k, hk);
        force = c.force;
        arm = c.torque;
        return true;
      }
    } else {
      const int wc = partner_wall(j);
      const int axis = wc / 2;
      const double gap = (wc % 2 == 0) ? xi_[axis] : box.length[axis] - xi_[axis];
      if (gap < ri) {
        const Vec<D> nrm = wall_normal<D>(wc);
        const Vec<D> vab = vi + cross(ri * wi, nrm);
        Vec<D> hk = load<D>(hist, k);
        const ContactForce<D> c = soft_sphere_contact_sqrtm<D>(wall(si), nrm, ri - gap, vab, sqrt_meff(k), 1.0, dt, hk);
        store<D>(hist, k, hk);
        force = c.force;
        arm = c.torque;
        return true;
      }
    }
    if (hist(k, 0) != 0.0 || hist(k, D - 1) != 0.0 || (D == 3 && hist(k, 1) != 0.0))
      store<D>(hist, k, Vec<D>::zero());  // contact ended: history reset
    return false;
  }

  // full list: force and torque on i from all its entries, in list order
  KOKKOS_FORCEINLINE_FUNCTION void operator()(const int i, const Vec<D>& xi_, const Vec<D>& vi, const Spin<D>& wi,
                                              const double dt, Vec<D>& F, Spin<D>& T) const {
    const double ri = rad(i);
    const int si = sp(i);
    F = Vec<D>::zero();
    T = Spin<D>::zero();
    const int e1 = off(i + 1);
    for (int k = off(i); k < e1; ++k) {
      Vec<D> fk;
      Spin<D> ak;
      if (entry(k, xi_, vi, wi, ri, si, dt, fk, ak)) {
        F = F + fk;
        T = T + ri * ak;
      }
    }
  }
};

// Computes f, t for every particle from the full list; advances the
// tangential displacement by dt (dt = 0 evaluates without advancing it).
// This is the reference evaluation (euler integrator, tests).
template <class Space, int D>
void contact_forces(const ParticleViews<Space, D>& p, const NeighborList<Space, D>& nl,
                    const ContactTables<Space>& tab, const BoxGeometry& box, double dt) {
  constexpr int R = SpinDim<D>::value;
  const ContactGather<Space, D> gather(p, nl, tab, box);
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  Kokkos::parallel_for(
      "dpm::contact::forces", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        Vec<D> F;
        Spin<D> T;
        gather(i, load<D>(x, i), load<D>(v, i), load<R>(w, i), dt, F, T);
        store<D>(f, i, F);
        store<R>(t, i, T);
      });
}

// Half-list pass: every contact evaluated once, by its owner, into its slot
// (force on the owner and arm n x F_t; zeros when the pair does not touch).
template <class Space, int D>
void contact_pairs(const ParticleViews<Space, D>& p, const NeighborList<Space, D>& nl,
                   const ContactTables<Space>& tab, const BoxGeometry& box, double dt) {
  constexpr int R = SpinDim<D>::value;
  const ContactGather<Space, D> gather(p, nl, tab, box);
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto rad = p.radius;
  auto sp = p.species;
  auto off = nl.offset;
  auto partner = nl.partner;
  auto slot = nl.slot;
  auto force = nl.force;
  auto arm = nl.arm;
  Kokkos::parallel_for(
      "dpm::contact::pairs", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const Vec<D> xi_ = load<D>(x, i);
        const Vec<D> vi = load<D>(v, i);
        const Spin<D> wi = load<R>(w, i);
        const double ri = rad(i);
        const int si = sp(i);
        for (int k = off(i); k < off(i + 1); ++k) {
          const int j = partner(k);
          if (j >= 0 && j < i) continue;  // evaluated by j
          Vec<D> fk;
          Spin<D> ak;
          if (!gather.entry(k, xi_, vi, wi, ri, si, dt, fk, ak)) {
            fk = Vec<D>::zero();
            ak = Spin<D>::zero();
          }
          store<D>(force, slot(k), fk);
          store<R>(arm, slot(k), ak);
        }
      });
}

// One verlet contact sub-step after contact_pairs(): each particle gathers
// its contacts from the slots in list order (the force of an entry it does
// not own is minus the owner's, which is bit for bit the value the full list
// computes from its side, kernels/laws/soft_sphere.hpp), then in place
//   second half kick:   v_s = v + (F/m - g) dt/2   (work += (F.v + T.w) dt/2)
// and, unless `last`, the first half kick and drift of the next sub-step:
//   v' = v_s + (F/m - g) dt/2, x' = x + v' dt       (work += (F.v' + T.w') dt/2).
// With `last` the state stays synchronised and F, T are stored for the next
// DT's first kick. The operations and their order are those of contact
// forces + kick() + kick_drift() (kernels/integrate.hpp): the same bits.
// Returns the largest squared displacement since the list build.
template <class Space, int D>
double contact_step(const ParticleViews<Space, D>& p, const NeighborList<Space, D>& nl, double dt, double g,
                    bool last) {
  constexpr int R = SpinDim<D>::value;
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  auto mass = p.mass;
  auto work = p.work;
  auto off = nl.offset;
  auto partner = nl.partner;
  auto slot = nl.slot;
  auto force = nl.force;
  auto arm = nl.arm;
  auto x_build = nl.x_build;
  const double h = 0.5 * dt;
  double max_d2 = 0.0;
  Kokkos::parallel_reduce(
      "dpm::contact::step", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        const double ri = rad(i);
        Vec<D> F = Vec<D>::zero();
        Spin<D> T = Spin<D>::zero();
        for (int k = off(i); k < off(i + 1); ++k) {
          const int j = partner(k);
          const int q = slot(k);
          const Vec<D> fk = load<D>(force, q);
          const Spin<D> ak = load<R>(arm, q);
          F = F + ((j >= 0 && j < i) ? -fk : fk);
          T = T + ri * ak;
        }
        Vec<D> vi = load<D>(v, i);
        Spin<D> wi = load<R>(w, i);
        const double inv_m = 1.0 / mass(i);
        const double inv_i = 1.0 / (0.4 * mass(i) * ri * ri);  // I = 2/5 m R^2, eq 2.8
        double wk = work(i);
        {  // second half kick (kick())
          double pw = 0.0;
          for (int k = 0; k < D; ++k) pw += F[k] * vi[k];
          for (int k = 0; k < R; ++k) pw += T[k] * wi[k];
          wk += pw * h;
          for (int k = 0; k < D; ++k) vi[k] += (F[k] * inv_m - (k == 1 ? g : 0.0)) * h;
          for (int k = 0; k < R; ++k) wi[k] += T[k] * inv_i * h;
        }
        store<D>(v, i, vi);
        store<R>(w, i, wi);
        if (last) {
          store<D>(f, i, F);
          store<R>(t, i, T);
          work(i) = wk;
          return;
        }
        {  // first half kick and drift of the next sub-step (kick_drift())
          double pw = 0.0;
          for (int k = 0; k < D; ++k) {
            const double vk = vi[k] + (F[k] * inv_m - (k == 1 ? g : 0.0)) * h;
            vi[k] = vk;
            pw += F[k] * vk;
          }
          for (int k = 0; k < R; ++k) {
            const double w1 = wi[k] + T[k] * inv_i * h;
            wi[k] = w1;
            pw += T[k] * w1;
          }
          wk += 0.5 * pw * dt;
        }
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) {
          const double xk = x(i, k) + vi[k] * dt;
          x(i, k) = xk;
          const double d = xk - x_build(i, k);
          d2 += d * d;
        }
        store<D>(v, i, vi);
        store<R>(w, i, wi);
        work(i) = wk;
        if (d2 > m) m = d2;
      },
      Kokkos::Max<double>(max_d2));
  return max_d2;
}

}  // namespace dpm
