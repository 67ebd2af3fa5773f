// Bubble diagnostic (core/gas/bubbles.hpp; [[probes]] kind = "bubble"): the
// equivalent diameter sqrt(4 A / pi) of the 4-connected region of gas cells
// above a void-fraction threshold that holds the probe's cell, on void
// fraction fields set by hand (a disc of known cells on a grid with dx != dy,
// two disconnected regions, a diagonal-only contact, cells exactly at the
// threshold, a seed below it); the split of a field into the freeboard (what
// reaches the top row) and the bubbles in the bed (hand-built regions, and a
// random field against the test's own search); the scene keys and their
// validation, with at = "largest" (the largest bubble in the bed, no
// position); and the series column d_<name> and the summary's report_times
// through the dpm binary, against the test's own connected-region search on
// the void fraction stored in the output, and (at = "largest") against the
// known size and centre of a void left between lattice blocks of particles.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/gas/bubbles.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/scene/scene.hpp"
#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed box (no-slip walls all round) of nx x ny cells over W x H.
GasSpec closed_box(int nx, int ny) {
  GasSpec s;
  s.enabled = true;
  s.nx = nx;
  s.ny = ny;
  return s;
}

// eps = `inside` where mark(i, j), `outside` elsewhere, then initialize()
template <class Mark>
void set_field(GasSolver& g, Mark mark, double inside, double outside) {
  for (int j = 1; j <= g.ny(); ++j)
    for (int i = 1; i <= g.nx(); ++i) g.void_fraction(i, j) = mark(i, j) ? inside : outside;
  g.initialize();
}

double centre_x(const GasSolver& g, int i) { return (i - 0.5) * g.dx(); }
double centre_y(const GasSolver& g, int j) { return (j - 0.5) * g.dy(); }
double diameter_of_cells(long n, double dx, double dy) { return std::sqrt(4.0 * n * dx * dy / kPi); }

// The test's own region search: label the seed, then sweep the grid until
// no above-threshold cell with a labelled face neighbour is left unlabelled
// (eps[j * nx + i], i, j from 0). Returns the membership of every cell (all
// 0 when the seed is not above the threshold).
std::vector<int> region_of(const std::vector<double>& eps, int nx, int ny, int i0, int j0, double threshold) {
  std::vector<int> in(eps.size(), 0);
  if (!(eps[static_cast<size_t>(j0) * nx + i0] > threshold)) return in;
  in[static_cast<size_t>(j0) * nx + i0] = 1;
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const size_t c = static_cast<size_t>(j) * nx + i;
        if (in[c] || !(eps[c] > threshold)) continue;
        const bool touches =
            (i > 0 && in[c - 1]) || (i + 1 < nx && in[c + 1]) || (j > 0 && in[c - nx]) || (j + 1 < ny && in[c + nx]);
        if (touches) {
          in[c] = 1;
          changed = true;
        }
      }
  }
  return in;
}

// The number of cells of the region that holds the seed.
long region_cells(const std::vector<double>& eps, int nx, int ny, int i0, int j0, double threshold) {
  long n = 0;
  for (int v : region_of(eps, nx, ny, i0, j0, threshold)) n += v;
  return n;
}

}  // namespace

TEST_CASE("bubble diameter of a disc of cells equals sqrt(4 A / pi) of its cells", "[bubble]") {
  // 40 x 30 cells of 1 x 1.5 mm; the cells whose centres lie within 8.3 mm
  // of an off-centre point are the bubble
  const int nx = 40, ny = 30;
  const double W = 0.04, H = 0.045;
  GasSolver g(closed_box(nx, ny), W, H, 1e-4, 9.81, false);
  const double cx = 0.0201, cy = 0.0217, R = 8.3e-3;
  long n = 0;
  auto in_disc = [&](int i, int j) { return std::hypot(centre_x(g, i) - cx, centre_y(g, j) - cy) < R; };
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) n += in_disc(i, j);
  set_field(g, in_disc, 0.93, 0.42);
  REQUIRE(n > 100);
  const double d = bubble_equivalent_diameter(g, cx, cy, 0.8);
  CHECK(d == Approx(diameter_of_cells(n, 1e-3, 1.5e-3)).epsilon(1e-12));
  // the cells of a disc of radius R have about its area: d about 2 R
  CHECK(d == Approx(2.0 * R).epsilon(0.03));
  // any seed inside gives the same region; the threshold is a strict bound
  CHECK(bubble_equivalent_diameter(g, cx + 5e-3, cy - 5e-3, 0.8) == Approx(d).epsilon(1e-12));
  CHECK(bubble_equivalent_diameter(g, cx, cy, 0.93) == 0.0);
  CHECK(bubble_equivalent_diameter(g, cx, cy, 0.4) == Approx(diameter_of_cells(nx * ny, 1e-3, 1.5e-3)));
  // the probe reads the same through probe_value
  ProbeSpec pr;
  pr.kind = ProbeKind::Bubble;
  pr.x = cx;
  pr.y = cy;
  pr.threshold = 0.8;
  CHECK(probe_value(g, pr) == d);
}

