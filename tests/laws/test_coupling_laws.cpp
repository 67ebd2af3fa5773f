// Pure laws of the particle-gas coupling against independent values:
//   * disc-cell areas (eqs 3.5-3.7) against a Gauss-Legendre quadrature of
//     the chord length, split at every kink so that it converges to
//     round-off; the 2-D to 3-D void fraction (eq 3.8) against the
//     hexagonal and FCC lattices it is derived from; the virtual depth
//     (eq 3.12);
//   * sphere caps (eq 3.9) and the product approximation (eq 3.10) against
//     quadratures of the sphere's cross-sections;
//   * the area weights of eqs 2.71-2.72 against linear fields and the
//     spreading they are also used for;
//   * the drag factors (eqs 2.66-2.70 and 7.2-7.4) against the single-
//     particle drag and its Stokes limit;
//   * Saffman-Mei and Magnus lift and the rotational drag (eqs 7.5-7.8,
//     table 7.1) against the published forms of Saffman (1965), Mei (1992),
//     Rubinow & Keller (1961) and Dennis et al. (1980).
// Set DPM_REPORT_ERRORS=1 to print the measured errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "kernels/laws/drag.hpp"
#include "kernels/laws/lift.hpp"
#include "kernels/laws/void_fraction.hpp"

using namespace dpm;

namespace {

const double pi = std::acos(-1.0);

void report(const char* what, double value) {
  if (std::getenv("DPM_REPORT_ERRORS")) std::printf("  %-62s %.3e\n", what, value);
}

// n-point Gauss-Legendre rule on [-1, 1] (Newton on P_n).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(n), w(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
  template <class F>
  double integrate(F f, double a, double b) const {
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    double s = 0.0;
    for (size_t i = 0; i < x.size(); ++i) s += w[i] * f(m + h * x[i]);
    return s * h;
  }
};
const GaussLegendre& gl() {
  static const GaussLegendre g(32);
  return g;
}

// Area of the disc (r, cx, cy) in [x0, x1] x [y0, y1] by quadrature of the
// chord length over x, with x = cx - r cos t (dx = r sin t dt, half-chord
// r sin t) so that the integrand is smooth in t between the kinks, which are
// the rectangle's sides and the x where the chord's ends cross y0 or y1.
double quadrature_disc_rectangle(double r, double cx, double cy, double x0, double x1, double y0, double y1) {
  std::vector<double> t = {0.0, pi};
  auto add_x = [&](double x) {
    const double c = (cx - x) / r;
    if (c > -1.0 && c < 1.0) t.push_back(std::acos(c));
  };
  add_x(x0);
  add_x(x1);
  for (double y : {y0, y1}) {
    const double dy = y - cy;
    if (std::abs(dy) < r) {
      const double s = std::sqrt(r * r - dy * dy);
      add_x(cx - s);
      add_x(cx + s);
    }
  }
  std::sort(t.begin(), t.end());
  double area = 0.0;
  for (size_t k = 0; k + 1 < t.size(); ++k) {
    area += gl().integrate(
        [&](double th) {
          const double x = cx - r * std::cos(th);
          if (x < x0 || x > x1) return 0.0;
          const double h = r * std::sin(th);
          const double len = std::min(y1, cy + h) - std::max(y0, cy - h);
          return len > 0.0 ? len * h : 0.0;
        },
        t[k], t[k + 1]);
  }
  return area;
}

// Volume of the sphere (r, centre at x = 0) between the planes x = lo and x = hi:
// quadrature of the cross-section pi (r^2 - x^2).
double quadrature_sphere_slab(double r, double lo, double hi) {
  lo = std::max(lo, -r);
  hi = std::min(hi, r);
  if (hi <= lo) return 0.0;
  // in s = x - lo, with r - lo and r + lo formed once (no cancellation in
  // r - x near a thin cap)
  const double p = r - lo, m = r + lo;
  return gl().integrate([&](double s) { return pi * (p - s) * (m + s); }, 0.0, hi - lo);
}

// Volume of the sphere (r at the origin) in the quadrant x > a, y > b, by
// quadrature over x of the analytic inner integral over y of the height
// 2 sqrt(c^2 - y^2), c^2 = r^2 - x^2 (the substitution x = r cos t keeps the
// outer integrand smooth enough for a few hundred points).
double quadrature_sphere_quadrant(double r, double a, double b) {
  auto inner = [&](double x) {
    const double c2 = r * r - x * x;
    if (c2 <= b * b && b >= 0.0) return 0.0;
    const double c = std::sqrt(std::max(c2, 0.0));
    // the primitive y sqrt(c^2 - y^2) + c^2 asin(y / c) at y = c is c^2 pi/2
    // (written so: sqrt(c2 - c c) would amplify round-off to 1e-9)
    const double top = 0.5 * pi * c2;
    if (b <= -c) return 2.0 * top;
    return top - (b * std::sqrt(c2 - b * b) + c2 * std::asin(b / c));
  };
  // x from a to x_max where the quadrant's chord ends
  const double xmax = b >= 0.0 ? std::sqrt(r * r - b * b) : r;
  const double t0 = std::acos(std::min(1.0, xmax / r)), t1 = std::acos(std::max(-1.0, a / r));
  const int pieces = 64;
  double v = 0.0;
  for (int k = 0; k < pieces; ++k) {
    const double ta = t0 + (t1 - t0) * k / pieces, tb = t0 + (t1 - t0) * (k + 1) / pieces;
    v += gl().integrate([&](double t) { return inner(r * std::cos(t)) * r * std::sin(t); }, ta, tb);
  }
  return v;
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

}  // namespace

// ---- discs ------------------------------------------------------------------

TEST_CASE("quadrature reference reproduces known disc areas", "[coupling][laws]") {
  // the reference itself: whole disc, half disc, quarter disc
  CHECK(quadrature_disc_rectangle(0.7, 0.1, 0.2, -5, 5, -5, 5) == Approx(pi * 0.49).epsilon(1e-15));
  CHECK(quadrature_disc_rectangle(0.7, 0.1, 0.2, 0.1, 5, -5, 5) == Approx(pi * 0.49 / 2).epsilon(1e-15));
  CHECK(quadrature_disc_rectangle(0.7, 0.1, 0.2, 0.1, 5, 0.2, 5) == Approx(pi * 0.49 / 4).epsilon(1e-15));
  // a square inscribed in the disc lies wholly inside: its area
  const double s = 0.7 / std::sqrt(2.0);
  CHECK(quadrature_disc_rectangle(0.7, 0.0, 0.0, -s, s, -s, s) == Approx(4 * s * s).epsilon(1e-15));
}

