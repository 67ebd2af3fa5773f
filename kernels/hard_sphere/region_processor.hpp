#pragma once
// Cell-parallel hard-sphere event processor (docs/architecture.md): fixed regions
// of the domain process their own events concurrently; events whose
// neighbourhood crosses a region border are conflicts, serialised; events
// processed too far ahead are rolled back. The result is bitwise the serial
// reference's (SerialEventProcessor, kernels/hard_sphere/serial_processor.hpp), which
// stays in the code as the oracle. Scene key hard_sphere.processor =
// "parallel", hard_sphere.regions = K. Label family: dpm::hard_sphere::regions.
//
// Regions and borders
// -------------------
// At the start of each step DT the domain is cut into K slabs along x
// (hard_sphere.regions, default 2; the threads take the slabs in turn, so
// any number of slabs runs on any number of threads, and the counters of
// the series do not depend on the thread count). The cuts
// (hard_sphere.region_cuts) are at equal widths, or, by default, where
// each slab held an equal share of the last step's collisions
// (balanced_slab_cuts below): the concurrent phase lasts as long as its
// busiest slab, and collisions gather where particles rest on each other
// (a static zone at one wall of the bubble-injection bed holds 12-22 % of
// them). The cuts depend only on the state and the counts of the last
// step, never on timing, and any cuts give the serial result. A particle is
// a *border* particle when one of its neighbour-list partners lies in
// another slab, otherwise it is *interior* to its slab. Then:
//  - an interior particle's list partners all lie in its own slab, so an
//    event of two interior particles (or of one with a wall) reads and
//    writes only that slab's particles: an *interior event*;
//  - any event that involves a border particle is a *border event*.
// Each slab keeps a search structure (Slab::search, a KeyCalendar,
// kernels/hard_sphere/key_calendar.hpp; "tree" below) over its interior
// particles' stored events; one more holds the border particles. The key
// order is the serial one, (time, low index, high index), and each particle
// stores the exact minimum of its candidates, as in the serial processor.
//
// A step is a sequence of segments; one segment is:
//  1. B = the earliest event stored by any border particle.
//  2. [concurrent, one thread per slab] each slab processes its interior
//     events in key order while key < B. When its next event is a border
//     event (an interior particle whose earliest event is with a border
//     particle: such events are created by the slab's own events), the slab
//     stops and publishes that key; the earliest published key is H. A slab
//     whose next key exceeds the H published so far stops as well (an
//     atomic read; this only saves work). Every change a slab makes (the
//     state of the two particles, the stored events of their partners, the
//     counters) is logged.
//  3. [one thread] each slab's events with key > H are undone from its
//     log (rare: H is usually not below B).
//  4. [the same thread] while the globally earliest stored event is a
//     border event, it is processed (the serial code path, all trees
//     updated). Then the next segment starts; the step ends when no event
//     within DT is left. A segment costs two team barriers (SpinBarrier).
//
// Why the result is the serial one, bit for bit
// ---------------------------------------------
// In phase 2 border particles do not change state (only border events
// change them) and a slab's interior events read only its own particles, so
// the slabs are independent: their events commute with each other's, and
// the sequence of a slab's earliest events depends on that slab alone. From
// the state at the segment's start the serial processor takes the earliest
// stored event of all; while that is an interior event it is some slab's
// earliest, below B, so the serial sequence up to its first border event is
// exactly the merge of phase 3 (the least head next). Border events appear
// in that merge as end keys: a border event created with an interior
// particle is that particle's stored event, hence its slab's earliest when
// it comes due; one between two border particles is predicted from states
// that did not change and is not below the minimum its particle stored
// before, which was not below B. Which events the merge keeps does not
// depend on thread timing: a slab stops early only at an event after a
// published time T_H, and the merge never reaches such an end key, because
// event times never decrease along the serial sequence and the slab that
// published T_H holds heads no later than T_H until its end key ends the
// merge. So after phase 3 the state is the serial state after the merged
// events, and phase 4 processes border events exactly where the serial
// processor takes them: each is the earliest stored event of the whole
// system. Predictions and the collision law are pure functions of the
// stored states of two particles (docs/architecture.md; the hard-sphere
// code is compiled without floating-point contraction, core/CMakeLists.txt),
// so each event has the serial outcome.
// Progress: a segment starts where phase 4 stopped, at an interior event e
// that is the earliest of all; every time published in the segment is not
// before e's, so e's slab processes it (it stops early only at a strictly
// later time) and the merge takes it first. Should a segment ever process
// no event (a defect: it would repeat forever), the processor ends with
// `stalled` set and the stepper redoes the step with the serial reference.
//
// Dissipated energies are booked per particle (the event's lower index) in
// that particle's event order, which is the same in both processors, and
// summed in fixed blocks by the stepper; the integer counters are summed per
// slab. The collision limit (hard_sphere.max_collisions_per_particle) ends
// the processor with `limit` set; the stepper then redoes the step with the
// serial reference, so that the failure names the particle the serial
// processor names.
//
// Cost: O(N) per step for the slabs and trees (concurrent), a log entry per
// changed particle per event, two team barriers per segment. The serial part is
// the border events: a fraction of about 2 K (list square) / width of all
// events; the measured figures are in docs/performance.md.
#include <Kokkos_Core.hpp>

