#pragma once
// Hard-sphere stepper (thesis ch. 2 §2.3-2.4, Fig 2.6): in each step DT
//   0. with [gas]: the coupling stage (core/steppers/coupling_stage.hpp): void
//      fraction, gas step, the gas force on every particle        [kernels]
//   1. external forces (gravity, gas) as one impulse of DT
//      (time.integrator = "euler", the thesis' scheme) or of DT/2, the
//      other half after step 4 (the default split scheme: free flight
//      under gravity is then the exact parabola at the step ends)  [kernel]
//   2. the step's records packed from the state, and the earliest
//      event of every particle (list pairs and walls); the list pairs
//      whose gap at the build exceeds what the two can travel since
//      (their moves and |v| DT) are not predicted: they cannot meet in
//      the step (kernels/hard_sphere/prediction.hpp, predict_all)  [kernels]
//   3. the events in time order, each advancing only the particles
//      involved (lazy update) and re-predicting their neighbours:
//      hard_sphere.processor = "serial": the reference        [host, serial]
//      "parallel": slabs of the domain process their interior events
//      concurrently, border events serially, with an undo log; the slab
//      borders balanced by the last step's collisions
//      (kernels/hard_sphere/region_processor.hpp)                       [host, threads]
//      "auto" (default): "parallel" from kAutoParallelParticles particles
//      on 2 or more threads, else "serial"
//   4. every particle moved to the end of DT (state from records)  [kernel]
//   5. checks: NaN, overlaps of list pairs and walls beyond
//      hard_sphere.overlap_tolerance, and, when a particle has moved
//      far enough since the list build that a pair outside the list
//      could have met, an overlap search over all pairs of the particles
//      that moved that far (missed collision)                      [kernels]
//   6. neighbour-list rebuild when a particle has moved an eighth of the
//      list margin (a pair a quarter of it), and every
//      hard_sphere.neighbor_list_interval steps when that is set (> 0;
//      the schedule does not change the trajectory, see docs/scenes.md):
//      a pair outside the list then cannot meet within the next step
//      unless the two close in by 3/4 of the margin in that step   [kernels]
//   (between 5 and 6, with [[particles.feeds]] or [[particles.outlets]]:
//      removal at the outlets and the feeds' insertion,
//      core/steppers/open_boundaries.hpp; the list is then rebuilt)   [host]
// The records are described in kernels/hard_sphere/records.hpp, the event
// order in kernels/hard_sphere/event_order.hpp. Step 3 runs on host views: with a host
// execution space these alias the records, with a device space the records
// are copied to host mirrors and back around it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <type_traits>
#include <vector>

#include "core/steppers/coupling_stage.hpp"
#include "core/steppers/open_boundaries.hpp"
#include "core/steppers/particle_transfer.hpp"
#include "core/steppers/simulation.hpp"
#include "core/steppers/statistics_stage.hpp"
#include "core/steppers/stepper_support.hpp"
#include "core/steppers/view_state.hpp"
#include "kernels/common/integrate.hpp"
#include "kernels/hard_sphere/drift.hpp"
#include "kernels/hard_sphere/neighbor_list.hpp"
#include "kernels/hard_sphere/overlap_checks.hpp"
#include "kernels/hard_sphere/prediction.hpp"
#include "kernels/hard_sphere/records.hpp"
#include "kernels/hard_sphere/region_processor.hpp"
#include "kernels/hard_sphere/serial_processor.hpp"
#include "kernels/hard_sphere/slab_cuts.hpp"
#include "kernels/statistics/tracers.hpp"

namespace dpm {

template <class Space, int D>
class HardSphereStepper final : public Simulation {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;
  // the parallel processor's threads: the stepper's own space when it runs
  // on the host (Kokkos::Serial: one thread, the slabs in index order), else
  // the default host space (the views' execution space is that one even for
  // a Serial stepper, whose views live in HostSpace)
  using HostExec = std::conditional_t<Kokkos::SpaceAccessibility<Space, Kokkos::HostSpace>::accessible, Space,
                                      Kokkos::DefaultHostExecutionSpace>;

