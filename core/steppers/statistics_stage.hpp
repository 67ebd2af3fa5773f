#pragma once
// The in-run statistics of a particle stepper (the scene's [[statistics]],
// docs/scenes.md; written by core/output/output_file.hpp): a sample at
// t = start + k interval, at the end of the step that reaches it (t = 0 is
// the state before the first step), of every entry's sums
// (kernels/statistics/eulerian.hpp) and, on the gas grid, of the gas' void
// fraction and cell-centred velocity. A scene without [[statistics]] holds
// no entry and costs one empty check per step.
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/common/errors.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/output/statistics_result.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/view_state.hpp"
#include "kernels/common/reduce.hpp"
#include "kernels/statistics/eulerian.hpp"
#include "kernels/statistics/frame.hpp"
#include "kernels/statistics/particle_means.hpp"
#include "kernels/statistics/segregation.hpp"
#include "kernels/statistics/tracking.hpp"

namespace dpm {

template <class Space, int D>
class ParticleStatistics {
  using mem = typename Space::memory_space;
  using Sums = Kokkos::View<double**, Kokkos::LayoutRight, mem>;

 public:
  ParticleStatistics(const Scene& s, long particles) : eps_(1e-9 * s.time.dt) {
    for (const StatisticsSpec& sp : s.statistics) {
      Entry e;
      e.r.spec = sp;
      e.r.dimension = D;
      e.r.species = s.species_count();
      e.r.particles = particles;
      e.r.depth = D == 3 ? s.domain.depth : 0.0;
      e.grid.x0 = sp.x0;
      e.grid.x1 = sp.x1;
      e.grid.y0 = sp.y0;
      e.grid.y1 = sp.y1;
      e.grid.nx = sp.nx;
      e.grid.ny = sp.ny;
      e.grid.inv_dx = sp.nx / (sp.x1 - sp.x0);
      e.grid.inv_dy = sp.ny / (sp.y1 - sp.y0);
      if (sp.kind == StatisticsKind::Eulerian)
        e.sums = Sums("dpm::statistics::sums", static_cast<size_t>(sp.nx) * sp.ny, eulerian_quantities(e.r.species));
      if (sp.kind == StatisticsKind::Frame || sp.kind == StatisticsKind::Segregation) {
        const size_t cells = sp.per_cell ? static_cast<size_t>(sp.nx) * sp.ny : 1;
        if (sp.per_cell) e.vals = decltype(e.vals)("dpm::statistics::frame_cells", cells, 2);
        else if (sp.kind == StatisticsKind::Frame)
          e.vals = decltype(e.vals)("dpm::statistics::frame_masses", particles, 2);
        else e.vals = decltype(e.vals)("dpm::statistics::segregation_moments", particles, kSegregationColumns);
        e.r.histogram.assign(cells * sp.bins, 0);
        e.r.empty_frames.assign(cells, 0);
        e.r.fraction_sums.assign(cells, 0.0);
        e.r.fraction_squares.assign(cells, 0.0);
      }
      if (sp.kind == StatisticsKind::Particle) e.sums = Sums("dpm::statistics::particle_sums", particles, 2 * D + 1);
      if (sp.kind == StatisticsKind::Tracking) {
        e.sums = Sums("dpm::statistics::tracking", static_cast<size_t>(sp.nx) * sp.ny, tracking_quantities(sp.bins));
        e.ids = device_ids<Space>(sp.ids, "dpm::statistics::tracked_ids");
        if (!sp.ids.empty()) e.r.particles = static_cast<long>(sp.ids.size());
      }
      if (sp.gas_grid && sp.kind == StatisticsKind::Eulerian) {
        const size_t c = static_cast<size_t>(sp.nx) * sp.ny;
        e.r.gas_eps.assign(c, 0.0);
        e.r.gas_u.assign(c, 0.0);
        e.r.gas_v.assign(c, 0.0);
      }
      entries_.push_back(std::move(e));
    }
  }

  bool empty() const { return entries_.empty(); }