#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include "kernels/hard_sphere/event_core.hpp"
#include "kernels/hard_sphere/key_calendar.hpp"
#include "kernels/hard_sphere/spin_barrier.hpp"

namespace dpm {

struct RegionStats {
  bool limit = false;  // a particle exceeded the collision limit: redo the step serially
  int regions = 0, threads = 0;
  long segments = 0;       // concurrent phases run
  long border_events = 0;  // events processed by the serial phase
  long undone = 0;         // events undone
  bool stalled = false;    // a segment processed no event (never expected): redo the step serially
};

// Host views and records (as for SerialEventProcessor); Exec is the host
// execution space whose threads run the slabs.
template <class Exec, int D, class WV, class SV, class IV, class DV>
class RegionEventProcessor {
  static constexpr int R = SpinDim<D>::value;
  using Core = EventCore<D, WV, SV, IV, DV>;
  using Record = HardSphereRecord<D>;

 public:
  using Inputs = PredictInputs<D, IV>;

  struct Slab;
  // The processor's buffers, kept from step to step by the stepper (no
  // allocation, no page faults per step): the slabs (trees, logs) and the
  // per-particle slab, border flag, leaf and collision count.
  struct Buffers {
    std::vector<Slab> slabs;
    Slab border;
    std::vector<int> region, leaf;
    std::vector<char> is_border;
    std::vector<long> count;
  };

  RegionEventProcessor(Inputs in, WV w, SV mass, IV species, const std::vector<HardSphereParams>& pair,
                       const std::vector<HardSphereParams>& wall, int species_count, DV diss, Buffers& buffers)
      : core_(in, w, mass, species, pair, wall, species_count, diss), in_(in), w_(w), diss_(diss),
        slabs_(buffers.slabs), border_slab_(buffers.border), region_(buffers.region), leaf_(buffers.leaf),
        border_(buffers.is_border), count_(buffers.count) {}

  // Processes every event of the step [0, horizon]; the records hold the
  // first predictions. `regions`: the number of slabs (at least 1);
  // `cuts`: the regions - 1 slab borders along x, ascending
  // (balanced_slab_cuts), or none for slabs of equal width.
  RegionStats run(long max_per_particle, int regions, CollisionTally& tally, const std::vector<double>& cuts = {}) {
    using Policy = Kokkos::TeamPolicy<Exec>;
    using Member = typename Policy::member_type;
    const long n = in_.n;
    const int T = team_size();
    const int K = regions > 0 ? regions : 1;
    reset(max_per_particle, K, T);
    const bool by_cuts = K > 1 && cuts.size() == static_cast<size_t>(K - 1);
    SpinBarrier barrier(T);
    Kokkos::parallel_for("dpm::hard_sphere::regions::run", Policy(1, T), [&](const Member& m) {
      const int rank = m.team_rank(), size = m.team_size();
      const long chunk = (n + size - 1) / size, i0 = rank * chunk, i1 = i0 + chunk < n ? i0 + chunk : n;
      assign_regions(i0, i1, K, by_cuts ? &cuts : nullptr);
      barrier.wait();
      mark_borders(i0, i1);
      barrier.wait();
      for (int r = rank; r < K; r += size) collect_slab(r);
      if (rank == 0) {
        for (long i = 0; i < n; ++i)
          if (border_[i]) border_slab_.members.push_back(static_cast<int>(i));
        build(border_slab_);
        start_segment();
      }
      barrier.wait();
      // two barriers per segment: the slabs run concurrently, then one
      // thread undoes, processes the border events and sets up the next
      for (;;) {
        for (int r = rank; r < K; r += size) run_slab(slabs_[r]);
        barrier.wait();
        if (rank == 0) {
          long processed = 0;
          for (Slab& s : slabs_) {
            processed += s.processed;
            s.processed = 0;
            s.kept = s.log.size();  // (one slab: nothing logged, nothing merged)
          }
          if (log_) keep_serial_prefix();
          const long undone0 = stats_.undone, border0 = stats_.border_events;
          for (Slab& s : slabs_) undo_to(s, s.kept);
          serial_phase();
          if (!done_ && processed - (stats_.undone - undone0) + (stats_.border_events - border0) == 0) {
            stats_.stalled = true;  // no progress: this segment would repeat forever
            done_ = true;
          }
          if (!done_) start_segment();
        }
        barrier.wait();
        if (done_) break;
      }
    });
    Kokkos::fence();
    add_tallies(tally);
    stats_.limit = abort_.load();
    return stats_;
  }