 public:
  HardSphereStepper(const Scene& s, const HostParticles& hp, std::string backend)
      : scene_(s), backend_(std::move(backend)), stats_(s, hp.size()) {
    if (s.tracers.enabled()) tracers_.emplace(s.tracers.ids);
    const long n = hp.size();
    if (D == 3) check_depth(s, hp);
    upload_particles<Space, D>(hp, p_);
    per_particle_.assign(static_cast<size_t>(n), 0);
    size_step_arrays();
    const int S = s.species_count();
    S_ = S;
    for (int a = 0; a < S; ++a)
      for (int b = 0; b < S; ++b) pair_.push_back(params(s.collisions.pair[a * S + b]));
    for (int a = 0; a < S; ++a) wall_.push_back(params(s.collisions.wall[a]));
    box_.length[0] = s.domain.width;
    box_.length[1] = s.domain.height;
    box_.length[2] = D == 3 ? s.domain.depth : 0.0;
    box_.open = open_walls(s);
    if (s.particles.open()) open_ = std::make_unique<OpenBoundaries<Space, D>>(scene_, hp);
    double rmax = 0.0, rmin = std::numeric_limits<double>::infinity();
    for (long i = 0; i < n; ++i) {
      rmax = std::max(rmax, hp.radius[i]);
      rmin = std::min(rmin, hp.radius[i]);
    }
    if (n == 0) rmax = rmin = 0.5 * s.max_diameter();
    if (s.particles.open()) {  // fed particles: the species' sizes bound them
      rmax = std::max(rmax, 0.5 * s.max_diameter());
      rmin = std::min(rmin, 0.5 * s.min_diameter());
    }
    half_side_ = 0.5 * s.hard_sphere.neighbor_list_size;
    margin_ = (half_side_ - 1.0) * 2.0 * rmin;
    rmax_ = rmax;
    // cells 2/3 as wide as the list's reach (for_each_in_block: the fastest
    // of 1/2, 2/3, 5/6 and 1 in bench_hard_sphere, 2-D and 3-D); the failure
    // report searches the stencil of cells as wide as the reach
    set_grid(n);
    report_grid_ = make_cell_grid<D>(box_.length, half_side_ * 2.0 * rmax);
    // a pair outside the list has closed in by the margin before it touches,
    // so one of the two has moved by half of it (slack for round-off)
    moved_ = std::max(
        0.0, 0.5 * margin_ * (1.0 - 1e-9) - 1e-12 * std::max({box_.length[0], box_.length[1], box_.length[2]}));
    g_ = s.effects.g();
    dt_ = s.time.dt;
    slack_ = pair_skip_slack(box_.length);
    split_ = s.time.integrator != Integrator::Euler;
    if (s.coupled()) gas_ = std::make_unique<GasCoupling<Space, D>>(s, p_, backend_ != "serial");
    rebuild();
    const OverlapScan o = list_overlaps<Space, D>(p_.x, p_.radius, nl_, box_, s.hard_sphere.overlap_tolerance);
    if (o.max_overlap > s.hard_sphere.overlap_tolerance) fail_overlap(o.max_overlap, false, 0.0, true);
    sample_statistics();
  }

  void advance() override {
    binned_ = false;
    // external forces: one impulse of DT at the start ("euler", the thesis'
    // scheme), or half of it at the start and half at the end (the others)
    const double h = split_ ? 0.5 * dt_ : dt_;
    if (gas_) gas_->begin_step(p_, h, g_, timer_);  // gravity in the same kick
    else if (g_ != 0.0) timer_("gravity", [&] { gravity_kick<Space, D>(p_, g_, h); });
    timer_("predict", [&] {
      // diss_ = 0 for the step; the reach only for a step that skips
      pack_records<Space, D>(p_.x, p_.v, p_.radius, recs_, diss_, skip_pairs_ ? nl_.x_build : decltype(nl_.x_build)(),
                             dt_);
      first_predictions();
    });
    CollisionLimitHit limit;
    step_segments_ = step_border_events_ = step_undone_ = 0;
    if (parallel_) {
      timer_("events", [&] {
        Kokkos::deep_copy(w0_, p_.w);
        const CollisionTally before = tally_;
        const RegionStats r = process_events(limit, true);
        step_segments_ = r.segments;
        step_border_events_ = r.border_events;
        step_undone_ = r.undone;
        regions_ = r.regions;
        threads_ = r.threads;
        if (r.limit || r.stalled) {
          // a particle exceeded the collision limit: restart the step (the
          // state x, v is still the one of its start; the spins are
          // restored) and let the serial reference find and name it. A
          // segment without progress (never expected, region_processor.hpp)
          // is redone the same way: the serial reference gives the same bits.
          ++rollbacks_;
          if (r.stalled) ++stalls_;
          tally_ = before;
          Kokkos::deep_copy(p_.w, w0_);
          pack_records<Space, D>(p_.x, p_.v, p_.radius, recs_, diss_);
          predict_all<Space, D>(device_inputs());
          process_events(limit, false);
        }
      });
    } else {
      timer_("events", [&] { process_events(limit, false); });
    }
    {
      const std::vector<double> ds = block_column_sums<Space>(diss_, sum_scratch_);
      tally_.dissipated_normal += ds[0];
      tally_.dissipated_tangential += ds[1];
    }
    total_segments_ += step_segments_;
    total_border_events_ += step_border_events_;
    total_undone_ += step_undone_;
    if (limit.hit) {
      unpack_records<Space, D>(recs_, p_.x, p_.v);  // the report shows the particles at their last event
      fail_limit(limit);
    }
    StepEnd end;
    timer_("drift", [&] { end = drift_to_end<Space, D>(recs_, p_.x, p_.v, nl_.x_build, dt_); });
    ++step_;
    time_ = step_ * dt_;
    ++since_build_;
    if (!end.finite) fail_nonfinite();
    if (split_) {
      if (gas_) gas_->kick(p_, h, g_, timer_);
      else if (g_ != 0.0) timer_("gravity", [&] { gravity_kick<Space, D>(p_, g_, h); });
    }
    timer_("checks", [&] {
      const double ov_list = list_max_overlap<Space, D>(p_.x, p_.radius, nl_, box_);
      if (ov_list > scene_.hard_sphere.overlap_tolerance) fail_overlap(ov_list, false);
      if (2.0 * end.max_displacement >= margin_) {
        // a pair outside the list may have met: look at all pairs of the
        // particles that moved by half the margin (the rebuild below, which
        // always follows, reuses the binning)
        bin_particles<Space, D>(p_.x, p_.size(), grid_, cl_);
        binned_ = true;
        const double ov = all_pair_overlap<Space, D>(p_.x, p_.radius, nl_.x_build, moved_, rmax_, grid_, cl_);
        ++missed_checks_;
        if (ov > scene_.hard_sphere.overlap_tolerance) fail_overlap(ov, true, end.max_displacement);
      }
    });
    const int every = scene_.hard_sphere.neighbor_list_interval;  // 0: no fixed schedule
    const bool due = (every > 0 && since_build_ >= every) || 2.0 * end.max_displacement >= 0.25 * margin_;
    // particles removed or fed: the list follows the new indices, carried
    // through the change unless a rebuild is due anyway
    ParticleResize<Space> z;
    if (open_) timer_("open", [&] { z = exchange(); });
    if (z.changed() && !due)
      timer_("neighbor", [&] { update_hard_sphere_list<Space, D>(p_.x, p_.radius, z, half_side_, nl_); });
    if (due) rebuild();
    sample_statistics();
  }

