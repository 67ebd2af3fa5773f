#pragma once
// The work of one hard-sphere event (thesis ch. 2 §2.3, Fig 2.6), shared by
// the serial reference (kernels/hard_sphere/serial_processor.hpp) and the
// cell-parallel processor (kernels/hard_sphere/region_processor.hpp). Host
// code on host views.
//
// After a collision of a and b (or a and a wall) the minima that may have
// changed are updated: a and b are predicted afresh; every list partner c
// of a or b whose stored event involved a or b is predicted afresh; every
// other partner c only compares its stored minimum with its new events with
// a and b (the predictions made for a and b, kept). Events later than DT
// are not stored: at the start of the next step everything is predicted
// again after the external forces have changed the velocities.
#include <algorithm>
#include <vector>

#include "kernels/common/box.hpp"
#include "kernels/common/particle_views.hpp"
#include "kernels/hard_sphere/event_order.hpp"
#include "kernels/hard_sphere/prediction.hpp"
#include "kernels/hard_sphere/records.hpp"
#include "kernels/laws/hard_sphere.hpp"

namespace dpm {
// Counters of the collisions processed (cumulative over the run).
struct CollisionTally {
  long pair = 0, wall = 0;         // collisions processed
  long sliding = 0, sticking = 0;  // by eqs 2.21-2.22 (a collision with no impulse counts as neither)
  long elastic = 0;                // normal impact below MINCO: e = 1 used
  double dissipated_normal = 0, dissipated_tangential = 0;  // J, eqs 2.27-2.29
  long step_collisions = 0;                                 // collisions of the last step (pairs + walls)
  long step_max_per_particle = 0;
};

// Per-thread scratch of the event work (EventCore): the partners
// re-predicted in a collision and the predictions of the last re-predicted
// pair.
struct EventScratch {
  std::vector<int> rescanned;          // partners of a re-predicted in the current collision (few)
  std::vector<double> seen_a, seen_b;  // predictions of the list entries of a and b
};

// The work of one event, shared by the serial reference (below) and the
// parallel processor (kernels/hard_sphere/region_processor.hpp): advance the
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

}  // namespace dpm
