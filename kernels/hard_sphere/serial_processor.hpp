#pragma once
// The serial hard-sphere event processor (thesis ch. 2 §2.3, Fig 2.6): the
// events of one step DT in key order, one at a time. Host code on host
// views: with a host execution space (Serial, OpenMP) these alias the
// device views, with CUDA the stepper copies the records and the list to
// host mirrors around it. It is the reference ("oracle") that the
// cell-parallel processor (kernels/hard_sphere/region_processor.hpp)
// reproduces bit for bit.
#include <algorithm>
#include <vector>

#include "kernels/hard_sphere/event_core.hpp"
#include "kernels/hard_sphere/event_search.hpp"
#include "kernels/hard_sphere/key_calendar.hpp"
#include "kernels/hard_sphere/key_tree.hpp"

namespace dpm {

// What stopped a step: a particle above the collision limit.
struct CollisionLimitHit {
  bool hit = false;
  int particle = -1, partner = 0;
  double time = 0;
  long count = 0;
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

}  // namespace dpm
