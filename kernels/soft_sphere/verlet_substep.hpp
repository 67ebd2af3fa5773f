#pragma once
// The verlet contact sub-step of the soft-sphere model (kick-drift-kick,
// kernels/common/integrate.hpp), fused with the gather of the contact
// forces. Label family: dpm::contact.
#include <Kokkos_Core.hpp>

#include "kernels/common/particle_views.hpp"
#include "kernels/laws/motion.hpp"
#include "kernels/soft_sphere/contact_forces.hpp"
#include "kernels/soft_sphere/contact_list.hpp"

namespace dpm {
// One verlet contact sub-step after contact_pairs(): each particle gathers
// its contacts from the slots in list order (the force of an entry it does
// not own is minus the owner's, which is bit for bit the value the full list
// computes from its side, kernels/laws/soft_sphere.hpp), then in place
//   second half kick:   v_s = v + (F/m - g) dt/2   (work += (F.v + T.w) dt/2)
// and, unless `last`, the first half kick and drift of the next sub-step:
//   v' = v_s + (F/m - g) dt/2, x' = x + v' dt       (work += (F.v' + T.w') dt/2).
// With `last` the state stays synchronised and F, T are stored for the next
// DT's first kick. The operations and their order are those of contact
// forces + kick() + kick_drift() (kernels/common/integrate.hpp): the same bits.
// Returns the largest squared displacement since the list build.
template <class Space, int D, class Layout>
double contact_step(const ParticleViews<Space, D, Layout>& p, const ContactList<Space, D>& nl, double dt, double g,
                    bool last) {
  constexpr int R = SpinDim<D>::value;
  const Rows<double, D, Layout> x(p.x), v(p.v), f(p.f);
  const Rows<double, D> x_build(nl.x_build);
  const Rows<double, R, Layout> w(p.w), t(p.t);
  auto rad = p.radius;
  auto mass = p.mass;
  auto work = p.work;
  const SlotGather<Space, D> gather(nl);
  const double h = 0.5 * dt;
  double max_d2 = 0.0;
  Kokkos::parallel_reduce(
      "dpm::contact::step", Kokkos::RangePolicy<Space>(0, p.size()),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        const double ri = rad(i);
        Vec<D> F;
        Spin<D> T;
        gather.after_pairs(i, ri, F, T);
        Vec<D> vi = load<D>(v, i);
        Spin<D> wi = load<R>(w, i);
        const double inv_m = 1.0 / mass(i);
        const double inv_i = inverse_inertia(mass(i), ri);
        // second half kick (kick())
        double wk = work(i) + power<D>(F, T, vi, wi) * h;
        kick_one<D>(F, T, inv_m, inv_i, g, h, false, vi, wi);
        if (last) {
          store<D>(v, i, vi);
          store<R>(w, i, wi);
          store<D>(f, i, F);
          store<R>(t, i, T);
          work(i) = wk;
          return;
        }
        // first half kick and drift of the next sub-step (kick_drift())
        wk += 0.5 * kick_one<D>(F, T, inv_m, inv_i, g, h, false, vi, wi) * dt;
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
