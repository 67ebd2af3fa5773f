#pragma once
// Hard-sphere event-driven dynamics inside one step DT (thesis ch. 2 §2.3,
// Fig 2.6, with the optimisations of §2.4). Label family: dpm::hard_sphere.
//
// What runs where
// ---------------
// - Kokkos kernels (any execution space, deterministic: no atomics on
//   doubles, only max-reductions and fixed-block sums): the neighbour-list
//   build, the first prediction of every particle's earliest event, the
//   final drift of all particles to the end of DT with the displacement
//   since the list build, and the overlap checks.
// - The serial event processor (SerialEventProcessor below) is host code.
//   It works on host views: with a host execution space (Serial, OpenMP)
//   these alias the device views, with CUDA the stepper copies the records
//   and the list to host mirrors around it. It is the reference ("oracle")
//   that the cell-parallel processor (kernels/hard_sphere_regions.hpp)
//   reproduces bit for bit.
//
// State and events (the data a parallel processor can reuse)
// ----------------------------------------------------------
// Within a step each particle i has a record (HardSphereRecord) with its
// position x_i at its own reference time t_i (lazy update, §2.4: a particle
// moves only when it collides and at the end of DT), its velocity, radius
// and earliest event; its spin, mass and species stay in the particle
// views. Times are measured from the start of the current step, t in
// [0, DT].
// Each particle also stores its earliest event within the step,
// (ev_time_i, ev_partner_i): partner j >= 0 a particle, -1 - w a wall w
// (wall codes 2*axis + side as in kernels/neighbor_list.hpp), kNoEvent
// with ev_time = +inf. It is a pure function of the stored states of i and
// of its list partners: the minimum over its partners of the event key
//     (time, min(i, j), max(i, j))      (a wall counts as index N + w),
// compared lexicographically. Predictions use predict_pair / predict_wall
// (kernels/laws/hard_sphere.hpp), which depend only on the two stored
// states and are symmetric in the pair. The key is a strict total order, so
// "the next event" is defined independently of how the minima are searched
// (calendar, tournament tree or heap here; per-region minima in a parallel
// processor), and ties of equal times (a lattice, the three-body case of
// Fig 2.15) are broken canonically by the particle indices.
//
// After a collision of a and b (or a and a wall) the processor updates the
// minima that may have changed: a and b are predicted afresh; every list
// partner c of a or b whose stored event involved a or b is predicted
// afresh; every other partner c only compares its stored minimum with its
// new events with a and b (the predictions made for a and b, kept). Events
// later than DT are not stored: at the
// start of the next step everything is predicted again after the external
// forces have changed the velocities.
//
// Neighbour list (§2.4, Figs 2.7 and 6.1): particle j is in i's list when
// |x_j,k - x_i,k| < D_nblist (R_i + R_j) / 2 on every axis at the build,
// i.e. in the square (cube) of side D_nblist times the pair's mean
// diameter. For one size this is the thesis' square of D_nblist D_p; for a
// mixture each pair kind gets its own cut-off (the two cut-offs of Fig 6.1
// for a binary mixture). The list is symmetric and stored in CSR form.
// A pair outside the list cannot touch before some particle has moved, on
// some axis, by half the list margin (D_nblist / 2 - 1)(R_i + R_j), which is
// what the stepper tracks (core/hard_sphere_stepper.hpp).
#include <Kokkos_Core.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <vector>

#include "binning.hpp"
#include "laws/hard_sphere.hpp"
#include "neighbor_list.hpp"
#include "particle_views.hpp"
#include "reduce.hpp"

// nvcc checks that a host-device function calls only host-device code.
// The helpers marked with this are templates on a callback, which the host
// instantiates with host lambdas (the failure reports, the serial
// processor's kept predictions) and the kernels with device ones; the
// check is off for them, as Thrust does for its algorithms.
#if defined(__CUDACC__) && !defined(__clang__)
#define DPM_HOST_DEVICE_CALLBACK _Pragma("nv_exec_check_disable")
#else
#define DPM_HOST_DEVICE_CALLBACK
#endif

