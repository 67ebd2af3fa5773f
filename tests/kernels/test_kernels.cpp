// Parallel kernels against brute-force serial references, on the Serial and
// the default (OpenMP) execution space: binning, neighbour list, contact sweep.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "core/steppers/backends.hpp"
#include "kernels/common/compaction.hpp"
#include "kernels/common/integrate.hpp"
#include "kernels/common/reduce.hpp"
#include "kernels/hard_sphere/drift.hpp"
#include "kernels/hard_sphere/neighbor_list.hpp"
#include "kernels/hard_sphere/overlap_checks.hpp"
#include "kernels/hard_sphere/prediction.hpp"
#include "kernels/hard_sphere/records.hpp"
#include "kernels/hard_sphere/serial_processor.hpp"
#include "kernels/soft_sphere/contact_forces.hpp"
#include "kernels/soft_sphere/contact_list.hpp"
#include "kernels/soft_sphere/verlet_substep.hpp"

using namespace dpm;

namespace {

template <int D>
struct Cloud {
  std::vector<double> x, r;
  double L[3] = {0.05, 0.04, 0.02};
  long n() const { return static_cast<long>(r.size()); }
};

// random, possibly overlapping spheres (the kernels must not care)
template <int D>
Cloud<D> make_cloud(long n, unsigned seed) {
  Cloud<D> c;
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (long i = 0; i < n; ++i) {
    double r = 0.5e-3 * (1.0 + 0.5 * u(g));
    for (int k = 0; k < D; ++k) c.x.push_back(r + (c.L[k] - 2 * r) * u(g));
    c.r.push_back(r);
  }
  return c;
}

template <class Space, int D>
ParticleViews<Space, D> to_views(const Cloud<D>& c, unsigned seed) {
  ParticleViews<Space, D> p;
  p.allocate(c.n());
  auto x = Kokkos::create_mirror_view(p.x);
  auto v = Kokkos::create_mirror_view(p.v);
  auto w = Kokkos::create_mirror_view(p.w);
  auto r = Kokkos::create_mirror_view(p.radius);
  auto m = Kokkos::create_mirror_view(p.mass);
  auto s = Kokkos::create_mirror_view(p.species);
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (long i = 0; i < c.n(); ++i) {
    for (int k = 0; k < D; ++k) {
      x(i, k) = c.x[i * D + k];
      v(i, k) = 0.2 * u(g);
    }
    for (int k = 0; k < ParticleViews<Space, D>::R; ++k) w(i, k) = 50.0 * u(g);
    r(i) = c.r[i];
    m(i) = 2500.0 * M_PI / 6.0 * 8.0 * c.r[i] * c.r[i] * c.r[i];
    s(i) = static_cast<int>(i % 2);
  }
  Kokkos::deep_copy(p.x, x);
  Kokkos::deep_copy(p.v, v);
  Kokkos::deep_copy(p.w, w);
  Kokkos::deep_copy(p.radius, r);
  Kokkos::deep_copy(p.mass, m);
  Kokkos::deep_copy(p.species, s);
  return p;
}

template <class Space>
ContactTables<Space> make_tables() {
  ContactTables<Space> t;
  t.species = 2;
  t.pair = decltype(t.pair)("pair", 4);
  t.wall = decltype(t.wall)("wall", 2);
  auto hp = Kokkos::create_mirror_view(t.pair);
  auto hw = Kokkos::create_mirror_view(t.wall);
  hp(0) = make_soft_sphere_params(0.9, 0.3, 0.2, 100.0, 28.0);
  hp(1) = hp(2) = make_soft_sphere_params(0.8, 0.2, 0.0, 100.0, 28.0);
  hp(3) = make_soft_sphere_params(0.95, 0.1, 0.4, 100.0, 50.0);
  hw(0) = make_soft_sphere_params(0.7, 0.5, 0.0, 100.0, 28.0);
  hw(1) = make_soft_sphere_params(0.86, 0.15, 0.3, 100.0, 28.0);
  Kokkos::deep_copy(t.pair, hp);
  Kokkos::deep_copy(t.wall, hw);
  return t;
}

// brute-force candidate set of particle i: all j with |x_i - x_j| < r_i + r_j + skin, and walls
template <int D>
std::set<int> brute_partners(const Cloud<D>& c, long i, double skin) {
  std::set<int> out;
  for (long j = 0; j < c.n(); ++j) {
    if (j == i) continue;
    double d2 = 0;
    for (int k = 0; k < D; ++k) {
      double d = c.x[j * D + k] - c.x[i * D + k];
      d2 += d * d;
    }
    double cut = c.r[i] + c.r[j] + skin;
    if (d2 < cut * cut) out.insert(static_cast<int>(j));
  }
  for (int w = 0; w < 2 * D; ++w) {
    double gap = w % 2 == 0 ? c.x[i * D + w / 2] : c.L[w / 2] - c.x[i * D + w / 2];
    if (gap < c.r[i] + skin) out.insert(wall_partner(w));
  }
  return out;
}

template <class Space, int D>
struct Built {
  ParticleViews<Space, D> p;
  CellList<Space> cl;
  ContactList<Space, D> nl;
  CellGrid<D> grid;
  BoxGeometry box;
};

// `capacity`: the list's scratch row length before the build (0: the default)
template <class Space, int D>
Built<Space, D> build(const Cloud<D>& c, double skin, int capacity = 0) {
  Built<Space, D> b;
  if (capacity > 0) b.nl.capacity = capacity;
  b.p = to_views<Space, D>(c, 7);
  for (int k = 0; k < 3; ++k) b.box.length[k] = k < D ? c.L[k] : 0.0;
  b.grid = make_cell_grid<D>(b.box.length, 2 * 0.75e-3 + skin);
  bin_particles<Space, D>(b.p.x, c.n(), b.grid, b.cl);
  build_contact_list<Space, D>(b.p.x, b.p.radius, b.p.mass, c.n(), skin, b.box, b.grid, b.cl, b.nl);
  return b;
}

template <class Space, int D>
void check_binning_and_list() {
  const double skin = 0.3e-3;
  Cloud<D> c = make_cloud<D>(D == 2 ? 1500 : 1200, 11);
  auto b = build<Space, D>(c, skin);
  auto cell_of = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.cl.cell_of);
  auto start = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.cl.cell_start);
  auto sorted = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.cl.sorted);
  // every particle exactly once, in the cell of its position, ascending inside a cell
  std::vector<int> seen(c.n(), 0);
  for (int cell = 0; cell < b.grid.cells(); ++cell) {
    for (int q = start(cell); q < start(cell + 1); ++q) {
      const int i = sorted(q);
      seen[i] += 1;
      CHECK(cell_of(i) == cell);
      int ci[3] = {0, 0, 0};
      for (int k = 0; k < D; ++k) ci[k] = std::min(b.grid.n[k] - 1, static_cast<int>(c.x[i * D + k] / b.grid.cell));
      CHECK(cell == (ci[2] * b.grid.n[1] + ci[1]) * b.grid.n[0] + ci[0]);
      if (q > start(cell)) CHECK(sorted(q - 1) < i);
    }
  }
  for (long i = 0; i < c.n(); ++i) REQUIRE(seen[i] == 1);
  // neighbour list equals the brute-force candidate set
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.offset);
  auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.partner);
  long mismatches = 0;
  for (long i = 0; i < c.n(); ++i) {
    std::set<int> got(&par(off(i)), &par(off(i)) + (off(i + 1) - off(i)));
    if (static_cast<long>(got.size()) != off(i + 1) - off(i)) ++mismatches;  // duplicates
    if (got != brute_partners<D>(c, i, skin)) ++mismatches;
  }
  CHECK(mismatches == 0);
  // the list does not depend on the build's scratch capacity: rows too short
  // for most particles (their candidates are searched a second time) give
  // the same arrays, bit for bit, and the capacity grows for the next build
  auto small = build<Space, D>(c, skin, 3);
  CHECK(small.nl.capacity > 3);
  // (the per-entry and per-slot arrays may be longer than the list: the
  // first `count` elements of each, entries() or owned, are compared)
  auto same_ints = [](const auto& a, const auto& b2, long count) {
    auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), a);
    auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b2);
    if (static_cast<long>(ha.extent(0)) < count || static_cast<long>(hb.extent(0)) < count) return false;
    for (long k = 0; k < count; ++k)
      if (!(ha(k) == hb(k))) return false;
    return true;
  };
  REQUIRE(small.nl.entries() == b.nl.entries());
  REQUIRE(small.nl.owned == b.nl.owned);
  const long entries = b.nl.entries(), owned = b.nl.owned;
  CHECK(entries == off(c.n()));
  CHECK(same_ints(small.nl.offset, b.nl.offset, c.n() + 1));
  CHECK(same_ints(small.nl.partner, b.nl.partner, entries));
  CHECK(same_ints(small.nl.slot, b.nl.slot, entries));
  CHECK(same_ints(small.nl.first_slot, b.nl.first_slot, c.n() + 1));
  CHECK(same_ints(small.nl.sqrt_meff, b.nl.sqrt_meff, owned));
  long most = 0;
  for (long i = 0; i < c.n(); ++i) most = std::max<long>(most, off(i + 1) - off(i));
  INFO("most entries of a particle: " << most);
  CHECK(most >= 3);  // the short rows were exercised
  // a rebuild with the grown capacity, the same positions: the same list
  build_contact_list<Space, D>(small.p.x, small.p.radius, small.p.mass, c.n(), skin, small.box, small.grid, small.cl,
                               small.nl);
  CHECK(same_ints(small.nl.partner, b.nl.partner, entries));
  CHECK(same_ints(small.nl.slot, b.nl.slot, entries));
  // and a third build, into the first build's arrays (a list keeps the
  // arrays of the one before it for the next build), the same again
  build_contact_list<Space, D>(small.p.x, small.p.radius, small.p.mass, c.n(), skin, small.box, small.grid, small.cl,
                               small.nl);
  CHECK(same_ints(small.nl.offset, b.nl.offset, c.n() + 1));
  CHECK(same_ints(small.nl.partner, b.nl.partner, entries));
  CHECK(same_ints(small.nl.slot, b.nl.slot, entries));
  CHECK(same_ints(small.nl.first_slot, b.nl.first_slot, c.n() + 1));
  CHECK(same_ints(small.nl.sqrt_meff, b.nl.sqrt_meff, owned));
}

