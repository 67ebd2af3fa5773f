#pragma once
// Open particle boundaries (thesis ch. 7 §2; docs/scenes.md, [[particles.feeds]]
// and [[particles.outlets]]): between two steps, at the end of each,
//   1. every particle whose centre has crossed the plane of a wall with an
//      outlet is removed; the survivors keep their order and ids (a stable
//      compaction, kernels/common/compaction.hpp), and the removed mass,
//      momentum and energy are counted;
//   2. each feed inserts the whole particles its flux owes by the end of
//      the step: floor(rate x time active so far) less those it has already
//      taken on, so that the count never drifts from the flux. A particle is
//      placed at random in the feed's region (centres inset by the radius,
//      so clear of the walls) where it overlaps no particle; after
//      max_tries positions it is carried over to the next step and counted.
// The positions come from a counter-based generator keyed by the scene's
// seed, the feed, the particle's serial number and the try: the insertion
// is serial host code over an ordered candidate list, so it gives the same
// bits on every thread count and backend. A scene without feeds or outlets
// builds no OpenBoundaries (no cost).
#include <Kokkos_Core.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/errors.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "core/steppers/view_state.hpp"
#include "kernels/common/box.hpp"
#include "kernels/common/compaction.hpp"
#include "kernels/common/particle_views.hpp"

namespace dpm {

// The outlets of a scene as open walls (kernels/common/box.hpp).
inline OpenWalls open_walls(const Scene& s) {
  OpenWalls o;
  for (const OutletSpec& out : s.particles.outlets) {
    o.lo[out.wall] = out.from;
    // (the segment's upper end on the box's edge: closed at the end would
    // leave a centre exactly on the far wall's plane on a closed wall)
    const int a = wall_tangent_axis(out.wall);
    const double len = a == 0 ? s.domain.width : s.domain.height;
    o.hi[out.wall] = out.to >= len ? std::numeric_limits<double>::infinity() : out.to;
    if (out.from <= 0.0) o.lo[out.wall] = -std::numeric_limits<double>::infinity();
    o.any = true;
  }
  return o;
}

// A uniform double in [0, 1) from a 64-bit counter (splitmix64's finaliser).
inline double counter_uniform(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t z = seed ^ (a * 0x9E3779B97F4A7C15ULL) ^ (b * 0xC2B2AE3D27D4EB4FULL) ^ (c * 0x165667B19E3779F9ULL);
  for (int r = 0; r < 2; ++r) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
  }
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

template <class Space, int D>
class OpenBoundaries {
  static constexpr int R = SpinDim<D>::value;
  using mem = typename Space::memory_space;

 public:
  OpenBoundaries(const Scene& s, const HostParticles& hp)
      : scene_(s), seed_(s.seed), capacity_(s.particle_capacity(hp.size())) {
    box_.length[0] = s.domain.width;
    box_.length[1] = s.domain.height;
    box_.length[2] = D == 3 ? s.domain.depth : 0.0;
    box_.open = open_walls(s);
    long id = -1;
    for (int i : hp.id) id = std::max<long>(id, i);
    next_id_ = id + 1;
    const size_t F = s.particles.feeds.size();
    owed_.assign(F, 0);
    pending_.assign(F, 0);
    serial_.assign(F, 0);
    rmax_ = 0.5 * s.max_diameter();
    for (double r : hp.radius) rmax_ = std::max(rmax_, r);
    g_ = s.effects.g();
  }

  const OpenFlowCounts& counts() const { return c_; }
  long capacity() const { return capacity_; }

