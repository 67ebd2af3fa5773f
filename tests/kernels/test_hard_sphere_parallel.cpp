// The parallel hard-sphere event processor (kernels/hard_sphere/region_processor.hpp,
// hard_sphere.processor = "parallel") against the serial reference: after
// every step DT the full particle state (positions, velocities, spins) and
// the series counters are the same bits, with the parallel processor on
// Kokkos::Serial (one thread, the slabs one after the other) and on the
// default space (OpenMP, this test runs with OMP_NUM_THREADS=2,
// tests/CMakeLists.txt), for adversarial scenes and several slab counts.
// Each scene also asserts that both parts of the processor did work: border
// events (the serial phase) and interior events (the concurrent phase), and
// that no step was redone by the serial reference, so that an equality
// reached through the fallback is not counted as a pass.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "kernels/hard_sphere/region_processor.hpp"
#include "kernels/hard_sphere/slab_cuts.hpp"
#include "tests/support/determinism.hpp"
#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"
#include "tests/support/random_gas.hpp"

using namespace dpm;
using dpm::test::random_gas;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Species {
  std::string name = "a";
  double density = 2500.0, diameter = 2e-3;
  long count = 1;
  std::string placement = "{ kind = \"lattice\", region = [0.0, 0.05, 0.0, 0.05] }";
};

struct ParScene {
  int dim = 2;
  double width = 0.05, height = 0.05, depth = 0.02;
  double dt = 1e-4;
  std::vector<Species> species = {Species()};
  double e = 1.0, mu = 0.0, beta0 = 0.0, e_wall = 1.0, mu_wall = 0.0;
  bool gravity = false;
  std::string extra;

  std::string toml(const std::string& processor) const {
    std::ostringstream o;
    o.precision(17);
    o << "[scene]\nname = \"hsp\"\ndimension = " << dim << "\nduration = 1.0\n";
    o << "[domain]\nwidth = " << width << "\nheight = " << height << "\n";
    if (dim == 3) o << "depth = " << depth << "\n";
    o << "[time]\ndt = " << dt << "\n[particles]\nmodel = \"hard-sphere\"\n";
    for (const Species& s : species)
      o << "[[particles.species]]\nname = \"" << s.name << "\"\ndensity = " << s.density
        << "\ndiameter = " << s.diameter << "\ncount = " << s.count << "\nplacement = " << s.placement << "\n";
    o << "[collisions]\nrestitution = " << e << "\nfriction = " << mu << "\ntangential_restitution = " << beta0
      << "\nwall = { restitution = " << e_wall << ", friction = " << mu_wall << " }\n";
    o << "[effects]\ngravity = " << (gravity ? "true" : "false") << "\n";
    o << "[hard_sphere]\nprocessor = \"" << processor << "\"\n" << extra;
    return o.str();
  }
  Scene scene(const std::string& processor) const { return parse_scene_text(toml(processor), "parallel test scene"); }
};

// Bodies given explicitly (one species).
struct Body {
  double x[3], v[3];
};
HostParticles bodies(const Scene& s, const std::vector<Body>& list) {
  HostParticles hp;
  hp.dimension = s.dimension;
  const int D = s.dimension;
  const SpeciesSpec& sp = s.particles.species[0];
  for (size_t i = 0; i < list.size(); ++i) {
    for (int k = 0; k < D; ++k) hp.position.push_back(list[i].x[k]);
    for (int k = 0; k < D; ++k) hp.velocity.push_back(list[i].v[k]);
    for (int k = 0; k < hp.spin_dim(); ++k) hp.angular_velocity.push_back(0.0);
    hp.radius.push_back(0.5 * sp.diameter);
    hp.mass.push_back(sp.density * kPi / 6.0 * std::pow(sp.diameter, 3));
    hp.species.push_back(0);
    hp.id.push_back(static_cast<int>(i));
  }
  check_initial_state(s, hp);
  return hp;
}

struct Outcome {
  long collisions = 0, wall_collisions = 0, segments = 0, border_events = 0, rollbacks = 0, steps = 0;
  long undone_serial = 0, undone_threads = 0;  // undone events on Kokkos::Serial and on 2 threads
};