namespace dpm {

constexpr int kNoEvent = INT_MIN;

template <class Space, int D>
struct HardSphereList {
  using mem = typename Space::memory_space;
  Kokkos::View<int*, mem> offset;               // [N + 1]
  Kokkos::View<int*, mem> partner;              // particle indices, ascending per particle
  Kokkos::View<double* [D], mem> x_build;       // positions at the build
  Kokkos::View<int*, mem> counts;               // [N], entries per particle (scratch of the build)
  Kokkos::View<int*, mem> scratch;              // [N * capacity], the build's entries before sorting
  Kokkos::View<double * [D + 1], mem> cell_xr;  // [N], positions and radii in the cell list's order (build scratch)
  int capacity = 16;                            // entries per particle in `scratch`; grows when a build needs more
  std::size_t bytes() const {
    return (offset.span() + partner.span() + counts.span() + scratch.span()) * sizeof(int) +
           (x_build.span() + cell_xr.span()) * sizeof(double);
  }
};

// One particle's event state in one record, so that a prediction reads a
// partner from one cache line (the 64 bytes of a record in 2-D; in 3-D the
// first 64 of its 128, the event in the second line): the position at the
// particle's own reference time t_ref (lazy update), the velocity, t_ref
// (s since the step start), the radius, and the earliest event within the
// step (ev_time, +inf: none; ev_partner: j >= 0, -1 - wall, or kNoEvent).
// The stepper packs the records from the state at the start of each step
// (pack_records, t_ref = 0) and drifts the state from them at its end
// (drift_to_end).
template <int D>
struct HardSphereRecord {
  double x[D];
  double v[D];
  double t_ref;
  double radius;
  double ev_time;
  int ev_partner;
  int padding[D == 2 ? 1 : 13];
};
static_assert(sizeof(HardSphereRecord<2>) == 64 && sizeof(HardSphereRecord<3>) == 128, "one or two cache lines");

template <class Space, int D>
struct HardSphereRecords {
  using mem = typename Space::memory_space;
  Kokkos::View<HardSphereRecord<D>*, mem> rec;
  void allocate(long n) { rec = decltype(rec)("dpm::hard_sphere::records", n); }
  std::size_t bytes() const { return rec.span() * sizeof(HardSphereRecord<D>); }
};

template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> record_position(const HardSphereRecord<D>& r) {
  Vec<D> p;
  for (int k = 0; k < D; ++k) p.c[k] = r.x[k];
  return p;
}
template <int D>
KOKKOS_INLINE_FUNCTION Vec<D> record_velocity(const HardSphereRecord<D>& r) {
  Vec<D> p;
  for (int k = 0; k < D; ++k) p.c[k] = r.v[k];
  return p;
}

// Event order: (time, low index, high index), a wall as index n + wall.
KOKKOS_INLINE_FUNCTION long event_high(int i, int partner, long n) {
  return partner >= 0 ? (partner > i ? partner : i) : n + partner_wall(partner);
}
KOKKOS_INLINE_FUNCTION long event_low(int i, int partner) { return partner >= 0 && partner < i ? partner : i; }
KOKKOS_INLINE_FUNCTION bool event_before(double ta, long la, long ha, double tb, long lb, long hb) {
  if (ta != tb) return ta < tb;
  if (la != lb) return la < lb;
  return ha < hb;
}

// ---- neighbour list ------------------------------------------------------

// Calls f(j) for every j != i inside i's neighbour square: |x_j,k - x_i,k| <
// half_side (R_i + R_j) on every axis. Fixed order (stencil cells in index
// order, ascending index inside a cell); the cells must be at least
// half_side * 2 R_max wide.
DPM_HOST_DEVICE_CALLBACK
template <int D, class XView, class RView, class CellStart, class Sorted, class F>
KOKKOS_INLINE_FUNCTION void for_each_in_square(const int i, const XView& x, const RView& r, const double half_side,
                                               const CellGrid<D>& grid, const CellStart& cell_start,
                                               const Sorted& sorted, F&& f) {
  const int cx = grid.coord(x(i, 0), 0), cy = grid.coord(x(i, 1), 1), cz = D == 3 ? grid.coord(x(i, D - 1), 2) : 0;
  const int z0 = D == 3 ? (cz > 0 ? cz - 1 : 0) : 0;
  const int z1 = D == 3 ? (cz + 1 < grid.n[2] ? cz + 1 : cz) : 0;
  for (int l = z0; l <= z1; ++l)
    for (int jy = (cy > 0 ? cy - 1 : 0); jy <= (cy + 1 < grid.n[1] ? cy + 1 : cy); ++jy)
      for (int jx = (cx > 0 ? cx - 1 : 0); jx <= (cx + 1 < grid.n[0] ? cx + 1 : cx); ++jx) {
        const int c = grid.index(jx, jy, l);
        for (int q = cell_start(c); q < cell_start(c + 1); ++q) {
          const int j = sorted(q);
          if (j == i) continue;
          const double h = half_side * (r(i) + r(j));
          bool in = true;
          for (int k = 0; k < D; ++k) {
            const double d = x(j, k) - x(i, k);
            if (!(d < h && -d < h)) in = false;
          }
          if (in) f(j);
        }
      }
}

// Calls g(q, j) for every particle j = sorted(q) != i in the block of cells that the square
// of half side half_side (R_i + r_max) around x_i covers (r_max: the largest
// radius; the reach is widened by a relative 1e-9 so that no rounding of
// x_i -/+ reach drops a cell), for cells of any width, in the order of the
// 3^D stencil (z, then y, then x, ascending index inside a cell). The cells
// of one row (consecutive x) are one contiguous range of `sorted`, so a row
// costs one loop whatever the cell width. With cells 2/3 as wide as the
// reach H = half_side 2 R_max (one size), the block spans about 2.67 H per
// axis instead of the 3 H of the stencil of cells H wide.
template <int D, class XView, class RView, class CellStart, class Sorted, class G>
KOKKOS_INLINE_FUNCTION void for_each_candidate(const int i, const XView& x, const RView& r, const double half_side,
                                               const double r_max, const CellGrid<D>& grid, const CellStart& cell_start,
                                               const Sorted& sorted, G&& g) {
  const double reach = half_side * (r(i) + r_max) * (1.0 + 1e-9);
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int k = 0; k < D; ++k) {
    lo[k] = grid.coord(x(i, k) - reach, k);
    hi[k] = grid.coord(x(i, k) + reach, k);
  }
  for (int l = lo[2]; l <= hi[2]; ++l)
    for (int jy = lo[1]; jy <= hi[1]; ++jy) {
      const int q1 = cell_start(grid.index(hi[0], jy, l) + 1);
      for (int q = cell_start(grid.index(lo[0], jy, l)); q < q1; ++q) {
        const int j = sorted(q);
        if (j != i) g(q, j);
      }
    }
}

// |x_j,k - x_i,k| < half_side (R_i + R_j) on every axis (without branches).
template <int D, class XView, class RView>
KOKKOS_INLINE_FUNCTION bool in_square(const int i, const int j, const XView& x, const RView& r,
                                      const double half_side) {
  const double h = half_side * (r(i) + r(j));
  bool in = true;
  for (int k = 0; k < D; ++k) {
    const double d = x(j, k) - x(i, k);
    in = in & (d < h) & (-d < h);
  }
  return in;
}

// The same set as for_each_in_square, for cells of any width (see
// for_each_candidate).
template <int D, class XView, class RView, class CellStart, class Sorted, class F>
KOKKOS_INLINE_FUNCTION void for_each_near(const int i, const XView& x, const RView& r, const double half_side,
                                          const double r_max, const CellGrid<D>& grid, const CellStart& cell_start,
                                          const Sorted& sorted, F&& f) {
  for_each_candidate<D>(i, x, r, half_side, r_max, grid, cell_start, sorted, [&](int, int j) {
    if (in_square<D>(i, j, x, r, half_side)) f(j);
  });
}

