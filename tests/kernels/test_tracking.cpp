// The tracking statistic's kernel (kernels/statistics/tracking.hpp; the PEPT
// analysis of thesis ch. 8 §4) and the tracer gather
// (kernels/statistics/tracers.hpp), on the Serial and the default (OpenMP)
// execution space: particles on a circle at constant speed against the
// occupancy and mean velocity of the continuous circle in each cell,
// computed from the angles where the circle crosses the grid lines;
// random particles in 2-D and 3-D, some outside the region and some faster
// than the histogram's range, with a subset of ids, against a brute-force
// binning; the tracers' rows against the particles that carry their ids.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "kernels/statistics/tracers.hpp"
#include "kernels/statistics/tracking.hpp"

using namespace dpm;

namespace {

StatisticsGrid grid_of(double x0, double x1, double y0, double y1, int nx, int ny) {
  StatisticsGrid g;
  g.x0 = x0;
  g.x1 = x1;
  g.y0 = y0;
  g.y1 = y1;
  g.nx = nx;
  g.ny = ny;
  g.inv_dx = nx / (x1 - x0);
  g.inv_dy = ny / (y1 - y0);
  return g;
}

// The continuous circle (centre cx, cy, radius R, speed V) on the grid of
// nx x ny unit cells over [0, nx] x [0, ny]: per cell the share of the
// circumference inside it and the mean of the velocity V (-sin t, cos t)
// over those arcs, from the angles where the circle crosses the lines
// x = i and y = j (each arc between two crossings lies in one cell: its
// midpoint's).
struct ArcMaps {
  std::vector<double> share, vx, vy;
};
ArcMaps circle_maps(double cx, double cy, double R, double V, int nx, int ny) {
  std::vector<double> cut = {0.0, 2.0 * kPi};
  auto add = [&](double c) {  // angles t in [0, 2 pi) with cos t = c (or, shifted, sin t = c)
    if (std::fabs(c) <= 1.0) {
      const double a = std::acos(c);
      cut.push_back(a);
      cut.push_back(2.0 * kPi - a);
    }
  };
  for (int i = 0; i <= nx; ++i) add((i - cx) / R);
  for (int j = 0; j <= ny; ++j) {
    const double s = (j - cy) / R;
    if (std::fabs(s) <= 1.0) {
      const double a = std::asin(s);
      cut.push_back(a < 0 ? a + 2.0 * kPi : a);
      cut.push_back(kPi - a);
    }
  }
  std::sort(cut.begin(), cut.end());
  ArcMaps m{std::vector<double>(nx * ny, 0.0), std::vector<double>(nx * ny, 0.0), std::vector<double>(nx * ny, 0.0)};
  for (size_t k = 0; k + 1 < cut.size(); ++k) {
    const double a = cut[k], b = cut[k + 1];
    if (b - a <= 0.0) continue;
    const double t = 0.5 * (a + b);
    const int i = static_cast<int>(std::floor(cx + R * std::cos(t))),
              j = static_cast<int>(std::floor(cy + R * std::sin(t)));
    REQUIRE((i >= 0 && i < nx && j >= 0 && j < ny));  // the circle lies inside the grid
    const int c = j * nx + i;
    m.share[c] += (b - a) / (2.0 * kPi);
    m.vx[c] += V * (std::cos(b) - std::cos(a)) / (2.0 * kPi);  // integral of -V sin t dt over the arc / 2 pi
    m.vy[c] += V * (std::sin(b) - std::sin(a)) / (2.0 * kPi);
  }
  for (int c = 0; c < nx * ny; ++c)
    if (m.share[c] > 0) {
      m.vx[c] /= m.share[c];
      m.vy[c] /= m.share[c];
    }
  return m;
}

template <class Space, int D>
Kokkos::View<double**, Kokkos::LayoutRight, typename Space::memory_space> sums_view(int cells, int bins) {
  return Kokkos::View<double**, Kokkos::LayoutRight, typename Space::memory_space>("sums", cells,
                                                                                   tracking_quantities(bins));
}

}  // namespace