  // Steps 1-2 of the file header at the end of the step that ends at time
  // t (step `step`): p is replaced by the new particle set. The returned
  // resize tells the stepper how to carry its own per-particle arrays.
  ParticleResize<Space> exchange(ParticleViews<Space, D>& p, long step, double dt) {
    const double t = step * dt;
    ParticleResize<Space> z = removal(p);
    const HostParticles fed = feed(p, z, t);
    z.n_new = z.kept + fed.size();
    if (!z.changed()) return z;
    if (z.n_new > capacity_) fail_capacity(t, z.n_new);
    ParticleViews<Space, D> q;
    q.x = remap_rows(p.x, z);
    q.v = remap_rows(p.v, z);
    q.w = remap_rows(p.w, z);
    q.f = remap_rows(p.f, z);
    q.t = remap_rows(p.t, z);
    q.radius = remap_rows(p.radius, z);
    q.mass = remap_rows(p.mass, z);
    q.work = remap_rows(p.work, z);
    q.species = remap_rows(p.species, z);
    q.id = remap_rows(p.id, z);
    if (fed.size() > 0) insert(q, z.kept, fed);
    p = q;
    return z;
  }

  // The checkpoint (docs/output.md): the counts, the feeds' progress and the
  // next id.
  template <class A>
  void state(A& a) {
    state_item(a, "open/capacity", capacity_);
    state_item(a, "open/next_id", next_id_);
    state_item(a, "open/owed", owed_);
    state_item(a, "open/pending", pending_);
    state_item(a, "open/serial", serial_);
    state_item(a, "open/fed", c_.fed);
    state_item(a, "open/removed", c_.removed);
    state_item(a, "open/carried", c_.carried);
    state_item(a, "open/carried_total", c_.carried_total);
    state_item(a, "open/fed_mass", c_.fed_mass);
    state_item(a, "open/removed_mass", c_.removed_mass);
    state_item(a, "open/removed_momentum_x", c_.removed_momentum[0]);
    state_item(a, "open/removed_momentum_y", c_.removed_momentum[1]);
    state_item(a, "open/removed_momentum_z", c_.removed_momentum[2]);
    state_item(a, "open/fed_energy", c_.fed_energy);
    state_item(a, "open/removed_energy", c_.removed_energy);
    state_item(a, "open/removed_work", c_.removed_work);
  }
  void save(StateWriter& w) const { const_cast<OpenBoundaries*>(this)->state(w); }
  void restore(const StateReader& r) { state(r); }