TEST_CASE("disc-cell area inside one cell, across two and four cells (eqs 3.5-3.7)", "[coupling][laws]") {
  const double r = 0.3;
  double worst = 0.0;
  struct Case {
    double cx, cy;
  };
  // one cell, two cells (across x = 1), two cells (across y = 1), four cells (corner)
  for (Case c : {Case{0.5, 0.5}, Case{0.9, 0.5}, Case{1.2, 0.45}, Case{0.5, 0.8}, Case{0.9, 0.85}, Case{1.05, 1.1},
                 Case{1.0, 1.0}, Case{0.71, 1.29}}) {
    double sum = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double a = disc_rectangle_area(r, c.cx, c.cy, i, i + 1, j, j + 1);
        const double q = quadrature_disc_rectangle(r, c.cx, c.cy, i, i + 1, j, j + 1);
        CHECK(a == Approx(q).margin(2e-15 * pi * r * r));
        worst = std::max(worst, std::abs(a - q) / (pi * r * r));
        sum += a;
      }
    CHECK(sum == Approx(pi * r * r).epsilon(1e-14));
  }
  report("disc in 1/2/4 cells vs quadrature, max |err| / (pi r^2)", worst);
  // inside one cell: the whole disc, exactly the other cells nothing
  CHECK(disc_rectangle_area(r, 0.5, 0.5, 0, 1, 0, 1) == Approx(pi * r * r).epsilon(1e-15));
  CHECK(disc_rectangle_area(r, 0.5, 0.5, 1, 2, 0, 1) == 0.0);
  // two cells: eq 3.6 (the thesis' form) gives the part beyond the face
  const double d = 0.1;  // centre at x = 0.9, face at x = 1
  const double eq36 = r * (r * std::acos(d / r) - d * std::sqrt(1.0 - (d / r) * (d / r)));
  CHECK(disc_rectangle_area(r, 0.9, 0.5, 1, 2, 0, 1) == Approx(eq36).epsilon(1e-14));
  CHECK(disc_rectangle_area(r, 0.9, 0.5, 0, 1, 0, 1) == Approx(pi * r * r - eq36).epsilon(1e-14));
  CHECK(disc_segment_area(r, d) == Approx(eq36).epsilon(1e-15));
  // slivers: a disc that just reaches into the next cell (and into the
  // diagonal one); the area is ill-conditioned near tangency, its error stays
  // at round-off of pi r^2
  for (int k = 2; k <= 12; ++k) {
    const double gap = r * std::pow(10.0, -k);
    for (double cy : {0.5, 1.0 - 0.5 * r}) {  // across one face; across a corner
      const double cx = 1.0 - r + gap;
      CHECK(disc_rectangle_area(r, cx, cy, 1, 2, 0, 1) ==
            Approx(quadrature_disc_rectangle(r, cx, cy, 1, 2, 0, 1)).margin(2e-15 * pi * r * r));
      CHECK(disc_rectangle_area(r, cx, cy, 1, 2, 1, 2) ==
            Approx(quadrature_disc_rectangle(r, cx, cy, 1, 2, 1, 2)).margin(2e-15 * pi * r * r));
      CHECK(disc_rectangle_area(r, cx, cy, 1, 2, 0, 1) > 0.0);
    }
  }
}

TEST_CASE("disc-cell area of a disc larger than the cells, and cells it does not touch", "[coupling][laws]") {
  std::mt19937_64 rng(20000521);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int n = 0; n < 40; ++n) {
    const double h = 0.2 + 0.3 * u(rng);        // cell size
    const double r = h * (0.6 + 2.4 * u(rng));  // up to 3 cells in radius: 3x3 to 7x7 cells
    const double cx = 10 * h * u(rng), cy = 10 * h * u(rng);
    for (int i = -2; i < 14; ++i)
      for (int j = -2; j < 14; ++j) {
        const double x0 = i * h, x1 = x0 + h, y0 = j * h, y1 = y0 + h;
        const double a = disc_rectangle_area(r, cx, cy, x0, x1, y0, y1);
        const double q = quadrature_disc_rectangle(r, cx, cy, x0, x1, y0, y1);
        CHECK(a == Approx(q).margin(2e-15 * pi * r * r));
        worst = std::max(worst, std::abs(a - q) / (pi * r * r));
        // no point of the cell within r of the centre: exactly 0
        const double nx = std::max(x0, std::min(cx, x1)), ny = std::max(y0, std::min(cy, y1));
        if ((nx - cx) * (nx - cx) + (ny - cy) * (ny - cy) >= r * r) CHECK(a == 0.0);
        // a cell wholly inside the disc: its own area
        bool inside = true;
        for (double x : {x0, x1})
          for (double y : {y0, y1}) inside = inside && (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r;
        if (inside) CHECK(a == Approx(h * h).epsilon(1e-13));
      }
  }
  report("disc up to 7x7 cells vs quadrature, max |err| / (pi r^2)", worst);
  // the bounding box touches the cell but the disc does not (corner)
  CHECK(disc_rectangle_area(1.0, 0.0, 0.0, 0.8, 1.5, 0.8, 1.5) == 0.0);
  CHECK(disc_rectangle_area(1.0, 0.0, 0.0, 1.0, 2.0, -1.0, 1.0) == 0.0);  // tangent
}

TEST_CASE("disc areas over the cells of a grid sum to pi r^2 to round-off", "[coupling][laws]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int n = 0; n < 2000; ++n) {
    const double h = 1e-3 * (1.0 + u(rng));
    const double r = h * (0.05 + 2.0 * u(rng));
    const double cx = 20 * h * u(rng), cy = 20 * h * u(rng);
    double sum = 0.0;
    const int i0 = static_cast<int>(std::floor((cx - r) / h)), i1 = static_cast<int>(std::floor((cx + r) / h));
    const int j0 = static_cast<int>(std::floor((cy - r) / h)), j1 = static_cast<int>(std::floor((cy + r) / h));
    for (int i = i0 - 1; i <= i1 + 1; ++i)
      for (int j = j0 - 1; j <= j1 + 1; ++j)
        sum += disc_rectangle_area(r, cx, cy, i * h, (i + 1) * h, j * h, (j + 1) * h);
    worst = std::max(worst, rel(sum, pi * r * r));
  }
  report("sum of disc-cell areas vs pi r^2, max relative error", worst);
  CHECK(worst < 2e-15);
}

TEST_CASE("disc corner area for every sign combination; eq 3.5 as printed", "[coupling][laws]") {
  const double r = 0.8;
  double worst = 0.0;
  for (double a : {-0.9, -0.6, -0.3, -0.05, 0.0, 0.05, 0.3, 0.6, 0.9})
    for (double b : {-0.9, -0.7, -0.2, 0.0, 0.1, 0.4, 0.75, 0.9}) {
      const double q = quadrature_disc_rectangle(r, 0.0, 0.0, a, 2.0, b, 2.0);
      const double c = disc_corner_area(r, a, b);
      CHECK(c == Approx(q).margin(1e-15));
      worst = std::max(worst, std::abs(c - q) / (pi * r * r));
    }
  report("disc_corner_area vs quadrature, max |err| / (pi r^2)", worst);
  // eq 3.5 literally, d1, d2 > 0 with the corner inside the disc
  for (double d1 : {0.05, 0.2, 0.4, 0.55})
    for (double d2 : {0.03, 0.25, 0.5}) {
      if (d1 * d1 + d2 * d2 >= r * r) continue;
      const double R = r;
      const double eq35 =
          d1 * d2 - 0.5 * R *
                        (d1 * std::sqrt(1.0 - (d1 / R) * (d1 / R)) + d2 * std::sqrt(1.0 - (d2 / R) * (d2 / R)) -
                         R * (std::acos(d1 / R) - std::asin(d2 / R)));
      CHECK(disc_corner_area(r, d1, d2) == Approx(eq35).epsilon(1e-14));
      // eq 3.7: the four areas of a disc across a grid corner add up to pi R^2
      const double a_ii_jj = disc_rectangle_area(r, 0, 0, d1, 5, d2, 5),
                   a_i_jj = disc_rectangle_area(r, 0, 0, -5, d1, d2, 5);
      const double a_ii_j = disc_rectangle_area(r, 0, 0, d1, 5, -5, d2),
                   a_i_j = disc_rectangle_area(r, 0, 0, -5, d1, -5, d2);
      CHECK(a_ii_jj == Approx(eq35).epsilon(1e-14));
      CHECK(a_i_j + a_ii_j + a_ii_jj + a_i_jj == Approx(pi * R * R).epsilon(1e-15));
      // eq 3.6: the upper two cells together are the segment beyond d2
      const double eq36 = R * (R * std::acos(d2 / R) - d2 * std::sqrt(1.0 - (d2 / R) * (d2 / R)));
      CHECK(a_i_jj + a_ii_jj == Approx(eq36).epsilon(1e-14));
    }
}

