#pragma once
// Soft-sphere contact forces (thesis ch. 2 §3, eqs 2.39-2.53). Each particle
// gathers the forces and torques of its own contacts (particles and walls)
// in list order, so the sums are deterministic without atomics. Label
// family: dpm::contact.
//
// Two ways share one contact evaluation (ContactGather::entry):
// - contact_forces_reference(): the full list, every pair evaluated from
//   both sides with a history per direction (the oracle of the tests);
// - contact_pairs() + contact_step() (kernels/soft_sphere/verlet_substep.hpp)
//   or contact_forces(): every pair evaluated once by its owner into a slot
//   (pass 1, reads the state only), then each particle gathers its slots
//   and integrates itself in place (pass 2, reads only its own state and
//   the slots). No thread reads what another thread writes in the same
//   pass; the result is bit for bit that of the full list followed by
//   kick() and kick_drift() (tests/kernels/test_kernels.cpp).
//   Measured: 1.7x faster than the fused full list on one thread, 1.2-1.65x
//   on two (docs/performance.md); not yet measured on a GPU.
#include <Kokkos_Core.hpp>

#include "kernels/common/box.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/laws/soft_sphere.hpp"
#include "kernels/soft_sphere/contact_list.hpp"

namespace dpm {

template <class Space>
struct ContactTables {
  using mem = typename Space::memory_space;
  Kokkos::View<SoftSphereParams*, mem> pair;  // [S * S]
  Kokkos::View<SoftSphereParams*, mem> wall;  // [S]
  int species = 1;
};

// Evaluates the contacts of particle i. `entry(...)` evaluates one list
// entry k (partner particle or wall) with the tangential displacement
// hist(h), advancing it by dt, and returns the force on i and the arm
// n x F_t (the torque on i is R_i times the arm, on a partner particle R_j
// times the same arm); it returns false when the pair does not touch
// (history reset).
template <class Space, int D, class Layout>
struct ContactGather {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  Rows<double, D, Layout> x, v;
  Rows<double, R, Layout> w;
  Kokkos::View<double*, mem> rad;
  Kokkos::View<int*, mem> sp;
  Kokkos::View<int*, mem> off, partner, slot;
  Kokkos::View<double*, mem> sqrt_meff;
  Kokkos::View<SoftSphereParams*, mem> pair, wall;
  int S;
  BoxGeometry box;

  ContactGather(const ParticleViews<Space, D, Layout>& p, const ContactList<Space, D>& nl,
                const ContactTables<Space>& tab, const BoxGeometry& b)
      : x(p.x), v(p.v), w(p.w), rad(p.radius), sp(p.species), off(nl.offset), partner(nl.partner), slot(nl.slot),
        sqrt_meff(nl.sqrt_meff), pair(tab.pair), wall(tab.wall), S(tab.species), box(b) {}

  template <class HistView>
  KOKKOS_FORCEINLINE_FUNCTION bool entry(const int k, const HistView& hist, const int h, const Vec<D>& xi_,
                                         const Vec<D>& vi, const Spin<D>& wi, const double ri, const int si,
                                         const double dt, Vec<D>& force, Spin<D>& arm) const {
    const int j = partner(k);
    SoftSphereParams prm;
    Vec<D> nrm, vab;
    double overlap;
    if (j >= 0) {
      const Vec<D> d = load<D>(x, j) - xi_;
      const double d2 = dot(d, d);
      const double rs = ri + rad(j);
      if (!(d2 < rs * rs)) return reset(hist, h);
      const double dist = sqrt_(d2);
      const double inv = 1.0 / dist;
      nrm = inv * d;  // eq 2.40, a -> b
      const Spin<D> wsum = ri * wi + rad(j) * load<R>(w, j);
      vab = (vi - load<D>(v, j)) + cross(wsum, nrm);  // eq 2.41
      overlap = rs - dist;
      prm = pair(si * S + sp(j));
    } else {
      const int wc = partner_wall(j);
      const int axis = wc / 2;
      const double gap = wall_gap(box, wc, xi_[axis], xi_[wall_tangent_axis(wc)]);
      if (!(gap < ri)) return reset(hist, h);
      nrm = wall_normal<D>(wc);
      vab = vi + cross(ri * wi, nrm);  // the wall does not move
      overlap = ri - gap;
      prm = wall(si);
    }
    Vec<D> hk = load<D>(hist, h);
    const ContactForce<D> c = soft_sphere_contact_sqrtm<D>(prm, nrm, overlap, vab, sqrt_meff(slot(k)), 1.0, dt, hk);
    store<D>(hist, h, hk);
    force = c.force;
    arm = c.torque;
    return true;
  }

  // a pair that does not touch has no history; returns false
  template <class HistView>
  KOKKOS_FORCEINLINE_FUNCTION static bool reset(const HistView& hist, const int h) {
    if (hist(h, 0) != 0.0 || hist(h, D - 1) != 0.0 || (D == 3 && hist(h, 1) != 0.0))
      store<D>(hist, h, Vec<D>::zero());  // contact ended: history reset
    return false;
  }
};

// Full-list reference: every pair evaluated from both sides, each direction
// with its own tangential displacement in `entry_hist` (one per list entry,
// zero at the start of a test). Used by the tests as the oracle of the
// half-list evaluation; the stepper does not use it.
template <class Space, int D, class Layout>
void contact_forces_reference(const ParticleViews<Space, D, Layout>& p, const ContactList<Space, D>& nl,
                              const ContactTables<Space>& tab, const BoxGeometry& box, double dt,
                              const Kokkos::View<double* [D], typename Space::memory_space>& entry_hist) {
  constexpr int R = SpinDim<D>::value;
  const ContactGather<Space, D, Layout> gather(p, nl, tab, box);
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  auto sp = p.species;
  auto off = nl.offset;
  Kokkos::parallel_for(
      "dpm::contact::reference", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const Vec<D> xi_ = load<D>(x, i);
        const Vec<D> vi = load<D>(v, i);
        const Spin<D> wi = load<R>(w, i);
        const double ri = rad(i);
        Vec<D> F = Vec<D>::zero();
        Spin<D> T = Spin<D>::zero();
        for (int k = off(i); k < off(i + 1); ++k) {
          Vec<D> fk;
          Spin<D> ak;
          if (gather.entry(k, entry_hist, k, xi_, vi, wi, ri, sp(i), dt, fk, ak)) {
            F = F + fk;
            T = T + ri * ak;
          }
        }
        store<D>(f, i, F);
        store<R>(t, i, T);
      });
}