  double time() const override { return time_; }
  long step() const override { return step_; }
  long particle_count() const override { return p_.size(); }
  long substeps_done() const override { return step_; }
  long events_done() const override { return tally_.pair + tally_.wall; }
  CollisionSpread collision_spread() const override {
    CollisionSpread c;
    const long n = p_.size();
    c.particles = n;
    if (n == 0) return c;
    long best = 0;
    for (long i = 0; i < n; ++i) {
      c.total += per_particle_[i];
      c.collided += per_particle_[i] > 0 ? 1 : 0;
      if (per_particle_[i] > per_particle_[best]) best = i;
    }
    c.top = std::max<long>(1, n / 100);
    std::vector<long> v(per_particle_);
    std::nth_element(v.begin(), v.begin() + (c.top - 1), v.end(), std::greater<long>());
    long top_sum = 0;
    for (long k = 0; k < c.top; ++k) top_sum += v[k];
    c.top_share = c.total > 0 ? static_cast<double>(top_sum) / c.total : 0.0;
    const HostParticles hp = snapshot();
    c.busiest_id = hp.id[best];
    c.busiest = per_particle_[best];
    c.busiest_position.assign(hp.position.begin() + best * D, hp.position.begin() + (best + 1) * D);
    return c;
  }
  std::string backend() const override { return backend_; }
  std::optional<EventProcessor> event_processor() const override {
    return parallel_ ? EventProcessor::Parallel : EventProcessor::Serial;
  }
  const std::map<std::string, StageStat>& stages() const override { return timer_.stages(); }
  std::size_t bytes() const override {
    return p_.bytes() + nl_.bytes() + cl_.bytes() + recs_.bytes() + (diss_.span() + w0_.span()) * sizeof(double) +
           (gas_ ? gas_->bytes() : 0);
  }
  const GasSolver* gas() const override { return gas_ ? &gas_->solver() : nullptr; }

