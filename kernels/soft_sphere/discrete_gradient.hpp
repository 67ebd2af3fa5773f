#pragma once
// Energy-conserving contact sub-step ("discrete-gradient" integrator).
// Label family: dpm::dg.
//
// Velocity Verlet conserves a shadow energy only while the force is smooth;
// the linear spring switches on and off at zero overlap, and each contact
// leaves an energy error of order (w dt)^2 / 8 that depends on where in a
// step the contact starts and ends (about 0.2 % of the impact energy at 21
// steps per contact). Over a pour of elastic, frictionless particles these
// errors add up to percent drifts. This scheme removes them by construction.
//
// One sub-step of length h from (x, v, w) to (x', v', w'), implicit:
//   x' = x + h v_m,  v_m = (v + v') / 2,  w_m = (w + w') / 2,
//   v' = v + h (F / m - g e_y),  w' = w + h T / I,
// where every contact force is evaluated from the two ends of the step:
// - the normal spring by the discrete gradient of U = k delta^2 / 2
//   (delta the overlap, zero when apart): along the pair axis
//   (d + d') / (r + r') with magnitude -(U' - U) / (r' - r), so that the
//   spring's work over the step is exactly -(U' - U), including the steps in
//   which a contact begins or ends;
// - the normal dash-pot with the mid-step velocities and the mid-step
//   normal, weighted by the fraction of the step in contact (overlap taken
//   linear over the step), so that it switches on and off continuously and
//   cannot make the iteration jump between two states;
// - the tangential spring/slider (eqs 2.48-2.50) once per sub-step, in the
//   first iteration, through the same contact law as the other integrators
//   (an effective overlap carries the discrete-gradient spring force into
//   it, so the Coulomb limit sees it), and then held fixed: the slider's
//   switch between sticking and sliding would otherwise keep the iteration
//   from converging.
// Kinetic energy then changes by exactly h (F . v_m + T . w_m) per particle,
// the booked work; gravity's work is the exact change of potential energy.
// So for elastic smooth contacts (e = 1, mu = 0) kinetic + potential +
// rotational + elastic energy is conserved to the iteration tolerance and
// round-off, and with dissipation the ledger closes to the same level.
//
// The implicit equations are solved by fixed-point iteration, each
// iteration one pass over the contacts (owner slots, as contact_pairs) and
// one gather per particle. The map contracts by about (w h)^2 / 4 per
// iteration (w the contact frequency), so a few iterations reach round-off
// at the steps per contact the contact-time check allows; the stepper stops
// with a clear message when the iteration does not converge.
#include <Kokkos_Core.hpp>

#include "kernels/common/box.hpp"
#include "kernels/laws/motion.hpp"
#include "kernels/soft_sphere/contact_forces.hpp"
#include "kernels/soft_sphere/contact_list.hpp"