// Half-list pass: every contact evaluated once, by its owner, with the
// history of its slot; the force on the owner and the arm n x F_t go to the
// slot (zeros when the pair does not touch), and the owner's sums over its
// owned entries, in list order, to own_force and own_torque.
template <class Space, int D, class Layout>
void contact_pairs(const ParticleViews<Space, D, Layout>& p, const ContactList<Space, D>& nl,
                   const ContactTables<Space>& tab, const BoxGeometry& box, double dt) {
  constexpr int R = SpinDim<D>::value;
  const ContactGather<Space, D, Layout> gather(p, nl, tab, box);
  const Rows<double, D, Layout> x(p.x), v(p.v);
  const Rows<double, R, Layout> w(p.w);
  const Rows<double, D> hist(nl.xi), force(nl.force), own_force(nl.own_force);
  const Rows<double, R> arm(nl.arm), own_torque(nl.own_torque);
  auto rad = p.radius;
  auto sp = p.species;
  auto off = nl.offset;
  auto first_slot = nl.first_slot;
  Kokkos::parallel_for(
      "dpm::contact::pairs", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const Vec<D> xi_ = load<D>(x, i);
        const Vec<D> vi = load<D>(v, i);
        const Spin<D> wi = load<R>(w, i);
        const double ri = rad(i);
        const int si = sp(i);
        // the owned entries lead the particle's list, their slots consecutive
        const int k0 = off(i), q0 = first_slot(i), owned = first_slot(i + 1) - q0;
        Vec<D> F = Vec<D>::zero();
        Spin<D> T = Spin<D>::zero();
        for (int m = 0; m < owned; ++m) {
          const int k = k0 + m, q = q0 + m;
          Vec<D> fk;
          Spin<D> ak;
          if (!gather.entry(k, hist, q, xi_, vi, wi, ri, si, dt, fk, ak)) {
            fk = Vec<D>::zero();
            ak = Spin<D>::zero();
          }
          store<D>(force, q, fk);
          store<R>(arm, q, ak);
          F = F + fk;
          T = T + ri * ak;
        }
        store<D>(own_force, i, F);
        store<R>(own_torque, i, T);
      });
}

// Force and torque on particle i from its slots, in list order: the force of
// an entry i does not own is minus the owner's, which is bit for bit the
// value the full list computes from i's side (kernels/laws/soft_sphere.hpp).
template <class Space, int D>
struct SlotGather {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  Kokkos::View<int*, mem> off, slot, first_slot;
  Rows<double, D> force, own_force;
  Rows<double, R> arm, own_torque;
  explicit SlotGather(const ContactList<Space, D>& nl)
      : off(nl.offset), slot(nl.slot), first_slot(nl.first_slot), force(nl.force), own_force(nl.own_force), arm(nl.arm),
        own_torque(nl.own_torque) {}
  // The same after contact_pairs(), which left the owned part of the sum in
  // own_force and own_torque: only the mirrors are read from the slots.
  KOKKOS_FORCEINLINE_FUNCTION void after_pairs(const int i, const double ri, Vec<D>& F, Spin<D>& T) const {
    F = load<D>(own_force, i);
    T = load<R>(own_torque, i);
    for (int k = off(i) + (first_slot(i + 1) - first_slot(i)); k < off(i + 1); ++k) {
      const int q = slot(k);
      F = F + (-load<D>(force, q));
      T = T + ri * load<R>(arm, q);
    }
  }
  KOKKOS_FORCEINLINE_FUNCTION void operator()(const int i, const double ri, Vec<D>& F, Spin<D>& T) const {
    F = Vec<D>::zero();
    T = Spin<D>::zero();
    // owned entries first (consecutive slots), then the mirrors: list order
    const int q0 = first_slot(i), q1 = first_slot(i + 1);
    for (int q = q0; q < q1; ++q) {
      F = F + load<D>(force, q);
      T = T + ri * load<R>(arm, q);
    }
    for (int k = off(i) + (q1 - q0); k < off(i + 1); ++k) {
      const int q = slot(k);
      F = F + (-load<D>(force, q));
      T = T + ri * load<R>(arm, q);
    }
  }
};

// Contact force and torque of every particle into f, t (euler integrator,
// the first forces of a run): contact_pairs() followed by this gather.
template <class Space, int D, class Layout>
void contact_forces(const ParticleViews<Space, D, Layout>& p, const ContactList<Space, D>& nl,
                    const ContactTables<Space>& tab, const BoxGeometry& box, double dt) {
  constexpr int R = SpinDim<D>::value;
  contact_pairs<Space, D>(p, nl, tab, box, dt);
  const SlotGather<Space, D> gather(nl);
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  Kokkos::parallel_for(
      "dpm::contact::gather", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        Vec<D> F;
        Spin<D> T;
        gather.after_pairs(i, rad(i), F, T);
        store<D>(f, i, F);
        store<R>(t, i, T);
      });
}

}  // namespace dpm