TEST_CASE("disc and sphere across at most one line per axis: the shares at once equal the cell-by-cell ones",
          "[coupling][laws]") {
  // the fast path of bin_and_deposit: cells of size 1 x 1.5, the
  // lines x = 1, y = 1.5; centres anywhere within r of them (both signs of
  // a and b, tangents and lines through the centre included)
  std::mt19937_64 rng(1858);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_disc = 0.0, worst_sphere = 0.0;
  const double X = 1.0, Y = 1.5;
  auto check = [&](double r, double cx, double cy) {
    const bool sx = std::abs(X - cx) < r, sy = std::abs(Y - cy) < r;
    // the cells of side 0 hold the centre's side when a line is not crossed
    const double x0 = sx ? 0.0 : (cx < X ? 0.0 : X), y0 = sy ? 0.0 : (cy < Y ? 0.0 : Y);
    const double xs[3] = {x0, sx ? X : x0 + X, sx ? 2 * X : x0 + X};
    const double ys[3] = {y0, sy ? Y : y0 + Y, sy ? 2 * Y : y0 + Y};
    double d[2][2], sp[2][2];
    disc_cross_areas(r, xs[1] - cx, ys[1] - cy, sx, sy, d);
    sphere_cross_volumes(r, xs[1] - cx, ys[1] - cy, sx, sy, sp);
    double sum_d = 0.0, sum_s = 0.0;
    for (int p = 0; p < 2; ++p)
      for (int q = 0; q < 2; ++q) {
        const bool used = (p == 0 || sx) && (q == 0 || sy);
        if (!used) {
          CHECK(d[p][q] == 0.0);
          CHECK(sp[p][q] == 0.0);
          continue;
        }
        CHECK(d[p][q] >= 0.0);
        const double ed = disc_rectangle_area(r, cx, cy, xs[p], xs[p + 1], ys[q], ys[q + 1]);
        const double es = sphere_cell_volume(r, cx, cy, xs[p], xs[p + 1], ys[q], ys[q + 1]);
        CHECK(d[p][q] == Approx(ed).margin(4e-16 * pi * r * r));
        CHECK(sp[p][q] == Approx(es).margin(4e-16 * r * r * r));
        worst_disc = std::max(worst_disc, std::abs(d[p][q] - ed) / (pi * r * r));
        worst_sphere = std::max(worst_sphere, std::abs(sp[p][q] - es) / (4.0 / 3.0 * pi * r * r * r));
        sum_d += d[p][q];
        sum_s += sp[p][q];
      }
    CHECK(sum_d == Approx(pi * r * r).epsilon(2e-15));
    CHECK(sum_s == Approx(4.0 / 3.0 * pi * r * r * r).epsilon(2e-15));
  };
  for (int n = 0; n < 4000; ++n) {
    const double r = 0.05 + 0.45 * u(rng);
    check(r, X + r * (2.0 * u(rng) - 1.0),
          Y + r * (2.0 * u(rng) - 1.0));          // across both lines or the corner's near side
    check(r, X + r * (2.0 * u(rng) - 1.0), 0.6);  // across x = 1 only
    check(r, 0.5, Y + r * (2.0 * u(rng) - 1.0));  // across y = 1.5 only
  }
  const double r = 0.3;
  for (double a : {0.0, 1e-12, r * (1 - 1e-12), r})  // through the centre, slivers, tangents
    for (double b : {0.0, -1e-12, -r * (1 - 1e-12), -r}) check(r, X - a, Y - b);
  check(r, 0.5, 0.75);  // inside one cell
  report("disc across one line per axis vs disc_rectangle_area, max |diff| / (pi r^2)", worst_disc);
  report("sphere across one line per axis vs sphere_cell_volume, max |diff| / V", worst_sphere);
}

// ---- eq 3.8, eq 3.12 ---------------------------------------------------------

TEST_CASE("2-D to 3-D void fraction maps the hexagonal lattice onto FCC (eq 3.8)", "[coupling][laws]") {
  const double hex = pi / (2.0 * std::sqrt(3.0)), fcc = pi / (3.0 * std::sqrt(2.0));
  CHECK(1.0 - void_fraction_3d_from_2d(1.0 - hex) == Approx(fcc).epsilon(1e-15));
  CHECK(void_fraction_3d_from_2d(1.0) == 1.0);
  // the derivation: a hexagonal lattice of discs (D) and an FCC lattice of
  // spheres (D) with the same spacing s >= D have solid fractions
  // hex (D/s)^2 and fcc (D/s)^3
  double worst = 0.0;
  for (double s = 1.0; s <= 6.0; s += 0.01) {
    const double e2 = 1.0 - hex / (s * s), e3 = 1.0 - fcc / (s * s * s);
    worst = std::max(worst, std::abs(void_fraction_3d_from_2d(e2) - e3));
  }
  report("eq 3.8 vs hexagonal/FCC lattices of equal spacing, max |err|", worst);
  CHECK(worst < 1e-15);
  // monotone increasing on [0, 1]
  double prev = void_fraction_3d_from_2d(0.0);
  CHECK(prev == Approx(1.0 - 2.0 / std::sqrt(pi * std::sqrt(3.0))).epsilon(1e-15));
  for (int k = 1; k <= 1000; ++k) {
    const double e = void_fraction_3d_from_2d(k / 1000.0);
    CHECK(e > prev);
    prev = e;
  }
}

TEST_CASE("virtual depth of a 2-D cell (eq 3.12)", "[coupling][laws]") {
  const double q = 1.0 / (std::sqrt(3.0) * std::sqrt(std::sqrt(3.0)));  // 3^-3/4
  for (double d : {1e-4, 5e-4, 2.5e-3}) CHECK(virtual_depth(d) == Approx(2.0 * q * d).epsilon(1e-15));
  CHECK(virtual_depth(1.0) == Approx(0.877382675).epsilon(1e-9));
}

// ---- spheres -------------------------------------------------------------------

TEST_CASE("sphere caps (eq 3.9) against the sphere's volume and a quadrature", "[coupling][laws]") {
  const double r = 0.37, v = 4.0 / 3.0 * pi * r * r * r;
  CHECK(sphere_cap_volume(r, 0.0) == Approx(v / 2).epsilon(1e-15));
  CHECK(sphere_cap_volume(r, -r) == Approx(v).epsilon(1e-15));
  CHECK(sphere_cap_volume(r, -2 * r) == Approx(v).epsilon(1e-15));
  CHECK(sphere_cap_volume(r, r) == 0.0);
  CHECK(sphere_cap_volume(r, 2 * r) == 0.0);
  double worst = 0.0;
  for (int k = -99; k <= 99; ++k) {
    const double d = r * k / 100.0;
    const double q = quadrature_sphere_slab(r, d, r);
    CHECK(sphere_cap_volume(r, d) == Approx(q).epsilon(1e-14));
    worst = std::max(worst, rel(sphere_cap_volume(r, d), q));
    // a cap and its complement make the sphere
    CHECK(sphere_cap_volume(r, d) + sphere_cap_volume(r, -d) == Approx(v).epsilon(1e-15));
  }
  report("sphere cap vs quadrature of pi (r^2 - x^2), max rel error", worst);
}