  Ledger ledger() override {
    Ledger l;
    timer_("diagnostics", [&] {
      const std::vector<double> e = energies();
      const OverlapScan o = list_overlaps<Space, D>(p_.x, p_.radius, nl_, box_, scene_.hard_sphere.overlap_tolerance);
      l.kinetic = e[0];
      l.rotational = e[1];
      l.potential = e[2];
      l.pair_contacts = o.touching_pairs;
      l.wall_contacts = o.touching_walls;
      l.max_overlap = o.max_overlap;
      if (!(e[3] == 0.0)) fail_nonfinite();
    });
    l.time = time_;
    l.elastic = 0.0;
    l.dissipated = tally_.dissipated_normal + tally_.dissipated_tangential;
    if (gas_) gas_->fill_ledger(l);
    l.total = l.kinetic + l.rotational + l.potential + l.dissipated - l.from_gas;  // eq 4.12
    l.particles = p_.size();
    if (open_) {  // the energy that left through the outlets, less what the feeds brought in
      l.open = open_->counts();
      l.total += l.open.removed_energy - l.open.fed_energy;
    }
    l.list_rebuilds = rebuilds_;
    if (!stats_.empty()) timer_("statistics", [&] { l.segregation_values = stats_.series_values(p_); });
    l.collisions = tally_.pair;
    l.wall_collisions = tally_.wall;
    l.sliding_collisions = tally_.sliding;
    l.sticking_collisions = tally_.sticking;
    l.elastic_collisions = tally_.elastic;
    l.dissipated_normal = tally_.dissipated_normal;
    l.dissipated_tangential = tally_.dissipated_tangential;
    l.step_collisions = tally_.step_collisions;
    l.step_max_per_particle = tally_.step_max_per_particle;
    l.step_segments = step_segments_;
    l.step_border_events = step_border_events_;
    l.step_undone = step_undone_;
    l.segments = total_segments_;
    l.border_events = total_border_events_;
    l.undone = total_undone_;
    l.rollbacks = rollbacks_;
    l.stalls = stalls_;
    l.regions = regions_;
    l.threads = threads_;
    l.region_cuts = cuts_;
    return l;
  }

  HostParticles snapshot() const override { return download_particles<Space, D>(p_); }

  // (public: nvcc does not allow a device lambda in a private member function)
  // KE, rotational, potential energy and a non-finite flag, fixed-block sums.
  std::vector<double> energies() const {
    const long n = p_.size();
    Kokkos::View<double**, mem> vals("dpm::hard_sphere::energy_vals", n, 4);
    auto x = p_.x;
    auto v = p_.v;
    auto w = p_.w;
    auto rad = p_.radius;
    auto mass = p_.mass;
    const double g = g_;
    Kokkos::parallel_for(
        "dpm::hard_sphere::energies", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const long i) {
          double v2 = 0.0, w2 = 0.0, bad = 0.0;
          for (int k = 0; k < D; ++k) v2 += v(i, k) * v(i, k);
          for (int k = 0; k < R; ++k) w2 += w(i, k) * w(i, k);
          for (int k = 0; k < D; ++k)
            if (!(x(i, k) - x(i, k) == 0.0) || !(v(i, k) - v(i, k) == 0.0)) bad = 1.0;
          const double m = mass(i), r = rad(i);
          vals(i, 0) = 0.5 * m * v2;
          vals(i, 1) = 0.5 * 0.4 * m * r * r * w2;  // I = 2/5 m R^2 (eq 2.8)
          vals(i, 2) = m * g * x(i, 1);
          vals(i, 3) = bad;
        });
    return block_column_sums<Space>(vals);
  }

  const CollisionTally& tally() const { return tally_; }
  long missed_checks() const { return missed_checks_; }

  // The checkpoint (docs/output.md): taken between steps, where the state
  // is the particles (x, v, w at the end of the step) and the neighbour
  // list with its build positions and gaps; the counters and tallies; the
  // step's collisions per particle, which place the parallel processor's
  // slab borders of the next step (hard_sphere.region_cuts = "balanced");
  // and the gas. The records and the event schedule are rebuilt from the
  // state at the start of every step.
  std::vector<StatisticsResult> statistics() const override { return stats_.results(p_); }
  std::vector<double> tracer_state() const override { return tracers_ ? (*tracers_)(p_) : std::vector<double>{}; }

  void save_state(StateWriter& w) const override {
    stats_.save(w);
    for_each_state(*this, w);
    w.put("stepper/last_counts", region_counts_ ? region_counts_() : std::vector<long>());
    if (open_) open_->save(w);
    if (gas_) gas_->save_state(w);
  }

  void restore_state(const StateReader& r) override {
    stats_.restore(r);
    for_each_state(*this, r);
    time_ = step_ * dt_;
    if (static_cast<long>(per_particle_.size()) != p_.size())
      throw std::runtime_error("the checkpoint " + r.path() + " holds collision counts of another particle count");
    restored_counts_ = r.vec<long>("stepper/last_counts");
    region_buffers_.reset();
    region_counts_ = nullptr;
    remap_counts_ = nullptr;
    if (open_) open_->restore(r);
    if (recs_.rec.extent(0) != static_cast<size_t>(p_.size())) size_step_arrays();  // a count changed by feeds
    if (gas_) gas_->restore_state(r);
  }

 private:
  HardSphereParams params(const CollisionSpec& c) const {
    HardSphereParams p;
    p.restitution = c.restitution;
    p.friction = c.friction;
    p.tangential_restitution = c.tangential_restitution;
    p.elastic_below = scene_.hard_sphere.elastic_below;
    return p;
  }