// Builds the list; `half_side` = D_nblist / 2 (the square's half side in
// units of R_i + R_j), r_max the largest radius; any cell width (2/3 of the
// reach is fastest here). One search per particle: its entries go
// (without branches) to a scratch row of nl.capacity entries, which the
// fill pass then sorts into the CSR list; a particle with capacity entries or
// more is searched again by the fill pass, and the capacity grows for the
// next build. Entries of each particle are sorted by index (insertion sort:
// a list holds tens of entries), so the list depends neither on the cell size
// nor on the capacity.
template <class Space, int D, class XView, class RView>
void build_hard_sphere_list(const XView& x, const RView& r, long n, double half_side, double r_max,
                            const CellGrid<D>& grid, const CellList<Space>& cl, HardSphereList<Space, D>& nl) {
  using mem = typename Space::memory_space;
  if (nl.offset.extent(0) != static_cast<size_t>(n + 1)) {
    nl.offset = Kokkos::View<int*, mem>("dpm::hard_sphere::offset", n + 1);
    nl.x_build = Kokkos::View<double* [D], mem>("dpm::hard_sphere::x_build", n);
    nl.counts = Kokkos::View<int*, mem>("dpm::hard_sphere::counts", n);
    nl.scratch = Kokkos::View<int*, mem>();
  }
  if (nl.scratch.extent(0) != static_cast<size_t>(n) * nl.capacity)
    nl.scratch = Kokkos::View<int*, mem>("dpm::hard_sphere::list_scratch", static_cast<size_t>(n) * nl.capacity);
  auto offset = nl.offset;
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  auto scratch = nl.scratch;
  auto counts = nl.counts;
  const int cap = nl.capacity;
  // positions and radii in cell order: the search reads its candidates in
  // sequence instead of by index
  copy_in_cell_order<Space, D>(x, r, n, cl, nl.cell_xr);
  const Rows<const double, D + 1> xr(nl.cell_xr);
  Kokkos::parallel_for(
      "dpm::hard_sphere::list_search", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const long row = ii * cap;
        double xi[D];
        for (int k = 0; k < D; ++k) xi[k] = x(i, k);
        const double ri = r(i);
        int cnt = 0;
        for_each_candidate<D>(i, x, r, half_side, r_max, grid, cell_start, sorted, [&](int q, int j) {
          // in_square(i, j) from the cell-ordered copy
          const double h = half_side * (ri + xr(q, D));
          bool in = true;
          for (int k = 0; k < D; ++k) {
            const double d = xr(q, k) - xi[k];
            in = in & (d < h) & (-d < h);
          }
          scratch(row + (cnt < cap ? cnt : cap - 1)) = j;  // kept when inside
          cnt += in ? 1 : 0;
        });
        counts(i) = cnt;
      });
  int most = 0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::list_most", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long i, int& m) {
        if (counts(i) > m) m = counts(i);
      },
      Kokkos::Max<int>(most));
  Kokkos::parallel_scan(
      "dpm::hard_sphere::list_offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const long i, int& acc, const bool final) {
        const int c = i < n ? counts(i) : 0;
        if (final) offset(i) = acc;
        acc += c;
      });
  int total = 0;
  Kokkos::deep_copy(total, Kokkos::subview(offset, n));
  if (nl.partner.extent(0) < static_cast<size_t>(total) || nl.partner.extent(0) > 2 * static_cast<size_t>(total) + 64)
    nl.partner = Kokkos::View<int*, mem>("dpm::hard_sphere::partner", total + total / 8 + 16);
  auto partner = nl.partner;
  auto x_build = nl.x_build;
  Kokkos::parallel_for(
      "dpm::hard_sphere::list_fill", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        const int lo = offset(i), cnt = offset(i + 1) - lo;
        int e = lo;
        auto insert = [&](int j) {  // insertion in ascending order
          int b = e - 1;
          while (b >= lo && partner(b) > j) {
            partner(b + 1) = partner(b);
            --b;
          }
          partner(b + 1) = j;
          ++e;
        };
        if (cnt < cap) {  // (at cnt == cap the last slot may hold a candidate outside the square)
          // the entries are distinct: each goes to its rank (branch-free,
          // vectorisable; cheaper than insertion for tens of entries)
          const int* row = &scratch(ii * cap);
          for (int q = 0; q < cnt; ++q) {
            const int j = row[q];
            int rank = 0;
            for (int u = 0; u < cnt; ++u) rank += row[u] < j ? 1 : 0;
            partner(lo + rank) = j;
          }
        } else for_each_near<D>(i, x, r, half_side, r_max, grid, cell_start, sorted, insert);
        for (int k = 0; k < D; ++k) x_build(i, k) = x(i, k);
      });
  // the next build keeps all in its scratch, unless a few particles have
  // far more entries than the others (a size mixture): those are searched
  // twice rather than every particle given their room
  if (most >= cap) {
    const long mean = n > 0 ? (total + n - 1) / n : 0;
    nl.capacity = static_cast<int>(std::max<long>(cap, std::min<long>(most + most / 4 + 4, 3 * mean + 16)));
  }
}

// ---- prediction ------------------------------------------------------------

// Everything the per-particle prediction needs: the records and the list
// (device memory in kernels, host memory in the serial processor).
template <int D, class IV>
struct PredictInputs {
  HardSphereRecord<D>* rec;  // [n]
  IV offset, partner;
  double length[3];
  double horizon;  // DT: later events are not stored
  long n;
};

// The partners of one batch of predict_pairs, read from their records.
template <int D>
struct RecordPartners {
  const HardSphereRecord<D>* rec;
  const int* ids;
  double r_a;
  KOKKOS_INLINE_FUNCTION int id(int q) const { return ids[q]; }
  KOKKOS_INLINE_FUNCTION double x(int q, int k) const { return rec[ids[q]].x[k]; }
  KOKKOS_INLINE_FUNCTION double v(int q, int k) const { return rec[ids[q]].v[k]; }
  KOKKOS_INLINE_FUNCTION double t(int q) const { return rec[ids[q]].t_ref; }
  KOKKOS_INLINE_FUNCTION double r_sum(int q) const { return r_a + rec[ids[q]].radius; }
};

// Pair predictions per batch (predict_pairs): a vector of doubles on the
// host; one at a time on a GPU, whose threads are the lanes.
#if defined(__CUDA_ARCH__) || defined(__HIP_DEVICE_COMPILE__)
constexpr int kPredictLanes = 1;
#else
constexpr int kPredictLanes = 8;
#endif

// The earliest event of particle i (eq 2.31 for the list partners, eq 2.32
// for the box walls), as (time, partner) by the event key order.
// `seen(e, t)` receives the prediction of every list entry e of i (the
// serial processor keeps them for the partners' updates).
struct IgnorePredictions {
  KOKKOS_INLINE_FUNCTION void operator()(int, double) const {}
};
DPM_HOST_DEVICE_CALLBACK
template <int D, class In, class Seen = IgnorePredictions>
KOKKOS_INLINE_FUNCTION void earliest_event(const In& in, const int i, double& t_best, int& p_best,
                                           Seen&& seen = Seen()) {
  t_best = no_event();
  p_best = kNoEvent;
  long lo_best = 0, hi_best = 0;
  const HardSphereRecord<D>& me = in.rec[i];
  const Vec<D> xi = record_position<D>(me), vi = record_velocity<D>(me);
  const double ti = me.t_ref, ri = me.radius;
  // the partners in batches of B lanes (predict_pairs; a short batch
  // repeats its last partner)
  constexpr int B = kPredictLanes;
  const int e1 = in.offset(i + 1);
  for (int e0 = in.offset(i); e0 < e1; e0 += B) {
    const int m = e1 - e0 < B ? e1 - e0 : B;
    int id[B];
    for (int q = 0; q < B; ++q) id[q] = in.partner(e0 + (q < m ? q : m - 1));
    double tt[B];
    predict_pairs<D, B>(i, xi, vi, ti, RecordPartners<D>{in.rec, id, ri}, tt);
    for (int q = 0; q < m; ++q) {
      const int j = id[q];
      const double t = tt[q];
      seen(e0 + q, t);
      if (!(t <= in.horizon)) continue;
      const long lo = j < i ? j : i, hi = j < i ? i : j;
      if (p_best == kNoEvent || event_before(t, lo, hi, t_best, lo_best, hi_best)) {
        t_best = t;
        p_best = j;
        lo_best = lo;
        hi_best = hi;
      }
    }
  }
  double tw[2 * D];
  predict_box_walls<D>(xi, vi, ti, ri, in.length, tw);
  for (int w = 0; w < 2 * D; ++w) {
    const double t = tw[w];
    if (!(t <= in.horizon)) continue;
    const long lo = i, hi = in.n + w;
    if (p_best == kNoEvent || event_before(t, lo, hi, t_best, lo_best, hi_best)) {
      t_best = t;
      p_best = wall_partner(w);
      lo_best = lo;
      hi_best = hi;
    }
  }
}