  // ---- the search structures EventCore reports to ----
  // phase 2: a slab's own tree; a border particle's change waits in the
  // slab's dirty list (the border tree belongs to the serial phase)
  void changed_in(Slab& s, int i, const EventKey& key) {
    if (border_[i]) s.dirty.push_back(i);
    else set_leaf(s, i, key);
  }
  // the serial phase: the tree the particle belongs to
  void changed_any(int i, const EventKey& key) { set_leaf(border_[i] ? border_slab_ : slabs_[region_[i]], i, key); }

  // The state of a particle before an event changed it. The stored events
  // of the partners are not logged: they are exact minima over pure
  // predictions, so after an undo they are predicted again and come out the
  // same.
  struct Snap {
    int i;
    Record rec;
    double w[R];
    long count;
    double diss[2];
  };
  struct Entry {
    EventKey key;
    size_t snap_begin;
    CollisionTally tally;  // the slab's tally before the event
  };
  struct Slab {
    RegionEventProcessor* owner = nullptr;
    std::vector<int> members;  // ascending particle indices (the tree's leaves)
    KeyCalendar search;        // the slab's search structure (the serial reference's default; "tree" in the comments)
    std::vector<Snap> snaps;
    std::vector<Entry> log;
    std::vector<int> dirty;         // border particles whose stored event the slab changed
    EventKey end = no_event_key();  // the key at which phase 2 stopped (its earliest event then)
    size_t kept = 0;                // phase 3: the logged events that precede every border event
    long processed = 0;             // events of this segment's phase 2
    CollisionTally tally;
    EventScratch scratch;
    void changed(int i, const EventKey& key) { owner->changed_in(*this, i, key); }
    void reset(RegionEventProcessor* o) {
      owner = o;
      members.clear();
      snaps.clear();
      log.clear();
      dirty.clear();
      end = no_event_key();
      kept = 0;
      processed = 0;
      tally = CollisionTally();
    }
  };
  struct SerialSearch {
    RegionEventProcessor* owner = nullptr;
    void changed(int i, const EventKey& key) { owner->changed_any(i, key); }
  };