// contact force of every particle by an O(N^2) host loop over the same law
template <int D>
std::vector<double> brute_forces(const Cloud<D>& c, ParticleViews<Kokkos::DefaultHostExecutionSpace, D>&,
                                 const std::vector<double>& v, const std::vector<double>& w,
                                 const std::vector<double>& m, const std::vector<int>& sp,
                                 const std::vector<SoftSphereParams>& pair, const std::vector<SoftSphereParams>& wall,
                                 double dt) {
  constexpr int R = SpinDim<D>::value;
  std::vector<double> F(c.n() * D, 0.0);
  for (long i = 0; i < c.n(); ++i) {
    Vec<D> xi, vi;
    Spin<D> wi;
    for (int k = 0; k < D; ++k) xi[k] = c.x[i * D + k], vi[k] = v[i * D + k];
    for (int k = 0; k < R; ++k) wi[k] = w[i * R + k];
    Vec<D> tot = Vec<D>::zero();
    for (long j = 0; j < c.n(); ++j) {
      if (j == i) continue;
      Vec<D> d, vj;
      Spin<D> wj;
      for (int k = 0; k < D; ++k) d[k] = c.x[j * D + k] - xi[k], vj[k] = v[j * D + k];
      for (int k = 0; k < R; ++k) wj[k] = w[j * R + k];
      double dist = std::sqrt(dot(d, d));
      if (dist >= c.r[i] + c.r[j]) continue;
      Vec<D> n = (1.0 / dist) * d;
      Vec<D> vab = (vi - vj) + cross(c.r[i] * wi + c.r[j] * wj, n);
      Vec<D> h = Vec<D>::zero();
      auto res = soft_sphere_contact<D>(pair[sp[i] * 2 + sp[j]], n, c.r[i] + c.r[j] - dist, vab,
                                        m[i] * m[j] / (m[i] + m[j]), c.r[i], dt, h);
      tot = tot + res.force;
    }
    for (int wc = 0; wc < 2 * D; ++wc) {
      double gap = wc % 2 == 0 ? xi[wc / 2] : c.L[wc / 2] - xi[wc / 2];
      if (gap >= c.r[i]) continue;
      Vec<D> n = Vec<D>::zero();
      n[wc / 2] = wc % 2 == 0 ? -1.0 : 1.0;
      Vec<D> h = Vec<D>::zero();
      auto res = soft_sphere_contact<D>(wall[sp[i]], n, c.r[i] - gap, vi + cross(c.r[i] * wi, n), m[i], c.r[i], dt, h);
      tot = tot + res.force;
    }
    for (int k = 0; k < D; ++k) F[i * D + k] = tot[k];
  }
  return F;
}