  // The checkpoint's items (save_state, restore_state): S is this stepper
  // (const when saving), A a StateWriter or a const StateReader.
  template <class S, class A>
  static void for_each_state(S& s, A& a) {
    particle_state(a, s.p_);
    state_item(a, "list/offset", s.nl_.offset);
    state_item(a, "list/partner", s.nl_.partner);
    state_item(a, "list/gap", s.nl_.gap);
    state_item(a, "list/x_build", s.nl_.x_build);
    state_item(a, "list/entries", s.nl_.entries);
    state_item(a, "list/capacity", s.nl_.capacity);
    state_item(a, "stepper/step", s.step_);
    state_item(a, "stepper/rebuilds", s.rebuilds_);
    state_item(a, "stepper/since_build", s.since_build_);
    state_item(a, "stepper/missed_checks", s.missed_checks_);
    state_item(a, "stepper/skip_pairs", s.skip_pairs_);
    state_item(a, "stepper/since_skip", s.since_skip_);
    state_item(a, "stepper/tally/pair", s.tally_.pair);
    state_item(a, "stepper/tally/wall", s.tally_.wall);
    state_item(a, "stepper/tally/sliding", s.tally_.sliding);
    state_item(a, "stepper/tally/sticking", s.tally_.sticking);
    state_item(a, "stepper/tally/elastic", s.tally_.elastic);
    state_item(a, "stepper/tally/dissipated_normal", s.tally_.dissipated_normal);
    state_item(a, "stepper/tally/dissipated_tangential", s.tally_.dissipated_tangential);
    state_item(a, "stepper/tally/step_collisions", s.tally_.step_collisions);
    state_item(a, "stepper/tally/step_max_per_particle", s.tally_.step_max_per_particle);
    state_item(a, "stepper/per_particle", s.per_particle_);
    state_item(a, "stepper/cuts", s.cuts_);
    state_item(a, "stepper/step_segments", s.step_segments_);
    state_item(a, "stepper/step_border_events", s.step_border_events_);
    state_item(a, "stepper/step_undone", s.step_undone_);
    state_item(a, "stepper/segments", s.total_segments_);
    state_item(a, "stepper/border_events", s.total_border_events_);
    state_item(a, "stepper/undone", s.total_undone_);
    state_item(a, "stepper/rollbacks", s.rollbacks_);
    state_item(a, "stepper/stalls", s.stalls_);
    state_item(a, "stepper/regions", s.regions_);
    state_item(a, "stepper/threads", s.threads_);
  }

  void sample_statistics() {
    if (stats_.empty()) return;
    timer_("statistics", [&] { stats_.sample(p_, time_, gas_ ? &gas_->solver() : nullptr); });
  }

  DevicePredictInputs<Space, D> device_inputs() const { return predict_inputs<Space, D>(recs_, nl_, box_, dt_); }

  // The first predictions of the step (step 2). They skip the pairs that
  // cannot meet within the step while that leaves out more than 3/4 of the
  // list (the homogeneous bed: 91 %, the 3-D benchmark bed 92 %); a step
  // that keeps more predicts every pair until the next look, 16 steps on
  // (the 2-D benchmark gas keeps 37 %, and the skip's selection then costs
  // more than it saves: docs/performance.md). The same events either way.
  void first_predictions() {
    if (!skip_pairs_) {
      predict_all<Space, D>(device_inputs());
      if (++since_skip_ >= 16) skip_pairs_ = true;
      return;
    }
    StepPairSkip<Space> s;
    s.gap = nl_.gap;
    s.reach = recs_.reach;
    s.slack = slack_;
    const long kept = predict_all<Space, D>(device_inputs(), s);
    skip_pairs_ = 4 * kept < nl_.entries;
    since_skip_ = 0;
  }

