#pragma once
// Verlet neighbour/contact list in CSR form with a skin (full list: every
// pair appears from both sides, so each particle gathers its own force
// without atomics). Box walls enter the same list as pseudo-partners with
// index -1 - wall, so a wall contact keeps its tangential history exactly as
// a particle contact does. History is carried across rebuilds by partner:
// particles are never reordered during a run, so a particle's index is its
// stable id (placement orders particles by id); a future locality reorder
// must carry the history through the permutation.
// Label family: dpm::neighbor.
#include <Kokkos_Core.hpp>

#include "binning.hpp"
#include "laws/vec.hpp"

namespace dpm {

// Wall codes: 2*axis + side; side 0 is the wall at coordinate 0, side 1 the
// wall at the box length. 2-D: left, right, bottom, top; 3-D adds back, front.
KOKKOS_INLINE_FUNCTION int wall_partner(int wall) { return -1 - wall; }
KOKKOS_INLINE_FUNCTION int partner_wall(int partner) { return -1 - partner; }

template <class Space, int D>
struct NeighborList {
  using mem = typename Space::memory_space;
  Kokkos::View<int*, mem> offset;     // [N + 1]
  Kokkos::View<int*, mem> partner;    // particle index, or -1 - wall
  Kokkos::View<double* [D], mem> xi;  // tangential displacement of the contact (eq 2.46)
  Kokkos::View<double*, mem> sqrt_meff;  // sqrt(1/B2) of the pair (eq 2.16), for the damping
  // Half-list view of the same contacts: an entry is "owned" by particle i
  // when its partner is a wall or has a larger index. Each owned entry has a
  // slot in `force`/`arm`; the mirror entry (j -> i) points at the same slot.
  Kokkos::View<int*, mem> slot;            // per entry
  Kokkos::View<double* [D], mem> force;    // per owned slot: force on the owner
  Kokkos::View<double* [SpinDim<D>::value], mem> arm;  // per owned slot: n x F_t
  int owned = 0;
  Kokkos::View<double* [D], mem> x_build;  // positions at the last build
  std::size_t bytes() const {
    return offset.span() * sizeof(int) + partner.span() * sizeof(int) + xi.span() * sizeof(double) +
           sqrt_meff.span() * sizeof(double) + x_build.span() * sizeof(double) + slot.span() * sizeof(int) +
           (force.span() + arm.span()) * sizeof(double);
  }
  long entries() const { return static_cast<long>(partner.extent(0)); }
};

struct BoxGeometry {
  double length[3] = {0, 0, 0};
};

// Slots of the half list: owned entries numbered per particle in list order
// (offsets by a scan), then each mirror entry takes its owner's slot.
template <class Space, int D>
void build_slots(long n, NeighborList<Space, D>& nl) {
  using mem = typename Space::memory_space;
  constexpr int R = SpinDim<D>::value;
  auto off = nl.offset;
  auto partner = nl.partner;
  const long entries = nl.entries();
  nl.slot = Kokkos::View<int*, mem>("dpm::neighbor::slot", entries);
  auto slot = nl.slot;
  Kokkos::View<int*, mem> first("dpm::neighbor::first_slot", n + 1);
  Kokkos::parallel_scan(
      "dpm::neighbor::slot_offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const long i, int& acc, const bool final) {
        int c = 0;
        if (i < n)
          for (int e = off(i); e < off(i + 1); ++e)
            if (partner(e) < 0 || partner(e) > i) ++c;
        if (final) first(i) = acc;
        acc += c;
      });
  int owned = 0;
  Kokkos::deep_copy(owned, Kokkos::subview(first, n));
  Kokkos::parallel_for(
      "dpm::neighbor::own_slots", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long i) {
        int q = first(i);
        for (int e = off(i); e < off(i + 1); ++e)
          if (partner(e) < 0 || partner(e) > i) slot(e) = q++;
      });
  Kokkos::parallel_for(
      "dpm::neighbor::mirror_slots", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long i) {
        for (int e = off(i); e < off(i + 1); ++e) {
          const int j = partner(e);
          if (j < 0 || j > i) continue;
          slot(e) = -1;
          for (int e2 = off(j); e2 < off(j + 1); ++e2)
            if (partner(e2) == i) {
              slot(e) = slot(e2);
              break;
            }
        }
      });
  nl.owned = owned;
  nl.force = Kokkos::View<double* [D], mem>("dpm::neighbor::force", owned);
  nl.arm = Kokkos::View<double* [R], mem>("dpm::neighbor::arm", owned);
}