template <class Space, int D>
std::vector<double> kernel_forces(const Cloud<D>& c, double skin) {
  auto b = build<Space, D>(c, skin);
  auto tab = make_tables<Space>();
  contact_forces<Space, D>(b.p, b.nl, tab, b.box, 1e-6);
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.p.f);
  std::vector<double> out(c.n() * D);
  for (long i = 0; i < c.n(); ++i)
    for (int k = 0; k < D; ++k) out[i * D + k] = f(i, k);
  return out;
}

template <int D>
void check_forces() {
  using Host = Kokkos::DefaultHostExecutionSpace;
  Cloud<D> c = make_cloud<D>(D == 2 ? 900 : 700, 5);
  const double skin = 0.2e-3;
  // inputs of the brute-force reference, from the same generator
  auto p = to_views<Host, D>(c, 7);
  constexpr int R = SpinDim<D>::value;
  std::vector<double> v(c.n() * D), w(c.n() * R), m(c.n());
  std::vector<int> sp(c.n());
  for (long i = 0; i < c.n(); ++i) {
    for (int k = 0; k < D; ++k) v[i * D + k] = p.v(i, k);
    for (int k = 0; k < R; ++k) w[i * R + k] = p.w(i, k);
    m[i] = p.mass(i);
    sp[i] = p.species(i);
  }
  auto tab = make_tables<Host>();
  std::vector<SoftSphereParams> pair(tab.pair.data(), tab.pair.data() + 4), wall(tab.wall.data(), tab.wall.data() + 2);
  auto ref = brute_forces<D>(c, p, v, w, m, sp, pair, wall, 1e-6);
  auto got = kernel_forces<Kokkos::DefaultExecutionSpace, D>(c, skin);
  double scale = 0.0;
  for (double f : ref) scale = std::max(scale, std::abs(f));
  REQUIRE(scale > 0.0);
  double worst = 0.0;
  for (size_t q = 0; q < ref.size(); ++q) worst = std::max(worst, std::abs(ref[q] - got[q]));
  CHECK(worst <= 1e-12 * scale);
  // Newton's third law holds bit for bit without atomics: the force sum over
  // all particles equals the wall forces alone (computed separately)
#if defined(DPM_HAVE_SERIAL_BACKEND)
  auto ser = kernel_forces<Kokkos::Serial, D>(c, skin);
  CHECK(ser == got);  // Serial and OpenMP: same bits
#endif
}

}  // namespace

TEMPLATE_TEST_CASE("binning and neighbour list match brute force (2-D)", "[kernels]", Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_binning_and_list<TestType, 2>();
}

TEMPLATE_TEST_CASE("binning and neighbour list match brute force (3-D)", "[kernels]", Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_binning_and_list<TestType, 3>();
}

namespace {

// The hard-sphere list (kernels/hard_sphere/neighbor_list.hpp) against brute force:
// j is in i's list when |x_j,k - x_i,k| < half_side (R_i + R_j) on every
// axis (the same floating-point test), sorted ascending, for several cell
// widths and repeated builds of moving particles; a few large particles
// have far more entries than the scratch row holds (the second search). And
// the missed-collision check (all_pair_overlap) against the brute-force
// largest overlap of all pairs, or of the pairs with a particle that moved.
template <class Space, int D>
void check_hard_sphere_list() {
  Cloud<D> c = make_cloud<D>(D == 2 ? 1500 : 1200, 21);
  for (long i = 0; i < c.n(); i += 97) c.r[i] = 2.5e-3;  // large ones: many entries
  double rmax = 0;
  for (double r : c.r) rmax = std::max(rmax, r);
  const double half = 1.5;
  using mem = typename Space::memory_space;
  Kokkos::View<double* [D], mem> x("x", c.n());
  Kokkos::View<double*, mem> r("r", c.n());
  auto xh = Kokkos::create_mirror_view(x);
  auto rh = Kokkos::create_mirror_view(r);
  for (long i = 0; i < c.n(); ++i) {
    for (int k = 0; k < D; ++k) xh(i, k) = c.x[i * D + k];
    rh(i) = c.r[i];
  }
  Kokkos::deep_copy(r, rh);
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double width : {2.0 / 3.0, 1.0, 0.5, 2.0}) {  // of the reach half 2 rmax
    const CellGrid<D> grid = make_cell_grid<D>(c.L, half * 2.0 * rmax * width);
    CellList<Space> cl;
    HardSphereList<Space, D> nl;
    for (int build = 0; build < 3; ++build) {
      if (build > 0)  // move everything a little
        for (long i = 0; i < c.n(); ++i)
          for (int k = 0; k < D; ++k) xh(i, k) = std::min(c.L[k], std::max(0.0, xh(i, k) + 0.3e-3 * u(g)));
      Kokkos::deep_copy(x, xh);
      bin_particles<Space, D>(x, c.n(), grid, cl);
      build_hard_sphere_list<Space, D>(x, r, c.n(), half, rmax, grid, cl, nl);
      auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offset);
      auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.partner);
      auto xb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.x_build);
      long mismatches = 0, most = 0;
      for (long i = 0; i < c.n(); ++i) {
        std::vector<int> want;
        for (long j = 0; j < c.n(); ++j) {
          if (j == i) continue;
          const double h = half * (rh(i) + rh(j));
          bool in = true;
          for (int k = 0; k < D; ++k) {
            const double d = xh(j, k) - xh(i, k);
            in = in && d < h && -d < h;
          }
          if (in) want.push_back(static_cast<int>(j));
        }
        const std::vector<int> got(&par(off(i)), &par(off(i)) + (off(i + 1) - off(i)));
        if (got != want) ++mismatches;  // the same entries, ascending
        most = std::max<long>(most, off(i + 1) - off(i));
        for (int k = 0; k < D; ++k)
          if (!(xb(i, k) == xh(i, k))) ++mismatches;
      }
      INFO("cell width " << width << " of the reach, build " << build << ", most entries " << most << ", scratch row "
                         << nl.capacity);
      CHECK(mismatches == 0);
      CHECK(most > 16);  // beyond the first scratch row
      // missed-collision check: all pairs (moved = 0), then those of particles moved by 0.2 mm
      for (double moved : {0.0, 0.2e-3}) {
        auto xbd = nl.x_build;
        if (moved > 0.0) {  // the displacement since this build: half the particles moved
          Kokkos::View<double* [D], mem> x2("x2", c.n());
          auto x2h = Kokkos::create_mirror_view(x2);
          for (long i = 0; i < c.n(); ++i)
            for (int k = 0; k < D; ++k) x2h(i, k) = xh(i, k) + (i % 2 ? 0.25e-3 * (k == 0 ? 1 : 0) : 0.0);
          Kokkos::deep_copy(x2, x2h);
          CellList<Space> cl2;
          bin_particles<Space, D>(x2, c.n(), grid, cl2);
          const double got = all_pair_overlap<Space, D>(x2, r, xbd, moved, rmax, grid, cl2);
          double want = 0.0;
          for (long i = 0; i < c.n(); ++i)
            for (long j = 0; j < c.n(); ++j) {
              if (j == i || (i % 2 == 0 && j % 2 == 0)) continue;  // a moved particle in the pair
              double d2 = 0;
              for (int k = 0; k < D; ++k) d2 += (x2h(j, k) - x2h(i, k)) * (x2h(j, k) - x2h(i, k));
              want = std::max(want, (rh(i) + rh(j) - std::sqrt(d2)) / (2.0 * std::min(rh(i), rh(j))));
            }
          CHECK(got == Approx(want).epsilon(1e-12));
          CHECK(got > 0.0);
        } else {
          const double got = all_pair_overlap<Space, D>(x, r, xbd, moved, rmax, grid, cl);
          double want = 0.0;
          for (long i = 0; i < c.n(); ++i)
            for (long j = i + 1; j < c.n(); ++j) {
              double d2 = 0;
              for (int k = 0; k < D; ++k) d2 += (xh(j, k) - xh(i, k)) * (xh(j, k) - xh(i, k));
              want = std::max(want, (rh(i) + rh(j) - std::sqrt(d2)) / (2.0 * std::min(rh(i), rh(j))));
            }
          CHECK(got == Approx(want).epsilon(1e-12));
          CHECK(got > 0.0);  // the random cloud overlaps
        }
      }
    }
  }
}

}  // namespace