TEMPLATE_TEST_CASE("tracking a particle on a circle gives the occupancy and velocity of the circle in each cell",
                   "[kernels][statistics]", Kokkos::DefaultExecutionSpace, Kokkos::Serial) {
  using Space = TestType;
  // 2,000 particles spaced evenly on the circle, 50 samples that each move
  // them on by 1/50 of their spacing: 100,000 points evenly spaced in angle,
  // t_k = 2 pi (k + 1/2) / 100000, at the speed V along the circle
  const double cx = 1.9, cy = 2.2, R = 1.3, V = 0.37;
  const int nx = 4, ny = 4, bins = 10, P = 2000, S = 50;
  const long M = static_cast<long>(P) * S;
  ParticleViews<Space, 2> p;
  p.allocate(P);
  auto x = Kokkos::create_mirror_view(p.x);
  auto v = Kokkos::create_mirror_view(p.v);
  auto id = Kokkos::create_mirror_view(p.id);
  for (int i = 0; i < P; ++i) id(i) = i;
  Kokkos::deep_copy(p.id, id);
  const StatisticsGrid grid = grid_of(0.0, nx, 0.0, ny, nx, ny);
  auto sums = sums_view<Space, 2>(nx * ny, bins);
  CellList<Space> cl;
  const auto all = device_ids<Space>({}, "ids");
  for (int s = 0; s < S; ++s) {
    for (int i = 0; i < P; ++i) {
      const double t = 2.0 * kPi * (static_cast<double>(i) * S + s + 0.5) / M;
      x(i, 0) = cx + R * std::cos(t);
      x(i, 1) = cy + R * std::sin(t);
      v(i, 0) = -V * std::sin(t);
      v(i, 1) = V * std::cos(t);
    }
    Kokkos::deep_copy(p.x, x);
    Kokkos::deep_copy(p.v, v);
    tracking_sample<Space, 2>(p, grid, bins, 1.0, all, cl, sums);
  }
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sums);
  const ArcMaps want = circle_maps(cx, cy, R, V, nx, ny);
  double total = 0.0;
  int crossed = 0;
  for (int c = 0; c < nx * ny; ++c) {
    const double n = h(c, 0);
    total += n;
    INFO("cell " << c << ": " << n << " samples, the arc's share " << want.share[c]);
    // a cell's samples are its arc's share of the 100,000 points, to one point at each end
    CHECK(std::fabs(n / M - want.share[c]) <= 2.0 / M);
    if (want.share[c] < 1e-3) continue;
    ++crossed;
    // the samples' mean velocity is the arc's to the spacing of the points
    // (an arc of 1/1000 of the circle holds 100 of them)
    CHECK(h(c, 1) / n == Approx(want.vx[c]).margin(2e-3 * V));
    CHECK(h(c, 2) / n == Approx(want.vy[c]).margin(2e-3 * V));
    CHECK(h(c, 3) / n == Approx(V).epsilon(1e-12));  // the speed is V everywhere
    CHECK(h(c, 4) / n == Approx(V * V).epsilon(1e-12));
    // every sample's speed in the bin of 0.37 m/s over [0, 1]: bin 3
    for (int b = 0; b <= bins; ++b) CHECK(h(c, 5 + b) == (b == 3 ? n : 0.0));
  }
  CHECK(crossed >= 8);  // the circle crosses most of the 16 cells
  CHECK(total == static_cast<double>(M));
}