 private:
  // ---- set-up and tallies ----
  // the threads of the team: all of Exec's, at most the largest team
  int team_size() const {
    using Policy = Kokkos::TeamPolicy<Exec>;
    using Member = typename Policy::member_type;
    int T = Exec().concurrency();
    const Policy probe(1, 1);
    const int tmax = probe.team_size_max([](const Member&) {}, Kokkos::ParallelForTag());
    if (T > tmax) T = tmax;
    return T < 1 ? 1 : T;
  }
  void reset(long max_per_particle, int K, int T) {
    const size_t n = static_cast<size_t>(in_.n);
    max_per_particle_ = max_per_particle;
    log_ = K > 1;  // one slab: nothing stops it early, nothing is undone
    slabs_.resize(static_cast<size_t>(K));
    for (Slab& sl : slabs_) sl.reset(this);
    border_slab_.reset(this);
    serial_search_.owner = this;
    region_.resize(n);
    border_.resize(n);
    leaf_.resize(n);
    count_.assign(n, 0);
    stats_ = RegionStats();
    stats_.regions = K;
    stats_.threads = T;
    abort_.store(false);
    done_ = false;
  }
  // the slab of particles i0..i1-1: by the cuts, or by equal widths
  void assign_regions(long i0, long i1, int K, const std::vector<double>* cuts) {
    const double width = in_.length[0];
    if (cuts)
      for (long i = i0; i < i1; ++i) {
        const double xi = in_.rec[i].x[0];
        int r = 0;
        while (r < K - 1 && !(xi < (*cuts)[static_cast<size_t>(r)])) ++r;
        region_[i] = r;
      }
    else
      for (long i = i0; i < i1; ++i) {
        const int r = static_cast<int>(std::floor(in_.rec[i].x[0] / width * K));
        region_[i] = r < 0 ? 0 : r >= K ? K - 1 : r;
      }
  }
  // a border particle has a list partner in another slab
  void mark_borders(long i0, long i1) {
    for (long i = i0; i < i1; ++i) {
      char b = 0;
      for (int e = in_.offset(i); e < in_.offset(i + 1) && !b; ++e)
        if (region_[in_.partner(e)] != region_[i]) b = 1;
      border_[i] = b;
    }
  }
  // slab r's interior particles, ascending, and its search
  void collect_slab(int r) {
    Slab& s = slabs_[r];
    for (long i = 0; i < in_.n; ++i)
      if (region_[i] == r && !border_[i]) s.members.push_back(static_cast<int>(i));
    build(s);
  }
  // the slabs' counters into the step's tally
  void add_tallies(CollisionTally& tally) const {
    long events = 0, mx = 0;
    auto add = [&](const CollisionTally& t) {
      tally.pair += t.pair;
      tally.wall += t.wall;
      tally.sliding += t.sliding;
      tally.sticking += t.sticking;
      tally.elastic += t.elastic;
      events += t.pair + t.wall;
    };
    for (const Slab& s : slabs_) add(s.tally);
    add(border_slab_.tally);
    for (long i = 0; i < in_.n; ++i)
      if (count_[i] > mx) mx = count_[i];
    tally.step_collisions = events;
    tally.step_max_per_particle = mx;
  }

  // ---- trees ----
  void build(Slab& s) {
    for (size_t k = 0; k < s.members.size(); ++k) leaf_[s.members[k]] = static_cast<int>(k);
    s.search.build(static_cast<long>(s.members.size()), in_.horizon,
                   [&](long k) { return core_.key_of(s.members[k]); });
  }
  void set_leaf(Slab& s, int i, const EventKey& key) { s.search.set(leaf_[i], key); }
  bool is_border_event(const EventKey& k) const {
    const int a = static_cast<int>(k.tie >> 32);
    const long hi = static_cast<long>(k.tie & 0xffffffffu);
    return border_[a] || (hi < in_.n && border_[hi]);
  }

  void start_segment() {
    limit_key_ = border_slab_.search.root();
    stop_t_.store(HUGE_VAL);
    ++stats_.segments;
  }

  // ---- phase 2: a slab's interior events ----
  void run_slab(Slab& s) {
    for (;;) {
      if (abort_.load(std::memory_order_relaxed)) return;
      const EventKey k = s.search.root();
      s.end = k;
      if (k.t == no_event()) return;
      if (!key_before(k, limit_key_)) return;
      // after a published border event's time: the merge of phase 3 ends
      // before it (equal times go on: a key may fall below the last one)
      if (k.t > stop_t_.load(std::memory_order_relaxed)) return;
      if (is_border_event(k)) {  // created by the slab's own events: stop and publish
        std::lock_guard<std::mutex> g(stop_mutex_);
        if (k.t < stop_t_.load(std::memory_order_relaxed)) stop_t_.store(k.t);
        return;
      }
      if (log_) {
        Entry e;
        e.key = k;
        e.snap_begin = s.snaps.size();
        e.tally = s.tally;
        s.log.push_back(e);
      }
      ++s.processed;
      if (!process(k, s, s, log_)) {
        abort_.store(true);
        return;
      }
    }
  }

  // ---- phase 3: the serial order of the slabs' logged events ----
  // The merge of the header: the least of B and each slab's head (its next
  // logged event, or its end key) is taken while it is a logged event; each
  // slab's `kept` counts the events taken. O(K) per event.
  void keep_serial_prefix() {
    for (Slab& s : slabs_) s.kept = 0;
    for (;;) {
      EventKey least = limit_key_;
      Slab* from = nullptr;
      for (Slab& s : slabs_) {
        const EventKey& h = s.kept < s.log.size() ? s.log[s.kept].key : s.end;
        if (key_before(h, least)) {
          least = h;
          from = &s;
        }
      }
      if (!from || from->kept == from->log.size()) return;  // B or an end key: the serial order reaches a border event
      ++from->kept;
    }
  }