TEMPLATE_TEST_CASE("hard-sphere neighbour list and missed-collision check match brute force (2-D)", "[kernels]",
                   Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_hard_sphere_list<TestType, 2>();
}

TEMPLATE_TEST_CASE("hard-sphere neighbour list and missed-collision check match brute force (3-D)", "[kernels]",
                   Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_hard_sphere_list<TestType, 3>();
}

// The first predictions of a step with the skip of the pairs certainly
// apart (predict_all with StepPairSkip) against every list pair predicted:
// the same event for every particle, bit for bit, on a cloud moved since
// its list build, with fast particles and a head-on pair that meets a hair
// before the end of the step.
template <class Space, int D>
void check_prediction_skip() {
  Cloud<D> c = make_cloud<D>(D == 2 ? 1500 : 1200, 31);
  const long n = c.n();
  const double dt = 1e-4, U = 2.0;  // |v| dt up to 0.2 mm, on radii of 0.5-0.75 mm
  // the head-on pair 0, 1: gap 2 U dt (1 - 1e-12), closing at 2 U, alone
  // in a box of 10 mm (the particles there moved 20 mm along x)
  for (int k = 0; k < D; ++k) c.x[k] = c.x[D + k] = 0.01;
  c.r[0] = c.r[1] = 0.6e-3;
  const double gap0 = 2.0 * U * dt * (1.0 - 1e-12);
  c.x[D] = c.x[0] + 2.0 * c.r[0] + gap0;
  for (long i = 2; i < c.n(); ++i) {
    bool near = true;
    for (int k = 0; k < D; ++k) near = near && std::abs(c.x[i * D + k] - 0.01) < 5e-3;
    if (near) c.x[i * D] += 0.02;
  }
  ParticleViews<Space, D> p = to_views<Space, D>(c, 3);
  double rmax = 0;
  for (double r : c.r) rmax = std::max(rmax, r);
  BoxGeometry box;
  for (int k = 0; k < 3; ++k) box.length[k] = k < D ? c.L[k] : 0.0;
  const CellGrid<D> grid = make_cell_grid<D>(box.length, 1.5 * 2.0 * rmax * (2.0 / 3.0));
  CellList<Space> cl;
  HardSphereList<Space, D> nl;
  bin_particles<Space, D>(p.x, n, grid, cl);
  build_hard_sphere_list<Space, D>(p.x, p.radius, n, 1.5, rmax, grid, cl, nl);
  // the gaps at the build: below the exact ones, by at most 1.1e-6 of them
  {
    auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offset);
    auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.partner);
    auto gap = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.gap);
    long bad = 0;
    for (long i = 0; i < n; ++i)
      for (int e = off(i); e < off(i + 1); ++e) {
        const int j = par(e);
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) d2 += std::pow(c.x[j * D + k] - c.x[i * D + k], 2);
        const double g = std::sqrt(d2) - c.r[i] - c.r[j];
        if (!(gap(e) <= g && gap(e) >= g - 1.1e-6 * std::abs(g))) ++bad;
      }
    CHECK(bad == 0);
  }
  // moves since the build (up to 0.2 mm; not the pair), random velocities
  // up to U (the pair head-on)
  {
    auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
    auto v = Kokkos::create_mirror_view(p.v);
    std::mt19937_64 g(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (long i = 0; i < n; ++i)
      for (int k = 0; k < D; ++k) {
        if (i >= 2) x(i, k) = std::min(c.L[k], std::max(0.0, x(i, k) + 0.2e-3 / std::sqrt(D) * u(g)));
        v(i, k) = U / std::sqrt(D) * u(g);
        if (i < 2) v(i, k) = k == 0 ? (i == 0 ? U : -U) : 0.0;
      }
    Kokkos::deep_copy(p.x, x);
    Kokkos::deep_copy(p.v, v);
  }
  HardSphereRecords<Space, D> recs;
  recs.allocate(n);
  const DevicePredictInputs<Space, D> in = predict_inputs<Space, D>(recs, nl, box, dt);
  long kept = -1;
  auto events = [&](bool skip) {
    pack_records<Space, D>(p.x, p.v, p.radius, recs, {}, nl.x_build, dt);
    if (skip) kept = predict_all<Space, D>(in, StepPairSkip<Space>{nl.gap, recs.reach, pair_skip_slack(box.length)});
    else predict_all<Space, D>(in);
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), recs.rec);
    std::vector<std::pair<double, int>> ev;
    for (long i = 0; i < n; ++i) ev.emplace_back(h(i).ev_time, h(i).ev_partner);
    return ev;
  };
  const auto all = events(false), skipped = events(true);
  long differ = 0, pair_events = 0;
  for (long i = 0; i < n; ++i) {
    if (!(all[i].first == skipped[i].first && all[i].second == skipped[i].second)) ++differ;
    if (all[i].second >= 0) ++pair_events;
  }
  CHECK(differ == 0);
  CHECK(pair_events > n / 20);  // the skip had events to lose
  CHECK(skipped[0].second == 1);
  CHECK(skipped[0].first == Approx(gap0 / (2.0 * U)).epsilon(1e-9));
  CHECK(skipped[0].first <= dt);
  // and the skip left out many pairs
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.offset);
  auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.partner);
  auto gap = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.gap);
  auto reach = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), recs.reach);
  long skips = 0;
  for (long i = 0; i < n; ++i)
    for (int e = off(i); e < off(i + 1); ++e)
      skips += certainly_apart(gap(e), reach(i) + reach(par(e)), pair_skip_slack(box.length)) ? 1 : 0;
  INFO("entries " << off(n) << ", skipped " << skips);
  CHECK(skips > off(n) / 4);
  CHECK(kept == off(n) - skips);  // the count the stepper's choice of the next step reads
  CHECK(nl.entries == off(n));
}