template <class Space, int D>
using DevicePredictInputs = PredictInputs<D, Kokkos::View<int*, typename Space::memory_space>>;

// The records at the start of a step: the state after the external forces,
// reference time 0, no event yet; and, when given, the step's per-particle
// dissipated energies (n x 2) set to 0 in the same pass.
template <class Space, int D>
void pack_records(const Kokkos::View<double* [D], typename Space::memory_space>& x,
                  const Kokkos::View<double* [D], typename Space::memory_space>& v,
                  const Kokkos::View<double*, typename Space::memory_space>& radius,
                  const HardSphereRecords<Space, D>& records,
                  const Kokkos::View<double**, typename Space::memory_space>& dissipated = {}) {
  auto rec = records.rec;
  auto diss = dissipated;
  const bool clear = dissipated.extent(0) > 0;
  Kokkos::parallel_for(
      "dpm::hard_sphere::pack", Kokkos::RangePolicy<Space>(0, static_cast<long>(rec.extent(0))),
      KOKKOS_LAMBDA(const long i) {
        if (clear) diss(i, 0) = diss(i, 1) = 0.0;
        HardSphereRecord<D>& r = rec(i);
        for (int k = 0; k < D; ++k) {
          r.x[k] = x(i, k);
          r.v[k] = v(i, k);
        }
        r.t_ref = 0.0;
        r.radius = radius(i);
        r.ev_time = no_event();
        r.ev_partner = kNoEvent;
      });
}

// The first prediction of a step, for every particle in parallel.
template <class Space, int D>
void predict_all(const DevicePredictInputs<Space, D>& in) {
  Kokkos::parallel_for(
      "dpm::hard_sphere::predict", Kokkos::RangePolicy<Space>(0, in.n), KOKKOS_LAMBDA(const long ii) {
        const int i = static_cast<int>(ii);
        double t;
        int p;
        earliest_event<D>(in, i, t, p);
        in.rec[i].ev_time = t;
        in.rec[i].ev_partner = p;
      });
}

// ---- the serial processor --------------------------------------------------

// Counters of the collisions processed (cumulative over the run).
struct CollisionTally {
  long pair = 0, wall = 0;         // collisions processed
  long sliding = 0, sticking = 0;  // by eqs 2.21-2.22 (a collision with no impulse counts as neither)
  long elastic = 0;                // normal impact below MINCO: e = 1 used
  double dissipated_normal = 0, dissipated_tangential = 0;  // J, eqs 2.27-2.29
  long step_collisions = 0;                                 // collisions of the last step (pairs + walls)
  long step_max_per_particle = 0;
};

// What stopped a step: a particle above the collision limit.
struct CollisionLimitHit {
  bool hit = false;
  int particle = -1, partner = 0;
  double time = 0;
  long count = 0;
};

// The event key (time, low index, high index) in two words: the time, and
// the two indices in one unsigned integer (low in the high 32 bits), so
// that the key order is (t, tie) lexicographically. "No event": (+inf, max).
struct EventKey {
  double t;
  std::uint64_t tie;
};
KOKKOS_INLINE_FUNCTION EventKey event_key(double t, long lo, long hi) {
  return EventKey{t, (static_cast<std::uint64_t>(lo) << 32) | static_cast<std::uint64_t>(hi)};
}
KOKKOS_INLINE_FUNCTION EventKey no_event_key() { return EventKey{no_event(), ~std::uint64_t(0)}; }
KOKKOS_INLINE_FUNCTION bool key_before(const EventKey& a, const EventKey& b) {
  return (a.t < b.t) | ((a.t == b.t) & (a.tie < b.tie));  // times are never NaN; no branches
}
// The earlier of the keys pair[0] and pair[1], selected by address without
// branches (which of two subtrees holds the earlier event is a coin toss for
// a branch predictor; compilers turn a ?: of two keys into a branch).
KOKKOS_INLINE_FUNCTION const EventKey& earlier(const EventKey* pair) {
  return pair[key_before(pair[1], pair[0]) ? 1 : 0];
}

// A tournament tree over event keys (host code): leaf k holds a key, node k
// the earliest key of its subtree, node 1 the earliest of all; the nodes hold
// the keys themselves, so that an update reads only the tree. The search of
// the serial processor (one leaf per particle) and of each slab of the
// parallel processor (kernels/hard_sphere_regions.hpp).
// How the serial processor finds the next event (hard_sphere.event_search).
enum class EventSearch { Tree, Heap, Calendar };

class KeyTree {
 public:
  // m leaves, leaf k with key(k); the buffer is kept from build to build.
  template <class F>
  void build(long m, F&& key) {
    leaves_ = 1;
    while (leaves_ < m) leaves_ *= 2;
    node_.resize(static_cast<size_t>(2 * leaves_));
    for (long k = 0; k < m; ++k) node_[leaves_ + k] = key(k);
    for (long k = m; k < leaves_; ++k) node_[leaves_ + k] = no_event_key();
    for (long k = leaves_ - 1; k >= 1; --k) node_[k] = earlier(&node_[2 * k]);
  }
  void set(long leaf, const EventKey& key) {
    EventKey* tree = node_.data();
    long k = leaves_ + leaf;
    tree[k] = key;
    for (k /= 2; k >= 1; k /= 2) {
      const EventKey w = earlier(tree + 2 * k);
      if (w.t == tree[k].t && w.tie == tree[k].tie) break;  // nothing above changes
      tree[k] = w;
    }
  }
  // The earliest key (no_event_key() when there is none).
  EventKey root() const { return node_.size() > 1 ? node_[1] : no_event_key(); }

 private:
  std::vector<EventKey> node_;
  long leaves_ = 1;
};

// A calendar of the same keys (hard_sphere.event_search = "calendar"): the
// step [0, horizon] cut into buckets of equal width, each bucket a doubly
// linked list of the leaves whose key falls in it; root() is the least key
// of the lowest non-empty bucket, found by a scan of that bucket and kept
// until a change may have made it stale. A key's bucket is monotone in its
// time, so the least key of the lowest non-empty bucket is the least of
// all (the key order is total): root() is KeyTree's, bit for bit. set() is
// O(1) (unlink, link); the scan is O(keys per bucket), a few, with one
// bucket per two leaves. Keys beyond the horizon (no_event()) are not
// stored. A key may also go below the lowest bucket scanned so far (the
// parallel processor's undo): the scan then starts from its bucket.
class KeyCalendar {
 public:
  // A scan longer than this marks the calendar crowded: many keys at
  // nearly one time (the particles of a dense bed touching at the start of
  // a step), for which scans would cost O(keys) per event. The calendar
  // then hands its keys to a KeyTree for the rest of the step (until the
  // next build): the same roots, O(log m) per change.
  static constexpr int kCrowded = 64;
  bool crowded() const { return tree_mode_; }

