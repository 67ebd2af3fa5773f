#pragma once
// Verlet neighbour/contact list in CSR form with a skin. Every pair appears
// from both sides (a full list: each particle can gather its own force
// without atomics), and the pair is *owned* by the side of smaller index;
// box walls enter the same list as pseudo-partners with index -1 - wall,
// owned by the particle. Each owned entry has a slot holding the contact's
// tangential displacement, sqrt(m_eff) and the force of the last evaluation;
// the mirror entry (j -> i) points at the same slot. So every contact has one
// history, and a wall contact keeps it exactly as a particle contact does.
//
// Each particle's entries are ordered owned first (in candidate order), then
// the mirrors (in candidate order), and its owned entries' slots are
// consecutive from first_slot(i): the contact pass loops over the owned
// entries without a test, and the gather reads the owned forces as they are
// and the mirror forces negated, in list order.
//
// History is carried across rebuilds by partner: particles are never
// reordered during a run, so a particle's index is its stable id (placement
// orders particles by id); a change of the particle set (an outlet, a feed)
// carries the histories through its index map (remap_contact_list), and a
// future locality reorder must carry them through its permutation. Label
// family: dpm::neighbor.
#include <Kokkos_Core.hpp>

#include <algorithm>
#include <string>
#include <type_traits>

#include "kernels/common/binning.hpp"
#include "kernels/common/box.hpp"
#include "kernels/common/compaction.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/laws/vec.hpp"