TEST_CASE("sphere slab fractions and the product approximation (eq 3.10)", "[coupling][laws]") {
  std::mt19937_64 rng(1998);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst_slab = 0.0, worst_sum = 0.0;
  for (int n = 0; n < 500; ++n) {
    // slabs of random widths covering the sphere
    const double r = 0.1 + u(rng);
    std::vector<double> cuts = {-r - u(rng)};
    while (cuts.back() < r) cuts.push_back(cuts.back() + 0.05 + 0.5 * u(rng));
    double sum = 0.0;
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
      const double f = sphere_slab_fraction(r, cuts[k], cuts[k + 1]);
      const double q = quadrature_sphere_slab(r, cuts[k], cuts[k + 1]) / (4.0 / 3.0 * pi * r * r * r);
      worst_slab = std::max(worst_slab, std::abs(f - q));
      sum += f;
    }
    worst_sum = std::max(worst_sum, std::abs(sum - 1.0));
    // a grid of cells covering the sphere: the volumes add up to V_p
    const double h = 1e-3 * (1.0 + u(rng)), rs = h * (0.05 + 2.0 * u(rng));
    const double cx = 10 * h * u(rng), cy = 10 * h * u(rng), vp = 4.0 / 3.0 * pi * rs * rs * rs;
    double vol = 0.0;
    for (int i = -4; i < 16; ++i)
      for (int j = -4; j < 16; ++j) vol += sphere_cell_volume(rs, cx, cy, i * h, (i + 1) * h, j * h, (j + 1) * h);
    worst_sum = std::max(worst_sum, rel(vol, vp));
  }
  report("sphere_slab_fraction vs quadrature, max |err|", worst_slab);
  report("slab fractions / cell volumes sum to 1 / V_p, max rel error", worst_sum);
  CHECK(worst_slab < 1e-15);
  CHECK(worst_sum < 2e-15);
}

TEST_CASE("sphere-cell volume is exact across one face, approximate across a corner", "[coupling][laws]") {
  const double r = 0.25, vp = 4.0 / 3.0 * pi * r * r * r;
  // centre 0.1 left of the face x = 1, well inside the row 0 < y < 1
  const double cx = 0.9, cy = 0.5;
  const double right = quadrature_sphere_slab(r, 1.0 - cx, r), left = quadrature_sphere_slab(r, -r, 1.0 - cx);
  CHECK(sphere_cell_volume(r, cx, cy, 1, 2, 0, 1) == Approx(right).epsilon(1e-14));
  CHECK(sphere_cell_volume(r, cx, cy, 0, 1, 0, 1) == Approx(left).epsilon(1e-14));
  CHECK(sphere_cell_volume(r, cx, cy, 0, 1, 1, 2) == 0.0);
  // a sphere centred on a grid corner: a quarter in each cell by symmetry
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      CHECK(sphere_cell_volume(r, 1.0, 1.0, i, i + 1, j, j + 1) == Approx(vp / 4).epsilon(1e-15));
  // off-centre across a corner eq 3.10 is an approximation: its error
  // against the exact quadrant volume, relative to V_p
  double worst = 0.0;
  for (double a : {0.02, 0.08, 0.15})
    for (double b : {0.05, 0.12}) {
      const double exact = quadrature_sphere_quadrant(r, a, b);
      const double approx = sphere_cell_volume(r, 0.0, 0.0, a, 5.0, b, 5.0);
      worst = std::max(worst, std::abs(approx - exact) / vp);
      CHECK(approx == Approx(exact).margin(0.02 * vp));
    }
  report("eq 3.10 across a corner vs exact quadrant volume, max |err| / V_p", worst);
  // the quadrature itself: a half and a quarter sphere
  CHECK(quadrature_sphere_quadrant(r, 0.0, 0.0) == Approx(vp / 4).epsilon(1e-10));
  CHECK(quadrature_sphere_quadrant(r, -r, 0.0) == Approx(vp / 2).epsilon(1e-10));
}

// ---- area weighting (eqs 2.71-2.72) -------------------------------------------------

TEST_CASE("area weights sum to 1 and interpolate linear fields exactly (eqs 2.71-2.72)", "[coupling][laws]") {
  std::mt19937_64 rng(1992);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // a staggered grid: points at x0 + i hx, i = lo_x..hi_x (here with a ghost
  // point, lo = -1), y0 + j hy
  const double x0 = 0.0025, hx = 0.005, y0 = -0.0025, hy = 0.004;
  const int lo_x = -1, hi_x = 20, lo_y = 0, hi_y = 30;
  const double ax = 3.7, by = -1.3, c = 0.4;
  double worst_lin = 0.0, worst_sum = 0.0;
  for (int n = 0; n < 5000; ++n) {
    const double x = x0 + (lo_x + (hi_x - lo_x) * u(rng)) * hx, y = y0 + (lo_y + (hi_y - lo_y) * u(rng)) * hy;
    const AxisWeight wx = axis_weight(x, x0, 1.0 / hx, lo_x, hi_x), wy = axis_weight(y, y0, 1.0 / hy, lo_y, hi_y);
    // the bracketing points and the fractions, independently
    const int kx = static_cast<int>(std::floor((x - x0) / hx));
    CHECK(wx.k == kx);
    CHECK(wx.f == Approx((x - (x0 + kx * hx)) / hx).margin(1e-12));
    CHECK(wx.f >= 0.0);
    CHECK(wx.f <= 1.0);
    const GridWeights g = grid_weights(wx, wy);
    double sum = 0.0, q = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        CHECK(g.w[a][b] >= 0.0);
        sum += g.w[a][b];
        const double px = x0 + (g.i + a) * hx, py = y0 + (g.j + b) * hy;
        q += g.w[a][b] * (ax * px + by * py + c);
      }
    worst_sum = std::max(worst_sum, std::abs(sum - 1.0));
    worst_lin = std::max(worst_lin, std::abs(q - (ax * x + by * y + c)));
    // eq 2.72 with the areas: A_i,j = (DX - dx)(DY - dy) etc. over DX DY
    const double dx = x - (x0 + g.i * hx), dy = y - (y0 + g.j * hy);
    CHECK(g.w[0][0] == Approx((hx - dx) * (hy - dy) / (hx * hy)).margin(1e-12));
    CHECK(g.w[1][0] == Approx(dx * (hy - dy) / (hx * hy)).margin(1e-12));
    CHECK(g.w[1][1] == Approx(dx * dy / (hx * hy)).margin(1e-12));
    CHECK(g.w[0][1] == Approx((hx - dx) * dy / (hx * hy)).margin(1e-12));
  }
  report("area weights: max |sum - 1|", worst_sum);
  report("area weights: bilinear interpolation of a linear field, max |err|", worst_lin);
  CHECK(worst_sum < 1e-15);
  CHECK(worst_lin < 1e-14);
}

TEST_CASE("area weights clamp beyond the end points", "[coupling][laws]") {
  const double x0 = 0.0, h = 0.1;
  for (double s : {-1.0, -0.05, 0.0}) {
    const AxisWeight w = axis_weight(s, x0, 1.0 / h, 0, 10);
    CHECK(w.k == 0);
    CHECK(w.f == 0.0);  // all on point 0
  }
  for (double s : {1.0, 1.05, 7.0}) {
    const AxisWeight w = axis_weight(s, x0, 1.0 / h, 0, 10);
    CHECK(w.k == 9);
    CHECK(w.f == 1.0);  // all on point 10
  }
  // with a ghost point (lo = -1): below it all on -1
  const AxisWeight g = axis_weight(-0.3, x0, 1.0 / h, -1, 10);
  CHECK(g.k == -1);
  CHECK(g.f == 0.0);
  // a single point: all on it
  const AxisWeight one = axis_weight(0.37, x0, 1.0 / h, 4, 4);
  CHECK(one.k == 4);
  CHECK(one.f == 0.0);
  // a corner beyond both ends: one point gets everything
  const GridWeights c = grid_weights(axis_weight(2.0, x0, 1.0 / h, 0, 10), axis_weight(-2.0, x0, 1.0 / h, 0, 5));
  CHECK(c.i == 9);
  CHECK(c.j == 0);
  CHECK(c.w[1][0] == 1.0);
  CHECK(c.w[0][0] + c.w[0][1] + c.w[1][1] == 0.0);
  // clamped interpolation gives the end value of a linear field
  const AxisWeight w = axis_weight(1.3, x0, 1.0 / h, 0, 10);
  const double q = (1.0 - w.f) * (2.0 * (w.k * h) + 1.0) + w.f * (2.0 * ((w.k + 1) * h) + 1.0);
  CHECK(q == Approx(2.0 * 1.0 + 1.0).epsilon(1e-15));
}