// Rebuilds `nl` for positions x (radius r): pairs with centre distance below
// r_i + r_j + skin, walls closer than r_i + skin. `old` is the previous list
// (same particle indexing) whose tangential displacements are carried over.
template <class Space, int D, class XView, class RView>
void build_neighbor_list(const XView& x, const RView& r, const RView& mass, long n, double skin, const BoxGeometry& box,
                         const CellGrid<D>& grid, const CellList<Space>& cl, NeighborList<Space, D>& nl) {
  using mem = typename Space::memory_space;
  NeighborList<Space, D> old = nl;
  NeighborList<Space, D> fresh;
  fresh.offset = Kokkos::View<int*, mem>("dpm::neighbor::offset", n + 1);
  fresh.x_build = old.x_build.extent(0) == static_cast<size_t>(n)
                      ? old.x_build
                      : Kokkos::View<double* [D], mem>("dpm::neighbor::x_build", n);
  auto offset = fresh.offset;
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  const BoxGeometry b = box;
  // visit(i, f): calls f(partner) for every candidate of i in a fixed order
  // (stencil cells in index order, ascending index inside a cell, then walls)
  auto counts = Kokkos::View<int*, mem>("dpm::neighbor::counts", n);
  Kokkos::parallel_for(
      "dpm::neighbor::count", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        int cnt = 0;
        const double xi0 = x(i, 0), xi1 = x(i, 1), xi2 = D == 3 ? x(i, D - 1) : 0.0;
        const double ri = r(i);
        const int cx = grid.coord(xi0, 0), cy = grid.coord(xi1, 1), cz = D == 3 ? grid.coord(xi2, 2) : 0;
        const int z0 = D == 3 ? (cz > 0 ? cz - 1 : 0) : 0;
        const int z1 = D == 3 ? (cz + 1 < grid.n[2] ? cz + 1 : cz) : 0;
        for (int l = z0; l <= z1; ++l)
          for (int jy = (cy > 0 ? cy - 1 : 0); jy <= (cy + 1 < grid.n[1] ? cy + 1 : cy); ++jy)
            for (int jx = (cx > 0 ? cx - 1 : 0); jx <= (cx + 1 < grid.n[0] ? cx + 1 : cx); ++jx) {
              const int c = grid.index(jx, jy, l);
              for (int q = cell_start(c); q < cell_start(c + 1); ++q) {
                const int j = sorted(q);
                if (j == i) continue;
                double d2 = 0.0;
                for (int k = 0; k < D; ++k) {
                  const double d = x(j, k) - x(i, k);
                  d2 += d * d;
                }
                const double cut = ri + r(j) + skin;
                if (d2 < cut * cut) ++cnt;
              }
            }
        for (int w = 0; w < 2 * D; ++w) {
          const int axis = w / 2;
          const double gap = (w % 2 == 0) ? x(i, axis) : b.length[axis] - x(i, axis);
          if (gap < ri + skin) ++cnt;
        }
        counts(i) = cnt;
      });
  Kokkos::parallel_scan(
      "dpm::neighbor::offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const long i, int& acc, const bool final) {
        const int c = i < n ? counts(i) : 0;
        if (final) offset(i) = acc;
        acc += c;
      });
  int total = 0;
  Kokkos::deep_copy(total, Kokkos::subview(offset, n));
  fresh.partner = Kokkos::View<int*, mem>("dpm::neighbor::partner", total);
  fresh.xi = Kokkos::View<double* [D], mem>("dpm::neighbor::xi", total);
  fresh.sqrt_meff = Kokkos::View<double*, mem>("dpm::neighbor::sqrt_meff", total);
  auto partner = fresh.partner;
  auto xi = fresh.xi;
  auto sqrt_meff = fresh.sqrt_meff;
  auto x_build = fresh.x_build;
  const bool have_old = old.offset.extent(0) == static_cast<size_t>(n + 1);
  auto old_offset = old.offset;
  auto old_partner = old.partner;
  auto old_xi = old.xi;
  Kokkos::parallel_for(
      "dpm::neighbor::fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        int e = offset(i);
        const double xi0 = x(i, 0), xi1 = x(i, 1), xi2 = D == 3 ? x(i, D - 1) : 0.0;
        const double ri = r(i);
        auto carry = [&](int slot, int p) {
          for (int k = 0; k < D; ++k) xi(slot, k) = 0.0;
          if (!have_old) return;
          for (int o = old_offset(i); o < old_offset(i + 1); ++o)
            if (old_partner(o) == p) {
              for (int k = 0; k < D; ++k) xi(slot, k) = old_xi(o, k);
              return;
            }
        };
        const int cx = grid.coord(xi0, 0), cy = grid.coord(xi1, 1), cz = D == 3 ? grid.coord(xi2, 2) : 0;
        const int z0 = D == 3 ? (cz > 0 ? cz - 1 : 0) : 0;
        const int z1 = D == 3 ? (cz + 1 < grid.n[2] ? cz + 1 : cz) : 0;
        for (int l = z0; l <= z1; ++l)
          for (int jy = (cy > 0 ? cy - 1 : 0); jy <= (cy + 1 < grid.n[1] ? cy + 1 : cy); ++jy)
            for (int jx = (cx > 0 ? cx - 1 : 0); jx <= (cx + 1 < grid.n[0] ? cx + 1 : cx); ++jx) {
              const int c = grid.index(jx, jy, l);
              for (int q = cell_start(c); q < cell_start(c + 1); ++q) {
                const int j = sorted(q);
                if (j == i) continue;
                double d2 = 0.0;
                for (int k = 0; k < D; ++k) {
                  const double d = x(j, k) - x(i, k);
                  d2 += d * d;
                }
                const double cut = ri + r(j) + skin;
                if (d2 < cut * cut) {
                  partner(e) = j;
                  carry(e, j);
                  const double mi = mass(i), mj = mass(j);
                  sqrt_meff(e) = sqrt_(mi * mj / (mi + mj));
                  ++e;
                }
              }
            }
        for (int w = 0; w < 2 * D; ++w) {
          const int axis = w / 2;
          const double gap = (w % 2 == 0) ? x(i, axis) : b.length[axis] - x(i, axis);
          if (gap < ri + skin) {
            partner(e) = wall_partner(w);
            carry(e, wall_partner(w));
            sqrt_meff(e) = sqrt_(mass(i));  // wall: infinite mass, B2 = 1/m
            ++e;
          }
        }
        for (int k = 0; k < D; ++k) x_build(i, k) = x(i, k);
      });
  build_slots<Space, D>(n, fresh);
  nl = fresh;  // the old list is released here
}

}  // namespace dpm