// Runs the serial reference and the parallel processor on 1 thread
// (Kokkos::Serial) and on the default space for `steps` steps, comparing
// the full state and the counters after every step.
// `cuts`: hard_sphere.region_cuts ("equal" widths, or "balanced" by the
// last step's collisions).
Outcome compare(ParScene d, const HostParticles& p0, long steps, int regions, const std::string& cuts) {
  d.extra += "regions = " + std::to_string(regions) + "\nregion_cuts = \"" + cuts + "\"\n";
  const Scene ss = d.scene("serial"), sp = d.scene("parallel");
  INFO(regions << " slabs, cuts " << cuts);
  auto ref = make_simulation(ss, p0, "serial");
  auto p1 = make_simulation(sp, p0, "serial");
  auto p2 = make_simulation(sp, p0, "default");
  INFO("default backend: " << backend_description("default") << ", " << backend_concurrency("default") << " threads");
  CHECK(backend_concurrency("default") >= 2);
  Outcome o;
  for (long k = 0; k < steps; ++k) {
    ref->advance();
    p1->advance();
    p2->advance();
    const HostParticles a = ref->snapshot(), b = p1->snapshot(), c = p2->snapshot();
    const Ledger la = ref->ledger(), lb = p1->ledger(), lc = p2->ledger();
    INFO("after step " << k + 1);
    const bool same = a.position == b.position && a.velocity == b.velocity &&
                      a.angular_velocity == b.angular_velocity && a.position == c.position &&
                      a.velocity == c.velocity && a.angular_velocity == c.angular_velocity;
    REQUIRE(same);
    for (const Ledger* l : {&lb, &lc}) {
      REQUIRE(l->collisions == la.collisions);
      REQUIRE(l->wall_collisions == la.wall_collisions);
      REQUIRE(l->sliding_collisions == la.sliding_collisions);
      REQUIRE(l->sticking_collisions == la.sticking_collisions);
      REQUIRE(l->elastic_collisions == la.elastic_collisions);
      REQUIRE(l->step_collisions == la.step_collisions);
      REQUIRE(l->step_max_per_particle == la.step_max_per_particle);
      REQUIRE(l->dissipated_normal == la.dissipated_normal);
      REQUIRE(l->dissipated_tangential == la.dissipated_tangential);
    }
    // for a given number of slabs the serial phase does not depend on the
    // thread count (the undone events do: they depend on thread timing)
    REQUIRE(lb.segments == lc.segments);
    REQUIRE(lb.border_events == lc.border_events);
    REQUIRE(lb.regions == regions);
    REQUIRE(lc.regions == regions);
    CHECK(la.segments == 0);
    if (lc.step_collisions > 0) CHECK(lc.step_segments >= 1);
    o.collisions = lc.collisions;
    o.wall_collisions = lc.wall_collisions;
    o.segments = lc.segments;
    o.border_events = lc.border_events;
    o.rollbacks = lb.rollbacks + lc.rollbacks;
    o.undone_serial = lb.undone;
    o.undone_threads = lc.undone;
  }
  o.steps = steps;
  return o;
}

// A jittered hexagonal lattice of n discs of diameter d at area fraction phi
// in a square box (the benchmark's gas, smaller).
HostParticles hex_gas(ParScene& d, long n, double diam, double phi, double speed, unsigned seed) {
  const double a = diam * std::sqrt(kPi / (2.0 * std::sqrt(3.0) * phi));
  const long nx = static_cast<long>(std::ceil(std::sqrt(n * std::sqrt(3.0) / 2.0)));
  const long ny = (n + nx - 1) / nx;
  d.width = (nx + 0.5) * a;
  d.height = ny * a * std::sqrt(3.0) / 2.0 + a;
  d.species[0].diameter = diam;
  d.species[0].placement = "{ kind = \"lattice\", region = [0.0, 0.01, 0.0, 0.01] }";
  const Scene s = d.scene("serial");
  HostParticles p;
  p.dimension = 2;
  Rng rng(seed);
  const double jitter = 0.2 * (a - diam);
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx && p.size() < n; ++i) {
      p.position.push_back((i + 0.5 + 0.5 * (j % 2)) * a + jitter * (2 * rng.uniform() - 1));
      p.position.push_back((j + 1) * a * std::sqrt(3.0) / 2.0 + jitter * (2 * rng.uniform() - 1));
      p.velocity.push_back(speed * rng.normal());
      p.velocity.push_back(speed * rng.normal());
      p.angular_velocity.push_back(0.0);
      p.radius.push_back(0.5 * diam);
      p.mass.push_back(s.particles.species[0].density * kPi / 6 * diam * diam * diam);
      p.species.push_back(0);
      p.id.push_back(static_cast<int>(p.size()));
    }
  check_initial_state(s, p);
  return p;
}