TEST_CASE("what a particle spreads to a point is that point's interpolation weight", "[coupling][laws]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 1.2);  // some beyond the ends
  const int nx = 8, ny = 6;
  const double h = 0.125, k = 1.0 / 5;
  for (int n = 0; n < 200; ++n) {
    const double x = u(rng) * nx * h, y = u(rng) * ny * k;
    const GridWeights g = grid_weights(axis_weight(x, 0.0, 1.0 / h, 0, nx), axis_weight(y, 0.0, 1.0 / k, 0, ny));
    // spread a unit quantity
    std::vector<double> spread((nx + 1) * (ny + 1), 0.0);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) spread[(g.i + a) * (ny + 1) + (g.j + b)] += g.w[a][b];
    double total = 0.0;
    for (int p = 0; p < (nx + 1) * (ny + 1); ++p) {
      // interpolate the indicator of point p
      double q = 0.0;
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) q += g.w[a][b] * ((g.i + a) * (ny + 1) + (g.j + b) == p ? 1.0 : 0.0);
      CHECK(q == spread[p]);
      total += spread[p];
    }
    CHECK(total == Approx(1.0).epsilon(1e-15));
  }
}

// ---- drag -------------------------------------------------------------------------

namespace {
// standard drag of a lone sphere, 3/4 C_d rho |u - v| / D per unit particle
// volume, with the Schiller-Naumann C_d (the form of eq 2.69 and eq 7.3) at
// Re = rho |u - v| D / mu
double single_particle_factor(double slip, double d, double rho, double mu) {
  const double re = rho * slip * d / mu;
  if (re <= 0.0) return 18.0 * mu / (d * d);  // Stokes: 3 pi mu D / V_p
  const double cd = re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
  return 0.75 * cd * rho * slip / d;
}
}  // namespace

TEST_CASE("particle drag factor beta / (1 - eps) (eq 2.66)", "[coupling][laws]") {
  const double d = 5e-4, rho = 1.2, mu = 1.8e-5;
  double worst = 0.0;
  for (double eps : {0.3, 0.45, 0.6, 0.79, 0.7999999, 0.8, 0.85, 0.95, 0.999})
    for (double slip : {0.0, 1e-7, 1e-3, 0.1, 1.0, 5.0, 40.0, 100.0}) {
      const double f = ergun_wen_yu_drag_factor(eps, slip, d, rho, mu);
      const double ref = ergun_wen_yu_beta(eps, slip, d, rho, mu) / (1.0 - eps);
      CHECK(f == Approx(ref).epsilon(1e-12));
      worst = std::max(worst, rel(f, ref));
    }
  report("ergun_wen_yu_drag_factor vs beta / (1 - eps), max rel error", worst);
  // finite at eps = 1 and at zero slip; the lone-particle drag there
  for (double slip : {0.0, 1e-9, 0.01, 0.3, 2.0, 10.0, 50.0}) {
    const double f = ergun_wen_yu_drag_factor(1.0, slip, d, rho, mu);
    CHECK(std::isfinite(f));
    CHECK(f == Approx(single_particle_factor(slip, d, rho, mu)).epsilon(1e-13));
    // V_p f |u - v| = pi/8 D^2 C_d rho |u - v|^2
    const double vp = pi / 6 * d * d * d, re = rho * slip * d / mu;
    if (re > 0 && re < 1000) {
      const double cd = 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687));
      CHECK(vp * f * slip == Approx(pi / 8 * d * d * cd * rho * slip * slip).epsilon(1e-13));
    }
  }
  // Stokes: 3 pi mu D |u - v| on the particle at eps = 1
  CHECK(ergun_wen_yu_drag_factor(1.0, 0.0, d, rho, mu) * pi / 6 * d * d * d == Approx(3 * pi * mu * d).epsilon(1e-14));
  // continuity towards eps -> 1 and slip -> 0
  CHECK(ergun_wen_yu_drag_factor(1.0 - 1e-12, 1.0, d, rho, mu) ==
        Approx(ergun_wen_yu_drag_factor(1.0, 1.0, d, rho, mu)).epsilon(1e-10));
  CHECK(ergun_wen_yu_drag_factor(0.9, 1e-12, d, rho, mu) ==
        Approx(ergun_wen_yu_drag_factor(0.9, 0.0, d, rho, mu)).epsilon(1e-6));
  CHECK(ergun_wen_yu_drag_factor(0.5, 0.0, d, rho, mu) == Approx(150.0 * 0.5 / 0.5 * mu / (d * d)).epsilon(1e-14));
}

TEST_CASE("riser drag with the Richardson-Zaki correction (eqs 7.2-7.4)", "[coupling][laws]") {
  const double d = 5e-4, rho = 1.2 * 1.2e5 / 101325.0, mu = 1.8e-5;
  const double vp = pi / 6 * d * d * d;
  double worst = 0.0;
  for (double eps : {0.6, 0.8, 0.9, 0.97, 1.0})
    for (double slip : {1e-6, 0.05, 0.5, 2.0, 5.0, 30.0}) {
      // eq 7.2 as printed, with eq 7.3 at Re_p of eq 7.4
      const double re = eps * rho * slip * d / mu;
      const double cd = re < 1000.0 ? 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687)) : 0.44;
      const double force = pi / 8 * d * d * cd * rho * slip * slip * std::pow(eps, -2.7);
      const double k = riser_drag_factor(eps, slip, d, rho, mu);
      CHECK(vp * k * slip == Approx(force).epsilon(1e-13));
      worst = std::max(worst, rel(vp * k * slip, force));
      // same C_d and Re as Wen & Yu's factor: the two differ by eps^-2.7 / eps^(1 - 2.65)
      if (eps >= 0.8)
        CHECK(k / ergun_wen_yu_drag_factor(eps, slip, d, rho, mu) == Approx(std::pow(eps, -1.05)).epsilon(1e-13));
    }
  report("riser_drag_factor vs eq 7.2 by hand, max rel error", worst);
  // a lone particle: the standard drag
  for (double slip : {0.0, 0.01, 1.0, 5.0, 100.0})
    CHECK(riser_drag_factor(1.0, slip, d, rho, mu) == Approx(single_particle_factor(slip, d, rho, mu)).epsilon(1e-13));
  // zero slip: Stokes drag 3 pi mu D V with the corrections, eps^-2.7 and the
  // 1/eps of Re_p (eq 7.4)
  for (double eps : {0.5, 0.9, 1.0}) {
    CHECK(riser_drag_factor(eps, 0.0, d, rho, mu) * vp == Approx(3 * pi * mu * d * std::pow(eps, -3.7)).epsilon(1e-14));
    CHECK(riser_drag_factor(eps, 1e-12, d, rho, mu) == Approx(riser_drag_factor(eps, 0.0, d, rho, mu)).epsilon(1e-6));
  }
}

// ---- lift and rotational drag (eqs 7.5-7.8, table 7.1) ----------------------------------