TEST_CASE("bubble diameter: only the region that holds the seed counts", "[bubble]") {
  const int nx = 30, ny = 20;
  const double W = 0.03, H = 0.02;  // 1 mm cells
  GasSolver g(closed_box(nx, ny), W, H, 1e-4, 9.81, false);
  // A: a block of 5 x 4 cells (i = 3..7, j = 4..7); B: an L in the corner at
  // the bottom-right walls, 6 x 3 cells (25..30 x 1..3) plus 2 x 3 above
  // (29..30 x 4..6); C: a block of 11 x 4 cells (8..18 x 8..11) that meets A
  // only at a corner, between cells (7, 7) and (8, 8)
  auto in_a = [](int i, int j) { return i >= 3 && i <= 7 && j >= 4 && j <= 7; };
  auto in_b = [](int i, int j) { return (i >= 25 && i <= 30 && j >= 1 && j <= 3) || (i >= 29 && j >= 4 && j <= 6); };
  auto in_c = [](int i, int j) { return i >= 8 && i <= 18 && j >= 8 && j <= 11; };
  set_field(
      g, [&](int i, int j) { return in_a(i, j) || in_b(i, j) || in_c(i, j); }, 0.85, 0.5);
  const double dx = g.dx(), dy = g.dy();
  auto at = [&](int i, int j) { return bubble_equivalent_diameter(g, centre_x(g, i), centre_y(g, j), 0.8); };
  CHECK(at(5, 5) == Approx(diameter_of_cells(5 * 4, dx, dy)).epsilon(1e-12));
  CHECK(at(30, 1) == Approx(diameter_of_cells(6 * 3 + 2 * 3, dx, dy)).epsilon(1e-12));
  CHECK(at(8, 8) == Approx(diameter_of_cells(11 * 4, dx, dy)).epsilon(1e-12));  // C meets A at a corner only
  // a seed in a low cell next to a bubble: no bubble
  CHECK(at(2, 5) == 0.0);
  CHECK(at(20, 10) == 0.0);
  // points on the box edge and corner belong to the cells at the wall
  CHECK(bubble_equivalent_diameter(g, W, 0.0, 0.8) == at(30, 1));
  CHECK(bubble_equivalent_diameter(g, 0.0, H, 0.8) == 0.0);
}

TEST_CASE("bubble diameter: cells that meet only at corners are not connected", "[bubble]") {
  const int nx = 12, ny = 12;
  GasSolver g(closed_box(nx, ny), 0.06, 0.06, 1e-4, 9.81, false);  // 5 mm cells
  // a diagonal staircase of 10 cells, (1, 1), (2, 2), ... (10, 10)
  set_field(
      g, [](int i, int j) { return i == j && i <= 10; }, 0.99, 0.45);
  const double one = diameter_of_cells(1, g.dx(), g.dy());
  for (int k = 1; k <= 10; ++k) {
    INFO("cell " << k);
    CHECK(bubble_equivalent_diameter(g, centre_x(g, k), centre_y(g, k), 0.8) == Approx(one).epsilon(1e-12));
  }
  // joined by a face: (2, 1) added, the first two steps and it are one region of 3
  g.void_fraction(2, 1) = 0.99;
  g.initialize();
  CHECK(bubble_equivalent_diameter(g, centre_x(g, 1), centre_y(g, 1), 0.8) ==
        Approx(diameter_of_cells(3, g.dx(), g.dy())).epsilon(1e-12));
  // a cell exactly at the threshold is not above it: it does not join
  g.void_fraction(3, 2) = 0.8;
  g.initialize();
  CHECK(bubble_equivalent_diameter(g, centre_x(g, 1), centre_y(g, 1), 0.8) ==
        Approx(diameter_of_cells(3, g.dx(), g.dy())).epsilon(1e-12));
  CHECK(bubble_equivalent_diameter(g, centre_x(g, 3), centre_y(g, 2), 0.8) == 0.0);
}