void report(const char* what, int regions, const std::string& cuts, const Outcome& o) {
  WARN(what << ", " << regions << " slabs (" << cuts << " cuts): " << o.collisions << " pair and " << o.wall_collisions
            << " wall collisions, " << o.border_events << " border events, " << o.segments << " segments, "
            << o.undone_serial << " (Serial) and " << o.undone_threads << " (2 threads) events undone, " << o.rollbacks
            << " steps redone serially");
}

// Both phases did work and nothing fell back to the serial reference.
void check_both_phases(const Outcome& o) {
  CHECK(o.border_events > 0);
  CHECK(o.collisions + o.wall_collisions > o.border_events);
  CHECK(o.rollbacks == 0);
}

}  // namespace

TEST_CASE("parallel hard sphere: dense elastic disc gas (area fraction 0.6) equals the serial reference",
          "[hard-sphere][parallel]") {
  ParScene d;
  d.dt = 5e-5;
  const HostParticles p = hex_gas(d, 400, 850e-6, 0.6, 0.5, 11);
  long undone_serial = 0;
  for (const char* cuts : {"equal", "balanced"})
    for (int k : {2, 3, 7}) {
      const Outcome o = compare(d, p, 40, k, cuts);
      report("dense gas", k, cuts, o);
      CHECK(o.collisions > 2000);
      check_both_phases(o);
      undone_serial += o.undone_serial;
    }
  // the undo path runs, and deterministically: on Kokkos::Serial one thread
  // takes the slabs in index order, and a later slab that publishes an
  // earlier border event makes the earlier slabs undo (seen: 7, 5 and 0
  // events with 2, 3 and 7 slabs of equal cuts; before the Serial stepper ran its slabs
  // on Kokkos::Serial they ran on the OpenMP threads there too)
  CHECK(undone_serial > 0);
}

TEST_CASE("parallel hard sphere: inelastic rough gas under gravity equals the serial reference",
          "[hard-sphere][parallel]") {
  ParScene d;
  d.dt = 5e-5;
  d.e = 0.8, d.mu = 0.3, d.beta0 = 0.3, d.e_wall = 0.7, d.mu_wall = 0.2;
  d.gravity = true;
  d.species[0].count = 300;
  d.species[0].placement = "{ kind = \"random\", region = [0.0, 0.05, 0.0, 0.05] }";
  const Scene s = d.scene("serial");
  const HostParticles p = random_gas(s, 0.5, 50.0, 5);
  for (const char* cuts : {"equal", "balanced"})
    for (int k : {2, 4}) {
      const Outcome o = compare(d, p, 120, k, cuts);
      report("inelastic gas", k, cuts, o);
      CHECK(o.collisions > 200);
      CHECK(o.wall_collisions > 20);
      check_both_phases(o);
    }
}