namespace dpm {

// A list entry (i -> partner) is owned by i when the partner is a wall
// (kernels/common/box.hpp) or a particle of larger index.
KOKKOS_INLINE_FUNCTION bool owns(int i, int partner) { return partner < 0 || partner > i; }

template <class Space, int D>
struct ContactList {
  using mem = typename Space::memory_space;
  static constexpr int R = SpinDim<D>::value;
  Kokkos::View<int*, mem> offset;                               // [N + 1]
  Kokkos::View<int*, mem> partner;                              // per entry: particle index, or -1 - wall
  Kokkos::View<int*, mem> slot;                                 // per entry: slot of the contact
  Kokkos::View<int*, mem> first_slot;                           // [N + 1]: slot of particle i's first owned entry
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> xi;       // per slot: tangential displacement (eq 2.46)
  Kokkos::View<double*, mem> sqrt_meff;                         // per slot: sqrt(1/B2) of the pair (eq 2.16)
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> force;    // per slot: force on the owner, last evaluation
  Kokkos::View<double* [R], Kokkos::LayoutRight, mem> arm;      // per slot: n x F_t of the last evaluation
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> x_build;  // positions at the last build
  // per particle: sum of its owned entries' forces and torques of the last
  // contact pass, in list order (the gather adds the mirrors to it)
  Kokkos::View<double* [D], Kokkos::LayoutRight, mem> own_force;
  Kokkos::View<double* [R], Kokkos::LayoutRight, mem> own_torque;
  int owned = 0;  // slots (owned entries)
  int total = 0;  // entries, offset(N)
  // the build's working buffers, kept from build to build: the positions
  // and radii in cell order, and each particle's candidates (a row of
  // `capacity` entries) found by the counting search for the fill pass
  Kokkos::View<double * [D + 1], Kokkos::LayoutRight, mem> cell_xr;
  Kokkos::View<int*, mem> scratch;
  int capacity = 16;                             // grows when a build needs more
  Kokkos::View<int*, mem> counts, owned_counts;  // [N], the build's counts
  // The arrays of the list before this one, which the next build fills
  // (it reads this list's offsets, partners, slots and histories while it
  // writes the new ones): no allocation, and so no page faults on fresh
  // memory, per rebuild (9 % of the neighbour stage of the bubble bed,
  // docs/performance.md). The per-entry and per-slot arrays may therefore be
  // longer than the list: its entries are `total`, its slots `owned`.
  struct Spare {
    Kokkos::View<int*, mem> offset, partner, slot;
    Kokkos::View<double* [D], Kokkos::LayoutRight, mem> xi;
  } spare;
  std::size_t bytes() const {
    return (offset.span() + partner.span() + slot.span() + first_slot.span() + scratch.span() + counts.span() +
            owned_counts.span() + spare.offset.span() + spare.partner.span() + spare.slot.span()) *
               sizeof(int) +
           (xi.span() + sqrt_meff.span() + force.span() + arm.span() + x_build.span() + own_force.span() +
            own_torque.span() + cell_xr.span() + spare.xi.span()) *
               sizeof(double);
  }
  long entries() const { return total; }
};

// Calls f(p, in) for every candidate p of particle i in a fixed order: the
// stencil cells in index order, ascending index inside a cell, then walls;
// `in`: p is a partner (centre distance below r_i + r_p + skin, a wall
// closer than r_i + skin). The candidates' positions and radii are read
// from xr, their copy in cell order (entry q is particle sorted(q)): a
// cell is one run of memory.
template <int D, class XView, class XR, class CellStart, class Sorted, class F>
KOKKOS_INLINE_FUNCTION void for_each_contact_candidate_flagged(const int i, const XView& x, const double ri,
                                                               const XR& xr, const double skin, const BoxGeometry& b,
                                                               const CellGrid<D>& grid, const CellStart& cell_start,
                                                               const Sorted& sorted, F&& f) {
  double xi[D];
  for (int k = 0; k < D; ++k) xi[k] = x(i, k);
  for_each_stencil_cell<D>(grid, xi, [&](const int c) {
    for (int q = cell_start(c); q < cell_start(c + 1); ++q) {
      const int j = sorted(q);
      if (j == i) continue;
      double d2 = 0.0;
      for (int k = 0; k < D; ++k) {
        const double d = xr(q, k) - xi[k];
        d2 += d * d;
      }
      const double cut = ri + xr(q, D) + skin;
      f(j, d2 < cut * cut);
    }
  });
  for (int w = 0; w < 2 * D; ++w) {
    const int axis = w / 2;
    const double gap = (w % 2 == 0) ? xi[axis] : b.length[axis] - xi[axis];
    f(wall_partner(w), gap < ri + skin);
  }
}
// Calls f(partner) for every partner of particle i, in the same order.
template <int D, class XView, class XR, class CellStart, class Sorted, class F>
KOKKOS_INLINE_FUNCTION void for_each_contact_candidate(const int i, const XView& x, const double ri, const XR& xr,
                                                       const double skin, const BoxGeometry& b, const CellGrid<D>& grid,
                                                       const CellStart& cell_start, const Sorted& sorted, F&& f) {
  for_each_contact_candidate_flagged<D>(i, x, ri, xr, skin, b, grid, cell_start, sorted, [&](int p, bool in) {
    if (in) f(p);
  });
}

// The pieces of build_contact_list, in the order it calls them.
namespace contact_list_build {

inline auto no_init(const char* label) { return Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label)); }
// An array of at least `need` entries: `keep` when it is long enough (the
// spare list's, or one of the old list's that the build does not read),
// else a new one with room to grow.
template <class V>
V reuse(const V& keep, size_t need, const char* label) {
  return keep.extent(0) >= need ? keep : V(no_init(label), need + need / 8 + 16);
}
// The same for the per-particle arrays, which have exactly `need` entries.
template <class V>
V reuse_exact(const V& keep, size_t need, const char* label) {
  return keep.extent(0) == need ? keep : V(no_init(label), need);
}

// The per-particle arrays of the new list: taken over from the old one when
// their size fits (the old list's offsets are read by the fill pass: the
// spare list's are taken), else allocated.
template <class Space, int D>
void per_particle_arrays(const ContactList<Space, D>& old, long n, ContactList<Space, D>& fresh) {
  using mem = typename Space::memory_space;
  constexpr int R = SpinDim<D>::value;
  const size_t np = static_cast<size_t>(n);
  fresh.offset = reuse_exact(old.spare.offset, np + 1, "dpm::neighbor::offset");
  const bool same_n = old.x_build.extent(0) == np;
  fresh.x_build =
      same_n ? old.x_build : Kokkos::View<double* [D], Kokkos::LayoutRight, mem>("dpm::neighbor::x_build", n);
  fresh.own_force =
      same_n ? old.own_force : Kokkos::View<double* [D], Kokkos::LayoutRight, mem>("dpm::neighbor::own_force", n);
  fresh.own_torque =
      same_n ? old.own_torque : Kokkos::View<double* [R], Kokkos::LayoutRight, mem>("dpm::neighbor::own_torque", n);
  fresh.capacity = old.capacity > 0 ? old.capacity : 16;
  fresh.cell_xr = old.cell_xr;
  fresh.scratch = old.scratch.extent(0) == np * fresh.capacity
                      ? old.scratch
                      : Kokkos::View<int*, mem>(no_init("dpm::neighbor::scratch"), np * fresh.capacity);
  fresh.counts = reuse_exact(old.counts, np, "dpm::neighbor::counts");
  fresh.owned_counts = reuse_exact(old.owned_counts, np, "dpm::neighbor::owned_counts");
  // (the old list's first slots are not read by the build)
  fresh.first_slot = reuse_exact(old.first_slot, np + 1, "dpm::neighbor::first_slot");
}