TEST_CASE("bubbles in the bed: the freeboard is what reaches the top row, every other region is a bubble", "[bubble]") {
  // 30 x 24 cells of 1 x 1.5 mm. Freeboard: the top four rows (j = 21..24)
  // with a dent of 3 x 2 cells (i = 5..7, j = 19..20), and a region of 4 x 7
  // cells (24..27 x 10..16) that has broken through to it along a channel of
  // one column (i = 25, j = 17..20). Bubbles: A, a block of 6 x 5 cells
  // (12..17 x 8..12) in the bed; B, 3 x 2 cells on the distributor (14..16 x
  // 1..2, like a bubble forming at an orifice); C, 2 x 4 cells at the left
  // wall (1..2 x 10..13); single cells F at the right wall (30, 5) and E at
  // (8, 18), which meets the dent only at a corner.
  const int nx = 30, ny = 24;
  GasSolver g(closed_box(nx, ny), 0.03, 0.036, 1e-4, 9.81, false);
  auto box = [](int i, int j, int i0, int i1, int j0, int j1) { return i >= i0 && i <= i1 && j >= j0 && j <= j1; };
  auto freeboard = [&](int i, int j) {
    return j >= 21 || box(i, j, 5, 7, 19, 20) || box(i, j, 24, 27, 10, 16) || box(i, j, 25, 25, 17, 20);
  };
  auto bubble = [&](int i, int j) {
    return box(i, j, 12, 17, 8, 12) || box(i, j, 14, 16, 1, 2) || box(i, j, 1, 2, 10, 13) || (i == 30 && j == 5) ||
           (i == 8 && j == 18);
  };
  set_field(
      g, [&](int i, int j) { return freeboard(i, j) || bubble(i, j); }, 0.97, 0.41);
  const double dx = g.dx(), dy = g.dy();
  const BedBubbles b = find_bubbles(g, 0.8);
  CHECK(b.freeboard.cells == 4 * 30 + 3 * 2 + 4 * 7 + 4);
  CHECK(b.freeboard.bottom == Approx(9 * dy).epsilon(1e-12));  // the broken-through region's lowest row, j = 10
  CHECK(b.freeboard.top == Approx(24 * dy).epsilon(1e-12));
  REQUIRE(b.bubbles.size() == 5);
  // largest first; the two single cells bottom-up
  const long cells[5] = {30, 8, 6, 1, 1};
  for (int k = 0; k < 5; ++k) {
    INFO("bubble " << k);
    CHECK(b.bubbles[k].cells == cells[k]);
    CHECK(b.bubbles[k].equivalent_diameter == Approx(diameter_of_cells(cells[k], dx, dy)).epsilon(1e-12));
  }
  const BubbleRegion& a = b.bubbles[0];
  CHECK(a.x == Approx(14.0 * dx).epsilon(1e-12));  // the centres of i = 12..17 at (i - 0.5) dx
  CHECK(a.y == Approx(9.5 * dy).epsilon(1e-12));
  CHECK(a.bottom == Approx(7 * dy).epsilon(1e-12));
  CHECK(a.top == Approx(12 * dy).epsilon(1e-12));
  // the region the point probe sees from inside it is the same
  CHECK(bubble_equivalent_diameter(g, a.x, a.y, 0.8) == a.equivalent_diameter);
  CHECK(b.bubbles[1].x == Approx(1.0 * dx).epsilon(1e-12));  // C at the left wall
  CHECK(b.bubbles[2].bottom == 0.0);                         // B sits on the distributor
  CHECK(b.bubbles[2].top == Approx(2 * dy).epsilon(1e-12));
  CHECK(b.bubbles[3].x == Approx(29.5 * dx).epsilon(1e-12));  // F (row 5) before E (row 18)
  CHECK(b.bubbles[3].y == Approx(4.5 * dy).epsilon(1e-12));
  CHECK(b.bubbles[4].y == Approx(17.5 * dy).epsilon(1e-12));

  // the broken-through region stops being a bubble when its channel closes
  g.void_fraction(25, 18) = 0.5;
  g.initialize();
  const BedBubbles closed = find_bubbles(g, 0.8);
  CHECK(closed.freeboard.cells == 4 * 30 + 3 * 2 + 2);
  CHECK(closed.freeboard.bottom == Approx(18 * dy).epsilon(1e-12));
  REQUIRE(closed.bubbles.size() == 6);
  CHECK(closed.bubbles[0].cells == 30);         // A
  CHECK(closed.bubbles[1].cells == 4 * 7 + 1);  // D and the lowest cell of the channel, now a bubble
  CHECK(closed.bubbles[1].bottom == Approx(9 * dy).epsilon(1e-12));
  CHECK(closed.bubbles[1].top == Approx(17 * dy).epsilon(1e-12));
}

TEST_CASE("bubbles in the bed: a bed without voids, a box without particles", "[bubble]") {
  GasSolver g(closed_box(10, 8), 0.05, 0.04, 1e-4, 9.81, false);
  set_field(
      g, [](int, int) { return false; }, 0.9, 0.4);
  BedBubbles b = find_bubbles(g, 0.8);
  CHECK(b.freeboard.cells == 0);
  CHECK(b.freeboard.equivalent_diameter == 0.0);
  CHECK(b.bubbles.empty());
  // all gas: one freeboard from the distributor to the top, no bubble
  set_field(
      g, [](int, int) { return true; }, 0.9, 0.4);
  b = find_bubbles(g, 0.8);
  CHECK(b.freeboard.cells == 80);
  CHECK(b.freeboard.bottom == 0.0);
  CHECK(b.freeboard.top == Approx(0.04).epsilon(1e-12));
  CHECK(b.bubbles.empty());
}