TEST_CASE("parallel hard sphere: a lattice with exactly simultaneous collisions and wall events",
          "[hard-sphere][parallel]") {
  // Dyadic sizes and speeds: rows of discs moving alternately left and right
  // meet pairwise at the same instant (exact ties, broken by the indices),
  // then the outer ones reach the walls together. Slab borders (equal cuts) at dyadic x
  // (16 and 8 slabs of a 32-diameter box) pass exactly through lattice
  // columns.
  ParScene d;
  const double D = std::ldexp(1.0, -8), s = 2 * D;  // pitch two diameters
  d.species[0].diameter = D;
  d.width = 16 * s, d.height = 16 * s;
  d.dt = std::ldexp(1.0, -12);
  const Scene sc = d.scene("serial");
  std::vector<Body> b;
  for (int j = 0; j < 15; ++j)
    for (int i = 0; i < 15; ++i) {
      const double u = (i % 2 == 0 ? 1.0 : -1.0), w = (j % 2 == 0 ? 1.0 : -1.0) * 0.5;
      b.push_back({{(i + 1) * s, (j + 1) * s, 0}, {u, (i % 3 == 0) ? w : 0.0, 0}});
    }
  for (const char* cuts : {"equal", "balanced"})
    for (int k : {2, 3, 8}) {
      const Outcome o = compare(d, bodies(sc, b), 120, k, cuts);
      report("lattice", k, cuts, o);
      CHECK(o.collisions > 200);
      CHECK(o.wall_collisions > 20);
      check_both_phases(o);
    }
}

TEST_CASE("parallel hard sphere: Newton's cradle across slab borders and the three-body case of Fig 2.15",
          "[hard-sphere][parallel]") {
  ParScene d;
  const double D = std::ldexp(1.0, -8), R = D / 2, gap = std::ldexp(1.0, -20);
  d.species[0].diameter = D;
  d.width = 0.2, d.height = 0.05;
  d.dt = 1e-3;
  const Scene sc = d.scene("serial");
  std::vector<Body> b;
  // a chain of 30 nearly touching discs from x = 0.02 to 0.137 m, indices
  // descending along the chain, hit by a fast disc: the momentum crosses
  // the borders at 0.1 m (2 slabs) or 0.067 and 0.133 m (3 slabs) with
  // equal cuts, and somewhere along it with balanced ones
  const int chain = 30;
  for (int k = chain - 1; k >= 0; --k) b.push_back({{0.02 + k * (D + gap), 0.01, 0}, {0, 0, 0}});
  b.push_back({{0.01, 0.01, 0}, {1.0, 0, 0}});
  // the three-body case: a comes down between b and c, both contacts at once
  const double X = 0.0625, Y = 0.03125, dx = R + gap, dy = std::sqrt(4 * R * R - dx * dx);
  b.push_back({{X, Y + dy + 1e-4, 0}, {0, -1.0, 0}});
  b.push_back({{X - dx, Y, 0}, {0, 0, 0}});
  b.push_back({{X + dx, Y, 0}, {0, 0, 0}});
  for (const char* cuts : {"equal", "balanced"})
    for (int k : {2, 3}) {
      const Outcome o = compare(d, bodies(sc, b), 40, k, cuts);
      report("cradle", k, cuts, o);
      CHECK(o.collisions >= chain + 2);
      check_both_phases(o);
    }
}

