// Size distribution (eq 4.13 with sieving) and placement (lattice, random
// fill) against independent references.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"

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
                     "\nduration = 0.01\n[domain]\nwidth = 0.1\nheight = 0.1\n" + (dim == 3 ? "depth = 0.02\n" : "") +
                     "[time]\ndt = 1e-4\n[particles]\n" + species_block + "[soft_sphere]\nnormal_stiffness = 100.0\n" +
                     extra;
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
      if (p.species[i] == 0 &&
          (p.position[2 * i + 1] + p.radius[i] > 0.06 + 1e-15 || p.position[2 * i] - p.radius[i] < 0.01 - 1e-15))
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

// ---- placement.separate (separate_overlaps) ----------------------------------

namespace {

// A hexagonal packing of discs (spheres on a square-hexagonal layering in
// 3-D) at pitch `pitch` x D, every neighbour pair overlapping by (1 - pitch) D,
// with jittered sizes, in the lower part of the 0.1 m box of scene_with.
HostParticles compressed_packing(int dim, double D, double pitch, int nx, int ny, int nz = 1) {
  HostParticles hp;
  hp.dimension = dim;
  Rng rng(7);
  int id = 0;
  for (int l = 0; l < nz; ++l)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double d = D * (1.0 + 0.02 * (rng.uniform() - 0.5));
        hp.position.push_back(0.01 + (i + 0.5 * (j % 2)) * pitch * D);
        hp.position.push_back(0.005 + j * pitch * D * std::sqrt(3.0) / 2.0);
        if (dim == 3) hp.position.push_back(0.004 + l * pitch * D);
        for (int k = 0; k < dim; ++k) hp.velocity.push_back(0.1 * k + 0.01 * i);
        for (int k = 0; k < (dim == 2 ? 1 : 3); ++k) hp.angular_velocity.push_back(3.0 + k);
        hp.radius.push_back(0.5 * d);
        hp.mass.push_back(2500.0 * M_PI / 6.0 * d * d * d);
        hp.species.push_back(0);
        hp.id.push_back(id++);
      }
  return hp;
}

// brute force over all pairs: the smallest gap relative to R_a + R_b, and the
// smallest gap to a wall relative to R
void check_separated(const HostParticles& p, const double* L) {
  const int D = p.dimension;
  double worst = HUGE_VAL, worst_wall = HUGE_VAL;
  for (long i = 0; i < p.size(); ++i) {
    for (int k = 0; k < D; ++k) {
      const double x = p.position[i * D + k];
      worst_wall = std::min({worst_wall, (x - p.radius[i]) / p.radius[i], (L[k] - x - p.radius[i]) / p.radius[i]});
    }
    for (long j = i + 1; j < p.size(); ++j) {
      double d2 = 0.0;
      for (int k = 0; k < D; ++k) d2 += std::pow(p.position[i * D + k] - p.position[j * D + k], 2);
      worst = std::min(worst, std::sqrt(d2) / (p.radius[i] + p.radius[j]) - 1.0);
    }
  }
  CHECK(worst >= 0.0);       // no pair overlaps
  CHECK(worst_wall >= 0.0);  // and none reaches beyond a wall
}

}  // namespace

TEST_CASE("placement.separate pushes a packing whose every contact overlaps by 2 % apart (2-D and 3-D)",
          "[placement]") {
  for (int dim : {2, 3}) {
    INFO("dimension " << dim);
    const Scene s =
        scene_with(R"([[particles.species]]
name = "glass"
density = 2500.0
diameter = 2e-3
count = 1
placement = { kind = "random", region = )" +
                       std::string(dim == 2 ? "[0.0, 0.1, 0.0, 0.1]" : "[0.0, 0.1, 0.0, 0.1, 0.0, 0.02]") + " }\n",
                   dim);
    const double D = 2e-3;
    HostParticles p = dim == 2 ? compressed_packing(2, D, 0.98, 30, 20) : compressed_packing(3, D, 0.98, 12, 10, 6);
    const HostParticles before = p;
    const SeparationStats st = separate_overlaps(s, p);
    const double L[3] = {s.domain.width, s.domain.height, s.domain.depth};
    check_separated(p, L);
    // the packing's own overlap: 2 % of D less the jitter of the radii
    CHECK(st.max_overlap_before > 0.01 * D);
    CHECK(st.max_overlap_before < 0.04 * D);
    CHECK(st.moved == p.size());  // every particle had an overlapping neighbour
    // a loosening, not a rearrangement: the packing expands by its overlap
    // per contact, so no particle moves farther than that overlap times
    // the rows, columns (and layers) it has to shift through
    const double cells = dim == 2 ? 30 + 20 : 12 + 10 + 6;
    CHECK(st.max_displacement <= st.max_overlap_before * cells);
    // velocities, spins, sizes and order are kept
    CHECK(p.velocity == before.velocity);
    CHECK(p.angular_velocity == before.angular_velocity);
    CHECK(p.radius == before.radius);
    CHECK(p.id == before.id);
    // deterministic: a second run gives the same bits; separated particles stay put
    HostParticles q = before;
    separate_overlaps(s, q);
    CHECK(q.position == p.position);
    HostParticles again = p;
    const SeparationStats st2 = separate_overlaps(s, again);
    CHECK(again.position == p.position);
    CHECK(st2.moved == 0);
    CHECK(st2.sweeps == 1);
  }
}

TEST_CASE("placement.separate: particles that do not fit the box end with an error", "[placement]") {
  const Scene s = scene_with(R"([[particles.species]]
name = "glass"
density = 2500.0
diameter = 2e-3
count = 1
placement = { kind = "random", region = [0.0, 0.1, 0.0, 0.1] }
)");
  // 60 x 60 discs of 2 mm at pitch 0.98 D in a 0.1 m box: 0.118 m of discs per row
  HostParticles p = compressed_packing(2, 2e-3, 0.98, 60, 3);
  REQUIRE_THROWS_WITH(separate_overlaps(s, p, 200), Catch::Contains("could not push the overlapping particles apart") &&
                                                        Catch::Contains("do not fit the domain"));
}

TEST_CASE("placement.separate is a key of file placements only", "[placement][scene]") {
  auto text = [](const std::string& placement) {
    return "[scene]\nname = \"p\"\ndimension = 2\nduration = 0.01\n[domain]\nwidth = 0.1\nheight = 0.1\n[time]\n"
           "dt = 1e-4\n[particles]\n[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2e-3\n"
           "count = 4\nplacement = " +
           placement + "\n[soft_sphere]\nnormal_stiffness = 100.0\n";
  };
  const Scene f = parse_scene_text(text("{ kind = \"file\", file = \"x.h5\", separate = true }"), "t.toml");
  CHECK(f.particles.species[0].placement.separate);
  CHECK_FALSE(
      parse_scene_text(text("{ kind = \"file\", file = \"x.h5\" }"), "t.toml").particles.species[0].placement.separate);
  REQUIRE_THROWS_WITH(
      parse_scene_text(text("{ kind = \"lattice\", region = [0, 0.1, 0, 0.1], separate = true }"), "t.toml"),
      Catch::Contains("separate"));
  REQUIRE_THROWS_WITH(parse_scene_text(text("{ kind = \"file\", file = \"x.h5\", separate = 1 }"), "t.toml"),
                      Catch::Contains("separate"));
}