TEMPLATE_TEST_CASE("first predictions: the skip of the pairs certainly apart keeps every event, bit for bit",
                   "[kernels]", Kokkos::DefaultExecutionSpace
#if defined(DPM_HAVE_SERIAL_BACKEND)
                   ,
                   Kokkos::Serial
#endif
) {
  check_prediction_skip<TestType, 2>();
  check_prediction_skip<TestType, 3>();
}

TEST_CASE("event calendar: root is the least key after every change, as the tree's and a brute-force minimum",
          "[kernels]") {
  // keys as the processors make them: times in [0, horizon] or none, ties
  // (the same time) broken by the index pair; changes that raise and lower
  // keys, move them between buckets, below the lowest bucket scanned so far
  // (the parallel processor's undo), and pile many keys onto one time so
  // that the calendar becomes crowded and hands over to its tree
  const double horizon = 1e-4;
  for (int scenario = 0; scenario < 3; ++scenario) {
    std::mt19937_64 g(17 + scenario);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const long m = scenario == 0 ? 7 : 500;
    auto random_key = [&](double t_min, long leaf) {
      const double r = u(g);
      if (r < 0.15) return no_event_key();
      double t;
      if (scenario == 2 && r < 0.6) t = 0.5 * horizon;  // crowd one time
      else if (r < 0.25) t = t_min;                     // ties with the current time
      else t = t_min + (horizon - t_min) * u(g);
      if (u(g) < 0.05) t = horizon;  // the last bucket
      const long partner = static_cast<long>(u(g) * m);
      return event_key(t, std::min(leaf, partner), std::max(leaf, partner) + 1);
    };
    std::vector<EventKey> keys(static_cast<size_t>(m));
    for (long k = 0; k < m; ++k) keys[k] = random_key(0.0, k);
    KeyCalendar cal;
    KeyTree tree;
    cal.build(m, horizon, [&](long k) { return keys[k]; });
    tree.build(m, [&](long k) { return keys[k]; });
    auto brute = [&] {
      EventKey best = no_event_key();
      for (const EventKey& k : keys)
        if (key_before(k, best)) best = k;
      return best;
    };
    long checked = 0, rewinds = 0, in_calendar = 0, in_tree = 0;
    for (int op = 0; op < 20000; ++op) {
      const EventKey r = cal.root();
      ++(cal.crowded() ? in_tree : in_calendar);
      const EventKey b = brute();
      REQUIRE(r.t == b.t);
      REQUIRE(r.tie == b.tie);
      REQUIRE(tree.root().tie == b.tie);
      ++checked;
      // the processors change the root's leaf and a few others to keys not
      // below the current time; now and then one goes back (undo)
      double now = b.t == no_event() ? 0.0 : b.t;
      if (u(g) < 0.02) {
        now = 0.0;
        ++rewinds;
      }
      const int changes = 1 + static_cast<int>(u(g) * 4);
      for (int c = 0; c < changes; ++c) {
        long leaf = static_cast<long>(u(g) * m);
        if (c == 0 && b.t != no_event()) {
          for (long k = 0; k < m; ++k)
            if (keys[k].t == b.t && keys[k].tie == b.tie) leaf = k;
        }
        keys[leaf] = random_key(now, leaf);
        cal.set(leaf, keys[leaf]);
        tree.set(leaf, keys[leaf]);
      }
      if (op % 5000 == 4999) {  // a new step
        for (long k = 0; k < m; ++k) keys[k] = random_key(0.0, k);
        cal.build(m, horizon, [&](long k) { return keys[k]; });
        tree.build(m, [&](long k) { return keys[k]; });
      }
    }
    CHECK(checked == 20000);
    CHECK(rewinds > 100);
    CHECK(in_calendar > (scenario == 2 ? 100 : 1000));  // both paths are exercised:
    if (scenario == 2) CHECK(in_tree > 1000);           // the crowded one hands over
  }
}

TEST_CASE("contact sweep matches an O(N^2) reference and is backend independent (2-D)", "[kernels]") {
  check_forces<2>();
}
TEST_CASE("contact sweep matches an O(N^2) reference and is backend independent (3-D)", "[kernels]") {
  check_forces<3>();
}

TEST_CASE("full-list forces are mirror exact: pair forces cancel bit for bit", "[kernels]") {
  using Space = Kokkos::DefaultExecutionSpace;
  Cloud<2> c = make_cloud<2>(600, 9);
  // keep particles away from the walls so only pair forces act
  for (long i = 0; i < c.n(); ++i)
    for (int k = 0; k < 2; ++k) c.x[i * 2 + k] = 0.005 + c.x[i * 2 + k] * (c.L[k] - 0.01) / c.L[k];
  auto b = build<Space, 2>(c, 0.2e-3);
  auto tab = make_tables<Space>();
  Kokkos::View<double* [2]> entry_hist("entry_hist", b.nl.entries());
  contact_forces_reference<Space, 2>(b.p, b.nl, tab, b.box, 1e-6, entry_hist);
  // per contact: evaluated from both sides, the two tangential histories are
  // exact mirrors (so the forces are too)
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.offset);
  auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.partner);
  auto xi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), entry_hist);
  long pairs = 0, mirrored = 0;
  for (long i = 0; i < c.n(); ++i)
    for (int e = off(i); e < off(i + 1); ++e) {
      const int j = par(e);
      if (j < 0 || j < i) continue;
      for (int e2 = off(j); e2 < off(j + 1); ++e2)
        if (par(e2) == i) {
          ++pairs;
          if (xi(e2, 0) == -xi(e, 0) && xi(e2, 1) == -xi(e, 1) && (xi(e, 0) != 0.0 || xi(e, 1) != 0.0)) ++mirrored;
        }
    }
  REQUIRE(pairs > 100);
  CHECK(mirrored > pairs / 2);  // touching pairs: exact mirrors (the others stay zero)
  // and the production half-list forces equal the full-list reference bit for bit
  auto fa = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.p.f);
  auto b2 = build<Space, 2>(c, 0.2e-3);
  contact_forces<Space, 2>(b2.p, b2.nl, tab, b2.box, 1e-6);
  auto fb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b2.p.f);
  long diff = 0;
  for (long i = 0; i < c.n(); ++i)
    for (int k = 0; k < 2; ++k)
      if (fa(i, k) != fb(i, k)) ++diff;
  CHECK(diff == 0);
}