  template <class F>
  void build(long m, double horizon, F&& key) {
    tree_mode_ = false;
    long nb = 16;
    while (nb < m / 2) nb *= 2;  // about two leaves per bucket (1 to 8 measured level in bench_hard_sphere)
    buckets_ = static_cast<int>(nb);
    inv_width_ = horizon > 0.0 ? nb / horizon : 0.0;
    head_.assign(static_cast<size_t>(nb), -1);
    key_.resize(static_cast<size_t>(m));
    bucket_.assign(static_cast<size_t>(m), -1);
    next_.resize(static_cast<size_t>(m));
    prev_.resize(static_cast<size_t>(m));
    low_ = buckets_;
    least_ = -1;
    for (long k = m - 1; k >= 0; --k) {  // pushed in front: the lists in leaf order (any order is right)
      key_[k] = key(k);
      link(static_cast<int>(k));
    }
  }
  void set(long leaf, const EventKey& key) {
    const int l = static_cast<int>(leaf);
    if (tree_mode_) {
      key_[l] = key;
      tree_.set(leaf, key);
      return;
    }
    const int b = bucket_of(key);
    if (b == bucket_[l]) {
      const EventKey old = key_[l];
      key_[l] = key;
      if (b < 0 || b != low_ || least_ < 0) return;
      if (least_ == l) {
        if (key_before(old, key)) least_ = -1;  // it grew: another may be least now
      } else if (key_before(key, key_[least_])) {
        least_ = l;
      }
      return;
    }
    unlink(l);
    key_[l] = key;
    link(l);
  }
  EventKey root() const {
    if (tree_mode_) return tree_.root();
    if (least_ >= 0) return key_[least_];
    while (low_ < buckets_ && head_[low_] < 0) ++low_;
    if (low_ >= buckets_) return no_event_key();
    int best = head_[low_], scanned = 1;
    for (int l = next_[best]; l >= 0; l = next_[l], ++scanned)
      if (key_before(key_[l], key_[best])) best = l;
    least_ = best;
    if (scanned > kCrowded) {
      tree_mode_ = true;
      tree_.build(static_cast<long>(key_.size()), [&](long k) { return key_[k]; });
    }
    return key_[best];
  }

 private:
  int bucket_of(const EventKey& key) const {
    if (key.t == no_event()) return -1;
    const double x = key.t * inv_width_;
    return x < buckets_ - 1 ? static_cast<int>(x) : buckets_ - 1;  // t <= horizon; t >= 0
  }
  void link(int l) {
    const int b = bucket_of(key_[l]);
    bucket_[l] = b;
    if (b < 0) return;
    prev_[l] = -1;
    next_[l] = head_[b];
    if (head_[b] >= 0) prev_[head_[b]] = l;
    head_[b] = l;
    if (b < low_) {  // no key lies below low_: the bucket held none before
      low_ = b;
      least_ = l;
    } else if (b == low_ && least_ >= 0 && key_before(key_[l], key_[least_])) {
      least_ = l;
    }
  }
  void unlink(int l) {
    const int b = bucket_[l];
    if (b < 0) return;
    if (prev_[l] >= 0) next_[prev_[l]] = next_[l];
    else head_[b] = next_[l];
    if (next_[l] >= 0) prev_[next_[l]] = prev_[l];
    bucket_[l] = -1;
    if (least_ == l) least_ = -1;
  }
  std::vector<int> head_;
  std::vector<EventKey> key_;
  std::vector<int> bucket_, next_, prev_;
  int buckets_ = 16;
  double inv_width_ = 0.0;
  mutable int low_ = 16;    // no bucket below holds a key
  mutable int least_ = -1;  // the least leaf of bucket low_, or -1: not known
  mutable bool tree_mode_ = false;
  mutable KeyTree tree_;
};

// Per-thread scratch of the event work (EventCore): the partners
// re-predicted in a collision and the predictions of the last re-predicted
// pair.
struct EventScratch {
  std::vector<int> rescanned;          // partners of a re-predicted in the current collision (few)
  std::vector<double> seen_a, seen_b;  // predictions of the list entries of a and b
};

// The work of one event, shared by the serial reference (below) and the
// parallel processor (kernels/hard_sphere_regions.hpp): advance the
// particles to the event (lazy update), apply the collision law, book the
// dissipated energy on the event's lower particle index (diss(i, 0):
// normal, diss(i, 1): tangential; in that particle's event order, which
// both processors share, so that the stepper's fixed-block sums are the same
// bits), and update the minima that may have changed, each to the exact
// minimum over its candidates (the order of the updates does not matter):
// a and b are predicted afresh, keeping the prediction of each of their list
// entries; a partner c whose stored event was with a or b is predicted
// afresh (once, also when it is a partner of both); every other partner
// compares its stored minimum with its events with a and b, which are the
// kept predictions (predict_pair is symmetric bit for bit). Each changed
// minimum is reported to the caller's search structure as
// search.changed(i, key).
template <int D, class WV, class SV, class IV, class DV>
class EventCore {
  static constexpr int R = SpinDim<D>::value;
  using Record = HardSphereRecord<D>;

 public:
  using Inputs = PredictInputs<D, IV>;

  EventCore(Inputs in, WV w, SV mass, IV species, const std::vector<HardSphereParams>& pair,
            const std::vector<HardSphereParams>& wall, int species_count, DV diss)
      : in_(in), w_(w), mass_(mass), species_(species), pair_(pair), wall_(wall), S_(species_count), diss_(diss) {}

  Record& rec(int i) const { return in_.rec[i]; }
  double horizon() const { return in_.horizon; }

  EventKey key_of(int i, double t, int p) const {
    return p == kNoEvent ? no_event_key() : event_key(t, event_low(i, p), event_high(i, p, in_.n));
  }
  EventKey key_of(int i) const { return key_of(i, rec(i).ev_time, rec(i).ev_partner); }

  // The collision of a < b at t: both advanced, the law applied.
  void collide_pair_at(int a, int b, double t, CollisionTally& tally) {
    prefetch_list(a);
    prefetch_list(b);
    advance(a, t);
    advance(b, t);
    collide_pair(a, b, tally);
  }
  // The collision of a with wall code `wall` (0 .. 2D-1) at t.
  void collide_wall_at(int a, int wall, double t, CollisionTally& tally) {
    advance(a, t);
    collide_wall(a, wall, tally);
  }