  // The samples due at time t (the end of a step, or t = 0).
  template <class Layout>
  void sample(const ParticleViews<Space, D, Layout>& p, double t, const GasSolver* gas) {
    for (Entry& e : entries_) {
      const StatisticsSpec& sp = e.r.spec;
      if (t < sp.start + e.next * sp.interval - eps_) continue;
      if (sp.kind == StatisticsKind::Eulerian) eulerian_sample<Space, D>(p, e.grid, e.r.species, e.cl, e.sums);
      if (sp.kind == StatisticsKind::Particle) particle_sums<Space, D>(p, e.sums);
      if (sp.kind == StatisticsKind::Tracking) {
        if (!e.checked) check_ids(p, e);
        tracking_sample<Space, D>(p, e.grid, sp.bins, sp.speed_max, e.ids, e.cl, e.sums);
      }
      if (sp.kind == StatisticsKind::Frame && !sp.per_cell) {
        frame_masses<Space, D>(p, e.grid, sp.species, e.vals);
        const std::vector<double> m = block_column_sums<Space>(e.vals, e.blocks);
        count_fraction(e, 0, m[0], m[1]);
      }
      if (sp.kind == StatisticsKind::Frame && sp.per_cell) {
        frame_cell_masses<Space, D>(p, e.grid, sp.species, e.cl, e.vals);
        auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), e.vals);
        for (size_t c = 0; c < m.extent(0); ++c) count_fraction(e, c, m(c, 0), m(c, 1));
      }
      if (sp.kind == StatisticsKind::Segregation) {
        const SegregationDegree d = segregation(p, e);
        // bins over [-1, 1]; a value outside goes to the end bin on its side
        count_value(e, 0, d.defined(), d.s, static_cast<int>(std::floor((d.s + 1.0) * 0.5 * sp.bins)));
        if (d.defined()) {
          e.r.height_sums[0] += d.jetsam_height;
          e.r.height_sums[1] += d.flotsam_height;
        }
      }
      if (gas && sp.gas_grid && sp.kind == StatisticsKind::Eulerian)
        for (int j = 0; j < sp.ny; ++j)
          for (int i = 0; i < sp.nx; ++i) {
            const size_t c = static_cast<size_t>(j) * sp.nx + i;
            e.r.gas_eps[c] += gas->void_fraction_at(i + 1, j + 1);
            e.r.gas_u[c] += gas->u_centre(i + 1, j + 1);
            e.r.gas_v[c] += gas->v_centre(i + 1, j + 1);
          }
      if (e.r.samples == 0) e.r.first = t;
      e.r.last = t;
      ++e.r.samples;
      while (sp.start + e.next * sp.interval <= t + eps_) ++e.next;
    }
  }

  // The series columns s_<name> of the kind = "segregation" entries, in
  // scene order: s of the state now (NaN where undefined).
  template <class Layout>
  std::vector<double> series_values(const ParticleViews<Space, D, Layout>& p) {
    std::vector<double> out;
    for (Entry& e : entries_)
      if (e.r.spec.kind == StatisticsKind::Segregation) out.push_back(segregation(p, e).s);
    return out;
  }

  template <class Layout>
  std::vector<StatisticsResult> results(const ParticleViews<Space, D, Layout>& p) const {
    std::vector<StatisticsResult> out;
    for (const Entry& e : entries_) {
      StatisticsResult r = e.r;
      auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), e.sums);
      if (e.r.spec.kind == StatisticsKind::Particle) {
        r.particle_sums.assign(h.data(), h.data() + h.size());
        auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.id);
        r.ids.assign(id.data(), id.data() + id.size());
      } else {
        r.sums.assign(h.data(), h.data() + h.size());
      }
      out.push_back(std::move(r));
    }
    return out;
  }

  // The running sums and counters, for a checkpoint (docs/output.md).
  void save(StateWriter& w) const {
    for (const Entry& e : entries_) {
      const std::string g = "statistics/" + e.r.spec.name + "/";
      save_view(w, g + "sums", e.sums);
      w.put(g + "gas_eps", e.r.gas_eps);
      w.put(g + "gas_u", e.r.gas_u);
      w.put(g + "gas_v", e.r.gas_v);
      w.put(g + "samples", e.r.samples);
      w.put(g + "histogram", e.r.histogram);
      w.put(g + "empty_frames", e.r.empty_frames);
      w.put(g + "fraction_sums", e.r.fraction_sums);
      w.put(g + "fraction_squares", e.r.fraction_squares);
      w.put(g + "height_sums", std::vector<double>{e.r.height_sums[0], e.r.height_sums[1]});
      w.put(g + "next", e.next);
      w.put(g + "first", e.r.first);
      w.put(g + "last", e.r.last);
    }
  }
  void restore(const StateReader& r) {
    for (Entry& e : entries_) {
      const std::string g = "statistics/" + e.r.spec.name + "/";
      const auto cells = e.sums.extent(0), q = e.sums.extent(1);
      load_view(r, g + "sums", e.sums);
      if (e.sums.extent(0) != cells || e.sums.extent(1) != q)
        throw std::runtime_error("the checkpoint " + r.path() + " holds statistics '" + e.r.spec.name +
                                 "' on another grid");
      const size_t gas = e.r.gas_eps.size();
      r.get(g + "gas_eps", e.r.gas_eps);
      r.get(g + "gas_u", e.r.gas_u);
      r.get(g + "gas_v", e.r.gas_v);
      if (e.r.gas_eps.size() != gas || e.r.gas_u.size() != gas || e.r.gas_v.size() != gas)
        throw std::runtime_error("the checkpoint " + r.path() + " holds statistics '" + e.r.spec.name +
                                 "' of another gas grid");
      r.get(g + "samples", e.r.samples);
      const size_t bins = e.r.histogram.size();
      r.get(g + "histogram", e.r.histogram);
      if (e.r.histogram.size() != bins)
        throw std::runtime_error("the checkpoint " + r.path() + " holds statistics '" + e.r.spec.name +
                                 "' with another number of bins");
      const size_t frames = e.r.empty_frames.size();
      r.get(g + "empty_frames", e.r.empty_frames);
      r.get(g + "fraction_sums", e.r.fraction_sums);
      r.get(g + "fraction_squares", e.r.fraction_squares);
      if (e.r.empty_frames.size() != frames || e.r.fraction_sums.size() != frames ||
          e.r.fraction_squares.size() != frames)
        throw std::runtime_error("the checkpoint " + r.path() + " holds statistics '" + e.r.spec.name +
                                 "' of another number of cells");
      const auto hs = r.vec<double>(g + "height_sums");
      if (hs.size() != 2) throw std::runtime_error("the checkpoint " + r.path() + ": bad height sums");
      e.r.height_sums[0] = hs[0];
      e.r.height_sums[1] = hs[1];
      r.get(g + "next", e.next);
      r.get(g + "first", e.r.first);
      r.get(g + "last", e.r.last);
    }
  }

 private:
  struct Entry;
  // kind = "tracking" with `ids`: every id names a particle of the scene
  // (checked at the first sample; a fresh placement numbers its particles
  // 0 .. N - 1, a file placement keeps the file's /particles/id)
  template <class Layout>
  static void check_ids(const ParticleViews<Space, D, Layout>& p, Entry& e) {
    e.checked = true;
    const long want = static_cast<long>(e.ids.extent(0));
    if (want == 0) return;
    auto ids = e.ids;
    auto id = p.id;
    long found = 0;
    Kokkos::parallel_reduce(
        "dpm::statistics::tracked_count", Kokkos::RangePolicy<Space>(0, p.size()),
        KOKKOS_LAMBDA(const long i, long& c) { c += tracked(ids, want, id(i)) ? 1 : 0; }, found);
    if (found != want)
      throw SceneError("[[statistics]] \"" + e.r.spec.name + "\": " + std::to_string(want - found) + " of its " +
                       std::to_string(want) +
                       " ids name no particle of the scene (ids are /particles/id, docs/output.md: 0 .. N - 1 "
                       "for a fresh placement of N particles)");
  }
  // kind = "frame": one sample of cell c, the masses of all its particles and
  // of the species'
  static void count_fraction(Entry& e, size_t c, double all, double of) {
    const double f = all > 0.0 ? of / all : 0.0;
    count_value(e, c, all > 0.0, f, static_cast<int>(f * e.r.spec.bins));
  }
  // kind = "frame" or "segregation": one sample's value v of cell c into the
  // histogram (bin k, clamped to the bins), the sums and their squares; or,
  // when the sample has none (`defined` false), into the empty frames
  static void count_value(Entry& e, size_t c, bool defined, double v, int k) {
    if (!defined) {
      ++e.r.empty_frames[c];
      return;
    }
    const int bins = e.r.spec.bins;
    ++e.r.histogram[c * bins + std::clamp(k, 0, bins - 1)];
    e.r.fraction_sums[c] += v;
    e.r.fraction_squares[c] += v * v;
  }
  template <class Layout>
  SegregationDegree segregation(const ParticleViews<Space, D, Layout>& p, Entry& e) {
    segregation_moments<Space, D>(p, e.grid, e.r.spec.jetsam, e.r.spec.flotsam, e.vals);
    return segregation_degree(block_column_sums<Space>(e.vals, e.blocks));
  }
  struct Entry {
    StatisticsResult r;  // its spec and counters (the sums live in `sums` until results())
    StatisticsGrid grid;
    Sums sums;                                 // eulerian: per cell; particle: per particle
    Kokkos::View<double**, mem> vals, blocks;  // frame, segregation: each particle's (or cell's) terms, block sums
    CellList<Space> cl;
    Kokkos::View<long*, mem> ids;  // tracking: the tracked ids, ascending (empty: all)
    bool checked = false;          // tracking: its ids were found
    long next = 0;                 // the next sample is at start + next interval
  };
  double eps_;
  std::vector<Entry> entries_;
};

}  // namespace dpm