// The counting pass: every particle's candidates into its scratch row, its
// entries and owned entries counted.
template <class Space, int D, class XView, class RView>
void count(const XView& x, const RView& r, long n, double skin, const BoxGeometry& box, const CellGrid<D>& grid,
           const CellList<Space>& cl, const ContactList<Space, D>& fresh) {
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto scratch = fresh.scratch;
  auto counts = fresh.counts;
  auto owned_counts = fresh.owned_counts;
  const int cap = fresh.capacity;
  const BoxGeometry b = box;
  const Rows<const double, D + 1> xr(fresh.cell_xr);
  Kokkos::parallel_for(
      "dpm::neighbor::count", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const long row = ii * cap;
        int cnt = 0, own = 0;
        // without branches on `in`: every candidate is written to the next
        // free place of the row (the last one when the row is full), which
        // the next partner overwrites
        for_each_contact_candidate_flagged<D>(i, x, r(i), xr, skin, b, grid, cell_start, sorted, [&](int p, bool in) {
          scratch(row + (cnt < cap ? cnt : cap - 1)) = p;
          cnt += in ? 1 : 0;
          own += (in & owns(i, p)) ? 1 : 0;
        });
        counts(i) = cnt;
        owned_counts(i) = own;
      });
}

// Offsets of every particle's entries and first slots; the entry and slot
// totals.
template <class Space, int D>
void offsets(long n, ContactList<Space, D>& fresh) {
  auto offset = fresh.offset;
  auto first_slot = fresh.first_slot;
  auto counts = fresh.counts;
  auto owned_counts = fresh.owned_counts;
  Kokkos::parallel_scan(
      "dpm::neighbor::offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const long i, int& acc, const bool final) {
        const int c = i < n ? counts(i) : 0;
        if (final) offset(i) = acc;
        acc += c;
      });
  Kokkos::parallel_scan(
      "dpm::neighbor::slot_offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const long i, int& acc, const bool final) {
        const int c = i < n ? owned_counts(i) : 0;
        if (final) first_slot(i) = acc;
        acc += c;
      });
  Kokkos::deep_copy(fresh.total, Kokkos::subview(offset, n));
  Kokkos::deep_copy(fresh.owned, Kokkos::subview(first_slot, n));
}

// The per-entry and per-slot arrays. Every entry of these is written by
// the fill pass; force and arm are written, for every slot, by the next
// contact pass before anything reads them (contact_pairs, and the
// discrete-gradient pass), so none is zero-filled. Partners, slots and
// histories are read from the old list: the spare list's arrays take the
// new ones, and the old ones become the spares; the masses and the forces
// of the old list are not read, so its own arrays are reused.
template <class Space, int D>
void per_entry_arrays(const ContactList<Space, D>& old, ContactList<Space, D>& fresh) {
  const size_t total = static_cast<size_t>(fresh.total), owned = static_cast<size_t>(fresh.owned);
  fresh.partner = reuse(old.spare.partner, total, "dpm::neighbor::partner");
  fresh.slot = reuse(old.spare.slot, total, "dpm::neighbor::slot");
  fresh.xi = reuse(old.spare.xi, owned, "dpm::neighbor::xi");
  fresh.sqrt_meff = reuse(old.sqrt_meff, owned, "dpm::neighbor::sqrt_meff");
  fresh.force = reuse(old.force, owned, "dpm::neighbor::force");
  fresh.arm = reuse(old.arm, owned, "dpm::neighbor::arm");
  fresh.spare.offset = old.offset;
  fresh.spare.partner = old.partner;
  fresh.spare.slot = old.slot;
  fresh.spare.xi = old.xi;
}