TEST_CASE("parallel hard sphere: an event that creates an earlier key at the same instant, across a slab border",
          "[hard-sphere][parallel]") {
  // Discs that touch with no relative normal velocity (a gap of exactly
  // zero, as in a bed at rest) meet again at once when a third disc pushes
  // one of them. Here M (index 1) and L (index 0) fall side by side,
  // touching, at the same speed; M lands on N (index 2), which deflects it
  // towards L, so the collision (M, N) at t creates (L, M) at the same t,
  // whose key (t, 0, 1) is below (t, 1, 2). The serial processor takes (L, M)
  // next. L has a list partner P across the slab border at x = 16 D (equal
  // cuts), so (L, M) is a border event that the slab of M and N publishes
  // after processing (M, N): a processor that cut the slab's log at the
  // published key would undo (M, N) and repeat the segment forever. Dyadic
  // positions and speeds keep the touch exact.
  ParScene d;
  const double D = std::ldexp(1.0, -8);
  d.species[0].diameter = D;
  d.width = 32 * D, d.height = 16 * D;
  d.dt = 1e-3;
  const Scene sc = d.scene("serial");
  const double xn = 13.875 * D, yn = 8 * D - std::sqrt(1.0 - 0.625 * 0.625) * D - D / 16;
  const std::vector<Body> b = {{{15.5 * D, 8 * D, 0}, {0, -1.0, 0}},  // L: border particle of slab 0
                               {{14.5 * D, 8 * D, 0}, {0, -1.0, 0}},  // M: touching L, interior
                               {{xn, yn, 0}, {0, 0, 0}},              // N: M lands on it at 2.4e-4 s
                               {{16.75 * D, 8 * D, 0}, {0, 0, 0}}};   // P: in slab 1, in L's list
  const HostParticles p0 = bodies(sc, b);
  {
    // the serial reference: (M, N), then (L, M) at the same instant, which
    // sets L moving towards P (without the second collision L keeps v_x = 0)
    auto ref = make_simulation(d.scene("serial"), p0, "serial");
    ref->advance();
    const HostParticles a = ref->snapshot();
    CHECK(ref->ledger().collisions == 2);
    CHECK(a.velocity[0] > 0.1);
  }
  const Outcome o = compare(d, p0, 40, 2, "equal");
  report("touching discs", 2, "equal", o);
  CHECK(o.collisions == 2);  // (M, N) and (L, M); L then passes P and lands on the floor
  CHECK(o.wall_collisions >= 1);
  check_both_phases(o);
}

TEST_CASE("parallel hard sphere: a polydisperse 3-D flat bed with friction equals the serial reference",
          "[hard-sphere][parallel]") {
  ParScene d;
  d.dim = 3;
  d.width = 0.04, d.height = 0.04, d.depth = 0.02;  // 6.7 of the largest diameters deep
  d.dt = 5e-5;
  d.e = 0.9, d.mu = 0.2, d.beta0 = 0.3, d.e_wall = 0.8, d.mu_wall = 0.2;
  d.gravity = true;
  std::vector<Species> sp;
  const double sizes[] = {3e-3, 2.4e-3, 1.8e-3, 1.2e-3};
  const long counts[] = {60, 100, 150, 250};
  for (int q = 0; q < 4; ++q) {
    Species x;
    x.name = "s" + std::to_string(q);
    x.diameter = sizes[q];
    x.count = counts[q];
    x.density = q % 2 ? 2500.0 : 7800.0;
    x.placement = "{ kind = \"random\", region = [0.0, 0.04, 0.0, 0.04, 0.0, 0.02] }";
    sp.push_back(x);
  }
  d.species = sp;
  const Scene s = d.scene("serial");
  const HostParticles p = random_gas(s, 1.0, 30.0, 9);
  for (const char* cuts : {"equal", "balanced"})
    for (int k : {2, 5}) {
      const Outcome o = compare(d, p, 100, k, cuts);
      report("3-D flat bed", k, cuts, o);
      CHECK(o.collisions > 300);
      check_both_phases(o);
    }
}

TEST_CASE("parallel hard sphere: a dense inelastic cluster up to the step where the serial reference refuses it",
          "[hard-sphere][parallel][failure]") {
  // A heap of inelastic discs settling on the floor; the collision limit is
  // low so that the static zone is refused after a few hundred steps. The
  // parallel processor gives the same bits up to the step before and then
  // the same failure, naming the same particle.
  ParScene d;
  d.dt = 1e-4;
  d.width = 0.03, d.height = 0.03;
  d.e = 0.7, d.mu = 0.3, d.e_wall = 0.7, d.mu_wall = 0.3;
  d.gravity = true;
  d.species[0].count = 150;
  d.species[0].diameter = 1.5e-3;
  d.species[0].placement = "{ kind = \"random\", region = [0.0, 0.03, 0.0, 0.03] }";
  d.extra = "max_collisions_per_particle = 100\n";
  const Scene s = d.scene("serial");
  const HostParticles p0 = random_gas(s, 0.2, 0.0, 3);
  auto ref = make_simulation(s, p0, "serial");
  long fail_step = -1;
  std::string message;
  for (long k = 1; k <= 5000 && fail_step < 0; ++k) {
    try {
      ref->advance();
    } catch (const NumericalError& e) {
      fail_step = k;
      message = e.what();
    }
  }
  INFO(message);
  REQUIRE(fail_step > 20);
  CHECK(message.find("soft-sphere") != std::string::npos);
  for (int k : {2, 3}) {
    INFO(k << " slabs");
    ParScene dp = d;
    const Outcome o = compare(dp, p0, fail_step - 1, k, "balanced");
    report("inelastic cluster", k, "balanced", o);
    check_both_phases(o);
    dp.extra += "regions = " + std::to_string(k) + "\n";
    const Scene sp = dp.scene("parallel");
    for (const char* backend : {"serial", "default"}) {
      auto sim = make_simulation(sp, p0, backend);
      for (long q = 1; q < fail_step; ++q) sim->advance();
      std::string got;
      try {
        sim->advance();
      } catch (const NumericalError& e) {
        got = e.what();
      }
      CHECK(got == message);
      CHECK(sim->ledger().rollbacks == 1);
    }
  }
}

