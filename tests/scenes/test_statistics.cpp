// The in-run [[statistics]] (docs/scenes.md, docs/output.md) against a
// brute-force post-processing of the same run's snapshots: with the samples
// at the snapshot times, every average of /statistics/<name> equals the one
// computed here from the snapshots; the same bits on 1 and 2 threads, with
// either model, and after a resume; the degree of segregation against
// lattices of known value and a brute-force computation from snapshots; the
// tracking statistics (thesis ch. 8 §4) and the tracers against the
// snapshots; a scene without statistics runs no statistics stage; invalid
// entries and unknown particle ids are refused with exit code 2.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A 2-D pour of two species with a statistics grid of 4 x 6 cells over the
// lower part of the box, sampled at the snapshot times.
std::string pour(const std::string& name, const std::string& model, const std::string& stats) {
  return "[scene]\nname = \"" + name +
         "\"\ndimension = 2\nduration = 0.03\nseed = 5\n[domain]\nwidth = 0.04\nheight = 0.06\n"
         "[time]\ndt = 1.0e-4\noutput_interval = 0.005\n[particles]\nmodel = \"" +
         model +
         "\"\n[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2.0e-3\n"
         "size_distribution = { kind = \"lognormal\", geometric_std = 0.2e-3 }\ncount = 150\n"
         "placement = { kind = \"random\", region = [0.0, 0.04, 0.0, 0.06] }\ninitial_velocity = [0.3, -0.2]\n"
         "[[particles.species]]\nname = \"steel\"\ndensity = 7800.0\ndiameter = 3.0e-3\ncount = 20\n"
         "placement = { kind = \"random\", region = [0.0, 0.04, 0.0, 0.06] }\n"
         "[collisions]\nrestitution = 0.9\nfriction = 0.3\n[soft_sphere]\nnormal_stiffness = 2000.0\n" +
         stats;
}

const char* kStats =
    "[[statistics]]\nname = \"low\"\nregion = [0.0, 0.04, 0.0, 0.045]\ncells = [4, 6]\ninterval = 0.005\n";

bool close(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::fabs(a - b) <= 1e-10 * std::max({std::fabs(a), std::fabs(b), 1e-30});
}

// The averages of the statistic "low" from the snapshots, as docs/output.md
// defines them; the particle masses from /species/density and the radii
// (the run's own masses are not in the file: a relative tolerance of 1e-10
// covers their rounding).
void check_against_snapshots(const std::string& h5) {
  const long snaps = read_count(h5, "snapshots/count");
  REQUIRE(snaps == 7);
  const auto pos = read_doubles(h5, "particles/position"), vel = read_doubles(h5, "particles/velocity");
  const auto rad = read_doubles(h5, "particles/radius"), spc = read_doubles(h5, "particles/species");
  const auto dens = read_doubles(h5, "species/density");
  const long N = static_cast<long>(rad.size() / read_doubles(h5, "snapshots/time").size());
  const int nx = 4, ny = 6, S = 2;
  const double x0 = 0.0, x1 = 0.04, y0 = 0.0, y1 = 0.045, dx = (x1 - x0) / nx, dy = (y1 - y0) / ny;
  std::vector<double> count(nx * ny, 0.0), area(nx * ny, 0.0), mass(nx * ny, 0.0), mx(nx * ny, 0.0), my(nx * ny, 0.0),
      e2(nx * ny, 0.0), sarea(S * nx * ny, 0.0), smx(S * nx * ny, 0.0);
  for (long k = 0; k < snaps; ++k)
    for (long i = 0; i < N; ++i) {
      const long a = k * N + i;
      const double x = pos[2 * a], y = pos[2 * a + 1];
      if (!(x >= x0 && x < x1 && y >= y0 && y < y1)) continue;
      const int ci = std::min(nx - 1, static_cast<int>((x - x0) * (nx / (x1 - x0))));
      const int cj = std::min(ny - 1, static_cast<int>((y - y0) * (ny / (y1 - y0))));
      const int c = cj * nx + ci, s = static_cast<int>(spc[a]);
      const double r = rad[a], m = dens[s] * 4.0 / 3.0 * kPi * r * r * r, vx = vel[2 * a], vy = vel[2 * a + 1];
      count[c] += 1.0;
      area[c] += kPi * r * r;
      mass[c] += m;
      mx[c] += m * vx;
      my[c] += m * vy;
      e2[c] += m * (vx * vx + vy * vy);
      sarea[s * nx * ny + c] += kPi * r * r;
      smx[s * nx * ny + c] += m * vx;
    }
  const std::string g = "statistics/low/";
  REQUIRE(read_count(h5, g + "samples") == snaps);
  const auto frac = read_doubles(h5, g + "solids_fraction"), occ = read_doubles(h5, g + "occupancy");
  const auto v = read_doubles(h5, g + "velocity"), th = read_doubles(h5, g + "granular_temperature");
  const auto flux = read_doubles(h5, g + "mass_flux"), sfrac = read_doubles(h5, g + "species_solids_fraction");
  const auto sflux = read_doubles(h5, g + "species_mass_flux"), ps = read_doubles(h5, g + "particle_samples");
  const double n = static_cast<double>(snaps), cell = dx * dy;
  long visited = 0, bad = 0;
  for (int c = 0; c < nx * ny; ++c) {
    const double ux = mass[c] > 0 ? mx[c] / mass[c] : NAN, uy = mass[c] > 0 ? my[c] / mass[c] : NAN;
    const double theta = mass[c] > 0 ? (e2[c] / mass[c] - ux * ux - uy * uy) / 2.0 : NAN;
    visited += count[c] > 0 ? 1 : 0;
    bad += !(ps[c] == count[c]);
    bad += !close(frac[c], area[c] / (n * cell));
    bad += !close(occ[c], count[c] / (n * N));
    bad += !close(v[2 * c], ux) + !close(v[2 * c + 1], uy);
    bad += !close(th[c], theta);
    bad += !close(flux[2 * c], mx[c] / (n * cell)) + !close(flux[2 * c + 1], my[c] / (n * cell));
    for (int s = 0; s < S; ++s) {
      bad += !close(sfrac[s * nx * ny + c], sarea[s * nx * ny + c] / (n * cell));
      bad += !close(sflux[2 * (s * nx * ny + c)], smx[s * nx * ny + c] / (n * cell));
    }
  }
  CHECK(visited > 12);  // the particles fill most of the region
  CHECK(bad == 0);
}

}  // namespace