  // The minima after a collision of a and b (b = a: a wall event).
  template <class Search>
  void update_after(int a, int b, EventScratch& ws, Search& search) {
    // the partners' records are read next: all their cache lines in flight at once
    prefetch_partners(a);
    if (b != a) prefetch_partners(b);
    repredict_keep(a, ws.seen_a, search);
    if (b != a) repredict_keep(b, ws.seen_b, search);
    std::vector<int>& rescanned = ws.rescanned;
    rescanned.clear();
    const int ea = in_.offset(a);
    for (int e = ea; e < in_.offset(a + 1); ++e) {
      const int c = in_.partner(e);
      if (c == b) continue;
      const int pc = rec(c).ev_partner;
      if (pc == a || pc == b) {
        repredict(c, search);
        rescanned.push_back(c);
      } else {
        offer(c, a, ws.seen_a[e - ea], search);
      }
    }
    if (b == a) return;
    const int eb = in_.offset(b);
    for (int e = eb; e < in_.offset(b + 1); ++e) {
      const int c = in_.partner(e);
      if (c == a || std::find(rescanned.begin(), rescanned.end(), c) != rescanned.end())
        continue;  // re-predicted above, with b's new state
      // A stored event with a was set above by offer (a stored event with a
      // from before the collision was re-predicted above): c's minimum is
      // exact but for its event with b. A stored event with b is from before.
      if (rec(c).ev_partner == b) repredict(c, search);
      else offer(c, b, ws.seen_b[e - eb], search);
    }
  }

  // i's minimum predicted afresh.
  template <class Search>
  void repredict(int i, Search& search) {
    double t;
    int p;
    earliest_event<D>(in_, i, t, p);
    set_event(i, t, p, search);
  }

 private:
  void advance(int i, double t) {
    Record& r = rec(i);
    const double dt = t - r.t_ref;
    if (dt != 0.0)
      for (int k = 0; k < D; ++k) r.x[k] += r.v[k] * dt;  // eq 2.33, lazily
    r.t_ref = t;
  }

  void book(int lo, const HardSphereImpulse<D>& r, CollisionTally& tally) {
    if (dot(r.impulse, r.impulse) > 0.0) {  // no impulse: the pair did not approach (round-off)
      if (r.sliding) ++tally.sliding;
      else ++tally.sticking;
    }
    if (r.elastic) ++tally.elastic;
    diss_(lo, 0) += r.dissipated_normal;
    diss_(lo, 1) += r.dissipated_tangential;
  }

  void collide_pair(int a, int b, CollisionTally& tally) {
    Record& ra = rec(a);
    Record& rb = rec(b);
    const Vec<D> n = pair_normal<D>(record_position<D>(ra), record_position<D>(rb));
    Vec<D> va = record_velocity<D>(ra), vb = record_velocity<D>(rb);
    Spin<D> wa = load<R>(w_, a), wb = load<R>(w_, b);
    const HardSphereParams& prm = pair_[species_(a) * S_ + species_(b)];
    const HardSphereImpulse<D> r = hard_sphere_collide<D>(prm, n, solid_sphere(mass_(a), ra.radius), va, wa,
                                                          solid_sphere(mass_(b), rb.radius), vb, wb);
    for (int k = 0; k < D; ++k) {
      ra.v[k] = va[k];
      rb.v[k] = vb[k];
    }
    store<R>(w_, a, wa);
    store<R>(w_, b, wb);
    ++tally.pair;
    book(a, r, tally);
  }

  void collide_wall(int a, int wall, CollisionTally& tally) {
    Vec<D> n = Vec<D>::zero();
    n[wall / 2] = wall % 2 ? 1.0 : -1.0;  // from the particle into the wall
    Record& ra = rec(a);
    Vec<D> va = record_velocity<D>(ra);
    Spin<D> wa = load<R>(w_, a);
    const HardSphereImpulse<D> r =
        hard_sphere_collide_wall<D>(wall_[species_(a)], n, solid_sphere(mass_(a), ra.radius), va, wa);
    for (int k = 0; k < D; ++k) ra.v[k] = va[k];
    store<R>(w_, a, wa);
    ++tally.wall;
    book(a, r, tally);
  }

  template <class Search>
  void set_event(int i, double t, int p, Search& search) {
    rec(i).ev_time = t;
    rec(i).ev_partner = p;
    search.changed(i, key_of(i, t, p));
  }
  // Predicts i afresh and keeps the prediction of each list entry.
  template <class Search>
  void repredict_keep(int i, std::vector<double>& seen, Search& search) {
    const int e0 = in_.offset(i);
    if (seen.size() < static_cast<size_t>(in_.offset(i + 1) - e0)) seen.resize(in_.offset(i + 1) - e0);
    double* s = seen.data();
    double t;
    int p;
    earliest_event<D>(in_, i, t, p, [&](int e, double te) { s[e - e0] = te; });
    set_event(i, t, p, search);
  }
  // c's event with i, predicted at t, against c's stored minimum.
  template <class Search>
  void offer(int c, int i, double t, Search& search) {
    if (!(t <= in_.horizon)) return;
    const int pc = rec(c).ev_partner;
    const long lo = c < i ? c : i, hi = c < i ? i : c;
    if (pc == kNoEvent || event_before(t, lo, hi, rec(c).ev_time, event_low(c, pc), event_high(c, pc, in_.n)))
      set_event(c, t, i, search);
  }

  void prefetch_list(int i) const {
#if defined(__GNUC__)
    __builtin_prefetch(&in_.partner(in_.offset(i)));
#else
    (void)i;
#endif
  }
  void prefetch_partners(int i) const {
#if defined(__GNUC__)
    for (int e = in_.offset(i); e < in_.offset(i + 1); ++e) __builtin_prefetch(&in_.rec[in_.partner(e)]);
#else
    (void)i;
#endif
  }

  Inputs in_;
  WV w_;
  SV mass_;
  IV species_;
  const std::vector<HardSphereParams>& pair_;
  const std::vector<HardSphereParams>& wall_;
  int S_;
  DV diss_;
};

// Buffers of the serial processor, kept from step to step (no allocation
// per step): the tournament tree or the heap, the per-particle collision
// counts of the step (reset through the list of particles that collided),
// the heap's stamps and the event scratch.
class SerialEventWorkspace {
  template <int, class, class, class, class>
  friend class SerialEventProcessor;

 public:
  // The last step's collisions of each particle that collided (the
  // stepper's per-particle totals): count[i] for i in touched.
  template <class F>
  void for_each_count(F&& f) const {
    for (int i : touched) f(i, count[i]);
  }

 private:
  struct HeapEntry {  // a copy of the key; stale when the particle's stamp has moved on
    EventKey key;
    int particle;
    long stamp;
  };
  struct HeapLess {  // std:: heaps keep the largest on top: invert
    bool operator()(const HeapEntry& a, const HeapEntry& b) const { return key_before(b.key, a.key); }
  };
  void prepare(long n) {
    if (static_cast<long>(count.size()) != n) {
      count.assign(static_cast<size_t>(n), 0);
      stamp.assign(static_cast<size_t>(n), 0);
      touched.clear();
    }
    for (int i : touched) count[i] = 0;
    touched.clear();
  }
  KeyTree tree;                 // one leaf per particle
  KeyCalendar calendar;         // the same leaves
  std::vector<HeapEntry> heap;  // a binary heap (std::push_heap / pop_heap)
  std::vector<long> count, stamp;
  std::vector<int> touched;  // particles with count > 0
  EventScratch scratch;
};