TEST_CASE("bubbles in the bed: a random field against the test's own region search", "[bubble]") {
  // about half the cells above the threshold, near the percolation point of
  // the square lattice: regions of every size and shape, some reaching the top
  const int nx = 23, ny = 17;
  GasSolver g(closed_box(nx, ny), 0.023, 0.034, 1e-4, 9.81, false);
  std::vector<double> eps(static_cast<size_t>(nx) * ny);
  unsigned long long state = 12345;
  for (double& e : eps) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;  // Knuth's MMIX LCG
    e = 0.4 + 0.6 * static_cast<double>(state >> 11) / 9007199254740992.0;
  }
  for (int j = 1; j <= ny; ++j)
    for (int i = 1; i <= nx; ++i) g.void_fraction(i, j) = eps[static_cast<size_t>(j - 1) * nx + (i - 1)];
  g.initialize();
  const double threshold = 0.65;
  // reference: the union of the regions of the top row's cells, then the
  // other regions in the order of their lowest, leftmost cell
  std::vector<int> taken(eps.size(), 0);
  long freeboard = 0;
  for (int i = 0; i < nx; ++i) {
    const auto in = region_of(eps, nx, ny, i, ny - 1, threshold);
    for (size_t c = 0; c < in.size(); ++c)
      if (in[c] && !taken[c]) {
        taken[c] = 1;
        ++freeboard;
      }
  }
  struct Ref {
    long cells;
    double x, y;
    int j_low, j_high;
  };
  std::vector<Ref> ref;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const size_t c0 = static_cast<size_t>(j) * nx + i;
      if (taken[c0] || !(eps[c0] > threshold)) continue;
      const auto in = region_of(eps, nx, ny, i, j, threshold);
      Ref r{0, 0.0, 0.0, ny, -1};
      for (int jj = 0; jj < ny; ++jj)
        for (int ii = 0; ii < nx; ++ii)
          if (in[static_cast<size_t>(jj) * nx + ii]) {
            taken[static_cast<size_t>(jj) * nx + ii] = 1;
            ++r.cells;
            r.x += (ii + 0.5) * g.dx();
            r.y += (jj + 0.5) * g.dy();
            r.j_low = std::min(r.j_low, jj);
            r.j_high = std::max(r.j_high, jj);
          }
      r.x /= r.cells;
      r.y /= r.cells;
      ref.push_back(r);
    }
  std::stable_sort(ref.begin(), ref.end(), [](const Ref& a, const Ref& b) { return a.cells > b.cells; });
  REQUIRE(freeboard > 0);
  REQUIRE(ref.size() > 10);
  REQUIRE(ref[0].cells > 5);

  const BedBubbles b = find_bubbles(g, threshold);
  CHECK(b.freeboard.cells == freeboard);
  REQUIRE(b.bubbles.size() == ref.size());
  for (size_t k = 0; k < ref.size(); ++k) {
    INFO("bubble " << k << " of " << ref.size());
    CHECK(b.bubbles[k].cells == ref[k].cells);
    CHECK(b.bubbles[k].x == Approx(ref[k].x).epsilon(1e-12));
    CHECK(b.bubbles[k].y == Approx(ref[k].y).epsilon(1e-12));
    CHECK(b.bubbles[k].bottom == Approx(ref[k].j_low * g.dy()).margin(1e-15));
    CHECK(b.bubbles[k].top == Approx((ref[k].j_high + 1) * g.dy()).epsilon(1e-12));
  }
}