TEST_CASE("parallel hard sphere: the dpm binary gives the same bits on 1 and 2 threads as the serial processor",
          "[hard-sphere][parallel][determinism]") {
  using namespace dpm::test;
  ScratchDir dir("hs-par");
  auto scene = [](const std::string& processor) {
    return std::string(R"([scene]
name = "hspar"
dimension = 2
duration = 0.03
seed = 3
[domain]
width = 0.06
height = 0.1
[time]
dt = 1.0e-4
output_interval = 0.01
[particles]
model = "hard-sphere"
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
count = 200
placement = { kind = "random", region = [0.0, 0.06, 0.0, 0.1] }
initial_velocity = [0.3, -0.5]
initial_angular_velocity = 5.0
[[particles.species]]
name = "steel"
density = 7800.0
diameter = 3.0e-3
count = 40
placement = { kind = "random", region = [0.0, 0.06, 0.0, 0.1] }
[collisions]
restitution = 0.9
friction = 0.3
tangential_restitution = 0.2
[hard_sphere]
processor = ")") +
           processor + "\"\n";
  };
  const std::string sp = dir.write("hspar.toml", scene("parallel"));
  const std::string ss = dir.write("hsser.toml", scene("serial"));
  auto r1 = run_dpm("run " + sp + " -q --threads 1 --out " + dir.file("p1"));
  auto r2 = run_dpm("run " + sp + " -q --threads 2 --out " + dir.file("p2"));
  auto rs = run_dpm("run " + ss + " -q --threads 2 --out " + dir.file("s"));
  INFO(r1.output + r2.output + rs.output);
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  REQUIRE(rs.exit_code == 0);
  const std::string f = "/hspar.h5";
  for (const char* col : {"particles/position", "particles/velocity", "particles/angular_velocity", "series/total",
                          "series/collisions", "series/dissipated_normal", "series/dissipated_tangential"}) {
    INFO(col);
    const auto a = read_doubles(dir.file("s") + "/hspar.h5", col);
    for (const char* other : {"p1", "p2"}) {
      const auto b = read_doubles(dir.file(other) + f, col);
      REQUIRE(a.size() == b.size());
      long diff = 0;  // unwritten capacity holds NaN
      for (size_t i = 0; i < a.size(); ++i)
        if (!(a[i] == b[i]) && !(std::isnan(a[i]) && std::isnan(b[i]))) ++diff;
      CHECK(diff == 0);
    }
  }
  // the parallel work counters: the same on 1 and 2 threads (the default 2 slabs), non-zero
  for (const char* col : {"series/step_segments", "series/step_border_events"}) {
    INFO(col);
    const auto a1 = read_doubles(dir.file("p1") + f, col), a2 = read_doubles(dir.file("p2") + f, col);
    REQUIRE(a1.size() == a2.size());
    double sum = 0;
    for (size_t i = 0; i < a1.size(); ++i) {
      CHECK((a1[i] == a2[i] || (std::isnan(a1[i]) && std::isnan(a2[i]))));
      if (a1[i] == a1[i]) sum += a1[i];
    }
    CHECK(sum > 0);
  }
  const long nrows = read_count(dir.file("p2") + f, "series/count");
  const auto coll = read_doubles(dir.file("p2") + f, "series/collisions");
  CHECK(coll[nrows - 1] > 100);
}