namespace dpm {

// Effective overlap that makes the law's spring term -k overlap_eff n equal
// the discrete-gradient spring force, for overlaps d0 and d1 at the two ends
// of the step (each may be negative: apart). It is
//   (U1 - U0) / (k (d1 - d0)),  U = k max(d, 0)^2 / 2,
// written without cancellation: (d0 + d1) / 2 when both touch, and
// d^2 / (2 (d_touching - d_apart)) when one end touches.
KOKKOS_INLINE_FUNCTION double dg_overlap(double d0, double d1) {
  if (d0 > 0.0 && d1 > 0.0) return 0.5 * (d0 + d1);
  if (d0 > 0.0) return 0.5 * d0 * d0 / (d0 - d1);
  if (d1 > 0.0) return 0.5 * d1 * d1 / (d1 - d0);
  return 0.0;
}

// Fraction of the step in contact for overlaps d0, d1 at its two ends, the
// overlap taken linear in time: continuous in both.
KOKKOS_INLINE_FUNCTION double dg_contact_fraction(double d0, double d1) {
  if (d0 > 0.0 && d1 > 0.0) return 1.0;
  if (d0 > 0.0) return d0 / (d0 - d1);
  if (d1 > 0.0) return d1 / (d1 - d0);
  return 0.0;
}

// Start-of-step state and the new tangential histories of one sub-step.
template <class Space, int D>
struct DgState {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  Kokkos::View<double*[D], Kokkos::LayoutRight, mem> x0, v0;
  Kokkos::View<double* [R], Kokkos::LayoutRight, mem> w0;
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> xi_new;  // per slot: history after the sub-step
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> f_t;     // per slot: tangential force of the sub-step
  std::size_t bytes() const {
    return (x0.span() + v0.span() + w0.span() + xi_new.span() + f_t.span()) * sizeof(double);
  }
};

// Pass 1 of an iteration: every contact once, by its owner, from the start
// state (x0) and the current iterate (x, v, w hold x', v', w'); force on the
// owner into the slot. In the `first` iteration also the tangential force,
// its arm and the advanced history; later iterations keep those.
template <class Space, int D, class Layout>
void dg_contact_pairs(const ParticleViews<Space, D, Layout>& p, const DgState<Space, D>& s,
                      const ContactList<Space, D>& nl, const ContactTables<Space>& tab, const BoxGeometry& box,
                      double h, bool first) {
  constexpr int R = SpinDim<D>::value;
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto x0 = s.x0;
  auto v0 = s.v0;
  auto w0 = s.w0;
  auto xi_new = s.xi_new;
  auto f_t = s.f_t;
  auto rad = p.radius;
  auto sp = p.species;
  auto off = nl.offset;
  auto partner = nl.partner;
  auto slot = nl.slot;
  auto hist = nl.xi;
  auto force = nl.force;
  auto arm = nl.arm;
  auto sqm = nl.sqrt_meff;
  auto pair = tab.pair;
  auto wall = tab.wall;
  const int S = tab.species;
  const BoxGeometry b = box;
  Kokkos::parallel_for(
      "dpm::dg::pairs", Kokkos::RangePolicy<Space>(0, p.size()), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const Vec<D> xa0 = load<D>(x0, i), xa1 = load<D>(x, i);
        const Vec<D> va = 0.5 * (load<D>(v0, i) + load<D>(v, i));
        const Spin<D> wa = 0.5 * (load<R>(w0, i) + load<R>(w, i));
        const double ri = rad(i);
        const int si = sp(i);
        for (int k = off(i); k < off(i + 1); ++k) {
          const int j = partner(k);
          if (!owns(i, j)) continue;
          const int q = slot(k);
          SoftSphereParams prm;
          Vec<D> nrm, vab;
          double ov, frac;
          bool touch;
          if (j >= 0) {
            const Vec<D> d0 = load<D>(x0, j) - xa0, d1 = load<D>(x, j) - xa1;
            const double q0 = dot(d0, d0), q1 = dot(d1, d1);
            const double rs = ri + rad(j);
            touch = q0 < rs * rs || q1 < rs * rs;
            if (touch) {
              const double r0 = sqrt_(q0), r1 = sqrt_(q1);
              const Vec<D> dm = d0 + d1;
              const double lm = sqrt_(dot(dm, dm));
              nrm = (1.0 / lm) * dm;  // mid-step normal, a -> b
              ov = dg_overlap(rs - r0, rs - r1) * (lm / (r0 + r1));
              frac = dg_contact_fraction(rs - r0, rs - r1);
              const Spin<D> wsum = ri * wa + rad(j) * (0.5 * (load<R>(w0, j) + load<R>(w, j)));
              vab = (va - 0.5 * (load<D>(v0, j) + load<D>(v, j))) + cross(wsum, nrm);
              prm = pair(si * S + sp(j));
            }
          } else {
            const int wc = partner_wall(j);
            const int axis = wc / 2;
            const int ta = wall_tangent_axis(wc);
            const double g0 = wall_gap(b, wc, xa0[axis], xa0[ta]);
            const double g1 = wall_gap(b, wc, xa1[axis], xa1[ta]);
            touch = g0 < ri || g1 < ri;
            if (touch) {
              nrm = wall_normal<D>(wc);
              ov = dg_overlap(ri - g0, ri - g1);
              frac = dg_contact_fraction(ri - g0, ri - g1);
              vab = va + cross(ri * wa, nrm);
              prm = wall(si);
            }
          }
          if (first) {
            Vec<D> ft = Vec<D>::zero(), hk = Vec<D>::zero();
            Spin<D> ak = Spin<D>::zero();
            if (touch) {
              hk = load<D>(hist, q);
              const ContactForce<D> c = soft_sphere_contact_sqrtm<D>(prm, nrm, ov, vab, sqm(q), 1.0, h, hk);
              const double eta = prm.normal_damping_factor * sqm(q);
              ft = c.force - (-(prm.normal_stiffness * ov + eta * dot(vab, nrm))) * nrm;
              ak = c.torque;
            }
            store<D>(f_t, q, ft);
            store<R>(arm, q, ak);
            store<D>(xi_new, q, hk);
          }
          Vec<D> fk = load<D>(f_t, q);
          if (touch) {  // eq 2.47 with the discrete-gradient spring
            const double eta = frac * prm.normal_damping_factor * sqm(q);
            fk = fk + (-(prm.normal_stiffness * ov + eta * dot(vab, nrm))) * nrm;
          }
          store<D>(force, q, fk);
        }
      });
}