  // Step 3 on host views (aliases of the state for a host execution space).
  // `parallel`: the cell-parallel processor (its statistics are returned),
  // else the serial reference.
  RegionStats process_events(CollisionLimitHit& limit, bool parallel) {
    auto rec = Kokkos::create_mirror_view(recs_.rec);
    auto w = Kokkos::create_mirror_view(p_.w);
    auto mass = Kokkos::create_mirror_view(p_.mass);
    auto sp = Kokkos::create_mirror_view(p_.species);
    auto off = Kokkos::create_mirror_view(nl_.offset);
    auto partner = Kokkos::create_mirror_view(nl_.partner);
    Kokkos::deep_copy(rec, recs_.rec);
    Kokkos::deep_copy(w, p_.w);
    Kokkos::deep_copy(mass, p_.mass);
    Kokkos::deep_copy(sp, p_.species);
    Kokkos::deep_copy(off, nl_.offset);
    Kokkos::deep_copy(partner, nl_.partner);
    auto diss = Kokkos::create_mirror_view(diss_);
    Kokkos::deep_copy(diss, diss_);
    using SV = decltype(mass);
    using IV = decltype(off);
    using WV = decltype(w);
    using DV = decltype(diss);
    PredictInputs<D, IV> in;
    in.rec = rec.data();
    in.offset = off;
    in.partner = partner;
    for (int k = 0; k < 3; ++k) in.length[k] = box_.length[k];
    in.open = box_.open;
    in.horizon = dt_;
    in.n = p_.size();
    RegionStats stats;
    if (parallel) {
      using Proc = RegionEventProcessor<HostExec, D, WV, SV, IV, DV>;
      using Buffers = typename Proc::Buffers;
      if (!region_buffers_) {
        auto b = std::make_shared<Buffers>();
        b->count = std::move(restored_counts_);  // a resumed run: the last step's counts (restore_state)
        region_counts_ = [p = b.get()] { return p->count; };
        remap_counts_ = [p = b.get()](const ParticleResize<Space>& z) { p->count = remap_host(p->count, z, 0L); };
        region_buffers_ = b;
      }
      Buffers& buffers = *static_cast<Buffers*>(region_buffers_.get());
      Proc proc(in, w, mass, sp, pair_, wall_, S_, diss, buffers);
      const int K = scene_.hard_sphere.regions;
      std::vector<double> cuts;
      if (K > 1 && scene_.hard_sphere.region_cuts == RegionCuts::Balanced) {
        // the buffers still hold each particle's collisions of the last
        // step (none before the first; a step stopped at the collision
        // limit ends the run)
        const std::vector<long>& last = buffers.count;
        const bool have = last.size() == static_cast<size_t>(in.n);
        cuts = balanced_slab_cuts(
            in.n, [&](long i) { return rec(i).x[0]; }, [&](long i) { return have ? last[i] : 0L; }, box_.length[0], K);
      }
      stats = proc.run(scene_.hard_sphere.max_collisions_per_particle, K, tally_, cuts);
      cuts_ = cuts;
      if (!stats.limit)  // (else the step is redone by the serial reference, which counts it)
        for (size_t i = 0; i < buffers.count.size(); ++i) per_particle_[i] += buffers.count[i];
    } else {
      SerialEventProcessor<D, WV, SV, IV, DV> proc(in, w, mass, sp, pair_, wall_, S_, scene_.hard_sphere.event_search,
                                                   diss, &workspace_);
      proc.run(scene_.hard_sphere.max_collisions_per_particle, tally_, limit);
      workspace_.for_each_count([&](int i, long c) { per_particle_[i] += c; });
    }
    Kokkos::deep_copy(recs_.rec, rec);
    Kokkos::deep_copy(p_.w, w);
    Kokkos::deep_copy(diss_, diss);
    return stats;
  }

  // The open boundaries' exchange at the end of a step (removal at the
  // outlets, the feeds; core/steppers/open_boundaries.hpp) and the
  // per-particle arrays carried through it; the caller carries the list
  // (update_hard_sphere_list) or rebuilds it.
  ParticleResize<Space> exchange() {
    ParticleResize<Space> z = open_->exchange(p_, step_, dt_);
    if (!z.changed()) return z;
    per_particle_ = remap_host(per_particle_, z, 0L);
    if (remap_counts_) remap_counts_(z);
    if (gas_) gas_->resize(z);
    size_step_arrays();
    binned_ = false;
    return z;
  }
  // The arrays of one step for the current particle count (their contents
  // are written in every step before they are read); the event processor
  // as hard_sphere.processor resolves for that count.
  void size_step_arrays() {
    const long n = p_.size();
    recs_.allocate(n);
    diss_ = Kokkos::View<double**, mem>("dpm::hard_sphere::dissipated", n, 2);
    parallel_ = scene_.hard_sphere.parallel(n, HostExec().concurrency());
    if (parallel_) w0_ = decltype(w0_)("dpm::hard_sphere::w0", n);
  }

  // The cells of the list search: 2/3 as wide as the list's reach
  // (for_each_in_block: the fastest of 1/2, 2/3, 5/6 and 1 in
  // bench_hard_sphere, 2-D and 3-D, dense beds), or wider where that would
  // give the box more cells than particles (a dilute scene: the riser, where
  // empty cells cost the binning and the search without a candidate; its
  // neighbour stage took 6.6 s instead of 12.3 s for the first 2 s,
  // docs/performance.md). The list and the events do not depend on the
  // cell width (build_hard_sphere_list).
  void set_grid(long n) {
    double volume = 1.0;
    for (int k = 0; k < D; ++k) volume *= box_.length[k];
    const double sparse = std::pow(volume / (kCellsPerParticle * std::max<long>(n, 1)), 1.0 / D);
    grid_ = make_cell_grid<D>(box_.length, std::max(half_side_ * 2.0 * rmax_ * (2.0 / 3.0), sparse));
    grid_n_ = std::max<long>(n, 1);
  }
  static constexpr double kCellsPerParticle = 1.0;  // (set_grid)