namespace {
Vec<3> v3(double x, double y, double z) {
  Vec<3> v;
  v[0] = x;
  v[1] = y;
  v[2] = z;
  return v;
}
Vec<2> v2(double x, double y) {
  Vec<2> v;
  v[0] = x;
  v[1] = y;
  return v;
}
Vec<1> s1(double w) {
  Vec<1> v;
  v[0] = w;
  return v;
}
double len(const Vec<3>& a) { return std::sqrt(dot(a, a)); }

// Mei (1992) as published: F / F_Saffman = (1 - 0.3314 b^1/2) exp(-Re/10) +
// 0.3314 b^1/2 for Re <= 40, 0.0524 (b Re)^1/2 above; b = D |w| / (2 |V|)
double mei_published(double re, double b) {
  return re <= 40 ? (1 - 0.3314 * std::sqrt(b)) * std::exp(-re / 10) + 0.3314 * std::sqrt(b)
                  : 0.0524 * std::sqrt(b * re);
}
}  // namespace

TEST_CASE("Saffman-Mei shear lift against the published forms (eq 7.5, table 7.1)", "[coupling][laws]") {
  const double rho = 1.42, mu = 1.8e-5;
  double worst_pub = 0.0;
  std::mt19937_64 rng(1965);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double d : {1e-4, 5e-4, 2e-3})
    for (int n = 0; n < 50; ++n) {
      const Vec<3> slip = v3(u(rng), 3 * u(rng), u(rng));
      const Vec<3> w0 = v3(50 * u(rng), 20 * u(rng), 400 * u(rng));
      // Saffman's configuration: the vorticity perpendicular to the slip
      const Vec<3> w = w0 - (dot(w0, slip) / dot(slip, slip)) * slip;
      const Vec<3> f = saffman_lift_force<3>(slip, w, d, rho, mu);
      // Saffman (1965): 6.46 mu a^2 (|w| / nu)^1/2 along V x w, i.e.
      // 1.615 mu D^2 (rho/mu)^1/2 |w|^-1/2 (V x w); Mei's ratio on top
      const Vec<3> vxw = cross(slip, w);
      const double re = rho * len(slip) * d / mu, b = d * len(w) / (2 * len(slip));
      const double ref =
          6.46 * mu * (d / 2) * (d / 2) * std::sqrt(rho / mu) / std::sqrt(len(w)) * len(vxw) * mei_published(re, b);
      for (int i = 0; i < 3; ++i) CHECK(f[i] == Approx(ref * vxw[i] / len(vxw)).epsilon(2e-4).margin(1e-4 * ref));
      worst_pub = std::max(worst_pub, std::abs(len(f) - ref) / ref);
      // perpendicular to the slip and to the vorticity
      CHECK(std::abs(dot(f, slip)) <= 1e-12 * len(f) * len(slip));
      CHECK(std::abs(dot(f, w)) <= 1e-12 * len(f) * len(w));
      // the thesis' coefficient form exactly
      const double re_e = rho * len(w) * d * d / (4 * mu);
      const double ratio = re <= 40 ? (1 - 0.3314 * std::sqrt(b)) * std::exp(-re / 10) + 0.3314 * std::sqrt(b)
                                    : 0.0741 * std::sqrt(re_e);
      const double clg = 8.225 * std::sqrt(re_e) / re * ratio;
      CHECK(len(f) ==
            Approx(pi / 8 * d * d * clg * rho * dot(slip, slip) * len(vxw) / (len(slip) * len(w))).epsilon(1e-13));
      CHECK(shear_lift_coefficient(re, b) == Approx(clg).epsilon(1e-13));
    }
  report("Saffman-Mei lift vs Saffman 6.46 and Mei 0.0524, max rel diff", worst_pub);
  // Re -> 0: Saffman's own value (Mei's ratio is 1)
  CHECK(mei_lift_ratio(0.0, 0.2) == Approx(1.0).epsilon(1e-15));
  CHECK(saffman_lift_coefficient(2.0, 0.5) == Approx(16 * 1.615 / pi * std::sqrt(0.5) / 2.0).epsilon(5e-5));
}

TEST_CASE("Saffman lift: eq 7.5 in 2-D, direction and limits", "[coupling][laws]") {
  const double d = 5e-4, rho = 1.42, mu = 1.8e-5;
  // eq 7.5 as printed: slip along y (particle lags the gas), chi = du_y/dx
  for (double vy : {0.2, 1.0, 3.0, 8.0})
    for (double chi : {-300.0, -20.0, 5.0, 150.0}) {
      const Vec<2> f = saffman_lift_force<2>(v2(0.0, vy), s1(chi), d, rho, mu);
      const double re = rho * vy * d / mu, xi = d * std::abs(chi) / (2 * vy),
                   re_e = rho * std::abs(chi) * d * d / (4 * mu);
      const double ratio = re <= 40 ? (1 - 0.3314 * std::sqrt(xi)) * std::exp(-re / 10) + 0.3314 * std::sqrt(xi)
                                    : 0.0741 * std::sqrt(re_e);
      const double clg = 8.225 * std::sqrt(re_e) / re * ratio;
      CHECK(f[0] == Approx(pi / 8 * d * d * clg * rho * vy * vy * (chi > 0 ? 1.0 : -1.0)).epsilon(1e-13));
      CHECK(f[1] == 0.0);
      // the 3-D form in the plane gives the same
      const Vec<3> f3 = saffman_lift_force<3>(v3(0.0, vy, 0.0), v3(0.0, 0.0, chi), d, rho, mu);
      CHECK(f3[0] == Approx(f[0]).epsilon(1e-15));
      CHECK(f3[1] == 0.0);
      CHECK(f3[2] == 0.0);
    }
  // a particle lagging the gas (u_y - v_y > 0) is pushed towards the faster
  // gas: u_y grows with x (chi > 0) -> F_x > 0
  CHECK(saffman_lift_force(v2(0.0, 1.0), s1(100.0), d, rho, mu)[0] > 0.0);  // D deduced from the slip
  // leading the gas it is pushed the other way (Saffman's sign; eq 7.5 as
  // printed keeps sign(chi) alone)
  CHECK(saffman_lift_force<2>(v2(0.0, -1.0), s1(100.0), d, rho, mu)[0] < 0.0);
  // zero slip, zero vorticity: no force; small slip: small force
  const Vec<2> z1 = saffman_lift_force<2>(v2(0.0, 0.0), s1(100.0), d, rho, mu);
  const Vec<2> z2 = saffman_lift_force<2>(v2(0.3, 1.0), s1(0.0), d, rho, mu);
  CHECK(z1[0] == 0.0);
  CHECK(z1[1] == 0.0);
  CHECK(z2[0] == 0.0);
  CHECK(z2[1] == 0.0);
  const double small = std::abs(saffman_lift_force<2>(v2(0.0, 1e-8), s1(100.0), d, rho, mu)[0]);
  CHECK(small < 1e-12);
  // as Re_p -> 0 Mei's ratio -> 1 whatever xi: Saffman's 1.615 D^2 (rho mu |w|)^1/2 |V|
  CHECK(small == Approx(6.46 / 4 * d * d * std::sqrt(rho * mu * 100.0) * 1e-8).epsilon(1e-4));
}