// Host-side processor of the events of one step, on the records and host
// views: the reference ("oracle") of the parallel processor.
// `search` selects the structure that finds the earliest event: a
// tournament tree over the per-particle minima (update O(log N), root =
// minimum; the nodes hold the keys themselves, so that an update reads only
// the tree) or a binary heap of (key, particle, stamp) entries with lazy
// deletion. Both give the same sequence of events (the key order is total);
// which is faster is measured in perf/ (docs/performance.md). The work of
// each event is EventCore's.
template <int D, class WV, class SV, class IV, class DV>
class SerialEventProcessor {
  using Core = EventCore<D, WV, SV, IV, DV>;

 public:
  using Inputs = PredictInputs<D, IV>;

  // `workspace`: buffers to reuse across steps (nullptr: the processor's own).
  SerialEventProcessor(Inputs in, WV w, SV mass, IV species, const std::vector<HardSphereParams>& pair,
                       const std::vector<HardSphereParams>& wall, int species_count, EventSearch search, DV diss,
                       SerialEventWorkspace* workspace = nullptr)
      : core_(in, w, mass, species, pair, wall, species_count, diss), n_(in.n), heap_mode_(search == EventSearch::Heap),
        calendar_mode_(search == EventSearch::Calendar), ws_(workspace ? *workspace : own_) {}

  // Processes every event of the step [0, horizon]; the records hold the
  // first predictions. Stops early, with `limit` set, when a particle
  // exceeds max_per_particle collisions.
  void run(long max_per_particle, CollisionTally& tally, CollisionLimitHit& limit) {
    const long n = n_;
    ws_.prepare(n);
    init_search();
    long step_total = 0, step_max = 0;
    auto count = [&](int q, int other, double t) {
      long& c = ws_.count[q];
      if (c == 0) ws_.touched.push_back(q);
      ++c;
      if (c > step_max) step_max = c;
      if (c > max_per_particle) {  // (both of a pair: the second is reported)
        limit.hit = true;
        limit.particle = q;
        limit.partner = other;
        limit.time = t;
        limit.count = c;
      }
    };
    for (;;) {
      EventKey k;
      if (!earliest(k)) break;
      const double t = k.t;
      const int a = static_cast<int>(k.tie >> 32);
      const long hi = static_cast<long>(k.tie & 0xffffffffu);
      if (hi < n) {
        // a pair event is held by both particles: processed in index order
        const int b = static_cast<int>(hi);
        core_.collide_pair_at(a, b, t, tally);
        step_total += 1;
        count(a, b, t);
        count(b, a, t);
        if (limit.hit) break;
        core_.update_after(a, b, ws_.scratch, *this);
      } else {
        const int p = wall_partner(static_cast<int>(hi - n));
        core_.collide_wall_at(a, partner_wall(p), t, tally);
        step_total += 1;
        count(a, p, t);
        if (limit.hit) break;
        core_.update_after(a, a, ws_.scratch, *this);  // only a changed
      }
    }
    tally.step_collisions = step_total;
    tally.step_max_per_particle = step_max;
  }

  // ---- search structures (Core reports every changed minimum here) ----
  void changed(int i, const EventKey& key) {
    if (heap_mode_) {
      ++ws_.stamp[i];
      if (key.t != no_event()) {
        ws_.heap.push_back({key, i, ws_.stamp[i]});
        std::push_heap(ws_.heap.begin(), ws_.heap.end(), SerialEventWorkspace::HeapLess());
      }
      return;
    }
    if (calendar_mode_) ws_.calendar.set(i, key);
    else ws_.tree.set(i, key);
  }

 private:
  void init_search() {
    const long n = n_;
    if (heap_mode_) {
      auto& heap = ws_.heap;
      heap.clear();
      for (long i = 0; i < n; ++i)
        if (core_.rec(i).ev_partner != kNoEvent)
          heap.push_back({core_.key_of(static_cast<int>(i)), static_cast<int>(i), ws_.stamp[i]});
      // (not the heap that pushing them one by one would give, but every
      // heap has the same minimum, and equal keys are the same event)
      std::make_heap(heap.begin(), heap.end(), SerialEventWorkspace::HeapLess());
      return;
    }
    auto key = [&](long i) { return core_.key_of(static_cast<int>(i)); };
    if (calendar_mode_) ws_.calendar.build(n, core_.horizon(), key);
    else ws_.tree.build(n, key);
  }
  // The earliest key of all particles; false when no event is left.
  bool earliest(EventKey& k) {
    if (heap_mode_) {
      auto& heap = ws_.heap;
      while (!heap.empty()) {
        const SerialEventWorkspace::HeapEntry& top = heap.front();
        if (top.stamp == ws_.stamp[top.particle]) {
          k = top.key;
          return true;
        }
        std::pop_heap(heap.begin(), heap.end(), SerialEventWorkspace::HeapLess());
        heap.pop_back();
      }
      return false;
    }
    k = calendar_mode_ ? ws_.calendar.root() : ws_.tree.root();
    return k.t != no_event();
  }

  Core core_;
  long n_;
  bool heap_mode_, calendar_mode_;
  SerialEventWorkspace own_;
  SerialEventWorkspace& ws_;
};

// ---- end of step -------------------------------------------------------------

struct StepEnd {
  double max_displacement = 0;  // largest |x - x_build| on any axis since the list build
  bool finite = true;
};

// Moves every particle to the end of the step (t = horizon): the state x, v
// from the records.
template <class Space, int D>
StepEnd drift_to_end(const HardSphereRecords<Space, D>& records,
                     const Kokkos::View<double* [D], typename Space::memory_space>& x,
                     const Kokkos::View<double* [D], typename Space::memory_space>& v,
                     const Kokkos::View<double* [D], typename Space::memory_space>& x_build, double horizon) {
  auto rec = records.rec;
  const long n = static_cast<long>(rec.extent(0));
  double dmax = 0.0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::drift", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long i, double& m) {
        const HardSphereRecord<D>& r = rec(i);
        const double dt = horizon - r.t_ref;
        double d = 0.0;
        for (int k = 0; k < D; ++k) {
          const double xk = dt != 0.0 ? r.x[k] + r.v[k] * dt : r.x[k];
          x(i, k) = xk;
          v(i, k) = r.v[k];
          const double dk = xk - x_build(i, k);
          const double ad = dk < 0 ? -dk : dk;
          if (!(ad <= d)) d = ad;                             // NaN propagates
          if (!(r.v[k] - r.v[k] == 0.0)) d = HUGE_VAL * 0.0;  // NaN or inf velocity: NaN
        }
        if (!(d <= m)) m = d;
      },
      Kokkos::Max<double>(dmax));
  StepEnd s;
  s.finite = dmax == dmax && dmax < HUGE_VAL;
  s.max_displacement = s.finite ? dmax : 0.0;
  return s;
}