  void rebuild() {
    timer_("neighbor", [&] {
      const long n = p_.size();
      if (n > 2 * grid_n_ || 2 * n < grid_n_) {  // the count has changed (feeds, outlets): cells for it
        set_grid(n);
        binned_ = false;
      }
      if (!binned_) bin_particles<Space, D>(p_.x, p_.size(), grid_, cl_);
      binned_ = false;
      build_hard_sphere_list<Space, D>(p_.x, p_.radius, p_.size(), half_side_, rmax_, grid_, cl_, nl_);
    });
    ++rebuilds_;
    since_build_ = 0;
  }

  // ---- failures (exit code 3) -------------------------------------------

  static void check_depth(const Scene& s, const HostParticles& hp) {
    double d = 0.0;  // the largest species diameter (count median)
    for (const SpeciesSpec& sp : s.particles.species) d = std::max(d, sp.diameter);
    (void)hp;
    if (s.domain.depth < 5.0 * d) {
      std::ostringstream o;
      o.precision(4);
      o << "the 3-D bed is " << s.domain.depth / d << " particle diameters deep (domain.depth = " << s.domain.depth
        << " m, D = " << d << " m): below 5 diameters the hard-sphere model jams between the front and back "
        << "walls (thesis ch. 4 §6). Make domain.depth at least " << 5.0 * d
        << " m, or use the soft-sphere model (particles.model = \"soft-sphere\").";
      throw NumericalError(o.str());
    }
  }

  std::string where(long i, const HostParticles& hp) const { return particle_where(scene_, hp, i, 6); }
  static const char* wall_name(int w) {
    static const char* names[] = {"left (x = 0)",     "right (x = width)", "bottom (y = 0)",
                                  "top (y = height)", "back (z = 0)",      "front (z = depth)"};
    return names[w];
  }

  [[noreturn]] void fail_limit(const CollisionLimitHit& h) const {
    HostParticles hp = snapshot();  // positions at the particles' own reference times
    std::ostringstream o;
    o.precision(6);
    o << where(h.particle, hp) << " took part in more than hard_sphere.max_collisions_per_particle = "
      << scene_.hard_sphere.max_collisions_per_particle << " collisions within one step DT = " << dt_
      << " s, at t = " << step_ * dt_ + h.time << " s (last with ";
    if (h.partner >= 0) o << "particle " << hp.id[h.partner];
    else o << "the " << wall_name(partner_wall(h.partner)) << " wall";
    o << "). This is a static zone or inelastic collapse (thesis ch. 4 §1, ch. 6): particles in lasting contact "
         "cannot be represented by binary collisions. Use the soft-sphere model (particles.model = "
         "\"soft-sphere\"); raise the limit only if the bed is dense but still moving.";
    throw NumericalError(o.str());
  }

  [[noreturn]] void fail_nonfinite() const {
    HostParticles hp = snapshot();
    const long bad = first_nonfinite(hp);
    std::ostringstream o;
    o << "the particle state became non-finite (NaN or infinity) at t = " << time_ << " s";
    if (bad >= 0) o << ", first at particle " << hp.id[bad];
    o << ". Check the scene's velocities and collision parameters.";
    throw NumericalError(o.str());
  }