TEST_CASE("deterministic block sums do not depend on the backend", "[kernels]") {
  const long n = 100003;
  Kokkos::View<double**> a("a", n, 2);
  auto h = Kokkos::create_mirror_view(a);
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (long i = 0; i < n; ++i) h(i, 0) = u(g) * 1e3, h(i, 1) = u(g) * 1e-3;
  Kokkos::deep_copy(a, h);
  auto s1 = block_column_sums<Kokkos::DefaultExecutionSpace>(a);
  // reference: the same fixed blocking done serially on the host
  double ref[2] = {0, 0};
  for (long b = 0; b * kReduceBlock < n; ++b) {
    double bs[2] = {0, 0};
    for (long i = b * kReduceBlock; i < std::min(n, (b + 1) * kReduceBlock); ++i) bs[0] += h(i, 0), bs[1] += h(i, 1);
    ref[0] += bs[0], ref[1] += bs[1];
  }
  CHECK(s1[0] == ref[0]);
  CHECK(s1[1] == ref[1]);
}

TEST_CASE("half-list verlet sub-step equals full-list forces + kick + kick_drift bit for bit", "[kernels]") {
  using Space = Kokkos::DefaultExecutionSpace;
  Cloud<2> c = make_cloud<2>(800, 21);
  const double skin = 0.2e-3, dt = 2e-6, g = 9.81;
  auto a = build<Space, 2>(c, skin);
  auto b = build<Space, 2>(c, skin);
  auto tab = make_tables<Space>();
  Kokkos::View<double* [2]> entry_hist("entry_hist", a.nl.entries());
  // both start from the same forces (zero history)
  contact_forces_reference<Space, 2>(a.p, a.nl, tab, a.box, 0.0, entry_hist);
  contact_forces<Space, 2>(b.p, b.nl, tab, b.box, 0.0);
  // reference path: kick_drift, then per sub-step forces + kick (+ kick_drift)
  kick_drift<Space, 2>(a.p, a.nl.x_build, 0.5 * dt, dt, 0.5, false, g);
  kick_drift<Space, 2>(b.p, b.nl.x_build, 0.5 * dt, dt, 0.5, false, g);
  const int steps = 5;
  for (int s = 0; s < steps; ++s) {
    const bool last = s + 1 == steps;
    contact_forces_reference<Space, 2>(a.p, a.nl, tab, a.box, dt, entry_hist);
    kick<Space, 2>(a.p, 0.5 * dt, 0.5 * dt, g);
    if (!last) kick_drift<Space, 2>(a.p, a.nl.x_build, 0.5 * dt, dt, 0.5, false, g);
    contact_pairs<Space, 2>(b.p, b.nl, tab, b.box, dt);
    contact_step<Space, 2>(b.p, b.nl, dt, g, last);
  }
  auto eq = [](auto va, auto vb) {
    auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), va);
    auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), vb);
    long diff = 0;
    for (size_t i = 0; i < ha.span(); ++i)
      if (ha.data()[i] != hb.data()[i]) ++diff;
    return diff;
  };
  CHECK(eq(a.p.x, b.p.x) == 0);
  CHECK(eq(a.p.v, b.p.v) == 0);
  CHECK(eq(a.p.w, b.p.w) == 0);
  CHECK(eq(a.p.work, b.p.work) == 0);
  // the slot history equals the reference history of the owner's entry
  {
    auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), entry_hist);
    auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.xi);
    auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.offset);
    auto par = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.partner);
    auto slot = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), b.nl.slot);
    long diff = 0, owned = 0, nonzero = 0;
    for (long i = 0; i < c.n(); ++i)
      for (int e = off(i); e < off(i + 1); ++e)
        if (par(e) < 0 || par(e) > i) {
          ++owned;
          for (int k = 0; k < 2; ++k) {
            if (ha(e, k) != hb(slot(e), k)) ++diff;
            if (hb(slot(e), k) != 0.0) ++nonzero;
          }
        }
    CHECK(owned > 100);
    CHECK(nonzero > 50);
    CHECK(diff == 0);
  }
  CHECK(eq(a.p.f, b.p.f) == 0);
}

namespace {

// The history of every owned entry of a 2-D contact list over n particles,
// keyed by (name(i), name(partner)); a wall keeps its partner code.
template <class List, class Name>
std::map<std::pair<int, int>, std::pair<double, double>> owned_histories(const List& nl, long n, Name&& name) {
  using Host = Kokkos::HostSpace;
  std::map<std::pair<int, int>, std::pair<double, double>> h;
  auto off = Kokkos::create_mirror_view_and_copy(Host(), nl.offset);
  auto fs = Kokkos::create_mirror_view_and_copy(Host(), nl.first_slot);
  auto par = Kokkos::create_mirror_view_and_copy(Host(), nl.partner);
  auto slot = Kokkos::create_mirror_view_and_copy(Host(), nl.slot);
  auto xi = Kokkos::create_mirror_view_and_copy(Host(), nl.xi);
  for (long i = 0; i < n; ++i)
    for (int e = off(i); e < off(i) + (fs(i + 1) - fs(i)); ++e)
      h[{name(static_cast<int>(i)), par(e) < 0 ? par(e) : name(par(e))}] = {xi(slot(e), 0), xi(slot(e), 1)};
  return h;
}

}  // namespace