// The state at the particles' own reference times (the failure report of a
// step stopped early).
template <class Space, int D>
void unpack_records(const HardSphereRecords<Space, D>& records,
                    const Kokkos::View<double* [D], typename Space::memory_space>& x,
                    const Kokkos::View<double* [D], typename Space::memory_space>& v) {
  auto rec = records.rec;
  Kokkos::parallel_for(
      "dpm::hard_sphere::unpack", Kokkos::RangePolicy<Space>(0, static_cast<long>(rec.extent(0))),
      KOKKOS_LAMBDA(const long i) {
        for (int k = 0; k < D; ++k) {
          x(i, k) = rec(i).x[k];
          v(i, k) = rec(i).v[k];
        }
      });
}

// The overlap checks' pieces (list_overlaps, list_max_overlap,
// all_pair_overlap): the squared centre distance of i and j, the pair's
// overlap as a fraction of the smaller diameter, "apart beyond round-off"
// (the overlap is <= 0, which a largest positive overlap ignores: the sqrt
// is skipped), and the overlap with wall w (2 axis + side) as a fraction of
// the diameter.
template <int D, class XV>
KOKKOS_INLINE_FUNCTION double distance2(const XV& x, int i, int j) {
  double d2 = 0.0;
  for (int k = 0; k < D; ++k) {
    const double d = x(j, k) - x(i, k);
    d2 += d * d;
  }
  return d2;
}
template <class RV>
KOKKOS_INLINE_FUNCTION double pair_overlap(const RV& r, int i, int j, double d2) {
  const double dmin = 2.0 * (r(i) < r(j) ? r(i) : r(j));
  return (r(i) + r(j) - sqrt_(d2)) / dmin;
}
template <class RV>
KOKKOS_INLINE_FUNCTION bool apart(const RV& r, int i, int j, double d2) {
  const double rs = r(i) + r(j);
  return d2 > (rs * rs) * (1.0 + 1e-12);
}
template <class XV, class RV>
KOKKOS_INLINE_FUNCTION double wall_overlap(const XV& x, const RV& r, int i, int w, const BoxGeometry& b) {
  const int axis = w / 2;
  const double gap = (w % 2 == 0) ? x(i, axis) : b.length[axis] - x(i, axis);
  return (r(i) - gap) / (2.0 * r(i));
}

struct OverlapScan {
  double max_overlap = 0;                         // largest overlap / smaller diameter (walls: / diameter); 0 when none
  double touching_pairs = 0, touching_walls = 0;  // gaps below the tolerance
};

// Overlaps of the list pairs and of the walls, all particles at one time.
template <class Space, int D>
OverlapScan list_overlaps(const Kokkos::View<double* [D], typename Space::memory_space>& x,
                          const Kokkos::View<double*, typename Space::memory_space>& r,
                          const HardSphereList<Space, D>& nl, const BoxGeometry& box, double touch_tol) {
  using mem = typename Space::memory_space;
  const long n = static_cast<long>(r.extent(0));
  auto off = nl.offset;
  auto partner = nl.partner;
  const BoxGeometry b = box;
  Kokkos::View<double**, mem> vals("dpm::hard_sphere::overlap_vals", n, 2);
  double mo = 0.0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::overlaps", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        double pc = 0.0, wc = 0.0;
        for (int e = off(i); e < off(i + 1); ++e) {
          const int j = partner(e);
          if (j < i) continue;
          const double ov = pair_overlap(r, i, j, distance2<D>(x, i, j));
          if (ov > -touch_tol) pc += 1.0;
          if (ov > m) m = ov;
        }
        for (int w = 0; w < 2 * D; ++w) {
          const double ov = wall_overlap(x, r, i, w, b);
          if (ov > -touch_tol) wc += 1.0;
          if (ov > m) m = ov;
        }
        vals(i, 0) = pc;
        vals(i, 1) = wc;
      },
      Kokkos::Max<double>(mo));
  auto s = block_column_sums<Space>(vals);
  OverlapScan o;
  o.max_overlap = mo > 0.0 ? mo : 0.0;
  o.touching_pairs = s[0];
  o.touching_walls = s[1];
  return o;
}

// The largest overlap of list pairs and walls (list_overlaps without the
// touching counts): the per-step check.
template <class Space, int D>
double list_max_overlap(const Kokkos::View<double* [D], typename Space::memory_space>& x,
                        const Kokkos::View<double*, typename Space::memory_space>& r,
                        const HardSphereList<Space, D>& nl, const BoxGeometry& box) {
  const long n = static_cast<long>(r.extent(0));
  auto off = nl.offset;
  auto partner = nl.partner;
  const BoxGeometry b = box;
  double mo = 0.0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::max_overlap", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        for (int e = off(i); e < off(i + 1); ++e) {
          const int j = partner(e);
          if (j < i) continue;
          const double d2 = distance2<D>(x, i, j);
          if (apart(r, i, j, d2)) continue;
          const double ov = pair_overlap(r, i, j, d2);
          if (ov > m) m = ov;
        }
        for (int w = 0; w < 2 * D; ++w) {
          const double ov = wall_overlap(x, r, i, w, b);
          if (ov > m) m = ov;
        }
      },
      Kokkos::Max<double>(mo));
  return mo > 0.0 ? mo : 0.0;
}

// Largest pair overlap over all pairs that a particle moved by at least
// `moved` (on some axis, since the list build) takes part in, independent
// of the neighbour list (cell search over `grid`, any cell width, r_max the
// largest radius): the check for a collision the list missed. A pair outside
// the list has closed in by at least the list margin on some axis before it
// can touch, so one of the two has moved by half the margin: with `moved` a
// little below half the margin this is the largest overlap of all pairs
// outside the list (and of some list pairs, which list_max_overlap has
// checked), with moved = 0 the largest over all pairs.
template <class Space, int D>
double all_pair_overlap(const Kokkos::View<double* [D], typename Space::memory_space>& x,
                        const Kokkos::View<double*, typename Space::memory_space>& r,
                        const Kokkos::View<double* [D], typename Space::memory_space>& x_build, double moved,
                        double r_max, const CellGrid<D>& grid, const CellList<Space>& cl) {
  const long n = static_cast<long>(r.extent(0));
  auto cell_start = cl.cell_start;
  auto sorted = cl.sorted;
  double mo = 0.0;
  // half side 1: every pair within R_i + R_j on each axis
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::all_overlaps", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const long ii, double& m) {
        const int i = static_cast<int>(ii);
        bool fast = false;
        for (int k = 0; k < D; ++k) {
          const double dk = x(i, k) - x_build(i, k);
          if (!(dk < moved && -dk < moved)) fast = true;
        }
        if (!fast) return;
        for_each_near<D>(i, x, r, 1.0, r_max, grid, cell_start, sorted, [&](int j) {
          const double d2 = distance2<D>(x, i, j);
          if (apart(r, i, j, d2)) return;
          const double ov = pair_overlap(r, i, j, d2);
          if (ov > m) m = ov;
        });
      },
      Kokkos::Max<double>(mo));
  return mo > 0.0 ? mo : 0.0;
}

}  // namespace dpm