  // The worst overlap (host search, the rare path): over all pairs within
  // R_i + R_j (cell grid) and the walls; `missed` says the list check did
  // not see it (a pair outside the list).
  // `initial`: the state the run starts from overlaps (nothing has moved yet)
  [[noreturn]] void fail_overlap(double ov, bool missed, double moved = 0.0, bool initial = false) {
    HostParticles hp = snapshot();
    const long n = hp.size();
    CellList<Space> cl;
    bin_particles<Space, D>(p_.x, n, report_grid_, cl);
    auto cs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cl.cell_start);
    auto so = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cl.sorted);
    auto xh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p_.x);
    auto rh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p_.radius);
    auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl_.offset);
    auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl_.partner);
    long a = -1, b = -1;
    double worst = -1.0;
    for (long i = 0; i < n; ++i) {
      for (int w = 0; w < 2 * D; ++w) {
        const double o = wall_overlap(xh, rh, static_cast<int>(i), w, box_);
        if (o > worst) {
          worst = o;
          a = i;
          b = -1 - w;
        }
      }
      for_each_in_square<D>(static_cast<int>(i), xh, rh, 1.0, report_grid_, cs, so, [&](int j) {
        if (j < i) return;
        const int ii = static_cast<int>(i);
        const double o = pair_overlap(rh, ii, j, distance2<D>(xh, ii, j));
        if (o > worst) {
          worst = o;
          a = i;
          b = j;
        }
      });
    }
    bool in_list = false;
    if (b >= 0)
      for (int e = off(a); e < off(a + 1); ++e) in_list = in_list || par(e) == b;
    std::ostringstream o;
    o.precision(4);
    o << "overlap of " << 100.0 * ov << " % of the diameter at t = " << time_
      << " s exceeds hard_sphere.overlap_tolerance = " << 100.0 * scene_.hard_sphere.overlap_tolerance << " %: ";
    if (a >= 0) {
      o << where(a, hp);
      if (b >= 0) o << " and " << where(b, hp);
      else o << " against the " << wall_name(-1 - b) << " wall";
    }
    if (initial) {
      o << ". The initial state already overlaps, before any step: hard spheres cannot start from touching "
           "particles that overlap (a restart file written by the soft-sphere model, whose contacts overlap, is the "
           "usual cause). Start the hard-sphere model from a state without overlaps (a lattice or random "
           "placement), or relax the soft-sphere state first (a stiffer normal_stiffness shrinks its overlaps).";
    } else if (b >= 0 && (missed || !in_list)) {
      o << ". The pair was not in the neighbour list: a collision was missed because the list is too small for "
           "the particle speeds (a particle moved up to "
        << (moved > 0 ? moved : margin_) << " m on one axis since the list build; the list margin is " << margin_
        << " m). Raise hard_sphere.neighbor_list_size (now " << scene_.hard_sphere.neighbor_list_size
        << "), rebuild it every step (hard_sphere.neighbor_list_interval = 1; now "
        << scene_.hard_sphere.neighbor_list_interval
        << (scene_.hard_sphere.neighbor_list_interval == 0 ? ", by displacement only" : "") << "), or shorten time.dt.";
    } else {
      o << ". The collision was lost to round-off, typically in a static zone where particles rest on each other "
           "(thesis ch. 4 §1): use the soft-sphere model (particles.model = \"soft-sphere\").";
    }
    throw NumericalError(o.str());
  }

  Scene scene_;
  std::string backend_;
  ParticleViews<Space, D> p_;
  HardSphereRecords<Space, D> recs_;  // the event state of the current step
  HardSphereList<Space, D> nl_;
  CellList<Space> cl_;
  BoxGeometry box_;
  CellGrid<D> grid_, report_grid_;
  long grid_n_ = 1;  // the particle count grid_ was made for (set_grid)
  std::vector<HardSphereParams> pair_, wall_;
  int S_ = 1;
  double half_side_ = 1.5, margin_ = 0, moved_ = 0, rmax_ = 0, g_ = 0, dt_ = 0, time_ = 0;
  double slack_ = 0;        // pair_skip_slack of the box (first_predictions)
  bool skip_pairs_ = true;  // the next step's first predictions skip (first_predictions)
  int since_skip_ = 0;      // steps since the last one that did
  bool binned_ = false;     // cl_ holds the current positions (the missed-collision check binned them)
  long step_ = 0, rebuilds_ = 0, since_build_ = 0, missed_checks_ = 0;
  CollisionTally tally_;
  SerialEventWorkspace workspace_;  // the serial processor's buffers, kept across steps
  std::vector<long> per_particle_;  // collisions of each particle since t = 0 (collision_spread)
  std::vector<double> cuts_;        // the parallel processor's slab borders in the last step
  bool split_ = true;               // external forces as two half impulses per DT (time.integrator other than "euler")
  std::unique_ptr<GasCoupling<Space, D>> gas_;  // a coupled scene's gas and coupling stage, else null
  Kokkos::View<double**, mem> diss_;            // dissipated energy of the step per particle (normal, tangential)
  Kokkos::View<double**, mem> sum_scratch_;     // block sums of diss_ (block_column_sums), kept from step to step
  bool parallel_ = false;
  std::shared_ptr<void> region_buffers_;              // the parallel processor's buffers, kept across steps
  std::function<std::vector<long>()> region_counts_;  // their collisions per particle of the last step
  std::vector<long> restored_counts_;                 // those of a checkpoint, for the next buffers
  std::function<void(const ParticleResize<Space>&)> remap_counts_;  // carries them through a change of the particles
  std::unique_ptr<OpenBoundaries<Space, D>> open_;                  // feeds and outlets (null without them)
  decltype(ParticleViews<Space, D>::w) w0_;  // the spins at the start of the step (collision-limit restart)
  long step_segments_ = 0, step_border_events_ = 0, step_undone_ = 0;
  int regions_ = 0, threads_ = 0;
  long total_segments_ = 0, total_border_events_ = 0, total_undone_ = 0, rollbacks_ = 0;
  long stalls_ = 0;                                // of the rollbacks: steps whose parallel processing made no progress
  ParticleStatistics<Space, D> stats_;             // the scene's [[statistics]] (none: nothing sampled)
  std::optional<TracerGather<Space, D>> tracers_;  // the scene's [tracers] (none: nothing gathered)
  StageTimer timer_;
};

}  // namespace dpm