TEST_CASE("parallel hard sphere: balanced slab cuts split the weights evenly, by an independent count",
          "[hard-sphere][parallel]") {
  const double W = 0.195;
  Rng rng(21);
  for (int round = 0; round < 200; ++round) {
    const int K = 2 + round % 5;
    const long n = 50 + static_cast<long>(rng.uniform() * 3000);
    std::vector<double> x(n);
    std::vector<long> c(n);
    // a lopsided bed: a hot zone of heavy collisions at a random place
    const double hot = rng.uniform() * W, hot_w = 0.02 * W;
    for (long i = 0; i < n; ++i) {
      x[i] = rng.uniform() * W;
      c[i] = std::fabs(x[i] - hot) < hot_w ? static_cast<long>(rng.uniform() * 1000)
                                           : static_cast<long>(rng.uniform() * 3);
    }
    if (round % 7 == 0) std::fill(c.begin(), c.end(), 0L);  // a first step: by particle numbers
    const auto cuts = balanced_slab_cuts(
        n, [&](long i) { return x[i]; }, [&](long i) { return c[i]; }, W, K);
    INFO("round " << round << ", K = " << K << ", n = " << n);
    REQUIRE(cuts.size() == static_cast<size_t>(K - 1));
    // each slab at least W / (2K) wide
    const double m = W / (2.0 * K);
    double prev = 0.0;
    for (double cut : cuts) {
      CHECK(cut >= prev + m * (1 - 1e-12));
      prev = cut;
    }
    CHECK(W - prev >= m * (1 - 1e-12));
    // the weight left of each cut, counted particle by particle: at least
    // k/K of the total, and short of it by less than one bin's weight
    // before the cut's bin edge (unless the width limit moved the cut)
    long long total = 0;
    for (long i = 0; i < n; ++i) total += 1 + c[i];
    const double bin = W / 1024.0;
    for (int k = 1; k < K; ++k) {
      const double cut = cuts[k - 1];
      long long left = 0, before = 0;  // x < cut, x < cut - bin
      for (long i = 0; i < n; ++i) {
        if (x[i] < cut) left += 1 + c[i];
        if (x[i] < cut - bin) before += 1 + c[i];
      }
      const bool limited = std::fabs(cut - (k * m)) < 1e-12 || std::fabs(cut - (W - (K - k) * m)) < 1e-12 ||
                           (k > 1 && std::fabs(cut - cuts[k - 2] - m) < 1e-12);
      if (limited) continue;
      CHECK(left * K >= k * total);
      CHECK(before * K < k * total);
    }
  }
  // a hot zone against the right wall: the cut follows it, up to the limit
  std::vector<double> x;
  std::vector<long> c;
  for (int i = 0; i < 1000; ++i) {
    x.push_back((i + 0.5) * W / 1000);
    c.push_back(x.back() > 0.9 * W ? 10000 : 0);
  }
  const auto cuts = balanced_slab_cuts(
      1000, [&](long i) { return x[i]; }, [&](long i) { return c[i]; }, W, 2);
  REQUIRE(cuts.size() == 1);
  CHECK(cuts[0] == Approx(0.75 * W));  // held W / 4 from the right wall
  const auto cuts3 = balanced_slab_cuts(
      1000, [&](long i) { return x[i]; }, [&](long) { return 0L; }, W, 3);
  REQUIRE(cuts3.size() == 2);
  CHECK(cuts3[0] == Approx(W / 3).margin(W / 1024));  // uniform: equal widths, to a bin
  CHECK(cuts3[1] == Approx(2 * W / 3).margin(W / 1024));
}