  // ---- phase 3: undo a slab's logged events after its first `keep` ----
  void undo_to(Slab& s, size_t keep) {
    std::vector<int>& restored = s.scratch.rescanned;
    restored.clear();
    while (s.log.size() > keep) {
      const Entry& e = s.log.back();
      for (size_t q = s.snaps.size(); q-- > e.snap_begin;) {
        restore(s.snaps[q]);
        restored.push_back(s.snaps[q].i);
      }
      s.snaps.resize(e.snap_begin);
      s.tally = e.tally;
      s.log.pop_back();
      ++stats_.undone;
    }
    // the stored events the undone events changed: those of the restored
    // particles and of their partners
    for (int i : restored) {
      core_.repredict(i, s);
      for (int e = in_.offset(i); e < in_.offset(i + 1); ++e) core_.repredict(in_.partner(e), s);
    }
    s.log.clear();
    s.snaps.clear();
    for (int i : s.dirty) set_leaf(border_slab_, i, core_.key_of(i));
    s.dirty.clear();
  }

  // ---- phase 4: border events, one thread, all trees ----
  void serial_phase() {
    if (abort_.load()) {
      done_ = true;
      return;
    }
    for (;;) {
      EventKey k = border_slab_.search.root();
      for (const Slab& s : slabs_) {
        const EventKey r = s.search.root();
        if (key_before(r, k)) k = r;
      }
      if (k.t == no_event()) {
        done_ = true;
        return;
      }
      if (!is_border_event(k)) return;  // an interior event: the next segment
      ++stats_.border_events;
      if (!process(k, border_slab_, serial_search_, false)) {
        abort_.store(true);
        done_ = true;
        return;
      }
    }
  }

  // ---- one event: EventCore's work, with an undo log in phase 2 ----
  template <class Search>
  bool process(const EventKey& k, Slab& s, Search& search, bool log) {
    const int a = static_cast<int>(k.tie >> 32);
    const long hi = static_cast<long>(k.tie & 0xffffffffu);
    if (hi < in_.n) {
      const int b = static_cast<int>(hi);
      if (log) {
        snap(s, a);
        snap(s, b);
      }
      core_.collide_pair_at(a, b, k.t, s.tally);
      if (++count_[a] > max_per_particle_ || ++count_[b] > max_per_particle_) return false;
      core_.update_after(a, b, s.scratch, search);
    } else {
      if (log) snap(s, a);
      core_.collide_wall_at(a, static_cast<int>(hi - in_.n), k.t, s.tally);
      if (++count_[a] > max_per_particle_) return false;
      core_.update_after(a, a, s.scratch, search);
    }
    return true;
  }

  void snap(Slab& s, int i) {
    Snap q;
    q.i = i;
    q.rec = in_.rec[i];
    for (int k = 0; k < R; ++k) q.w[k] = w_(i, k);
    q.count = count_[i];
    q.diss[0] = diss_(i, 0);
    q.diss[1] = diss_(i, 1);
    s.snaps.push_back(q);
  }
  void restore(const Snap& q) {
    const int i = q.i;
    in_.rec[i] = q.rec;
    for (int k = 0; k < R; ++k) w_(i, k) = q.w[k];
    count_[i] = q.count;
    diss_(i, 0) = q.diss[0];
    diss_(i, 1) = q.diss[1];
  }

  Core core_;
  Inputs in_;
  WV w_;
  DV diss_;
  long max_per_particle_ = 0;
  bool log_ = true;
  std::vector<Slab>& slabs_;
  Slab& border_slab_;  // the border particles' tree, and the tally of the serial phase
  SerialSearch serial_search_;
  std::vector<int>& region_;
  std::vector<int>& leaf_;
  std::vector<char>& border_;
  std::vector<long>& count_;
  RegionStats stats_;
  EventKey limit_key_ = no_event_key();
  std::atomic<double> stop_t_{HUGE_VAL};
  std::mutex stop_mutex_;
  std::atomic<bool> abort_{false};
  bool done_ = false;
};

}  // namespace dpm