 private:
  // Step 1: the particles beyond a wall with an outlet, and their counts.
  ParticleResize<Space> removal(const ParticleViews<Space, D>& p) {
    const long n = p.size();
    Kokkos::View<int*, mem> gone(Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::open::gone"), n);
    auto x = p.x;
    const BoxGeometry b = box_;
    long out = 0;
    Kokkos::parallel_reduce(
        "dpm::open::outflow", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const long i, long& cnt) {
          int g = 0;
          for (int w = 0; w < 2 * D; ++w) {
            if (!(b.open.lo[w] < b.open.hi[w])) continue;
            const int a = w / 2;
            if (w % 2 == 0 ? x(i, a) < 0.0 : x(i, a) > b.length[a]) g = 1;
          }
          gone(i) = g;
          cnt += g;
        },
        out);
    if (out == 0) {
      ParticleResize<Space> z;
      z.n_old = z.kept = z.n_new = n;
      return z;
    }
    ParticleResize<Space> z = compaction_map<Space>(gone, n);
    auto xh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
    auto vh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
    auto wh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.w);
    auto mh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.mass);
    auto rh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.radius);
    auto work = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.work);
    for (int i : z.removed) {  // in index order: the same bits everywhere
      const double m = mh(i), r = rh(i);
      double v2 = 0.0, w2 = 0.0;
      for (int k = 0; k < D; ++k) {
        v2 += vh(i, k) * vh(i, k);
        c_.removed_momentum[k] += m * vh(i, k);
      }
      for (int k = 0; k < R; ++k) w2 += wh(i, k) * wh(i, k);
      c_.removed_mass += m;
      c_.removed_energy += 0.5 * m * v2 + 0.5 * 0.4 * m * r * r * w2 + m * g_ * xh(i, 1);  // I = 2/5 m R^2 (eq 2.8)
      c_.removed_work += work(i);
    }
    c_.removed += static_cast<long>(z.removed.size());
    return z;
  }

  // Step 2: the particles the feeds insert at the end of the step ending at
  // t, placed clear of the survivors of p (z) and of each other.
  HostParticles feed(const ParticleViews<Space, D>& p, const ParticleResize<Space>& z, double t) {
    HostParticles out;
    out.dimension = D;
    if (scene_.particles.feeds.empty()) return out;
    c_.carried = 0;
    bool have_candidates = false;
    std::vector<double> cx, cr;  // the survivors near the feeds: centres (D each) and radii
    for (size_t k = 0; k < scene_.particles.feeds.size(); ++k) {
      const FeedSpec& f = scene_.particles.feeds[k];
      const SpeciesSpec& sp = scene_.particles.species[f.species];
      const double active = std::max(0.0, std::min(t, f.end) - f.start);
      const long target = static_cast<long>(std::floor(scene_.feed_rate(k) * active));
      const long due = target - owed_[k];  // newly owed in this step
      owed_[k] = target;
      long want = pending_[k] + (due > 0 ? due : 0);
      if (want == 0) continue;
      if (!have_candidates) {
        candidates(p, z, cx, cr);
        have_candidates = true;
      }
      long placed = 0;
      for (long q = 0; q < want; ++q) {
        const std::uint64_t serial = serial_[k];
        const double d = diameter(sp, k, serial);
        const double r = 0.5 * d;
        bool ok = false;
        double x[3] = {0, 0, 0};
        for (long attempt = 0; attempt < f.max_tries && !ok; ++attempt) {
          for (int a = 0; a < D; ++a) {
            const double lo = f.region[2 * a] + r, hi = f.region[2 * a + 1] - r;
            x[a] =
                lo + (hi - lo) * counter_uniform(seed_, 2 * k + 1, serial, static_cast<std::uint64_t>(attempt * 4 + a));
          }
          ok = clear(x, r, cx, cr);
        }
        if (!ok) break;  // the rest waits for the next step, in order
        ++serial_[k];
        ++placed;
        const double m = sp.density * M_PI / 6.0 * d * d * d;
        double v2 = 0.0;
        for (int a = 0; a < D; ++a) {
          out.position.push_back(x[a]);
          out.velocity.push_back(f.velocity[a]);
          v2 += f.velocity[a] * f.velocity[a];
          cx.push_back(x[a]);
        }
        cr.push_back(r);
        for (int a = 0; a < R; ++a) out.angular_velocity.push_back(0.0);
        out.radius.push_back(r);
        out.mass.push_back(m);
        out.species.push_back(f.species);
        out.id.push_back(static_cast<int>(next_id_++));
        c_.fed_mass += m;
        c_.fed_energy += 0.5 * m * v2 + m * g_ * x[1];
      }
      pending_[k] = want - placed;
      c_.fed += placed;
      c_.carried += pending_[k];
      c_.carried_total += pending_[k];
    }
    return out;
  }

  // The diameter of a fed particle: the species' own, or a draw from its
  // log-normal distribution (eq 4.13, with sieving) from the counter generator.
  double diameter(const SpeciesSpec& sp, size_t k, std::uint64_t serial) const {
    if (sp.size_kind != SizeKind::Lognormal) return sp.diameter;
    const double lnsg = std::log(1.0 + sp.geometric_std / sp.diameter);
    const double lo = sp.diameter - sp.geometric_std, hi = sp.diameter + sp.geometric_std;
    for (std::uint64_t draw = 0;; ++draw) {
      double u1 = counter_uniform(seed_, 2 * k + 2, serial, 2 * draw);
      const double u2 = counter_uniform(seed_, 2 * k + 2, serial, 2 * draw + 1);
      if (u1 <= 0.0) u1 = 0x1.0p-53;
      const double v = sp.diameter * std::exp(lnsg * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
      if (v >= lo && v <= hi) return v;
    }
  }

  // The survivors whose centres lie within reach of a feed region, in
  // index order, on the host.
  void candidates(const ParticleViews<Space, D>& p, const ParticleResize<Space>& z, std::vector<double>& cx,
                  std::vector<double>& cr) const {
    const long n = p.size();
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int a = 0; a < D; ++a) {
      lo[a] = std::numeric_limits<double>::infinity();
      hi[a] = -lo[a];
    }
    const double reach = 2.0 * rmax_;
    for (const FeedSpec& f : scene_.particles.feeds)
      for (int a = 0; a < D; ++a) {
        lo[a] = std::min(lo[a], f.region[2 * a] - reach);
        hi[a] = std::max(hi[a], f.region[2 * a + 1] + reach);
      }
    Kokkos::View<int*, mem> sel(Kokkos::view_alloc(Kokkos::WithoutInitializing, "dpm::open::near"), n);
    auto x = p.x;
    auto map = z.map;
    const bool mapped = z.kept != z.n_old;
    long m = 0;
    double l0 = lo[0], l1 = lo[1], l2 = lo[2], h0 = hi[0], h1 = hi[1], h2 = hi[2];
    Kokkos::parallel_scan(
        "dpm::open::near", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const long i, long& acc, const bool final) {
          const double ll[3] = {l0, l1, l2}, hh[3] = {h0, h1, h2};
          bool in = !mapped || map(i) >= 0;  // (a removed particle is no obstacle)
          for (int a = 0; a < D; ++a) in = in && x(i, a) >= ll[a] && x(i, a) <= hh[a];
          if (in) {
            if (final) sel(acc) = static_cast<int>(i);
            ++acc;
          }
        },
        m);
    if (m == 0) return;
    auto sh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), Kokkos::subview(sel, std::make_pair(0L, m)));
    auto xh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
    auto rh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.radius);
    for (long q = 0; q < m; ++q) {
      const int i = sh(q);
      for (int a = 0; a < D; ++a) cx.push_back(xh(i, a));
      cr.push_back(rh(i));
    }
  }

  // No overlap of a sphere at x, radius r, with any candidate.
  static bool clear(const double* x, double r, const std::vector<double>& cx, const std::vector<double>& cr) {
    for (size_t q = 0; q < cr.size(); ++q) {
      double d2 = 0.0;
      for (int a = 0; a < D; ++a) {
        const double d = cx[q * D + a] - x[a];
        d2 += d * d;
      }
      const double rs = r + cr[q];
      if (d2 < rs * rs) return false;
    }
    return true;
  }

  // Writes the fed particles into rows [at, at + fed.size()) of q.
  static void insert(ParticleViews<Space, D>& q, long at, const HostParticles& fed) {
    const long m = fed.size();
    const auto rows = std::make_pair(at, at + m);
    auto put = [&](auto view, const auto& values) {
      auto sub = Kokkos::subview(view, rows, Kokkos::ALL);
      auto h = Kokkos::create_mirror_view(sub);
      for (long i = 0; i < m; ++i)
        for (size_t k = 0; k < h.extent(1); ++k) h(i, k) = values[i * h.extent(1) + k];
      Kokkos::deep_copy(sub, h);
    };
    auto put1 = [&](auto view, const auto& values) {
      auto sub = Kokkos::subview(view, rows);
      auto h = Kokkos::create_mirror_view(sub);
      for (long i = 0; i < m; ++i) h(i) = values[i];
      Kokkos::deep_copy(sub, h);
    };
    put(q.x, fed.position);
    put(q.v, fed.velocity);
    put(q.w, fed.angular_velocity);
    put1(q.radius, fed.radius);
    put1(q.mass, fed.mass);
    put1(q.species, fed.species);
    put1(q.id, fed.id);
  }

  [[noreturn]] void fail_capacity(double t, long n) const {
    std::ostringstream o;
    o << "the domain would hold " << n << " particles at t = " << t
      << " s, more than particles.capacity = " << capacity_
      << ": raise particles.capacity (it sizes the output file's particle datasets, docs/output.md), or lower the "
         "feeds' mass_flux";
    throw NumericalError(o.str());
  }

  const Scene& scene_;
  std::uint64_t seed_;
  long capacity_;
  BoxGeometry box_;
  long next_id_ = 0;
  std::vector<long> owed_;     // per feed: floor(rate x active time) at the last step's end
  std::vector<long> pending_;  // per feed: particles owed and not yet placed
  std::vector<long> serial_;   // per feed: particles placed so far (the generator's counter)
  double rmax_ = 0.0, g_ = 0.0;
  OpenFlowCounts c_;
};

}  // namespace dpm