TEMPLATE_TEST_CASE("tracking sums over a subset of ids equal a brute-force binning (2-D and 3-D)",
                   "[kernels][statistics]", Kokkos::DefaultExecutionSpace, Kokkos::Serial) {
  using Space = TestType;
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto run = [&](auto dim) {
    constexpr int D = decltype(dim)::value;
    const long N = 3000;
    const int nx = 5, ny = 7, bins = 8;
    const double speed_max = 0.8;
    // the region inside a box of 0.1 x 0.14 (x 0.05): particles outside it are not counted
    const StatisticsGrid grid = grid_of(0.01, 0.09, 0.0, 0.12, nx, ny);
    ParticleViews<Space, D> p;
    p.allocate(N);
    auto x = Kokkos::create_mirror_view(p.x);
    auto v = Kokkos::create_mirror_view(p.v);
    auto id = Kokkos::create_mirror_view(p.id);
    std::vector<long> ids;
    for (long i = 0; i < N; ++i) {
      id(i) = static_cast<int>(N - 1 - i + 100);  // ids in another order than the indices
      if (i % 3 == 0) ids.push_back(id(i));
    }
    std::sort(ids.begin(), ids.end());
    Kokkos::deep_copy(p.id, id);
    const auto idv = device_ids<Space>(ids, "ids");
    auto sums = sums_view<Space, D>(nx * ny, bins);
    CellList<Space> cl;
    std::vector<double> want(static_cast<size_t>(nx * ny) * tracking_quantities(bins), 0.0);
    const int Q = tracking_quantities(bins);
    for (int s = 0; s < 4; ++s) {
      for (long i = 0; i < N; ++i) {
        x(i, 0) = 0.1 * u(g);
        x(i, 1) = 0.14 * u(g);
        if (D == 3) x(i, D - 1) = 0.05 * u(g);
        for (int d = 0; d < D; ++d) v(i, d) = 1.6 * (u(g) - 0.5);
      }
      x(0, 0) = 0.09;  // on the region's upper edges: the last cell
      x(0, 1) = 0.12;
      Kokkos::deep_copy(p.x, x);
      Kokkos::deep_copy(p.v, v);
      tracking_sample<Space, D>(p, grid, bins, speed_max, idv, cl, sums);
      for (long i = 0; i < N; ++i) {
        if (i % 3 != 0) continue;
        if (!(x(i, 0) >= 0.01 && x(i, 0) <= 0.09 && x(i, 1) >= 0.0 && x(i, 1) <= 0.12)) continue;
        const int ci = std::min(nx - 1, static_cast<int>((x(i, 0) - 0.01) * (nx / (0.09 - 0.01))));
        const int cj = std::min(ny - 1, static_cast<int>(x(i, 1) * (ny / 0.12)));
        double v2 = 0.0;
        for (int d = 0; d < D; ++d) v2 += v(i, d) * v(i, d);
        const double sp = std::sqrt(v2);
        double* q = &want[static_cast<size_t>(cj * nx + ci) * Q];
        q[0] += 1.0;
        q[1] += v(i, 0);
        q[2] += v(i, 1);
        q[3] += sp;
        q[4] += v2;
        q[5 + std::min(bins, static_cast<int>(sp / speed_max * bins))] += 1.0;
      }
    }
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sums);
    long bad = 0;
    double above = 0.0, counted = 0.0;
    for (int c = 0; c < nx * ny; ++c)
      for (int q = 0; q < Q; ++q) {
        const double a = h(c, q), b = want[static_cast<size_t>(c) * Q + q];
        bad += !(std::fabs(a - b) <= 1e-12 * std::max(1.0, std::fabs(b)));
        if (q == 0) counted += a;
        if (q == Q - 1) above += a;
      }
    INFO(D << "-D");
    CHECK(bad == 0);
    CHECK(counted > 1500);    // most of the tracked thousand, four times
    CHECK(counted < 4000.0);  // and not the particles outside the region or the ids
    CHECK(above > 50);        // some faster than speed_max, counted apart
  };
  run(std::integral_constant<int, 2>{});
  run(std::integral_constant<int, 3>{});
}

TEMPLATE_TEST_CASE("the tracer gather returns the rows of the particles that carry the ids", "[kernels][statistics]",
                   Kokkos::DefaultExecutionSpace, Kokkos::Serial) {
  using Space = TestType;
  const long N = 500;
  ParticleViews<Space, 3> p;
  p.allocate(N);
  auto x = Kokkos::create_mirror_view(p.x);
  auto v = Kokkos::create_mirror_view(p.v);
  auto id = Kokkos::create_mirror_view(p.id);
  for (long i = 0; i < N; ++i) {
    id(i) = static_cast<int>((i * 7919) % N);  // a permutation of 0 .. N - 1
    for (int d = 0; d < 3; ++d) {
      x(i, d) = 0.001 * i + d;
      v(i, d) = -0.5 * i + 10.0 * d;
    }
  }
  Kokkos::deep_copy(p.x, x);
  Kokkos::deep_copy(p.v, v);
  Kokkos::deep_copy(p.id, id);
  const std::vector<long> ids = {3, 250, 499, 600};  // 600: no particle carries it
  TracerGather<Space, 3> gather(ids);
  const std::vector<double> rows = gather(p);
  REQUIRE(rows.size() == ids.size() * 6);
  for (size_t k = 0; k < ids.size(); ++k) {
    long at = -1;
    for (long i = 0; i < N; ++i)
      if (id(i) == ids[k]) at = i;
    INFO("id " << ids[k]);
    for (int d = 0; d < 3; ++d) {
      if (at < 0) {
        CHECK(std::isnan(rows[k * 6 + d]));
        CHECK(std::isnan(rows[k * 6 + 3 + d]));
      } else {
        CHECK(rows[k * 6 + d] == x(at, d));
        CHECK(rows[k * 6 + 3 + d] == v(at, d));
      }
    }
  }
}