// The fill pass: owned entries first, then mirrors, each in candidate
// order; owned entries get their slot, their history from the old list
// (zero for a new pair) and sqrt(m_eff).
template <class Space, int D, class XView, class RView>
void fill(const XView& x, const RView& r, const RView& mass, long n, double skin, const BoxGeometry& box,
          const CellGrid<D>& grid, const CellList<Space>& cl, const ContactList<Space, D>& old,
          const ContactList<Space, D>& fresh) {
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto scratch = fresh.scratch;
  auto offset = fresh.offset;
  auto first_slot = fresh.first_slot;
  auto partner = fresh.partner;
  auto slot = fresh.slot;
  auto xi = fresh.xi;
  auto sqrt_meff = fresh.sqrt_meff;
  auto x_build = fresh.x_build;
  const bool have_old = old.offset.extent(0) == static_cast<size_t>(n + 1);
  auto old_offset = old.offset;
  auto old_partner = old.partner;
  auto old_slot = old.slot;
  auto old_xi = old.xi;
  const int cap = fresh.capacity;
  const BoxGeometry b = box;
  const Rows<const double, D + 1> xr(fresh.cell_xr);
  Kokkos::parallel_for(
      "dpm::neighbor::fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        int q = first_slot(i);
        int e_own = offset(i), e_mirror = offset(i) + (first_slot(i + 1) - first_slot(i));
        auto put = [&](int p) {
          if (owns(i, p)) {
            const int e = e_own++;
            partner(e) = p;
            slot(e) = q;
            for (int k = 0; k < D; ++k) xi(q, k) = 0.0;
            if (have_old)
              for (int o = old_offset(i); o < old_offset(i + 1); ++o)
                if (old_partner(o) == p) {
                  for (int k = 0; k < D; ++k) xi(q, k) = old_xi(old_slot(o), k);
                  break;
                }
            const double mi = mass(i);
            sqrt_meff(q) = p >= 0 ? sqrt_(mi * mass(p) / (mi + mass(p))) : sqrt_(mi);  // wall: B2 = 1/m
            ++q;
          } else {
            partner(e_mirror++) = p;
          }
        };
        const int cnt = offset(i + 1) - offset(i);
        if (cnt < cap)  // (a full row may have been overwritten by later candidates)
          for (int m = 0; m < cnt; ++m) put(scratch(ii * cap + m));
        else for_each_contact_candidate<D>(i, x, r(i), xr, skin, b, grid, cell_start, sorted, put);
        for (int k = 0; k < D; ++k) x_build(i, k) = x(i, k);
      });
}

// Each mirror entry (j -> i, j > i) takes the slot of its owner's entry.
template <class Space, int D>
void mirror_slots(long n, const ContactList<Space, D>& fresh) {
  auto offset = fresh.offset;
  auto first_slot = fresh.first_slot;
  auto partner = fresh.partner;
  auto slot = fresh.slot;
  Kokkos::parallel_for(
      "dpm::neighbor::mirror_slots", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        for (int e = offset(i) + (first_slot(i + 1) - first_slot(i)); e < offset(i + 1); ++e) {
          const int j = partner(e);
          slot(e) = -1;
          for (int e2 = offset(j); e2 < offset(j) + (first_slot(j + 1) - first_slot(j)); ++e2)
            if (partner(e2) == i) {
              slot(e) = slot(e2);
              break;
            }
        }
      });
}

// The scratch row length of the next build (grown_row_capacity,
// kernels/common/binning.hpp) from the most entries of a particle.
template <class Space, int D>
void grow_capacity(long n, ContactList<Space, D>& fresh) {
  auto offset = fresh.offset;
  int most = 0;
  Kokkos::parallel_reduce(
      "dpm::neighbor::most", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long i, int& m) {
        const int c = offset(i + 1) - offset(i);
        if (c > m) m = c;
      },
      Kokkos::Max<int>(most));
  fresh.capacity = grown_row_capacity(fresh.capacity, most, fresh.total, n);
}

}  // namespace contact_list_build

