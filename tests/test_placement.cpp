// Size distribution (eq 4.13 with sieving) and placement (lattice, random
// fill) against independent references.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/particles.hpp"
#include "core/scene.hpp"

using namespace dpm;

namespace {

double Phi(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// inverse of Phi by bisection (independent of the code under test)
double Phi_inv(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 200; ++i) {
    double mid = 0.5 * (lo + hi);
    (Phi(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Scene scene_with(const std::string& species_block, int dim = 2, const std::string& extra = "") {
  std::string text = "[scene]\nname = \"p\"\ndimension = " + std::to_string(dim) +
                     "\nduration = 0.01\n[domain]\nwidth = 0.1\nheight = 0.1\n" +
                     (dim == 3 ? "depth = 0.02\n" : "") + "[time]\ndt = 1e-4\n[particles]\n" + species_block +
                     "[soft_sphere]\nnormal_stiffness = 100.0\n" + extra;
  return parse_scene_text(text, "test.toml");
}

}  // namespace

TEST_CASE("log-normal diameters: median and sieving cut-offs of 1e5 draws (eq 4.13)", "[placement]") {
  SpeciesSpec s;
  s.name = "glass";
  s.density = 2930;
  s.diameter = 850e-6;
  s.size_kind = SizeKind::Lognormal;
  s.geometric_std = 50e-6;
  Rng rng(12345);
  const long n = 100000;
  auto d = draw_diameters(s, n, rng);
  REQUIRE(static_cast<long>(d.size()) == n);
  const double lo = 800e-6, hi = 900e-6;
  CHECK(*std::min_element(d.begin(), d.end()) >= lo);
  CHECK(*std::max_element(d.begin(), d.end()) <= hi);
  // sieving is sharp: draws reach close to both cut-offs
  CHECK(*std::min_element(d.begin(), d.end()) < lo + 1e-6);
  CHECK(*std::max_element(d.begin(), d.end()) > hi - 1e-6);
  // z = ln(d / D_cm) / ln(sigma_g), sigma_g = 1 + sigma/D_cm: a standard normal
  // truncated to [a, b]; its median solves Phi(z) = (Phi(a) + Phi(b)) / 2.
  const double ls = std::log(1.0 + 50.0 / 850.0);
  const double a = std::log(lo / 850e-6) / ls, b = std::log(hi / 850e-6) / ls;
  const double z_med = Phi_inv(0.5 * (Phi(a) + Phi(b)));
  std::vector<double> z(d.size());
  for (size_t i = 0; i < d.size(); ++i) z[i] = std::log(d[i] / 850e-6) / ls;
  std::nth_element(z.begin(), z.begin() + n / 2, z.end());
  // sampling error of a median ~ 1.25 sd / sqrt(n) = 0.004 here
  CHECK(z[n / 2] == Approx(z_med).margin(0.015));
  // the fraction inside one geometric sd below the median matches the truncated CDF
  const double p_ref = (Phi(0.0) - Phi(a)) / (Phi(b) - Phi(a));
  const double p = static_cast<double>(std::count_if(d.begin(), d.end(), [](double x) { return x < 850e-6; })) / n;
  CHECK(p == Approx(p_ref).margin(0.005));
}

TEST_CASE("same seed, same diameters; another seed, others", "[placement]") {
  SpeciesSpec s;
  s.diameter = 1e-3;
  s.size_kind = SizeKind::Lognormal;
  s.geometric_std = 0.1e-3;
  Rng a(7), b(7), c(8);
  auto da = draw_diameters(s, 1000, a), db = draw_diameters(s, 1000, b), dc = draw_diameters(s, 1000, c);
  CHECK(da == db);
  CHECK(da != dc);
}

namespace {
// brute-force O(N^2) check of a placement
void check_no_overlap_inside(const HostParticles& p, const std::vector<double>& region) {
  const int D = p.dimension;
  long overlaps = 0, outside = 0;
  for (long i = 0; i < p.size(); ++i) {
    for (int k = 0; k < D; ++k) {
      const double x = p.position[i * D + k];
      if (x - p.radius[i] < region[2 * k] - 1e-15 || x + p.radius[i] > region[2 * k + 1] + 1e-15) ++outside;
    }
    for (long j = i + 1; j < p.size(); ++j) {
      double d2 = 0;
      for (int k = 0; k < D; ++k) {
        const double d = p.position[i * D + k] - p.position[j * D + k];
        d2 += d * d;
      }
      const double rs = p.radius[i] + p.radius[j];
      if (d2 < rs * rs) ++overlaps;
    }
  }
  CHECK(overlaps == 0);
  CHECK(outside == 0);
}
}  // namespace

TEST_CASE("random fill: no overlaps, all inside the region (2-D and 3-D, polydisperse, two species)", "[placement]") {
  SECTION("2-D") {
    Scene s = scene_with(R"([[particles.species]]
name = "a"
density = 2500.0
diameter = 2e-3
size_distribution = { kind = "lognormal", geometric_std = 0.5e-3 }
count = 500
placement = { kind = "random", region = [0.01, 0.09, 0.0, 0.06] }
[[particles.species]]
name = "b"
density = 2500.0
diameter = 3e-3
count = 150
placement = { kind = "random", region = [0.01, 0.09, 0.0, 0.1] }
)");
    HostParticles p = place_particles(s);
    REQUIRE(p.size() == 650);
    check_no_overlap_inside(p, {0.0, 0.1, 0.0, 0.1});
    // species a stays in its own region
    long outside_a = 0;
    for (long i = 0; i < p.size(); ++i)
      if (p.species[i] == 0 && (p.position[2 * i + 1] + p.radius[i] > 0.06 + 1e-15 ||
                                p.position[2 * i] - p.radius[i] < 0.01 - 1e-15))
        ++outside_a;
    CHECK(outside_a == 0);
    // ids are 0..N-1, each once
    std::vector<int> ids = p.id;
    std::sort(ids.begin(), ids.end());
    for (long i = 0; i < p.size(); ++i) REQUIRE(ids[i] == i);
  }
  SECTION("3-D") {
    Scene s = scene_with(R"([[particles.species]]
name = "a"
density = 2500.0
diameter = 2e-3
size_distribution = { kind = "lognormal", geometric_std = 0.3e-3 }
count = 1500
placement = { kind = "random", region = [0.0, 0.1, 0.0, 0.05, 0.0, 0.02] }
)",
                         3);
    HostParticles p = place_particles(s);
    REQUIRE(p.size() == 1500);
    check_no_overlap_inside(p, {0.0, 0.1, 0.0, 0.05, 0.0, 0.02});
  }
}

TEST_CASE("lattice placement puts particles on the pitch, bottom layer first", "[placement]") {
  Scene s = scene_with(R"([[particles.species]]
name = "a"
density = 2500.0
diameter = 2e-3
count = 30
placement = { kind = "lattice", region = [0.0, 0.025, 0.0, 0.1], spacing = 2.5e-3 }
)");
  HostParticles p = place_particles(s);
  REQUIRE(p.size() == 30);
  // 10 per row: rows at y = 1.25, 3.75, 6.25 mm
  for (long i = 0; i < p.size(); ++i) {
    const double x = p.position[2 * i], y = p.position[2 * i + 1];
    const double fx = x / 2.5e-3 - 0.5, fy = y / 2.5e-3 - 0.5;
    CHECK(std::abs(fx - std::round(fx)) < 1e-9);
    CHECK(std::abs(fy - std::round(fy)) < 1e-9);
    CHECK(y < 7e-3);
  }
  check_no_overlap_inside(p, {0.0, 0.1, 0.0, 0.1});
}

TEST_CASE("mass of every particle is that of a sphere, in 2-D as in 3-D", "[placement]") {
  Scene s = scene_with(R"([[particles.species]]
name = "a"
density = 2700.0
diameter = 4e-3
count = 3
placement = { kind = "lattice", region = [0.0, 0.1, 0.0, 0.1] }
)");
  HostParticles p = place_particles(s);
  for (long i = 0; i < p.size(); ++i) CHECK(p.mass[i] == Approx(2700.0 * M_PI / 6.0 * 64e-9).epsilon(1e-14));
}