namespace {

std::string bubble_scene(const std::string& probes, double duration = 0.04) {
  std::ostringstream o;
  o << "[scene]\nname = \"bub\"\ndimension = 2\nduration = " << duration << "\n"
    << "[domain]\nwidth = 0.04\nheight = 0.08\n"
    << "[time]\ndt = 1.0e-4\noutput_interval = 0.01\nintegrator = \"euler\"\n"
    << "[particles]\nmodel = \"soft-sphere\"\n"
    << "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 1.5e-3\ncount = 400\n"
    << "placement = { kind = \"lattice\", region = [0.0, 0.04, 0.0, 0.03] }\n"
    << "[collisions]\nrestitution = 0.9\nfriction = 0.3\n"
    << "[soft_sphere]\nnormal_stiffness = 1000.0\n"
    << "[gas]\ncells = [8, 16]\n"
    << "boundaries = [ { side = \"bottom\", kind = \"influx\", x = [0.0, 0.015], velocity = 0.8 },\n"
    << "  { side = \"bottom\", kind = \"influx\", x = [0.015, 0.025], velocity = 5.0 },\n"
    << "  { side = \"bottom\", kind = \"influx\", x = [0.025, 0.04], velocity = 0.8 },\n"
    << "  { side = \"top\", kind = \"pressure\" } ]\n"
    << probes;
  return o.str();
}

std::string expect_error(const std::string& text) {
  try {
    parse_scene_text(text, "bub.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("[[probes]] kind = \"bubble\": keys, defaults and validation", "[bubble][scene]") {
  const Scene s = parse_scene_text(
      bubble_scene("[[probes]]\nkind = \"bubble\"\nposition = [0.02, 0.0075]\n"
                   "[[probes]]\nkind = \"bubble\"\nname = \"top\"\nposition = [0.02, 0.07]\nthreshold = 0.95\n"
                   "report_times = [0.0, 0.01, 0.02]\n"
                   "[[probes]]\nkind = \"pressure\"\nname = \"p\"\nposition = [0.02, 0.04]\n"),
      "bub.toml");
  REQUIRE(s.probes.size() == 3);
  CHECK(s.probes[0].kind == ProbeKind::Bubble);
  CHECK(s.probes[0].threshold == 0.8);
  CHECK(s.probes[0].report_times.empty());
  CHECK(s.probes[0].column() == "d_probe1");
  CHECK(s.probes[1].threshold == 0.95);
  CHECK(s.probes[1].report_times == std::vector<double>{0.0, 0.01, 0.02});
  CHECK(s.probes[1].column() == "d_top");
  CHECK(s.probes[2].kind == ProbeKind::Pressure);
  CHECK(s.probes[2].column() == "p_p");

  const std::string base = "[[probes]]\nkind = \"bubble\"\nposition = [0.02, 0.0075]\n";
  std::string e = expect_error(bubble_scene(base + "threshold = 1.0\n"));
  CHECK(e.find("probes[0].threshold") != std::string::npos);
  CHECK(e.find("below 1") != std::string::npos);
  e = expect_error(bubble_scene(base + "threshold = 0.0\n"));
  CHECK(e.find("probes[0].threshold") != std::string::npos);
  e = expect_error(bubble_scene(base + "report_times = [0.01, -0.5]\n"));
  CHECK(e.find("probes[0].report_times") != std::string::npos);
  CHECK(e.find("got -0.5") != std::string::npos);
  // a time after scene.duration is valid (the summary says it was not reached)
  CHECK(expect_error(bubble_scene(base + "report_times = [0.01, 0.5]\n")).empty());
  e = expect_error(bubble_scene(base + "report_times = 0.01\n"));
  CHECK(e.find("probes[0].report_times") != std::string::npos);
  // threshold and report_times belong to bubble probes only
  e = expect_error(bubble_scene("[[probes]]\nkind = \"pressure\"\nposition = [0.02, 0.04]\nthreshold = 0.8\n"));
  CHECK(e.find("probes[0]") != std::string::npos);
  CHECK(e.find("threshold") != std::string::npos);
  e = expect_error(bubble_scene("[[probes]]\nkind = \"void\"\nposition = [0.02, 0.04]\n"));
  CHECK(e.find("probes[0].kind") != std::string::npos);
}

TEST_CASE("[[probes]] kind = \"bubble\", at = \"largest\": keys, defaults and validation", "[bubble][scene]") {
  const Scene s = parse_scene_text(
      bubble_scene("[[probes]]\nkind = \"bubble\"\nname = \"bed\"\nat = \"largest\"\nreport_times = [0.01, 0.02]\n"
                   "[[probes]]\nkind = \"bubble\"\nname = \"jet\"\nat = \"position\"\nposition = [0.02, 0.0075]\n"
                   "[[probes]]\nkind = \"bubble\"\nname = \"big\"\nat = \"largest\"\nthreshold = 0.9\n"
                   "[[probes]]\nkind = \"bubble\"\nposition = [0.02, 0.07]\n"),
      "bub.toml");
  REQUIRE(s.probes.size() == 4);
  CHECK(s.probes[0].kind == ProbeKind::Bubble);
  CHECK(s.probes[0].at == BubbleTarget::Largest);
  CHECK(s.probes[0].threshold == 0.8);
  CHECK(s.probes[0].report_times == std::vector<double>{0.01, 0.02});
  CHECK(s.probes[0].column() == "d_bed");
  CHECK(s.probes[1].at == BubbleTarget::Position);
  CHECK(s.probes[1].x == 0.02);
  CHECK(s.probes[1].y == 0.0075);
  CHECK(s.probes[2].at == BubbleTarget::Largest);
  CHECK(s.probes[2].threshold == 0.9);
  CHECK(s.probes[2].report_times.empty());
  CHECK(s.probes[3].at == BubbleTarget::Position);  // the default
  CHECK(s.probes[3].column() == "d_probe4");

  const std::string largest = "[[probes]]\nkind = \"bubble\"\nat = \"largest\"\n";
  // a bad value, with the line of the key (line 1 of the probe table is "[[probes]]")
  const std::string bad = bubble_scene("[[probes]]\nkind = \"bubble\"\nat = \"bed\"\n");
  const long at_line = 1 + static_cast<long>(std::count(bad.begin(), bad.begin() + bad.find("at = \"bed\""), '\n'));
  std::string e = expect_error(bad);
  CHECK(e.find("bub.toml:" + std::to_string(at_line) + ": key 'probes[0].at'") != std::string::npos);
  CHECK(e.find("must be one of \"position\", \"largest\", got \"bed\"") != std::string::npos);
  e = expect_error(bubble_scene("[[probes]]\nkind = \"bubble\"\nat = 1\n"));
  CHECK(e.find("probes[0].at") != std::string::npos);
  CHECK(e.find("must be a string, got an integer") != std::string::npos);
  // with at = "largest" a position would be ignored: it is an error
  e = expect_error(bubble_scene(largest + "position = [0.02, 0.0075]\n"));
  CHECK(e.find("probes[0].position") != std::string::npos);
  CHECK(e.find("not used with at = \"largest\"") != std::string::npos);
  // without at, a bubble probe still needs its point; the message names the alternative
  e = expect_error(bubble_scene("[[probes]]\nkind = \"bubble\"\nname = \"x\"\n"));
  CHECK(e.find("probes[0].position") != std::string::npos);
  CHECK(e.find("is required") != std::string::npos);
  CHECK(e.find("at = \"largest\"") != std::string::npos);
  e = expect_error(bubble_scene("[[probes]]\nkind = \"bubble\"\nat = \"position\"\n"));
  CHECK(e.find("probes[0].position") != std::string::npos);
  CHECK(e.find("is required") != std::string::npos);
  // the other bubble keys are validated as with a position
  e = expect_error(bubble_scene(largest + "threshold = 1.0\n"));
  CHECK(e.find("probes[0].threshold") != std::string::npos);
  CHECK(e.find("below 1") != std::string::npos);
  e = expect_error(bubble_scene(largest + "report_times = [-0.1]\n"));
  CHECK(e.find("probes[0].report_times") != std::string::npos);
  // at belongs to bubble probes only
  e = expect_error(bubble_scene("[[probes]]\nkind = \"pressure\"\nposition = [0.02, 0.04]\nat = \"largest\"\n"));
  CHECK(e.find("probes[0].at") != std::string::npos);
  CHECK(e.find("unknown key") != std::string::npos);
  // names stay unique across both kinds of bubble probe
  e = expect_error(bubble_scene(largest + "name = \"b\"\n[[probes]]\nkind = \"bubble\"\nname = \"b\"\n"
                                          "position = [0.02, 0.0075]\n"));
  CHECK(e.find("probes[1].name") != std::string::npos);
  CHECK(e.find("duplicate") != std::string::npos);
  // through --set, on a probe of the file
  const Scene o = parse_scene_text(bubble_scene(largest), "bub.toml", {"probes.0.threshold=0.85"});
  CHECK(o.probes[0].at == BubbleTarget::Largest);
  CHECK(o.probes[0].threshold == 0.85);
}

TEST_CASE("bubble probes through dpm run: series column d_<name> and the summary at report_times", "[bubble]") {
  using namespace dpm::test;
  ScratchDir dir("bubble");
  // a jet into a small bed: one probe above the orifice, one in the
  // freeboard above the bed; report times on the snapshots
  const std::string scene =
      dir.write("bub.toml", bubble_scene("[[probes]]\nkind = \"bubble\"\nname = \"jet\"\nposition = [0.02, 0.0075]\n"
                                         "report_times = [0.03, 0.04, 0.05]\n"
                                         "[[probes]]\nkind = \"bubble\"\nname = \"free\"\nposition = [0.02, 0.075]\n"
                                         "threshold = 0.9\nreport_times = [0.0, 0.01]\n"));
  auto r = run_dpm("run '" + scene + "' --threads 1 --out '" + dir.file("out") + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string h5 = dir.file("out/bub.h5");
  const long ns = read_count(h5, "snapshots/count");
  REQUIRE(ns == 5);                                        // t = 0, 0.01, ..., 0.04
  const auto eps = read_doubles(h5, "gas/void_fraction");  // [C, ny, nx]
  const auto snap_t = read_doubles(h5, "snapshots/time");
  const int nx = 8, ny = 16;
  const double dx = 0.005, dy = 0.005;
  auto expected = [&](long k, int i0, int j0, double threshold) {
    std::vector<double> e(eps.begin() + k * nx * ny, eps.begin() + (k + 1) * nx * ny);
    return diameter_of_cells(region_cells(e, nx, ny, i0, j0, threshold), dx, dy);
  };
  // probe cells (from 0): jet (4, 1), free (4, 15)
  const double jet3 = expected(3, 4, 1, 0.8), jet4 = expected(4, 4, 1, 0.8);
  const double free0 = expected(0, 4, 15, 0.9), free1 = expected(1, 4, 15, 0.9);
  CHECK(free0 > 0.0);                    // the freeboard above the bed holds no particles
  CHECK(expected(0, 4, 1, 0.8) == 0.0);  // the packed bed at the start
  CHECK(jet3 > 0.0);                     // the jet has opened a void above the orifice

  // series: the rows at the snapshot times carry the same values
  const long nt = read_count(h5, "series/count");
  const auto t = read_doubles(h5, "series/time");
  const auto d_jet = read_doubles(h5, "series/d_jet"), d_free = read_doubles(h5, "series/d_free");
  int matched = 0;
  for (long row = 0; row < nt; ++row)
    for (long k = 0; k < ns; ++k)
      if (std::abs(t[row] - snap_t[k]) < 1e-9) {
        INFO("row " << row << " t = " << t[row]);
        CHECK(d_jet[row] == Approx(expected(k, 4, 1, 0.8)).epsilon(1e-12));
        CHECK(d_free[row] == Approx(expected(k, 4, 15, 0.9)).epsilon(1e-12));
        ++matched;
      }
  CHECK(matched == 5);

  // summary: one line per probe with report times, the values at those times
  auto number_after = [&](const std::string& probe, const std::string& time) {
    const std::regex re(
        "bubble " + probe +
        " \\(void fraction > [0-9.]+ at \\([^)]*\\) m\\), equivalent diameter:.*?([0-9.eE+-]+) m at t = " + time +
        " s");
    std::smatch m;
    REQUIRE(std::regex_search(r.output, m, re));
    return std::stod(m[1]);
  };
  CHECK(number_after("jet", "0.03") == Approx(jet3).epsilon(1e-5));
  CHECK(number_after("jet", "0.04") == Approx(jet4).epsilon(1e-5));
  CHECK(r.output.find("m at t = 0.04 s, t = 0.05 s not reached\n") != std::string::npos);
  CHECK(number_after("free", "0") == Approx(free0).epsilon(1e-5));
  CHECK(number_after("free", "0.01") == Approx(free1).epsilon(1e-5));
}

TEST_CASE("bubble probe in a gas-only scene: the whole box is one bubble", "[bubble][gas]") {
  using namespace dpm::test;
  ScratchDir dir("bubble-gas");
  const std::string scene =
      dir.write("g.toml",
                "[scene]\nname = \"g\"\ndimension = 2\nduration = 0.005\n[domain]\nwidth = 0.05\nheight = 0.03\n"
                "[time]\ndt = 1.0e-4\n[gas]\ncells = [10, 6]\n"
                "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.5 }, { side = \"top\", kind = "
                "\"pressure\" } ]\n"
                "[[probes]]\nkind = \"bubble\"\nname = \"all\"\nposition = [0.01, 0.02]\nreport_times = [0.005]\n");
  // dpm check lists the probe of a gas-only scene too
  auto c = run_dpm("check '" + scene + "'");
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  CHECK(c.output.find("a single-phase gas flow") != std::string::npos);
  CHECK(c.output.find("probe all: equivalent diameter of the bubble (void fraction > 0.8) holding (0.01, 0.02) m, "
                      "series column d_all") != std::string::npos);
  auto r = run_dpm("run '" + scene + "' --threads 1 --out '" + dir.file("out") + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const double whole = std::sqrt(4.0 * 0.05 * 0.03 / kPi);
  const long nt = read_count(dir.file("out/g.h5"), "series/count");
  const auto d = read_doubles(dir.file("out/g.h5"), "series/d_all");
  REQUIRE(nt > 2);
  for (long row = 0; row < nt; ++row) CHECK(d[row] == Approx(whole).epsilon(1e-12));
  std::ostringstream want;
  want << whole << " m at t = 0.005 s";
  CHECK(r.output.find(want.str()) != std::string::npos);
}

namespace {

// A bed with two voids made by hand: 1 mm discs on lattices of 1.1 mm pitch
// in seven blocks that tile [0, 0.04] x [0, 0.05] except void A = [0.01,
// 0.025] x [0.02, 0.035] (3 x 3 gas cells of 5 mm) and void B = [0.03,
// 0.035] x [0.005, 0.01] (one cell); every block edge lies on a cell face,
// so no disc reaches into a void cell. Above the bed, 0.05-0.08 m, the
// freeboard (48 cells, larger than A). Gas at rest (no influx, the top open):
// over the 2 ms of the run the discs fall by 20 um, less than the 50 um
// between the lattice's outer discs and the block edges.
std::string voided_bed_scene(const std::string& probes) {
  struct Block {
    double x0, x1, y0, y1;
  };
  const Block blocks[] = {{0.0, 0.04, 0.0, 0.005}, {0.0, 0.03, 0.005, 0.01}, {0.035, 0.04, 0.005, 0.01},
                          {0.0, 0.04, 0.01, 0.02}, {0.0, 0.01, 0.02, 0.035}, {0.025, 0.04, 0.02, 0.035},
                          {0.0, 0.04, 0.035, 0.05}};
  const double pitch = 1.1e-3;
  std::ostringstream o;
  o.precision(17);
  o << "[scene]\nname = \"voids\"\ndimension = 2\nduration = 0.002\n"
    << "[domain]\nwidth = 0.04\nheight = 0.08\n"
    << "[time]\ndt = 1.0e-4\noutput_interval = 0.001\nseries_interval = 0.0005\nintegrator = \"euler\"\n"
    << "[particles]\nmodel = \"soft-sphere\"\n";
  int k = 0;
  for (const Block& b : blocks) {
    // the whole lattice of the block: as many discs as it holds
    const long n = static_cast<long>(std::floor((b.x1 - b.x0) / pitch + 1e-9)) *
                   static_cast<long>(std::floor((b.y1 - b.y0) / pitch + 1e-9));
    o << "[[particles.species]]\nname = \"block" << k++ << "\"\ndensity = 2500.0\ndiameter = 1.0e-3\ncount = " << n
      << "\nplacement = { kind = \"lattice\", region = [" << b.x0 << ", " << b.x1 << ", " << b.y0 << ", " << b.y1
      << "], spacing = " << pitch << " }\n";
  }
  o << "[soft_sphere]\nnormal_stiffness = 1000.0\n"
    << "[gas]\ncells = [8, 16]\nboundaries = [ { side = \"top\", kind = \"pressure\" } ]\n"
    << probes;
  return o.str();
}

}  // namespace

TEST_CASE("bubble probe at = \"largest\" through dpm run: the larger of two hand-made voids, not the freeboard",
          "[bubble]") {
  using namespace dpm::test;
  ScratchDir dir("bubble-largest");
  const std::string scene =
      dir.write("voids.toml", voided_bed_scene("[[probes]]\nkind = \"bubble\"\nname = \"bed\"\nat = \"largest\"\n"
                                               "report_times = [0.0, 0.002, 0.5]\n"
                                               "[[probes]]\nkind = \"bubble\"\nname = \"b\"\n"
                                               "position = [0.0325, 0.0075]\n"));
  auto r = run_dpm("run '" + scene + "' --threads 1 --out '" + dir.file("out") + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // the voids by their geometry: A of 15 x 15 mm centred at (17.5, 27.5) mm
  // spanning y = 20-35 mm, B of 5 x 5 mm
  const double d_a = std::sqrt(4.0 * 0.015 * 0.015 / kPi), d_b = std::sqrt(4.0 * 0.005 * 0.005 / kPi);

  // the set-up holds in every snapshot: above 0.8 exactly the cells of the
  // two voids and of the freeboard
  const std::string h5 = dir.file("out/voids.h5");
  const long ns = read_count(h5, "snapshots/count");
  REQUIRE(ns == 3);                                        // t = 0, 0.001, 0.002
  const auto eps = read_doubles(h5, "gas/void_fraction");  // [C, ny, nx]
  const int nx = 8, ny = 16;
  for (long k = 0; k < ns; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const bool in_a = i >= 2 && i <= 4 && j >= 4 && j <= 6, in_b = i == 6 && j == 1;
        const bool gas = in_a || in_b || j >= 10;
        INFO("snapshot " << k << " cell (" << i << ", " << j << ")");
        REQUIRE((eps[(k * ny + j) * nx + i] > 0.8) == gas);
      }

  // series: every row
  const long nt = read_count(h5, "series/count");
  const auto d_bed = read_doubles(h5, "series/d_bed"), d_pb = read_doubles(h5, "series/d_b");
  REQUIRE(nt == 5);  // t = 0, 0.5, ..., 2 ms
  for (long row = 0; row < nt; ++row) {
    INFO("row " << row);
    CHECK(d_bed[row] == Approx(d_a).epsilon(1e-12));
    CHECK(d_pb[row] == Approx(d_b).epsilon(1e-12));
  }

  // dpm check names the probe; the run summary prints the bubble at each report time
  const auto c = run_dpm("check '" + scene + "'");
  CHECK(c.exit_code == 0);
  CHECK(c.output.find("probe bed: equivalent diameter of the largest bubble in the bed (void fraction > 0.8;") !=
        std::string::npos);
  const std::string num = "([0-9.eE+-]+)";
  auto entry = [&](const std::string& time) {
    const std::regex re("bubble bed \\(largest in the bed, void fraction > 0.8\\), equivalent diameter:.*? " + num +
                        " m, centre at y = " + num + " m \\(x = " + num + " m\\), from y = " + num + " to " + num +
                        " m, at t = " + time + " s");
    std::smatch m;
    REQUIRE(std::regex_search(r.output, m, re));
    return std::vector<double>{std::stod(m[1]), std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5])};
  };
  for (const std::string time : {"0", "0.002"}) {
    INFO("t = " << time);
    const auto v = entry(time);
    CHECK(v[0] == Approx(d_a).epsilon(1e-5));
    CHECK(v[1] == Approx(0.0275).epsilon(1e-5));
    CHECK(v[2] == Approx(0.0175).epsilon(1e-5));
    CHECK(v[3] == Approx(0.02).epsilon(1e-5));
    CHECK(v[4] == Approx(0.035).epsilon(1e-5));
  }
  CHECK(r.output.find(" m, at t = 0.002 s; t = 0.5 s not reached\n") != std::string::npos);
}

TEST_CASE("bubble probe at = \"largest\" in a gas-only scene: all freeboard, no bubble in the bed", "[bubble][gas]") {
  using namespace dpm::test;
  ScratchDir dir("bubble-largest-gas");
  const std::string scene =
      dir.write("g.toml",
                "[scene]\nname = \"g\"\ndimension = 2\nduration = 0.002\n[domain]\nwidth = 0.05\nheight = 0.03\n"
                "[time]\ndt = 1.0e-4\n[gas]\ncells = [10, 6]\n"
                "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.5 }, { side = \"top\", kind = "
                "\"pressure\" } ]\n"
                "[[probes]]\nkind = \"bubble\"\nname = \"bed\"\nat = \"largest\"\nreport_times = [0.0, 0.002]\n");
  auto r = run_dpm("run '" + scene + "' --threads 1 --out '" + dir.file("out") + "'");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // void fraction 1 everywhere: one region, connected to the top row
  const long nt = read_count(dir.file("out/g.h5"), "series/count");
  const auto d = read_doubles(dir.file("out/g.h5"), "series/d_bed");
  REQUIRE(nt > 2);
  for (long row = 0; row < nt; ++row) CHECK(d[row] == 0.0);
  CHECK(r.output.find("bubble bed (largest in the bed, void fraction > 0.8), equivalent diameter: 0 m (no bubble in "
                      "the bed) at t = 0 s; 0 m (no bubble in the bed) at t = 0.002 s\n") != std::string::npos);
}