TEST_CASE("in-run Eulerian statistics equal the averages of the run's snapshots (both models)", "[statistics]") {
  for (const std::string model : {"soft-sphere", "hard-sphere"}) {
    ScratchDir dir("stats");
    const std::string scene = dir.write("s.toml", pour("st", model, kStats));
    auto r1 = run_dpm("run " + scene + " --threads 1 --out " + dir.file("t1"));
    INFO(model << "\n" << r1.output);
    REQUIRE(r1.exit_code == 0);
    CHECK(r1.output.find("statistics ") != std::string::npos);  // its stage in the summary
    check_against_snapshots(dir.file("t1") + "/st.h5");
    // 2 threads: the same bits
    auto r2 = run_dpm("run " + scene + " -q --threads 2 --out " + dir.file("t2"));
    REQUIRE(r2.exit_code == 0);
    for (const char* d : {"solids_fraction", "velocity", "granular_temperature", "mass_flux", "occupancy",
                          "species_solids_fraction", "species_mass_flux"}) {
      const auto a = read_doubles(dir.file("t1") + "/st.h5", std::string("statistics/low/") + d);
      const auto b = read_doubles(dir.file("t2") + "/st.h5", std::string("statistics/low/") + d);
      REQUIRE(a.size() == b.size());
      long diff = 0;
      for (size_t k = 0; k < a.size(); ++k) diff += !(a[k] == b[k]) && !(std::isnan(a[k]) && std::isnan(b[k]));
      INFO(d);
      CHECK(diff == 0);
    }
  }
}