TEST_CASE(
    "hard sphere: processor \"auto\" takes the parallel processor from 10,000 particles on 2 threads, "
    "with the same output bits as the serial one on 1 thread",
    "[hard-sphere][parallel][determinism]") {
  using namespace dpm::test;
  ScratchDir dir("hs-auto");
  auto scene = [](long count, const std::string& processor) {
    std::ostringstream o;
    o << R"([scene]
name = "hsauto"
dimension = 2
duration = 0.02
seed = 5
[domain]
width = 0.12
height = 0.12
[time]
dt = 1.0e-4
output_interval = 0.005
[particles]
model = "hard-sphere"
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 850e-6
count = )"
      << count << R"(
placement = { kind = "random", region = [0.0, 0.12, 0.0, 0.12] }
initial_velocity = [0.2, -0.3]
[collisions]
restitution = 0.9
friction = 0.2
)";
    if (!processor.empty()) o << "[hard_sphere]\nprocessor = \"" << processor << "\"\n";
    return o.str();
  };
  const std::string big = dir.write("hsauto.toml", scene(10000, ""));
  const std::string small = dir.write("hsauto_small.toml", scene(9999, ""));
  const std::string ser = dir.write("hsauto_serial.toml", scene(10000, "serial"));
  auto r1 = run_dpm("run " + big + " --threads 1 --out " + dir.file("t1"));
  auto r2 = run_dpm("run " + big + " --threads 2 --out " + dir.file("t2"));
  auto rb = run_dpm("run " + big + " --backend serial --out " + dir.file("bs"));
  auto rm = run_dpm("run " + small + " --threads 2 --out " + dir.file("small"));
  auto rs = run_dpm("run " + ser + " --threads 2 --out " + dir.file("s"));
  INFO(r1.output + r2.output + rb.output + rm.output + rs.output);
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  REQUIRE(rb.exit_code == 0);
  REQUIRE(rm.exit_code == 0);
  REQUIRE(rs.exit_code == 0);
  CHECK(r2.output.find("event processor: parallel") != std::string::npos);
  CHECK(r2.output.find("parallel events: 2 slabs on 2 threads") != std::string::npos);
  CHECK(r1.output.find("event processor: serial") != std::string::npos);
  CHECK(rb.output.find("event processor: serial") != std::string::npos);
  CHECK(rm.output.find("event processor: serial") != std::string::npos);
  CHECK(rs.output.find("event processor") == std::string::npos);  // chosen by the scene: not reported
  // dpm check says which one a run on 2 or more threads takes
  auto cb = run_dpm("check " + big), cm = run_dpm("check " + small);
  INFO(cb.output + cm.output);
  CHECK(cb.output.find("event processor auto (the parallel one from 10000 particles on 2 or more threads: "
                       "parallel here") != std::string::npos);
  CHECK(cb.output.find("2 slabs along x, borders balanced") != std::string::npos);
  CHECK(cm.output.find("serial here") != std::string::npos);
  CHECK(cm.output.find("slabs along x") == std::string::npos);
  const std::string f = "/hsauto.h5";
  const std::vector<std::string> cols = {
      "particles/position",     "particles/velocity",       "particles/angular_velocity",
      "series/total",           "series/collisions",        "series/wall_collisions",
      "series/step_collisions", "series/dissipated_normal", "series/dissipated_tangential",
      "series/list_rebuilds"};
  require_bitwise_equal(dir.file("t1") + f, dir.file("t2") + f, cols);
  require_bitwise_equal(dir.file("t1") + f, dir.file("bs") + f, cols);
  require_bitwise_equal(dir.file("t1") + f, dir.file("s") + f, cols);
  const auto coll = read_doubles(dir.file("t2") + f, "series/collisions");
  CHECK(coll[read_count(dir.file("t2") + f, "series/count") - 1] > 1000);  // the processors did work
  // the parallel processor's counters are not written with "auto" (they
  // would depend on the thread count), nor with "serial"
  CHECK_THROWS(read_doubles(dir.file("t2") + f, "series/step_segments"));
  CHECK_THROWS(read_doubles(dir.file("s") + f, "series/step_border_events"));
}