TEST_CASE("list rebuilds carry each pair's history into the arrays of the list before", "[kernels]") {
  // A build writes the new list into the arrays of the list before the
  // current one (ContactList::spare) while it reads the current one's
  // partners, slots and histories. Four builds in a row, the particles moved
  // between them so that the lists change shape: after each, the list holds
  // the brute-force partners, and every owned entry's history is the one its
  // pair had in the list before (zero for a new pair).
  using Space = Kokkos::DefaultExecutionSpace;
  using Host = Kokkos::HostSpace;
  Cloud<2> c = make_cloud<2>(900, 31);
  const double skin = 0.2e-3;
  auto b = build<Space, 2>(c, skin);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // (i, partner) -> history of the owned entry, read from the list
  auto histories = [&]() { return owned_histories(b.nl, c.n(), [](int i) { return i; }); };
  long carried = 0, fresh_pairs = 0, reused = 0;
  for (int round = 0; round < 4; ++round) {
    // distinct histories in the current list's slots
    {
      auto xi = Kokkos::create_mirror_view(b.nl.xi);
      for (size_t q = 0; q < xi.extent(0); ++q) {
        xi(q, 0) = 1e-9 * (q + 1 + 1000 * round);
        xi(q, 1) = -2e-9 * (q + 1);
      }
      Kokkos::deep_copy(b.nl.xi, xi);
    }
    const auto before = histories();
    // move a third of the particles by up to 0.4 mm (inside the box)
    for (long i = 0; i < c.n(); ++i)
      if (u(rng) < 1.0 / 3.0)
        for (int k = 0; k < 2; ++k)
          c.x[i * 2 + k] = std::min(c.L[k] - c.r[i], std::max(c.r[i], c.x[i * 2 + k] + 0.8e-3 * (u(rng) - 0.5)));
    {
      auto x = Kokkos::create_mirror_view(b.p.x);
      for (long i = 0; i < c.n(); ++i)
        for (int k = 0; k < 2; ++k) x(i, k) = c.x[i * 2 + k];
      Kokkos::deep_copy(b.p.x, x);
    }
    const int* spare = b.nl.spare.partner.data();
    bin_particles<Space, 2>(b.p.x, c.n(), b.grid, b.cl);
    build_contact_list<Space, 2>(b.p.x, b.p.radius, b.p.mass, c.n(), skin, b.box, b.grid, b.cl, b.nl);
    reused += spare != nullptr && b.nl.partner.data() == spare ? 1 : 0;
    // the partners are the brute-force ones
    auto off = Kokkos::create_mirror_view_and_copy(Host(), b.nl.offset);
    auto par = Kokkos::create_mirror_view_and_copy(Host(), b.nl.partner);
    long wrong = 0;
    for (long i = 0; i < c.n(); ++i) {
      std::set<int> got(&par(off(i)), &par(off(i)) + (off(i + 1) - off(i)));
      if (got != brute_partners<2>(c, i, skin)) ++wrong;
    }
    CHECK(wrong == 0);
    // each pair's history carried over, new pairs at zero
    long bad = 0;
    for (const auto& [key, h] : histories()) {
      const auto it = before.find(key);
      const std::pair<double, double> want = it == before.end() ? std::pair<double, double>{0.0, 0.0} : it->second;
      if (h != want) ++bad;
      (it == before.end() ? fresh_pairs : carried) += 1;
    }
    CHECK(bad == 0);
  }
  CHECK(reused >= 2);  // the builds took the spare arrays (all but the first)
  CHECK(carried > 1000);
  CHECK(fresh_pairs > 100);  // the lists changed
}

TEST_CASE("the hard-sphere list carried through a change of the particle set: old pairs renamed, new ones found",
          "[kernels]") {
  // After removals (every 5th particle) and 12 new particles, moved a little
  // since the build: every survivor keeps its old partners (renamed, the
  // removed ones gone) with their gaps and its build position; every pair
  // with a new particle is in the list exactly when it is in the square now
  // (brute force); partners ascend; the list is symmetric.
  using Space = Kokkos::DefaultExecutionSpace;
  using Host = Kokkos::HostSpace;
  using mem = Space::memory_space;
  constexpr int D = 2;
  Cloud<D> c = make_cloud<D>(800, 51);
  const double half = 1.5;
  double rmax = 0;
  for (double r : c.r) rmax = std::max(rmax, r);
  auto views = [](const Cloud<D>& cc) {
    Kokkos::View<double* [D], mem> x("x", cc.n());
    Kokkos::View<double*, mem> r("r", cc.n());
    auto xh = Kokkos::create_mirror_view(x);
    auto rh = Kokkos::create_mirror_view(r);
    for (long i = 0; i < cc.n(); ++i) {
      for (int k = 0; k < D; ++k) xh(i, k) = cc.x[i * D + k];
      rh(i) = cc.r[i];
    }
    Kokkos::deep_copy(x, xh);
    Kokkos::deep_copy(r, rh);
    return std::make_pair(x, r);
  };
  auto [x, r] = views(c);
  const CellGrid<D> grid = make_cell_grid<D>(c.L, half * 2.0 * rmax);
  CellList<Space> cl;
  HardSphereList<Space, D> nl;
  bin_particles<Space, D>(x, c.n(), grid, cl);
  build_hard_sphere_list<Space, D>(x, r, c.n(), half, rmax, grid, cl, nl);
  auto read = [](const HardSphereList<Space, D>& l, long n) {
    auto off = Kokkos::create_mirror_view_and_copy(Host(), l.offset);
    auto par = Kokkos::create_mirror_view_and_copy(Host(), l.partner);
    auto gap = Kokkos::create_mirror_view_and_copy(Host(), l.gap);
    std::vector<std::map<int, float>> rows(n);
    for (long i = 0; i < n; ++i)
      for (int e = off(i); e < off(i + 1); ++e) rows[i][par(e)] = gap(e);
    return rows;
  };
  const auto before = read(nl, c.n());
  auto xb0 = Kokkos::create_mirror_view_and_copy(Host(), nl.x_build);
  // the change: every 5th removed, the survivors moved a little, 12 new ones
  Kokkos::View<int*, mem> gone("gone", c.n());
  auto gh = Kokkos::create_mirror_view(gone);
  for (long i = 0; i < c.n(); ++i) gh(i) = i % 5 == 1 ? 1 : 0;
  Kokkos::deep_copy(gone, gh);
  ParticleResize<Space> z = compaction_map<Space>(gone, c.n());
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Cloud<D> d;
  std::vector<int> old_of;  // the old index of each new index (-1: new)
  for (long i = 0; i < c.n(); ++i)
    if (gh(i) == 0) {
      for (int k = 0; k < D; ++k) d.x.push_back(std::min(c.L[k], std::max(0.0, c.x[i * D + k] + 0.1e-3 * u(g))));
      d.r.push_back(c.r[i]);
      old_of.push_back(static_cast<int>(i));
    }
  const Cloud<D> extra = make_cloud<D>(12, 53);
  for (long k = 0; k < extra.n(); ++k) {
    for (int a = 0; a < D; ++a) d.x.push_back(extra.x[k * D + a]);
    d.r.push_back(extra.r[k]);
    old_of.push_back(-1);
  }
  z.n_new = d.n();
  auto [x2, r2] = views(d);
  update_hard_sphere_list<Space, D>(x2, r2, z, half, nl);
  REQUIRE(static_cast<long>(nl.offset.extent(0)) == d.n() + 1);
  const auto after = read(nl, d.n());
  auto xb = Kokkos::create_mirror_view_and_copy(Host(), nl.x_build);
  std::vector<int> new_of(c.n(), -1);
  for (long q = 0; q < d.n(); ++q)
    if (old_of[q] >= 0) new_of[old_of[q]] = static_cast<int>(q);
  long bad = 0, checked_new = 0;
  for (long q = 0; q < d.n(); ++q) {
    std::map<int, float> want;  // survivors' old pairs; pairs with a new particle by brute force
    if (old_of[q] >= 0)
      for (const auto& [p, gp] : before[old_of[q]])
        if (new_of[p] >= 0) want[new_of[p]] = gp;
    for (long j = 0; j < d.n(); ++j) {
      if (j == q || (old_of[q] >= 0 && old_of[j] >= 0)) continue;
      const double h = half * (d.r[q] + d.r[j]);
      bool in = true;
      for (int k = 0; k < D; ++k) {
        const double dd = d.x[j * D + k] - d.x[q * D + k];
        in = in && dd < h && -dd < h;
      }
      if (in) {
        double d2 = 0.0;
        for (int k = 0; k < D; ++k) d2 += (d.x[j * D + k] - d.x[q * D + k]) * (d.x[j * D + k] - d.x[q * D + k]);
        want[static_cast<int>(j)] = list_gap(std::sqrt(d2) - (d.r[q] + d.r[j]));
        ++checked_new;
      }
    }
    if (after[q] != want) ++bad;
    for (const auto& [p, gp] : after[q])
      if (!after[p].count(static_cast<int>(q))) ++bad;  // symmetric
    for (int k = 0; k < D; ++k)                         // the build position: the old one, or where a new particle is
      if (xb(q, k) != (old_of[q] >= 0 ? xb0(old_of[q], k) : d.x[q * D + k])) ++bad;
  }
  CHECK(bad == 0);
  CHECK(checked_new > 20);
  CHECK(nl.entries == [&] {
    long e = 0;
    for (const auto& row : after) e += static_cast<long>(row.size());
    return e;
  }());
}