// Rebuilds `nl` for positions x (radius r, mass m): pairs with centre
// distance below r_i + r_j + skin, walls closer than r_i + skin. The
// tangential displacements of the previous list are carried over. One
// search per particle: the counting pass keeps the partners in a scratch
// row of nl.capacity entries, from which the fill pass builds the list; a
// particle with capacity partners or more is searched again by the fill
// pass, and the capacity grows for the next build. The list (entries,
// order, slots) does not depend on the capacity.
template <class Space, int D, class XView, class RView>
void build_contact_list(const XView& x, const RView& r, const RView& mass, long n, double skin, const BoxGeometry& box,
                        const CellGrid<D>& grid, const CellList<Space>& cl, ContactList<Space, D>& nl) {
  namespace b = contact_list_build;
  const ContactList<Space, D> old = nl;
  ContactList<Space, D> fresh;
  b::per_particle_arrays(old, n, fresh);
  // positions and radii in cell order: the searches read a cell in sequence
  copy_in_cell_order<Space, D>(x, r, n, cl, fresh.cell_xr);
  b::count<Space, D>(x, r, n, skin, box, grid, cl, fresh);
  b::offsets(n, fresh);
  b::per_entry_arrays(old, fresh);
  b::fill<Space, D>(x, r, mass, n, skin, box, grid, cl, old, fresh);
  b::mirror_slots(n, fresh);
  b::grow_capacity(n, fresh);
  nl = fresh;  // the old list is released here
}

// The list in the index space after a change of the particle set (z,
// kernels/common/compaction.hpp), as the old list of the next build, which
// reads its offsets, partners, slots and histories: a survivor's entries
// under its new index with their partners renamed, a removed partner named
// kGonePartner (it matches no candidate), no entries for new particles.
// The build must follow before the list is used otherwise.
constexpr int kGonePartner = -1000000;
template <class Space, int D>
ContactList<Space, D> remap_contact_list(const ContactList<Space, D>& nl, const ParticleResize<Space>& z) {
  using mem = typename Space::memory_space;
  ContactList<Space, D> out = nl;
  if (nl.offset.extent(0) != static_cast<size_t>(z.n_old + 1)) {  // no list yet
    out.offset = Kokkos::View<int*, mem>();
    return out;
  }
  const long n_new = z.n_new;
  Kokkos::View<int*, mem> offset("dpm::neighbor::offset", n_new + 1);
  auto old_offset = nl.offset;
  auto map = z.map;
  const bool identity = map.extent(0) == 0;  // nothing removed
  Kokkos::parallel_for(
      "dpm::neighbor::remap_counts", Kokkos::RangePolicy<Space>(0, z.n_old), KOKKOS_LAMBDA(const long i) {
        const int to = identity ? static_cast<int>(i) : map(i);
        if (to >= 0) offset(to + 1) = old_offset(i + 1) - old_offset(i);
      });
  int total = 0;
  Kokkos::parallel_scan(
      "dpm::neighbor::remap_offsets", Kokkos::RangePolicy<Space>(1, n_new + 1),
      KOKKOS_LAMBDA(const long q, int& acc, const bool final) {
        acc += offset(q);
        if (final) offset(q) = acc;
      },
      total);
  Kokkos::View<int*, mem> partner(Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::neighbor::partner"), total);
  Kokkos::View<int*, mem> slot(Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::neighbor::slot"), total);
  auto old_partner = nl.partner;
  auto old_slot = nl.slot;
  Kokkos::parallel_for(
      "dpm::neighbor::remap_entries", Kokkos::RangePolicy<Space>(0, z.n_old), KOKKOS_LAMBDA(const long i) {
        const int to = identity ? static_cast<int>(i) : map(i);
        if (to < 0) return;
        int e = offset(to);
        for (int o = old_offset(i); o < old_offset(i + 1); ++o, ++e) {
          const int p = old_partner(o);
          partner(e) = p < 0 || identity ? p : (map(p) >= 0 ? map(p) : kGonePartner);
          slot(e) = old_slot(o);
        }
      });
  out.offset = offset;
  out.partner = partner;
  out.slot = slot;
  out.total = total;
  return out;
}

}  // namespace dpm
