#pragma once
// Per-particle energy-ledger contributions (thesis eqs 4.8-4.10) and contact
// counts, reduced deterministically. Label family: dpm::diagnostics.
#include <Kokkos_Core.hpp>

#include "kernels/common/box.hpp"
#include "kernels/common/reduce.hpp"
#include "kernels/soft_sphere/contact_forces.hpp"
#include "kernels/soft_sphere/contact_list.hpp"

namespace dpm {

struct LedgerSums {
  double kinetic = 0, rotational = 0, potential = 0, elastic = 0, work = 0;
  double pair_contacts = 0, wall_contacts = 0;
  double max_overlap = 0;  // largest overlap / smaller diameter of the pair
  bool finite = true;
};

template <class Space, int D, class Layout>
LedgerSums ledger_sums(const ParticleViews<Space, D, Layout>& p, const ContactList<Space, D>& nl,
                       const ContactTables<Space>& tab, const BoxGeometry& box, double g) {
  constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  enum { KE, ROT, PE, EL, WORK, PC, WC, BAD, K };
  const long n = p.size();
  Kokkos::View<double**, mem> vals("dpm::diagnostics::vals", n, static_cast<int>(K));
  auto x = p.x;
  auto v = p.v;
  auto w = p.w;
  auto rad = p.radius;
  auto mass = p.mass;
  auto work = p.work;
  auto sp = p.species;
  auto off = nl.offset;
  auto partner = nl.partner;
  auto hist = nl.xi;
  auto slot = nl.slot;
  auto pair = tab.pair;
  auto wall = tab.wall;
  const int S = tab.species;
  const BoxGeometry b = box;
  double max_ov = 0.0;
  Kokkos::parallel_reduce(
      "dpm::diagnostics::ledger", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& mo) {
        const int i = static_cast<int>(ii);
        const double m = mass(i), r = rad(i);
        double v2 = 0.0, w2 = 0.0, bad = 0.0;
        for (int k = 0; k < D; ++k) v2 += v(i, k) * v(i, k);
        for (int k = 0; k < R; ++k) w2 += w(i, k) * w(i, k);
        for (int k = 0; k < D; ++k)
          if (!(x(i, k) == x(i, k)) || !(v(i, k) == v(i, k)) || v(i, k) - v(i, k) != 0.0) bad = 1.0;
        double el = 0.0, pc = 0.0, wcn = 0.0;
        for (int e = off(i); e < off(i + 1); ++e) {
          const int j = partner(e);
          if (!owns(i, j)) continue;  // each contact once, from its owner (slot history)
          const Vec<D> xi = load<D>(hist, slot(e));
          if (j >= 0) {
            double d2 = 0.0;
            for (int k = 0; k < D; ++k) {
              const double d = x(j, k) - x(i, k);
              d2 += d * d;
            }
            const double rs = r + rad(j);
            if (d2 < rs * rs) {
              const double ov = rs - sqrt_(d2);
              el += soft_sphere_elastic_energy<D>(pair(sp(i) * S + sp(j)), ov, xi);
              pc += 1.0;
              const double dmin = 2.0 * (r < rad(j) ? r : rad(j));
              if (ov / dmin > mo) mo = ov / dmin;
            }
          } else {
            const int wc = partner_wall(j);
            const double gap = wall_gap(b, wc, x(i, wc / 2), x(i, wall_tangent_axis(wc)));
            if (gap < r) {
              el += soft_sphere_elastic_energy<D>(wall(sp(i)), r - gap, xi);
              wcn += 1.0;
              if ((r - gap) / (2.0 * r) > mo) mo = (r - gap) / (2.0 * r);
            }
          }
        }
        vals(i, KE) = 0.5 * m * v2;
        vals(i, ROT) = 0.5 * 0.4 * m * r * r * w2;  // I = 2/5 m R^2
        vals(i, PE) = m * g * x(i, 1);
        vals(i, EL) = el;
        vals(i, WORK) = work(i);
        vals(i, PC) = pc;
        vals(i, WC) = wcn;
        vals(i, BAD) = bad;
      },
      Kokkos::Max<double>(max_ov));
  auto s = block_column_sums<Space>(vals);
  LedgerSums out;
  out.kinetic = s[KE];
  out.rotational = s[ROT];
  out.potential = s[PE];
  out.elastic = s[EL];
  out.work = s[WORK];
  out.pair_contacts = s[PC];
  out.wall_contacts = s[WC];
  out.max_overlap = max_ov > 0.0 ? max_ov : 0.0;  // Max's identity is -inf when nothing touches
  out.finite = s[BAD] == 0.0 && max_ov == max_ov;
  return out;
}

}  // namespace dpm