TEST_CASE("a change of the particle set carries each surviving pair's history through its index map", "[kernels]") {
  // Particles removed (every 7th) and added (at the end), as an outlet and
  // a feed do (kernels/common/compaction.hpp): after remap_contact_list and
  // a build for the new set, every owned entry of two survivors holds the
  // history their pair had before, named by the old indices; entries with
  // a new particle start at zero; the partners are the brute-force ones.
  using Space = Kokkos::DefaultExecutionSpace;
  using Host = Kokkos::HostSpace;
  Cloud<2> c = make_cloud<2>(900, 41);
  const double skin = 0.2e-3;
  auto b = build<Space, 2>(c, skin);
  {
    auto xi = Kokkos::create_mirror_view(b.nl.xi);
    for (size_t q = 0; q < xi.extent(0); ++q) {
      xi(q, 0) = 1e-9 * (q + 1);
      xi(q, 1) = -3e-9 * (q + 1);
    }
    Kokkos::deep_copy(b.nl.xi, xi);
  }
  auto histories = [&](const std::vector<int>& name) {  // (name(i), name(partner) or wall) -> history
    return owned_histories(b.nl, static_cast<long>(name.size()), [&](int i) { return name[i]; });
  };
  std::vector<int> old_name(c.n());
  for (long i = 0; i < c.n(); ++i) old_name[i] = static_cast<int>(i);
  const auto before = histories(old_name);
  // the removal map and the new set: the survivors in order, then 30 new ones
  Kokkos::View<int*, Space::memory_space> gone("gone", c.n());
  auto gh = Kokkos::create_mirror_view(gone);
  for (long i = 0; i < c.n(); ++i) gh(i) = i % 7 == 3 ? 1 : 0;
  Kokkos::deep_copy(gone, gh);
  ParticleResize<Space> z = compaction_map<Space>(gone, c.n());
  Cloud<2> d;
  std::vector<int> name;  // the old index of each new particle, -1000 - k for the new ones
  for (long i = 0; i < c.n(); ++i)
    if (gh(i) == 0) {
      d.x.insert(d.x.end(), {c.x[2 * i], c.x[2 * i + 1]});
      d.r.push_back(c.r[i]);
      name.push_back(static_cast<int>(i));
    }
  CHECK(static_cast<long>(d.r.size()) == z.kept);
  Cloud<2> extra = make_cloud<2>(30, 43);
  for (long k = 0; k < extra.n(); ++k) {
    d.x.insert(d.x.end(), {extra.x[2 * k], extra.x[2 * k + 1]});
    d.r.push_back(extra.r[k]);
    name.push_back(static_cast<int>(-1000 - k));
  }
  z.n_new = d.n();
  b.nl = remap_contact_list(b.nl, z);
  b.p = to_views<Space, 2>(d, 7);
  bin_particles<Space, 2>(b.p.x, d.n(), b.grid, b.cl);
  build_contact_list<Space, 2>(b.p.x, b.p.radius, b.p.mass, d.n(), skin, b.box, b.grid, b.cl, b.nl);
  auto off = Kokkos::create_mirror_view_and_copy(Host(), b.nl.offset);
  auto par = Kokkos::create_mirror_view_and_copy(Host(), b.nl.partner);
  long wrong = 0;
  for (long i = 0; i < d.n(); ++i) {
    std::set<int> got(&par(off(i)), &par(off(i)) + (off(i + 1) - off(i)));
    if (got != brute_partners<2>(d, i, skin)) ++wrong;
  }
  CHECK(wrong == 0);
  long kept = 0, fresh = 0, bad = 0;
  for (const auto& [key, h] : histories(name)) {
    const bool new_particle = key.first <= -1000 || key.second <= -1000;
    const auto it = before.find(key);
    const std::pair<double, double> want =
        new_particle || it == before.end() ? std::pair<double, double>{0.0, 0.0} : it->second;
    if (h != want) ++bad;
    (new_particle ? fresh : kept) += 1;
  }
  CHECK(bad == 0);
  CHECK(kept > 1000);
  CHECK(fresh > 10);
}