TEST_CASE("frame and per-particle statistics equal those of the run's snapshots", "[statistics]") {
  ScratchDir dir("stats_frame");
  const std::string stats =
      "[[statistics]]\nname = \"mix\"\nkind = \"frame\"\nspecies = \"steel\"\nbins = 10\n"
      "region = [0.0, 0.04, 0.0, 0.02]\ninterval = 0.005\n"
      "[[statistics]]\nname = \"each\"\nkind = \"particle\"\ninterval = 0.005\n"
      "[[statistics]]\nname = \"slices\"\nkind = \"frame\"\nspecies = \"steel\"\nbins = 5\ncells = [2, 3]\n"
      "region = [0.0, 0.04, 0.0, 0.06]\ninterval = 0.005\n";
  auto r = run_dpm("run " + dir.write("f.toml", pour("fr", "soft-sphere", stats)) + " -q --out " + dir.file("o"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string h5 = dir.file("o") + "/fr.h5";
  const long snaps = read_count(h5, "snapshots/count");
  const auto pos = read_doubles(h5, "particles/position"), vel = read_doubles(h5, "particles/velocity");
  const auto rad = read_doubles(h5, "particles/radius"), spc = read_doubles(h5, "particles/species");
  const auto dens = read_doubles(h5, "species/density");
  const long N = static_cast<long>(rad.size() / read_doubles(h5, "snapshots/time").size());
  // the frame histogram: the steel mass fraction below y = 0.02 m per snapshot
  std::vector<long> hist(10, 0);
  long empty = 0;
  double sum = 0.0;
  for (long k = 0; k < snaps; ++k) {
    double all = 0.0, steel = 0.0;
    for (long i = 0; i < N; ++i) {
      const long a = k * N + i;
      if (!(pos[2 * a] >= 0.0 && pos[2 * a] < 0.04 && pos[2 * a + 1] >= 0.0 && pos[2 * a + 1] < 0.02)) continue;
      const int s = static_cast<int>(spc[a]);
      const double m = dens[s] * 4.0 / 3.0 * kPi * rad[a] * rad[a] * rad[a];
      all += m;
      steel += s == 1 ? m : 0.0;
    }
    if (all > 0.0) {
      const double f = steel / all;
      ++hist[std::min(9, static_cast<int>(f * 10))];
      sum += f;
    } else {
      ++empty;
    }
  }
  REQUIRE(read_count(h5, "statistics/mix/samples") == snaps);
  const auto got = read_doubles(h5, "statistics/mix/histogram");
  REQUIRE(got.size() == 10);
  for (int b = 0; b < 10; ++b) CHECK(got[b] == static_cast<double>(hist[b]));
  CHECK(read_count(h5, "statistics/mix/empty_frames") == empty);
  CHECK(read_doubles(h5, "statistics/mix/mean_fraction")[0] == Approx(sum / (snaps - empty)).epsilon(1e-10));
  // per cell of a 2 x 3 grid over the box: histograms, empty frames, means and spreads
  {
    const int C = 6, B = 5;
    std::vector<long> h(C * B, 0), none(C, 0);
    std::vector<double> s1(C, 0.0), s2(C, 0.0);
    for (long k = 0; k < snaps; ++k) {
      std::vector<double> all(C, 0.0), steel(C, 0.0);
      for (long i = 0; i < N; ++i) {
        const long a = k * N + i;
        const int ci = std::min(1, static_cast<int>(pos[2 * a] / 0.02)),
                  cj = std::min(2, static_cast<int>(pos[2 * a + 1] / 0.02));
        const int s = static_cast<int>(spc[a]);
        const double m = dens[s] * 4.0 / 3.0 * kPi * rad[a] * rad[a] * rad[a];
        all[cj * 2 + ci] += m;
        steel[cj * 2 + ci] += s == 1 ? m : 0.0;
      }
      for (int c = 0; c < C; ++c) {
        if (!(all[c] > 0.0)) {
          ++none[c];
          continue;
        }
        const double f = steel[c] / all[c];
        ++h[c * B + std::min(B - 1, static_cast<int>(f * B))];
        s1[c] += f;
        s2[c] += f * f;
      }
    }
    const auto gh = read_doubles(h5, "statistics/slices/histogram"),
               ge = read_doubles(h5, "statistics/slices/empty_frames");
    const auto gm = read_doubles(h5, "statistics/slices/mean_fraction"),
               gs = read_doubles(h5, "statistics/slices/fraction_std");
    REQUIRE(gh.size() == static_cast<size_t>(C * B));
    REQUIRE(gm.size() == static_cast<size_t>(C));
    long bad = 0, framed_cells = 0;
    for (int c = 0; c < C; ++c) {
      for (int b = 0; b < B; ++b) bad += !(gh[c * B + b] == static_cast<double>(h[c * B + b]));
      bad += !(ge[c] == static_cast<double>(none[c]));
      const long n = snaps - none[c];
      if (n == 0) {
        bad += !std::isnan(gm[c]);
        continue;
      }
      ++framed_cells;
      const double mean = s1[c] / n;
      bad += !close(gm[c], mean);
      bad += !(std::fabs(gs[c] - std::sqrt(std::max(0.0, s2[c] / n - mean * mean))) <= 1e-9);
    }
    CHECK(framed_cells >= 3);  // the pour fills the lower cells
    CHECK(bad == 0);
  }
  // per particle: the means over the snapshots
  const auto mv = read_doubles(h5, "statistics/each/mean_velocity"),
             ms = read_doubles(h5, "statistics/each/mean_speed");
  const auto mx = read_doubles(h5, "statistics/each/mean_position"), id = read_doubles(h5, "statistics/each/id");
  REQUIRE(mv.size() == static_cast<size_t>(2 * N));
  long bad = 0;
  for (long i = 0; i < N; ++i) {
    double sv[2] = {0, 0}, sx[2] = {0, 0}, sp = 0.0;
    for (long k = 0; k < snaps; ++k) {
      const long a = k * N + i;
      for (int d = 0; d < 2; ++d) {
        sv[d] += vel[2 * a + d];
        sx[d] += pos[2 * a + d];
      }
      sp += std::sqrt(vel[2 * a] * vel[2 * a] + vel[2 * a + 1] * vel[2 * a + 1]);
    }
    for (int d = 0; d < 2; ++d) bad += !(mv[2 * i + d] == sv[d] / snaps) + !(mx[2 * i + d] == sx[d] / snaps);
    bad += !close(ms[i], sp / snaps);
    bad += !(id[i] == static_cast<double>(i));  // the ids of a fresh placement are the indices
  }
  CHECK(bad == 0);
}

namespace {

// Goldschmidt et al.'s degree of segregation (docs/scenes.md,
// "[[statistics]]") of snapshot k of a 2-D run, brute force: jetsam and
// flotsam species indices, heights above y = 0, area shares.
double degree_of_segregation(const std::vector<double>& pos, const std::vector<double>& rad,
                             const std::vector<double>& spc, const std::vector<double>& dens, long N, long k,
                             int jetsam, int flotsam, double* hj = nullptr, double* hf = nullptr) {
  double m[2] = {0, 0}, my[2] = {0, 0}, area[2] = {0, 0};
  for (long i = 0; i < N; ++i) {
    const long a = k * N + i;
    const int s = static_cast<int>(spc[a]);
    const int q = s == jetsam ? 0 : s == flotsam ? 1 : -1;
    if (q < 0) continue;
    const double r = rad[a], mass = dens[s] * 4.0 / 3.0 * kPi * r * r * r;
    m[q] += mass;
    my[q] += mass * pos[2 * a + 1];
    area[q] += kPi * r * r;
  }
  const double h_j = my[0] / m[0], h_f = my[1] / m[1], fj = area[0] / (area[0] + area[1]);
  if (hj) *hj = h_j;
  if (hf) *hf = h_f;
  return (h_f / h_j - 1.0) / ((1.0 + fj) / fj - 1.0);
}

// Two species of equal discs (2 mm, pitch 2.5 mm, 16 per row) on lattices in
// the given regions, at rest, no gravity: nothing moves.
std::string layers(const std::string& steel_region, const std::string& glass_region, const std::string& stats) {
  return "[scene]\nname = \"lay\"\ndimension = 2\nduration = 0.001\n[domain]\nwidth = 0.04\nheight = 0.04\n"
         "[time]\ndt = 1.0e-4\noutput_interval = 0.001\n[effects]\ngravity = false\n[particles]\n"
         "model = \"hard-sphere\"\n"
         "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2.0e-3\ncount = 64\n"
         "placement = { kind = \"lattice\", region = " +
         glass_region +
         ", spacing = 2.5e-3 }\n"
         "[[particles.species]]\nname = \"steel\"\ndensity = 7800.0\ndiameter = 2.0e-3\ncount = 64\n"
         "placement = { kind = \"lattice\", region = " +
         steel_region + ", spacing = 2.5e-3 }\n" + stats;
}

}  // namespace

TEST_CASE("the degree of segregation is 1, 0 and -1/3 for layered, side-by-side and reversed beds",
          "[statistics][segregation]") {
  // equal discs, equal counts: f_j = 1/2, S_max = 3. Rows at (k + 1/2) 2.5 mm:
  // the steel (jetsam, the heavier particle by default) in rows 0-3 and the
  // glass in rows 4-7 give h_j = 5 mm, h_f = 15 mm, S = 3, s = 1; swapped
  // S = 1/3, s = -f_j / (2 - f_j) = -1/3; side by side S = 1, s = 0
  struct Case {
    std::string steel, glass;
    double s;
  };
  const std::string low = "[0.0, 0.04, 0.0, 0.01]", high = "[0.0, 0.04, 0.01, 0.02]";
  const std::vector<Case> cases = {
      {low, high, 1.0}, {high, low, -1.0 / 3.0}, {"[0.0, 0.02, 0.0, 0.02]", "[0.02, 0.04, 0.0, 0.02]", 0.0}};
  for (const Case& c : cases) {
    ScratchDir dir("stats_layers");
    const std::string stats = "[[statistics]]\nname = \"seg\"\nkind = \"segregation\"\nbins = 8\n";
    auto r = run_dpm("run " + dir.write("l.toml", layers(c.steel, c.glass, stats)) + " -q --out " + dir.file("o"));
    INFO(c.steel << " " << c.glass << "\n" << r.output);
    REQUIRE(r.exit_code == 0);
    const std::string h5 = dir.file("o") + "/lay.h5";
    const long rows = read_count(h5, "series/count");
    const auto col = read_doubles(h5, "series/s_seg");
    REQUIRE(rows > 2);
    for (long k = 0; k < rows; ++k) CHECK(col[k] == Approx(c.s).margin(1e-12));
    const long samples = read_count(h5, "statistics/seg/samples");
    CHECK(samples == 11);  // every step DT and t = 0
    CHECK(read_doubles(h5, "statistics/seg/mean_index")[0] == Approx(c.s).margin(1e-12));
    CHECK(read_doubles(h5, "statistics/seg/index_std")[0] == Approx(0.0).margin(1e-6));
    // bins of width 0.25 over [-1, 1]: s = 1 in the last one (the upper edge
    // belongs to it), 0 in bin 4, -1/3 in bin 2
    const auto hist = read_doubles(h5, "statistics/seg/histogram");
    const int bin = c.s == 1.0 ? 7 : c.s == 0.0 ? 4 : 2;
    for (int b = 0; b < 8; ++b) CHECK(hist[b] == (b == bin ? static_cast<double>(samples) : 0.0));
    const auto h = read_doubles(h5, "statistics/seg/mean_heights");
    if (c.s == 1.0) {
      CHECK(h[0] == Approx(5e-3).epsilon(1e-12));
      CHECK(h[1] == Approx(15e-3).epsilon(1e-12));
    }
  }
}

TEST_CASE("the degree of segregation in a run equals that of its snapshots, on 1 and 2 threads",
          "[statistics][segregation]") {
  for (const std::string model : {"soft-sphere", "hard-sphere"}) {
    ScratchDir dir("stats_seg");
    const std::string stats =
        "[[statistics]]\nname = \"mix\"\nkind = \"segregation\"\ninterval = 0.005\nbins = 10\n"
        "[[statistics]]\nname = \"rev\"\nkind = \"segregation\"\njetsam = \"glass\"\nflotsam = \"steel\"\n"
        "interval = 0.005\nstart = 0.01\n";
    const std::string scene = dir.write("g.toml", pour("sg", model, stats));
    auto r1 = run_dpm("run " + scene + " -q --threads 1 --out " + dir.file("t1"));
    INFO(model << "\n" << r1.output);
    REQUIRE(r1.exit_code == 0);
    const std::string h5 = dir.file("t1") + "/sg.h5";
    const long snaps = read_count(h5, "snapshots/count");
    const auto pos = read_doubles(h5, "particles/position"), rad = read_doubles(h5, "particles/radius");
    const auto spc = read_doubles(h5, "particles/species"), dens = read_doubles(h5, "species/density");
    const auto times = read_doubles(h5, "snapshots/time");
    const long N = static_cast<long>(rad.size() / times.size());
    // the series rows at the snapshot times
    const long rows = read_count(h5, "series/count");
    const auto st = read_doubles(h5, "series/time"), col = read_doubles(h5, "series/s_mix");
    const auto rev = read_doubles(h5, "series/s_rev");
    long matched = 0;
    double sum = 0.0, squares = 0.0, hj_sum = 0.0, hf_sum = 0.0, rev_sum = 0.0;
    long rev_n = 0;
    std::vector<long> hist(10, 0);
    for (long k = 0; k < snaps; ++k) {
      double hj = 0, hf = 0;
      const double s = degree_of_segregation(pos, rad, spc, dens, N, k, 1, 0, &hj, &hf);
      const double sr = degree_of_segregation(pos, rad, spc, dens, N, k, 0, 1);
      sum += s;
      squares += s * s;
      hj_sum += hj;
      hf_sum += hf;
      ++hist[std::min(9, static_cast<int>(std::floor((s + 1.0) * 5.0)))];
      if (times[k] >= 0.01 - 1e-12) {
        rev_sum += sr;
        ++rev_n;
      }
      for (long j = 0; j < rows; ++j)
        if (std::fabs(st[j] - times[k]) < 1e-9) {
          ++matched;
          CHECK(close(col[j], s));
          CHECK(close(rev[j], sr));
        }
    }
    CHECK(matched == snaps);
    const std::string g = "statistics/mix/";
    REQUIRE(read_count(h5, g + "samples") == snaps);
    CHECK(read_count(h5, g + "empty_frames") == 0);
    CHECK(close(read_doubles(h5, g + "mean_index")[0], sum / snaps));
    const double mean = sum / snaps;
    CHECK(read_doubles(h5, g + "index_std")[0] == Approx(std::sqrt(squares / snaps - mean * mean)).epsilon(1e-8));
    const auto h = read_doubles(h5, g + "mean_heights");
    CHECK(close(h[0], hj_sum / snaps));
    CHECK(close(h[1], hf_sum / snaps));
    const auto got = read_doubles(h5, g + "histogram");
    for (int b = 0; b < 10; ++b) CHECK(got[b] == static_cast<double>(hist[b]));
    CHECK(read_count(h5, "statistics/rev/samples") == rev_n);
    CHECK(close(read_doubles(h5, "statistics/rev/mean_index")[0], rev_sum / rev_n));
    // 2 threads: the same bits
    auto r2 = run_dpm("run " + scene + " -q --threads 2 --out " + dir.file("t2"));
    REQUIRE(r2.exit_code == 0);
    const auto col2 = read_doubles(dir.file("t2") + "/sg.h5", "series/s_mix");
    long diff = 0;
    for (long j = 0; j < rows; ++j) diff += !(col2[j] == col[j]);
    CHECK(diff == 0);
    CHECK(read_doubles(dir.file("t2") + "/sg.h5", g + "mean_index")[0] == read_doubles(h5, g + "mean_index")[0]);
  }
}

TEST_CASE("statistics on the gas grid average the gas fields of the snapshot times exactly", "[statistics]") {
  ScratchDir dir("stats_gas");
  const std::string sets =
      " --set scene.duration=0.02 --set time.output_interval=0.005 --set particles.model=\"soft-sphere\""
      " --set 'statistics=[{name=\"bed\",interval=0.005}]'";
  auto r = run_dpm("run " + source_file("cases/homogeneous_bed.toml") + sets + " --out " + dir.file("o"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string h5 = dir.file("o") + "/homogeneous_bed.h5";
  const long snaps = read_count(h5, "snapshots/count");
  REQUIRE(read_count(h5, "statistics/bed/samples") == snaps);
  const auto eps = read_doubles(h5, "gas/void_fraction"), cv = read_doubles(h5, "gas/cell_velocity");
  const auto avg = read_doubles(h5, "statistics/bed/void_fraction"),
             gv = read_doubles(h5, "statistics/bed/gas_velocity");
  const size_t C = avg.size();
  REQUIRE(C == 15 * 25);
  long bad = 0;
  for (size_t c = 0; c < C; ++c) {
    double se = 0.0, su = 0.0, sv = 0.0;
    for (long k = 0; k < snaps; ++k) {
      se += eps[k * C + c];
      su += cv[2 * (k * C + c)];
      sv += cv[2 * (k * C + c) + 1];
    }
    bad += !(avg[c] == se / snaps) + !(gv[2 * c] == su / snaps) + !(gv[2 * c + 1] == sv / snaps);
  }
  CHECK(bad == 0);
  // the summary's Ergun u_mf at the mean void fraction of the final state's
  // cells below 0.8 (the last snapshot is that state)
  double sum = 0.0;
  long dense = 0;
  for (size_t c = 0; c < C; ++c) {
    const double e = eps[(snaps - 1) * C + c];
    if (e < 0.8) {
      sum += e;
      ++dense;
    }
  }
  REQUIRE(dense > 0);
  const std::string tag = "u_mf (Ergun at the bed's mean void fraction ";
  const size_t at = r.output.find(tag);
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(r.output.substr(at + tag.size())) == Approx(sum / dense).epsilon(2e-3));
  CHECK(r.output.find("over its " + std::to_string(dense) + " cells below 0.8") != std::string::npos);
}

TEST_CASE("a scene without statistics runs no statistics stage; invalid entries give exit code 2", "[statistics]") {
  ScratchDir dir("stats_bad");
  auto plain = run_dpm("run " + dir.write("p.toml", pour("plain", "soft-sphere", "")) + " --out " + dir.file("p"));
  REQUIRE(plain.exit_code == 0);
  CHECK(plain.output.find("statistics ") == std::string::npos);
  struct Bad {
    std::string stats, needle;
  };
  const std::vector<Bad> bad = {
      {"[[statistics]]\nname = \"a\"\n", "cells"},  // a dry scene has no gas grid to default to
      {"[[statistics]]\nname = \"a\"\ncells = [4, 4]\ninterval = 1e-5\n", "interval"},
      {"[[statistics]]\nname = \"a\"\ncells = [4, 4]\nregion = [0.0, 0.05, 0.0, 0.01]\n", "region"},
      {"[[statistics]]\nname = \"a b\"\ncells = [4, 4]\n", "name"},
      {"[[statistics]]\nname = \"a\"\ncells = [4, 4]\n[[statistics]]\nname = \"a\"\ncells = [2, 2]\n", "duplicate"},
      {"[[statistics]]\nkind = \"lagrangian\"\ncells = [4, 4]\n", "kind"},
      {"[[statistics]]\ncells = [0, 4]\n", "cells"},
      {"[[statistics]]\nkind = \"frame\"\nspecies = \"gold\"\n", "species"},
      {"[[statistics]]\nkind = \"frame\"\nspecies = \"steel\"\ncells = [0, 2]\n", "cells"},
      {"[[statistics]]\nkind = \"frame\"\nspecies = \"steel\"\ncells = [1000, 200]\n", "at most 1e5 cells"},
      {"[[statistics]]\nkind = \"frame\"\nspecies = \"steel\"\ncells = [1000, 100]\nbins = 100\n", "histogram bins"},
      {"[[statistics]]\nkind = \"particle\"\ncells = [2, 2]\n", "cells"},
      {"[[statistics]]\nkind = \"particle\"\nbins = 4\n", "bins"},
      {"[[statistics]]\nkind = \"segregation\"\njetsam = \"steel\"\n", "flotsam"},
      {"[[statistics]]\nkind = \"segregation\"\njetsam = \"steel\"\nflotsam = \"steel\"\n", "another species"},
      {"[[statistics]]\nkind = \"segregation\"\njetsam = \"gold\"\nflotsam = \"steel\"\n", "gold"},
      {"[[statistics]]\nkind = \"segregation\"\nspecies = \"steel\"\n", "species"},
      {"[[statistics]]\nkind = \"segregation\"\ncells = [2, 2]\n", "cells"},
      {"[[statistics]]\ncells = [2, 2]\njetsam = \"steel\"\n", "jetsam"},
      {"[[statistics]]\ncells = [2, 2]\nspeed_max = 0.5\n", "speed_max"},
      {"[[statistics]]\ncells = [2, 2]\nids = [1]\n", "ids"},
      {"[[statistics]]\nkind = \"tracking\"\n", "cells"},
      {"[[statistics]]\nkind = \"tracking\"\ncells = [2, 2]\nids = [3, 3]\n", "twice"},
      {"[[statistics]]\nkind = \"tracking\"\ncells = [2, 2]\nids = [-1]\n", "ids"},
      {"[[statistics]]\nkind = \"tracking\"\ncells = [2, 2]\nspeed_max = 0.0\n", "speed_max"},
      {"[[statistics]]\nkind = \"tracking\"\ncells = [1000, 1000]\nbins = 200\n", "1e8 sums"},
      {"[[statistics]]\nkind = \"tracking\"\ncells = [2, 2]\nspecies = \"steel\"\n", "species"},
      {"[tracers]\ninterval = 0.001\n", "ids"},
      {"[tracers]\nids = []\n", "ids"},
      {"[tracers]\nids = [1, 2, 1]\n", "twice"},
      {"[tracers]\nids = [1]\ninterval = 1e-5\n", "interval"},
      {"[tracers]\nids = [1]\nstart = 0.5\n", "start"},
      {"[tracers]\nids = [1]\ncolour = \"red\"\n", "colour"},
  };
  for (const Bad& b : bad) {
    auto r = run_dpm("check " + dir.write("b.toml", pour("bad", "soft-sphere", b.stats)));
    INFO(b.stats << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(b.needle) != std::string::npos);
  }
}

namespace {

// The speed bin of v among `bins` over [0, top] (bins: at or above top).
int speed_bin(double v, int bins, double top) { return std::min(bins, static_cast<int>(v * (bins / top))); }

}  // namespace

TEST_CASE("tracking statistics and tracers equal those of the run's snapshots (both models)",
          "[statistics][tracking]") {
  // the pour, sampled at the snapshot times: every particle tracked on the
  // grid of "low", three of them apart ("few"), and two tracers every 0.5 ms
  const std::string stats =
      "[[statistics]]\nname = \"all\"\nkind = \"tracking\"\nregion = [0.0, 0.04, 0.0, 0.045]\ncells = [4, 6]\n"
      "interval = 0.005\nbins = 6\nspeed_max = 0.4\n"
      "[[statistics]]\nname = \"few\"\nkind = \"tracking\"\ncells = [2, 3]\ninterval = 0.005\nids = [160, 2, 5]\n"
      "[tracers]\nids = [160, 5]\ninterval = 5.0e-4\n";
  for (const std::string model : {"soft-sphere", "hard-sphere"}) {
    ScratchDir dir("stats_tracking");
    auto r = run_dpm("run " + dir.write("t.toml", pour("tr", model, stats)) + " -q --threads 2 --out " + dir.file("o"));
    INFO(model << "\n" << r.output);
    REQUIRE(r.exit_code == 0);
    const std::string h5 = dir.file("o") + "/tr.h5";
    const long snaps = read_count(h5, "snapshots/count");
    REQUIRE(snaps == 7);
    const auto pos = read_doubles(h5, "particles/position"), vel = read_doubles(h5, "particles/velocity");
    const auto ids = read_doubles(h5, "particles/id"), st = read_doubles(h5, "snapshots/time");
    const long N = static_cast<long>(ids.size() / st.size());
    // brute force: entry "all" (4 x 6 cells over [0, 0.04] x [0, 0.045], 6 bins over [0, 0.4] m/s)
    {
      const int nx = 4, ny = 6, B = 6;
      std::vector<double> n(nx * ny, 0.0), vx(nx * ny, 0.0), vy(nx * ny, 0.0), sp(nx * ny, 0.0);
      std::vector<long> hist(B + 1, 0);
      double s1 = 0.0, s2 = 0.0, all = 0.0;
      for (long k = 0; k < snaps; ++k)
        for (long i = 0; i < N; ++i) {
          const long a = k * N + i;
          const double x = pos[2 * a], y = pos[2 * a + 1];
          if (!(x >= 0.0 && x <= 0.04 && y >= 0.0 && y <= 0.045)) continue;
          const int c = std::min(ny - 1, static_cast<int>(y * (ny / 0.045))) * nx +
                        std::min(nx - 1, static_cast<int>(x * (nx / 0.04)));
          const double u = vel[2 * a], w = vel[2 * a + 1], speed = std::sqrt(u * u + w * w);
          n[c] += 1.0;
          vx[c] += u;
          vy[c] += w;
          sp[c] += speed;
          ++hist[speed_bin(speed, B, 0.4)];
          all += 1.0;
          s1 += speed;
          s2 += speed * speed;
        }
      const std::string g = "statistics/all/";
      REQUIRE(read_count(h5, g + "samples") == snaps);
      CHECK(read_count(h5, g + "tracked") == N);
      const auto occ = read_doubles(h5, g + "occupancy"), v = read_doubles(h5, g + "velocity");
      const auto ms = read_doubles(h5, g + "mean_speed"), ps = read_doubles(h5, g + "particle_samples");
      const auto gh = read_doubles(h5, g + "speed_histogram"), edges = read_doubles(h5, g + "speed_bin_edges");
      long bad = 0, visited = 0;
      for (int c = 0; c < nx * ny; ++c) {
        visited += n[c] > 0;
        bad += !(ps[c] == n[c]);
        bad += !close(occ[c], n[c] / (static_cast<double>(snaps) * N));
        bad += !close(v[2 * c], n[c] > 0 ? vx[c] / n[c] : NAN) + !close(v[2 * c + 1], n[c] > 0 ? vy[c] / n[c] : NAN);
        bad += !close(ms[c], n[c] > 0 ? sp[c] / n[c] : NAN);
      }
      CHECK(visited > 12);
      CHECK(bad == 0);
      REQUIRE(gh.size() == static_cast<size_t>(B));
      for (int b = 0; b < B; ++b) CHECK(gh[b] == static_cast<double>(hist[b]));
      CHECK(read_count(h5, g + "speed_above") == hist[B]);
      REQUIRE(edges.size() == static_cast<size_t>(B + 1));
      CHECK(edges[B] == Approx(0.4));
      const double mean = s1 / all;
      CHECK(read_doubles(h5, g + "speed_mean")[0] == Approx(mean).epsilon(1e-10));
      CHECK(read_doubles(h5, g + "speed_std")[0] == Approx(std::sqrt(s2 / all - mean * mean)).epsilon(1e-8));
    }
    // entry "few": ids 2, 5, 160 on 2 x 3 cells over the box; occupancy over 3 tracers
    {
      std::vector<double> n(6, 0.0);
      for (long k = 0; k < snaps; ++k)
        for (long i = 0; i < N; ++i) {
          const long a = k * N + i;
          if (!(ids[a] == 2 || ids[a] == 5 || ids[a] == 160)) continue;
          const int c = std::min(2, static_cast<int>(pos[2 * a + 1] * (3 / 0.06))) * 2 +
                        std::min(1, static_cast<int>(pos[2 * a] * (2 / 0.04)));
          n[c] += 1.0;
        }
      const auto occ = read_doubles(h5, "statistics/few/occupancy");
      CHECK(read_count(h5, "statistics/few/tracked") == 3);
      CHECK(read_doubles(h5, "statistics/few/ids") == std::vector<double>{2, 5, 160});
      double total = 0.0;
      for (int c = 0; c < 6; ++c) {
        CHECK(close(occ[c], n[c] / (3.0 * snaps)));
        total += occ[c];
      }
      CHECK(total == Approx(1.0));  // the tracers never leave the box
    }
    // the tracers: ids as declared (ascending), a sample every 0.5 ms from
    // t = 0 to 0.03 s, and at the snapshot times the snapshots' rows
    {
      CHECK(read_doubles(h5, "tracers/id") == std::vector<double>{5, 160});
      const long count = read_count(h5, "tracers/count");
      CHECK(count == 61);
      const auto t = read_doubles(h5, "tracers/time");
      const auto tp = read_doubles(h5, "tracers/position"), tv = read_doubles(h5, "tracers/velocity");
      REQUIRE(static_cast<long>(t.size()) >= count);
      long off = 0, matched = 0, bad = 0;
      for (long q = 0; q < count; ++q) off += !(std::fabs(t[q] - 5.0e-4 * q) <= 1e-12);
      CHECK(off == 0);
      for (long q = count; q < static_cast<long>(t.size()); ++q) CHECK(std::isnan(t[q]));  // the capacity's spare
      for (long k = 0; k < snaps; ++k) {
        const long q = std::lround(st[k] / 5.0e-4);
        REQUIRE(std::fabs(t[q] - st[k]) <= 1e-12);
        for (int tr = 0; tr < 2; ++tr) {
          const double want = tr == 0 ? 5.0 : 160.0;
          for (long i = 0; i < N; ++i) {
            const long a = k * N + i;
            if (ids[a] != want) continue;
            ++matched;
            for (int d = 0; d < 2; ++d) {
              bad += !(tp[(q * 2 + tr) * 2 + d] == pos[2 * a + d]);
              bad += !(tv[(q * 2 + tr) * 2 + d] == vel[2 * a + d]);
            }
          }
        }
      }
      CHECK(matched == 2 * snaps);
      CHECK(bad == 0);
    }
  }
}

TEST_CASE("ids that name no particle stop a run with exit code 2 before its first step", "[statistics][tracking]") {
  ScratchDir dir("stats_ids");
  for (const std::string extra :
       {"[tracers]\nids = [3, 170, 9999]\n", "[[statistics]]\nkind = \"tracking\"\ncells = [2, 2]\nids = [170]\n"}) {
    auto r = run_dpm("run " + dir.write("i.toml", pour("ids", "soft-sphere", extra)) + " --out " + dir.file("o"));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("name no particle") != std::string::npos);
    CHECK((r.output.find("170") != std::string::npos || r.output.find("1 of its 1 ids") != std::string::npos));
  }
}

TEST_CASE("per-particle and tracking statistics of a run placed from a file hold the file's particles",
          "[statistics][tracking]") {
  // placement kind = "file" with count 0: the scene does not know the
  // particle count, the file does (170 particles of the pour)
  ScratchDir dir("stats_file");
  auto first = run_dpm("run " + dir.write("a.toml", pour("first", "soft-sphere", "")) + " -q --out " + dir.file("a"));
  REQUIRE(first.exit_code == 0);
  std::string scene = pour("second", "soft-sphere",
                           "[[statistics]]\nname = \"each\"\nkind = \"particle\"\n"
                           "[[statistics]]\nname = \"all\"\nkind = \"tracking\"\ncells = [2, 2]\n");
  const std::string file = "placement = { kind = \"file\", file = \"" + dir.file("a") + "/first.h5\" }";
  for (const char* random : {"count = 150\nplacement = { kind = \"random\", region = [0.0, 0.04, 0.0, 0.06] }",
                             "count = 20\nplacement = { kind = \"random\", region = [0.0, 0.04, 0.0, 0.06] }"}) {
    const size_t at = scene.find(random);
    REQUIRE(at != std::string::npos);
    scene.replace(at, std::string(random).size(), "count = 0\n" + file);
  }
  auto r = run_dpm("run " + dir.write("b.toml", scene) + " -q --out " + dir.file("b"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string h5 = dir.file("b") + "/second.h5";
  CHECK(read_doubles(h5, "statistics/each/mean_speed").size() == 170);
  CHECK(read_count(h5, "statistics/all/tracked") == 170);
  double total = 0.0;
  for (double o : read_doubles(h5, "statistics/all/occupancy")) total += o;
  CHECK(total == Approx(1.0));  // every particle in the box at every sample
}
