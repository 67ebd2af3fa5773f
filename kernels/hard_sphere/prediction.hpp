#pragma once
// The earliest event of a hard-sphere particle within the step (thesis
// ch. 2 §2.3, eqs 2.31-2.32): the minimum, in the event order of
// kernels/hard_sphere/event_order.hpp, over its list partners and the box
// walls; and the first prediction of every particle at the start of a step.
// Label family: dpm::hard_sphere.
#include <Kokkos_Core.hpp>

#include <type_traits>

#include "kernels/common/box.hpp"
#include "kernels/common/host_device.hpp"
#include "kernels/hard_sphere/event_order.hpp"
#include "kernels/hard_sphere/neighbor_list.hpp"
#include "kernels/hard_sphere/records.hpp"
#include "kernels/laws/hard_sphere_prediction.hpp"

namespace dpm {
// predict_box_walls with outlets: a wall that is open where the particle
// would touch it (its centre's tangential coordinate then) has no event.
template <int D>
KOKKOS_INLINE_FUNCTION void predict_open_box_walls(const Vec<D>& x, const Vec<D>& v, double t_ref, double radius,
                                                   const double* length, const OpenWalls& open, double* out) {
  predict_box_walls<D>(x, v, t_ref, radius, length, out);
  if (!open.any) return;
  for (int w = 0; w < 2 * D; ++w) {
    if (out[w] == no_event()) continue;
    const int a = wall_tangent_axis(w);
    if (wall_open(open, w, x[a] + v[a] * (out[w] - t_ref))) out[w] = no_event();
  }
}

// Everything the per-particle prediction needs: the records and the list
// (device memory in kernels, host memory in the serial processor).
template <int D, class IV>
struct PredictInputs {
  HardSphereRecord<D>* rec;  // [n]
  IV offset, partner;
  double length[3];
  OpenWalls open;  // outlets: walls that let particles through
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
// serial processor keeps them for the partners' updates); `keep(e, j)`
// selects the entries that are predicted (all by default; predict_all
// leaves out the pairs that cannot meet within the step).
struct IgnorePredictions {
  KOKKOS_INLINE_FUNCTION void operator()(int, double) const {}
};
struct KeepAll {
  KOKKOS_INLINE_FUNCTION bool operator()(int, int) const { return true; }
};
// The earliest event so far of earliest_event, by the event key order.
struct EarliestEvent {
  double t = no_event();
  int partner = kNoEvent;
  long lo = 0, hi = 0;
  KOKKOS_INLINE_FUNCTION void offer(double t_new, int p_new, long lo_new, long hi_new) {
    if (partner == kNoEvent || event_before(t_new, lo_new, hi_new, t, lo, hi)) {
      t = t_new;
      partner = p_new;
      lo = lo_new;
      hi = hi_new;
    }
  }
};

// One batch of earliest_event: the pairs (i, id[q]) of list entries
// entry[q], q < m, in B lanes (predict_pairs; a short batch repeats its last
// partner), or, a batch of a few, which a skip leaves, one pair at a time
// (predict_pair: the same bits).
DPM_HOST_DEVICE_CALLBACK
template <int D, class In, class Seen>
KOKKOS_INLINE_FUNCTION void predict_batch(const In& in, int i, const Vec<D>& xi, const Vec<D>& vi, double ti, double ri,
                                          int* id, const int* entry, int m, Seen& seen, EarliestEvent& best) {
  constexpr int B = kPredictLanes;
  double tt[B];
  if (B > 1 && 4 * m <= B) {
    for (int q = 0; q < m; ++q) {
      const HardSphereRecord<D>& o = in.rec[id[q]];
      tt[q] =
          predict_pair<D>(i, xi, vi, ti, id[q], record_position<D>(o), record_velocity<D>(o), o.t_ref, ri + o.radius);
    }
  } else {
    for (int q = m; q < B; ++q) id[q] = id[m - 1];
    predict_pairs<D, B>(i, xi, vi, ti, RecordPartners<D>{in.rec, id, ri}, tt);
  }
  for (int q = 0; q < m; ++q) {
    seen(entry[q], tt[q]);
    const double t = tt[q];
    if (!(t <= in.horizon)) continue;
    const int j = id[q];
    best.offer(t, j, j < i ? j : i, j < i ? i : j);
  }
}

DPM_HOST_DEVICE_CALLBACK
template <int D, class In, class Seen = IgnorePredictions, class Keep = KeepAll>
KOKKOS_INLINE_FUNCTION void earliest_event(const In& in, const int i, double& t_best, int& p_best, Seen&& seen = Seen(),
                                           Keep&& keep = Keep()) {
  EarliestEvent best;
  const HardSphereRecord<D>& me = in.rec[i];
  const Vec<D> xi = record_position<D>(me), vi = record_velocity<D>(me);
  const double ti = me.t_ref, ri = me.radius;
  constexpr int B = kPredictLanes;
  int id[B], entry[B];
  const int e1 = in.offset(i + 1);
  if (std::is_same<std::decay_t<Keep>, KeepAll>::value) {  // every entry, in batches of consecutive entries
    for (int e0 = in.offset(i); e0 < e1; e0 += B) {
      const int m = e1 - e0 < B ? e1 - e0 : B;
      for (int q = 0; q < m; ++q) {
        id[q] = in.partner(e0 + q);
        entry[q] = e0 + q;
      }
      predict_batch<D>(in, i, xi, vi, ti, ri, id, entry, m, seen, best);
    }
  } else {
    int m = 0;
    for (int e = in.offset(i); e < e1; ++e) {
      const int j = in.partner(e);
      if (!keep(e, j)) continue;
      id[m] = j;
      entry[m] = e;
      if (++m == B) {
        predict_batch<D>(in, i, xi, vi, ti, ri, id, entry, m, seen, best);
        m = 0;
      }
    }
    if (m > 0) predict_batch<D>(in, i, xi, vi, ti, ri, id, entry, m, seen, best);
  }
  double tw[2 * D];
  predict_open_box_walls<D>(xi, vi, ti, ri, in.length, in.open, tw);
  for (int w = 0; w < 2 * D; ++w) {
    const double t = tw[w];
    if (!(t <= in.horizon)) continue;
    best.offer(t, wall_partner(w), i, in.n + w);
  }
  t_best = best.t;
  p_best = best.partner;
}

template <class Space, int D>
using DevicePredictInputs = PredictInputs<D, Kokkos::View<int*, typename Space::memory_space>>;

// The inputs of predict_all: the step's records and list, the box, a step
// of length horizon.
template <class Space, int D>
DevicePredictInputs<Space, D> predict_inputs(const HardSphereRecords<Space, D>& recs,
                                             const HardSphereList<Space, D>& nl, const BoxGeometry& box,
                                             double horizon) {
  DevicePredictInputs<Space, D> in;
  in.rec = recs.rec.data();
  in.offset = nl.offset;
  in.partner = nl.partner;
  for (int k = 0; k < 3; ++k) in.length[k] = box.length[k];
  in.open = box.open;
  in.horizon = horizon;
  in.n = static_cast<long>(recs.rec.extent(0));
  return in;
}

// The first prediction of a step, for every particle in parallel: every
// list pair (predict_all(in)), or, given the list's gaps at the build and
// the records' reach (pack_records with x_build), all but the pairs that
// are certainly apart by more than the two can travel within the step
// (certainly_apart of kernels/hard_sphere/neighbor_list.hpp). Such a pair
// cannot meet before the horizon: a contact at time t <= DT needs
// |x_i - x_j| - R_i - R_j <= |v_i - v_j| t at the step start (the root of
// eq 2.31 is at least the gap over the relative speed, also as computed:
// c / (sqrt(disc) - b) with sqrt(disc) <= |v| sigma and -b <= |r| |v|),
// and the step-start distance is at least the gap at the build less the
// moves since. So the skip gives the same events, bit for bit; it costs a
// float and a double read per pair instead of a prediction.
template <class Space>
struct StepPairSkip {
  Kokkos::View<float*, typename Space::memory_space> gap;     // per list entry (HardSphereList)
  Kokkos::View<double*, typename Space::memory_space> reach;  // per particle (HardSphereRecords)
  double slack = 0.0;                                         // pair_skip_slack
};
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
// Returns the count of list entries predicted: the skip pays while it
// leaves out most of them (core/steppers/hard_sphere_stepper.hpp decides
// from it whether the next step skips).
template <class Space, int D>
long predict_all(const DevicePredictInputs<Space, D>& in, const StepPairSkip<Space>& skip) {
  auto gap = skip.gap;
  auto reach = skip.reach;
  const double slack = skip.slack;
  long kept = 0;
  Kokkos::parallel_reduce(
      "dpm::hard_sphere::predict_skip", Kokkos::RangePolicy<Space>(0, in.n),
      KOKKOS_LAMBDA(const long ii, long& sum) {
        const int i = static_cast<int>(ii);
        const double ri = reach(i);
        long k = 0;
        double t;
        int p;
        earliest_event<D>(in, i, t, p, IgnorePredictions(), [&](int e, int j) {
          const bool keep = !certainly_apart(gap(e), ri + reach(j), slack);
          k += keep ? 1 : 0;
          return keep;
        });
        in.rec[i].ev_time = t;
        in.rec[i].ev_partner = p;
        sum += k;
      },
      kept);
  return kept;
}

}  // namespace dpm
