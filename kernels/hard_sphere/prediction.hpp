#pragma once
// The earliest event of a hard-sphere particle within the step (thesis
// ch. 2 §2.3, eqs 2.31-2.32): the minimum, in the event order of
// kernels/hard_sphere/event_order.hpp, over its list partners and the box
// walls; and the first prediction of every particle at the start of a step.
// Label family: dpm::hard_sphere.
#include <Kokkos_Core.hpp>

#include "kernels/common/box.hpp"
#include "kernels/common/host_device.hpp"
#include "kernels/hard_sphere/event_order.hpp"
#include "kernels/hard_sphere/records.hpp"
#include "kernels/laws/hard_sphere_prediction.hpp"

namespace dpm {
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

}  // namespace dpm