// The iterate of one particle from its start state and the force F, torque
// T: v' = v0 + h (F / m - g e_y), x' = x0 + h (v0 + v') / 2,
// w' = w0 + h T / I. Returns the largest change of a velocity component
// (and of R w) against the previous iterate.
template <class Space, int D, class Layout>
struct DgIterate {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  Kokkos::View<double*[D], Layout, mem> x, v;
  Kokkos::View<double*[D], Kokkos::LayoutRight, mem> x0, v0;
  Kokkos::View<double* [R], Layout, mem> w;
  Kokkos::View<double* [R], Kokkos::LayoutRight, mem> w0;
  Kokkos::View<double*, mem> rad, mass;
  DgIterate(const ParticleViews<Space, D, Layout>& p, const DgState<Space, D>& s)
      : x(p.x), v(p.v), x0(s.x0), v0(s.v0), w(p.w), w0(s.w0), rad(p.radius), mass(p.mass) {}
  KOKKOS_FORCEINLINE_FUNCTION double operator()(const int i, const Vec<D>& F, const Spin<D>& T, const double h,
                                                const double g) const {
    const double ri = rad(i);
    const double inv_m = 1.0 / mass(i), inv_i = inverse_inertia(mass(i), ri);
    double c = 0.0;
    for (int k = 0; k < D; ++k) {
      const double vk = v0(i, k) + (F[k] * inv_m - (k == 1 ? g : 0.0)) * h;
      const double dv = vk - v(i, k);
      c = c > (dv < 0 ? -dv : dv) ? c : (dv < 0 ? -dv : dv);
      v(i, k) = vk;
      x(i, k) = x0(i, k) + 0.5 * (v0(i, k) + vk) * h;
    }
    for (int k = 0; k < R; ++k) {
      const double wk = w0(i, k) + T[k] * inv_i * h;
      const double dw = (wk - w(i, k)) * ri;
      c = c > (dw < 0 ? -dw : dw) ? c : (dw < 0 ? -dw : dw);
      w(i, k) = wk;
    }
    return c;
  }
};

// Pass 2 of an iteration: each particle gathers its slots and updates its
// iterate v', w', x' from the start state. Returns the largest change of a
// velocity component (and of R w) against the previous iterate.
template <class Space, int D, class Layout>
double dg_update(const ParticleViews<Space, D, Layout>& p, const DgState<Space, D>& s, const ContactList<Space, D>& nl,
                 double h, double g) {
  constexpr int R = SpinDim<D>::value;
  const DgIterate<Space, D, Layout> iterate(p, s);
  const SlotGather<Space, D> gather(nl);
  auto f = p.f;
  auto t = p.t;
  auto rad = p.radius;
  double change = 0.0;
  Kokkos::parallel_reduce(
      "dpm::dg::update", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        Vec<D> F;
        Spin<D> T;
        gather(i, rad(i), F, T);
        const double c = iterate(i, F, T, h, g);
        store<D>(f, i, F);
        store<R>(t, i, T);
        if (c > m) m = c;
      },
      Kokkos::Max<double>(change));
  return change;
}

// Before the first iteration: save the start state and make the first
// iterate from the forces of the last step, v' = v + h (F / m - g e_y).
// Returns the largest speed (scale of the convergence test).
template <class Space, int D, class Layout>
double dg_begin(const ParticleViews<Space, D, Layout>& p, const DgState<Space, D>& s, double h, double g) {
  constexpr int R = SpinDim<D>::value;
  const DgIterate<Space, D, Layout> iterate(p, s);
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto x0 = s.x0;
  auto v0 = s.v0;
  auto w0 = s.w0;
  auto rad = p.radius;
  double vmax = 0.0;
  Kokkos::parallel_reduce(
      "dpm::dg::begin", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        double s2 = 0.0;
        for (int k = 0; k < D; ++k) {
          x0(i, k) = x(i, k);
          v0(i, k) = v(i, k);
          s2 += v(i, k) * v(i, k);
        }
        for (int k = 0; k < R; ++k) {
          w0(i, k) = w(i, k);
          s2 += w(i, k) * w(i, k) * rad(i) * rad(i);
        }
        iterate(i, load<D>(f, i), load<R>(t, i), h, g);
        if (s2 > m) m = s2;
      },
      Kokkos::Max<double>(vmax));
  return sqrt_(vmax);
}

// After convergence: book the work h (F . v_m + T . w_m) of the contact
// forces and return the largest squared displacement since the list build.
// (The stepper then takes the new histories, s.xi_new, into the list.)
template <class Space, int D, class Layout>
double dg_finish(const ParticleViews<Space, D, Layout>& p, const DgState<Space, D>& s, const ContactList<Space, D>& nl,
                 double h) {
  constexpr int R = SpinDim<D>::value;
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto f = p.f;
  auto t = p.t;
  auto v0 = s.v0;
  auto w0 = s.w0;
  auto work = p.work;
  auto x_build = nl.x_build;
  double max_d2 = 0.0;
  Kokkos::parallel_reduce(
      "dpm::dg::finish", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long i, double& m) {
        double pw = 0.0, d2 = 0.0;
        for (int k = 0; k < D; ++k) {
          pw += f(i, k) * (0.5 * (v0(i, k) + v(i, k)));
          const double d = x(i, k) - x_build(i, k);
          d2 += d * d;
        }
        for (int k = 0; k < R; ++k) pw += t(i, k) * (0.5 * (w0(i, k) + w(i, k)));
        work(i) += pw * h;
        if (d2 > m) m = d2;
      },
      Kokkos::Max<double>(max_d2));
  return max_d2;
}

}  // namespace dpm
