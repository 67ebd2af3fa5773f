#pragma once
// The hard-sphere model's per-step event state (thesis ch. 2 §2.3-2.4):
// one record per particle with its position x_i at its own reference time
// t_i (lazy update, §2.4: a particle moves only when it collides and at the
// end of DT), its velocity, radius and earliest event; its spin, mass and
// species stay in the particle views. Times are measured from the start of
// the current step, t in [0, DT]. The stepper packs the records from the
// state at the start of each step (pack_records) and drifts the state from
// them at its end (kernels/hard_sphere/drift.hpp).
#include <Kokkos_Core.hpp>

#include <climits>

#include "kernels/laws/hard_sphere_prediction.hpp"
#include "kernels/laws/vec.hpp"

namespace dpm {

// The partner of a particle without an event in the step (ev_time = +inf).
constexpr int kNoEvent = INT_MIN;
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

// The records, and per particle a bound of its motion that lets the first
// predictions skip the list pairs that are far apart (predict_all, with the
// pairs' gaps at the list build: kernels/hard_sphere/neighbor_list.hpp):
// reach = |x - x_build| + |v| DT at the start of the step (pack_records),
// how far from its place at the build the particle can get within the step
// (free flight at v until its first collision).
template <class Space, int D>
struct HardSphereRecords {
  using mem = typename Space::memory_space;
  Kokkos::View<HardSphereRecord<D>*, mem> rec;
  Kokkos::View<double*, mem> reach;
  void allocate(long n) {
    rec = decltype(rec)("dpm::hard_sphere::records", n);
    reach = decltype(reach)("dpm::hard_sphere::reach", n);
  }
  std::size_t bytes() const { return rec.span() * sizeof(HardSphereRecord<D>) + reach.span() * sizeof(double); }
};

// |a - b| of two rows of D coordinates (the reach above).
template <int D, class A, class B>
KOKKOS_INLINE_FUNCTION double row_distance(const A& a, const B& b, long i) {
  double d2 = 0.0;
  for (int k = 0; k < D; ++k) {
    const double d = a(i, k) - b(i, k);
    d2 += d * d;
  }
  return sqrt_(d2);
}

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

// The records at the start of a step: the state after the external forces,
// reference time 0, no event yet; when given, the step's per-particle
// dissipated energies (n x 2) set to 0 in the same pass, and, when given the
// positions at the list build, each particle's reach within a step of
// length horizon.
template <class Space, int D, class XV, class VV, class RV, class XB = XV>
void pack_records(const XV& x, const VV& v, const RV& radius, const HardSphereRecords<Space, D>& records,
                  const Kokkos::View<double**, typename Space::memory_space>& dissipated = {}, const XB& x_build = XB(),
                  double horizon = 0.0) {
  auto rec = records.rec;
  auto diss = dissipated;
  auto reach = records.reach;
  const bool clear = dissipated.extent(0) > 0, bound = x_build.extent(0) > 0;
  Kokkos::parallel_for(
      "dpm::hard_sphere::pack", Kokkos::RangePolicy<Space>(0, static_cast<long>(rec.extent(0))),
      KOKKOS_LAMBDA(const long i) {
        if (clear) diss(i, 0) = diss(i, 1) = 0.0;
        if (bound) {
          double v2 = 0.0;
          for (int k = 0; k < D; ++k) v2 += v(i, k) * v(i, k);
          reach(i) = row_distance<D>(x, x_build, i) + sqrt_(v2) * horizon;
        }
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

// The state at the particles' own reference times (the failure report of a
// step stopped early).
template <class Space, int D, class XV, class VV>
void unpack_records(const HardSphereRecords<Space, D>& records, const XV& x, const VV& v) {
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

}  // namespace dpm