TEST_CASE("Shear lift as the thesis prints eq 7.5 (lift_shear = \"thesis\"): x only, |V|^2 sign(chi)",
          "[coupling][laws]") {
  const double d = 5e-4, rho = 1.42, mu = 1.8e-5;
  for (double vx : {-2.0, 0.0, 0.7})
    for (double vy : {-1.0, 0.2, 3.0, 8.0})
      for (double chi : {-300.0, -20.0, 5.0, 150.0}) {
        // table 7.1 written out, at |V| of the whole slip and |chi|
        const double v = std::sqrt(vx * vx + vy * vy);
        const double re = rho * v * d / mu, xi = d * std::abs(chi) / (2 * v),
                     re_e = rho * std::abs(chi) * d * d / (4 * mu);
        const double ratio = re <= 40 ? (1 - 0.3314 * std::sqrt(xi)) * std::exp(-re / 10) + 0.3314 * std::sqrt(xi)
                                      : 0.0741 * std::sqrt(re_e);
        const double want = pi / 8 * d * d * (8.225 * std::sqrt(re_e) / re * ratio) * rho * v * v * (chi > 0 ? 1 : -1);
        const Vec<2> f = thesis_shear_lift_force<2>(v2(vx, vy), chi, d, rho, mu);
        INFO("V = (" << vx << ", " << vy << "), chi = " << chi);
        CHECK(f[0] == Approx(want).epsilon(1e-13));
        CHECK(f[1] == 0.0);
        const Vec<3> f3 = thesis_shear_lift_force<3>(v3(vx, vy, 0.0), chi, d, rho, mu);
        CHECK(f3[0] == Approx(want).epsilon(1e-13));
        CHECK(f3[1] == 0.0);
        CHECK(f3[2] == 0.0);
        // a slip along +y: Saffman's vector form with w = chi, which the
        // thesis' riser has (its particles lag the gas)
        if (vx == 0.0 && vy > 0.0)
          CHECK(f[0] == Approx(saffman_lift_force<2>(v2(0.0, vy), s1(chi), d, rho, mu)[0]).epsilon(1e-13));
      }
  // printed as sign(chi) alone: a particle that leads the gas is pushed the
  // same way as one that lags it (Saffman's form reverses)
  CHECK(thesis_shear_lift_force<2>(v2(0.0, -1.0), 100.0, d, rho, mu)[0] > 0.0);
  CHECK(saffman_lift_force<2>(v2(0.0, -1.0), s1(100.0), d, rho, mu)[0] < 0.0);
  CHECK(thesis_shear_lift_force<2>(v2(0.0, 0.0), 100.0, d, rho, mu)[0] == 0.0);
  CHECK(thesis_shear_lift_force<2>(v2(0.3, 1.0), 0.0, d, rho, mu)[0] == 0.0);
}

TEST_CASE("Mei's two rows meet at Re_p = 40 up to exp(-4) (table 7.1)", "[coupling][laws]") {
  for (double xi : {0.005, 0.05, 0.2, 0.4}) {
    const double below = mei_lift_ratio(40.0, xi), above = mei_lift_ratio(std::nextafter(40.0, 100.0), xi);
    // the published rows at 40: the jump is exp(-4) (1 - 0.3314 xi^1/2) + (0.3314 - 0.0524 sqrt 40) xi^1/2
    const double jump =
        std::exp(-4.0) * (1 - 0.3314 * std::sqrt(xi)) + (0.3314 - 0.0524 * std::sqrt(40.0)) * std::sqrt(xi);
    CHECK(below - above == Approx(jump).margin(2e-5));
    CHECK(std::abs(below - above) < std::exp(-4.0) + 1e-4);
  }
}

TEST_CASE("Magnus lift against Rubinow & Keller and table 7.1 (eqs 7.6-7.7)", "[coupling][laws]") {
  const double rho = 1.42, mu = 1.8e-5;
  std::mt19937_64 rng(1961);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (double d : {1e-4, 5e-4, 3e-3})
    for (int n = 0; n < 50; ++n) {
      const Vec<3> slip = v3(u(rng), 5 * u(rng), u(rng));
      const Vec<3> wr = v3(300 * u(rng), 300 * u(rng), 3000 * u(rng));
      const Vec<3> f = magnus_lift_force<3>(slip, wr, d, rho, mu);
      const double re = rho * len(slip) * d / mu;
      const double gamma = d * len(wr) / (2 * len(slip));
      // the thesis' form: pi/8 D^2 C_LM rho |V| (V x w_r) / |w_r|
      const double clm = re < 10 ? 2 * gamma : re < 500 ? 3.8 * gamma / std::sqrt(re) : 0.40 * gamma;
      const Vec<3> vxw = cross(slip, wr);
      for (int i = 0; i < 3; ++i)
        CHECK(f[i] ==
              Approx(pi / 8 * d * d * clm * rho * len(slip) * vxw[i] / len(wr)).epsilon(1e-12).margin(1e-14 * len(f)));
      CHECK(magnus_lift_coefficient(re, gamma) == Approx(clm).epsilon(1e-14));
      // Rubinow & Keller (1961): F = pi a^3 rho (V x w_r) at low Re
      if (re < 10) {
        const double a = d / 2;
        for (int i = 0; i < 3; ++i)
          CHECK(f[i] == Approx(pi * a * a * a * rho * vxw[i]).epsilon(1e-13).margin(1e-14 * len(f)));
        worst = std::max(worst, len(f - pi * a * a * a * rho * vxw) / len(f));
      }
      CHECK(std::abs(dot(f, slip)) <= 1e-12 * len(f) * len(slip));
      CHECK(std::abs(dot(f, wr)) <= 1e-12 * len(f) * len(wr));
    }
  report("Magnus lift vs Rubinow & Keller pi a^3 rho V x w, max rel error", worst);
  // a ball moving in +x through still air (slip -x) with topspin (w along +y,
  // z up) is pushed down
  const Vec<3> top = magnus_lift_force<3>(v3(-1.0, 0.0, 0.0), v3(0.0, 200.0, 0.0), 1e-3, rho, mu);
  CHECK(top[2] < 0.0);
  // Re_p = 79: the middle row, F_z = -pi/16 D^3 rho 3.8 Re_p^-1/2 |V| |w|
  const double re_top = rho * 1.0 * 1e-3 / mu;
  CHECK(top[2] == Approx(-pi / 16 * 1e-9 * rho * 3.8 / std::sqrt(re_top) * 200.0).epsilon(1e-13));
  // 2-D and 3-D agree in the plane
  const Vec<2> f2 = magnus_lift_force<2>(v2(0.3, -1.2), s1(450.0), 5e-4, rho, mu);
  const Vec<3> f3 = magnus_lift_force<3>(v3(0.3, -1.2, 0.0), v3(0.0, 0.0, 450.0), 5e-4, rho, mu);
  CHECK(f2[0] == Approx(f3[0]).epsilon(1e-15));
  CHECK(f2[1] == Approx(f3[1]).epsilon(1e-15));
  // no slip or no relative spin: no force
  CHECK(len(magnus_lift_force<3>(v3(0, 0, 0), v3(0, 0, 100), 5e-4, rho, mu)) == 0.0);
  CHECK(len(magnus_lift_force<3>(v3(1, 0, 0), v3(0, 0, 0), 5e-4, rho, mu)) == 0.0);
  // the rows as printed, with their jumps at Re_p = 10 and 500
  CHECK(magnus_lift_slope(9.999) == 2.0);
  CHECK(magnus_lift_slope(10.0) == Approx(3.8 / std::sqrt(10.0)).epsilon(1e-15));
  CHECK(magnus_lift_slope(499.0) == Approx(3.8 / std::sqrt(499.0)).epsilon(1e-15));
  CHECK(magnus_lift_slope(500.0) == 0.40);
}

TEST_CASE("relative spin (eq 7.7): no torque in solid-body rotation with the gas", "[coupling][laws]") {
  // gas in solid-body rotation u = W x r has curl u = 2 W; a particle spinning
  // with it has w_r = 0
  const Vec<3> W = v3(0.0, 0.0, 37.0);
  const Vec<3> curl = 2.0 * W;
  const Vec<3> wr = relative_spin(W, curl);
  CHECK(len(wr) == 0.0);
  CHECK(len(rotational_drag_torque(wr, 5e-4, 1.2, 1.8e-5)) == 0.0);
  const Vec<1> w2 = relative_spin(s1(10.0), s1(4.0));
  CHECK(w2[0] == 8.0);
}

TEST_CASE("rotational drag against Stokes and Dennis et al. (eq 7.8, table 7.1)", "[coupling][laws]") {
  const double rho = 1.42, mu = 1.8e-5;
  double worst = 0.0;
  for (double d : {2e-4, 5e-4, 2e-3})
    for (double w : {1e-3, 10.0, 300.0, 3e3, 2e4, 1e5, 5e5}) {
      const Vec<3> wr = v3(0.3 * w, -0.4 * w, std::sqrt(0.75) * w);  // |wr| = w
      const Vec<3> t = rotational_drag_torque(wr, d, rho, mu);
      const double a = d / 2, re = rho * w * a * a / mu;  // Re_w = rho |w| D^2 / (4 mu)
      double ref;
      if (re <= 10) {
        ref = 8 * pi * mu * a * a * a * w;  // Stokes torque on a rotating sphere
      } else {
        // Dennis et al.: T = 1/2 rho w^2 a^5 C_M, C_M = alpha Re^-1/2 + beta Re^-1
        const double al = re <= 20 ? 5.32 : re <= 50 ? 6.44 : 6.45, be = re <= 20 ? 37.2 : re <= 50 ? 32.2 : 32.1;
        ref = 0.5 * rho * w * w * a * a * a * a * a * (al / std::sqrt(re) + be / re);
        // and the thesis' form -pi/64 D^5 C_m rho |w| w
        CHECK(len(t) ==
              Approx(pi / 64 * std::pow(d, 5) * rotational_drag_coefficient(re) * rho * w * w).epsilon(1e-13));
      }
      CHECK(len(t) == Approx(ref).epsilon(1e-13));
      worst = std::max(worst, rel(len(t), ref));
      // opposes the relative spin, along it
      for (int i = 0; i < 3; ++i) CHECK(t[i] == Approx(-len(t) / w * wr[i]).epsilon(1e-13).margin(1e-16 * len(t)));
    }
  report("rotational drag vs Stokes / Dennis et al., max rel error", worst);
  // 2-D (spin about z) equals 3-D
  for (double w : {-50.0, 2e3, -4e4}) {
    const Vec<1> t2 = rotational_drag_torque(s1(w), 5e-4, rho, mu);
    const Vec<3> t3 = rotational_drag_torque(v3(0, 0, w), 5e-4, rho, mu);
    CHECK(t2[0] == Approx(t3[2]).epsilon(1e-15));
    CHECK(t2[0] * w < 0.0);
  }
  // creeping flow: C_m = 16 / Re_w, pi C_m = C_M = 16 pi / Re_w
  CHECK(rotational_drag_coefficient(0.5) == Approx(32.0).epsilon(1e-15));
  // the Dennis rows meet within 4e-4; the creeping-flow value meets the first with 7.5%
  const auto jump = [](double re) {
    return rotational_drag_coefficient(std::nextafter(re, 1e9)) / rotational_drag_coefficient(re) - 1.0;
  };
  CHECK(std::abs(jump(20.0)) < 2e-4);
  CHECK(std::abs(jump(50.0)) < 4e-4);
  CHECK(jump(20.0) ==
        Approx((6.44 / std::sqrt(20.0) + 32.2 / 20) / (5.32 / std::sqrt(20.0) + 37.2 / 20) - 1).epsilon(1e-9));
  CHECK(jump(10.0) == Approx((5.32 / std::sqrt(10.0) + 3.72) / (16 * pi / 10) - 1).epsilon(1e-9));
  report("rotational drag coefficient: jump at Re_w = 10", jump(10.0));
  report("rotational drag coefficient: jump at Re_w = 20", jump(20.0));
  report("rotational drag coefficient: jump at Re_w = 50", jump(50.0));
  // zero spin: zero torque, no NaN
  const Vec<3> t0 = rotational_drag_torque(v3(0, 0, 0), 5e-4, rho, mu);
  CHECK(len(t0) == 0.0);
}

TEST_CASE("Wen and Yu's minimum fluidisation velocity gives the thesis' u_mf of 4 mm particles", "[coupling][laws]") {
  // thesis ch. 4 (table 4.1) and ch. 6 §2: 4 mm particles in air at 293 K
  // and 1 atm (rho_g = 1.2, mu_g = 1.8e-5 Pa s) of 2700, 1800 and
  // 900 kg/m^3 have u_mf = 1.78 (ch. 4; 1.79 in ch. 6), 1.42 and 0.98 m/s
  const double rho_g = 101325.0 * 28.8e-3 / (8.314 * 293.0), mu = 1.8e-5, g = 9.81;
  CHECK(wen_yu_minimum_fluidisation_velocity(4e-3, 2700.0, rho_g, mu, g) == Approx(1.785).margin(0.01));
  CHECK(wen_yu_minimum_fluidisation_velocity(4e-3, 1800.0, rho_g, mu, g) == Approx(1.42).margin(0.01));
  CHECK(wen_yu_minimum_fluidisation_velocity(4e-3, 900.0, rho_g, mu, g) == Approx(0.98).margin(0.01));
  // the creeping-flow limit of small particles: Re_mf -> 0.0408 Ar / (2 33.7),
  // u_mf = (rho_p - rho_g) g d^2 / (1650 mu_g) (Kunii & Levenspiel)
  const double d = 50e-6, rho_p = 2500.0;
  CHECK(wen_yu_minimum_fluidisation_velocity(d, rho_p, rho_g, mu, g) ==
        Approx((rho_p - rho_g) * g * d * d / (1651.96 * mu)).epsilon(1e-3));
}

TEST_CASE("Ergun's minimum fluidisation velocity balances the bed's weight at the packing's void fraction",
          "[coupling][laws]") {
  const double rho_g = 101325.0 * 28.8e-3 / (8.314 * 293.0), mu = 1.8e-5, g = 9.81;
  for (const double eps : {0.36, 0.4, 0.45, 0.5}) {
    for (const double d : {50e-6, 5e-4, 4e-3}) {
      const double rho_p = 2700.0;
      const double u = ergun_minimum_fluidisation_velocity(eps, d, rho_p, rho_g, mu, g);
      // the pressure gradient of eq 2.67's Ergun form at U = u equals the
      // buoyant weight per volume (1 - eps)(rho_p - rho_g) g
      const double grad = 150.0 * (1 - eps) * (1 - eps) * mu * u / (eps * eps * eps * d * d) +
                          1.75 * (1 - eps) * rho_g * u * u / (eps * eps * eps * d);
      INFO("eps " << eps << ", d " << d);
      CHECK(grad == Approx((1 - eps) * (rho_p - rho_g) * g).epsilon(1e-12));
    }
  }
  // the viscous limit: u = (rho_p - rho_g) g eps^3 d^2 / (150 (1 - eps) mu)
  const double eps = 0.4, d = 20e-6;
  CHECK(ergun_minimum_fluidisation_velocity(eps, d, 2500.0, rho_g, mu, g) ==
        Approx((2500.0 - rho_g) * g * eps * eps * eps * d * d / (150.0 * (1 - eps) * mu)).epsilon(1e-4));
  // looser packings fluidise later; and Wen & Yu's correlation sits between
  // the u_mf of eps = 0.38 and 0.45 for the thesis' 4 mm aluminium
  CHECK(ergun_minimum_fluidisation_velocity(0.45, 4e-3, 2700.0, rho_g, mu, g) >
        ergun_minimum_fluidisation_velocity(0.40, 4e-3, 2700.0, rho_g, mu, g));
  const double wy = wen_yu_minimum_fluidisation_velocity(4e-3, 2700.0, rho_g, mu, g);
  CHECK(ergun_minimum_fluidisation_velocity(0.38, 4e-3, 2700.0, rho_g, mu, g) < wy);
  CHECK(ergun_minimum_fluidisation_velocity(0.45, 4e-3, 2700.0, rho_g, mu, g) > wy);
}
