// Open particle boundaries (core/steppers/open_boundaries.hpp; docs/scenes.md,
// [[particles.feeds]] and [[particles.outlets]]): the feed rate against
// G_s A t / m_p, insertion without overlap, removal at an outlet with the
// survivors' order, ids and contact histories kept, the mass balance, and
// particles carried over when a feed finds no room. Both particle models.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

using namespace dpm;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A box 0.02 m wide and 0.05 m high (0.01 m deep in 3-D) of 500 um glass
// beads, no gravity; `extra` appends feeds, outlets and overrides.
std::string box_scene(const std::string& model, int dim, long count, const std::string& extra, double duration = 1.0,
                      bool gravity = false) {
  std::ostringstream o;
  o << "[scene]\nname = \"open\"\ndimension = " << dim << "\nduration = " << duration << "\nseed = 5\n";
  o << "[domain]\nwidth = 0.02\nheight = 0.05\n" << (dim == 3 ? "depth = 0.01\n" : "");
  o << "[time]\ndt = 1.0e-4\n" << (model == "soft-sphere" ? "contact_substeps = 50\n" : "");
  o << "[particles]\nmodel = \"" << model << "\"\n";
  o << "[[particles.species]]\nname = \"glass\"\ndensity = 2620.0\ndiameter = 5.0e-4\ncount = " << count << "\n";
  if (count > 0)
    o << "placement = { kind = \"lattice\", region = [0.0, 0.02, 0.02, 0.04" << (dim == 3 ? ", 0.0, 0.01" : "")
      << "] }\n";
  o << "[collisions]\nrestitution = 0.9\nfriction = 0.3\ntangential_restitution = 0.0\n";
  if (model == "soft-sphere") o << "[soft_sphere]\nnormal_stiffness = 1000.0\n";
  o << "[effects]\ngravity = " << (gravity ? "true" : "false") << "\n";
  o << extra;
  return o.str();
}

const char* kFeed = R"(
[[particles.feeds]]
species = "glass"
mass_flux = 25.0
region = [0.0, 0.02, 0.0, 0.005]
velocity = [0.0, 1.0]
)";
const char* kTop = R"(
[[particles.outlets]]
wall = "top"
)";

double bead_mass() { return 2620.0 * kPi / 6.0 * std::pow(5.0e-4, 3); }

// The largest overlap of any pair, brute force, / the smaller diameter.
double worst_overlap(const HostParticles& p) {
  const int D = p.dimension;
  double worst = 0.0;
  for (long i = 0; i < p.size(); ++i)
    for (long j = i + 1; j < p.size(); ++j) {
      double d2 = 0.0;
      for (int k = 0; k < D; ++k) {
        const double d = p.position[i * D + k] - p.position[j * D + k];
        d2 += d * d;
      }
      const double rs = p.radius[i] + p.radius[j];
      worst = std::max(worst, (rs - std::sqrt(d2)) / (2.0 * std::min(p.radius[i], p.radius[j])));
    }
  return worst;
}

HostParticles one_by_one(const Scene& s, const std::vector<std::vector<double>>& xv) {
  HostParticles hp;
  hp.dimension = s.dimension;
  const int D = s.dimension, R = D == 2 ? 1 : 3;
  for (size_t i = 0; i < xv.size(); ++i) {
    for (int k = 0; k < D; ++k) hp.position.push_back(xv[i][k]);
    for (int k = 0; k < D; ++k) hp.velocity.push_back(xv[i][3 + k]);
    for (int k = 0; k < R; ++k) hp.angular_velocity.push_back(0.0);
    hp.radius.push_back(2.5e-4);
    hp.mass.push_back(bead_mass());
    hp.species.push_back(0);
    hp.id.push_back(static_cast<int>(i));
  }
  return hp;
}

}  // namespace

TEST_CASE("feed: over 1 s the count fed is G_s A t / m_p to within one particle, without overlap", "[open][feed]") {
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    for (int dim : {2, 3}) {
      if (model == "soft-sphere" && dim == 3) continue;  // (the 2-D case covers the model; 3-D the geometry)
      INFO(model << ", " << dim << "-D");
      std::string feed3 = kFeed;
      feed3.replace(feed3.find("0.005]"), 6, "0.005, 0.0, 0.01]");
      feed3.replace(feed3.find("[0.0, 1.0]"), 10, "[0.0, 1.0, 0.0]");
      const Scene s =
          parse_scene_text(box_scene(model, dim, 0, (dim == 3 ? feed3 : std::string(kFeed)) + kTop), "feed scene");
      // the thesis' cross-section: width x D_p (2-D); width x depth (3-D)
      const double area = dim == 2 ? 0.02 * 5.0e-4 : 0.02 * 0.01;
      CHECK(s.particles.feeds[0].cross_section == Approx(area).epsilon(1e-14));
      const double rate = 25.0 * area / bead_mass();  // particles per second
      auto sim = make_simulation(s, place_particles(s), "serial");
      std::map<int, int> seen;                                   // ids seen so far
      const long steps = model == "soft-sphere" ? 2000 : 10000;  // 0.2 s or 1 s
      double worst = 0.0;
      long checked_new = 0;
      for (long k = 1; k <= steps; ++k) {
        sim->advance();
        if (k % 50 == 0 || k <= 20) {
          const HostParticles p = sim->snapshot();
          worst = std::max(worst, worst_overlap(p));
          for (long i = 0; i < p.size(); ++i) {
            if (seen.count(p.id[i])) continue;
            seen[p.id[i]] = 1;
            if (k <= 20) {  // a particle fed in this very step: its declared velocity, inside the region
              ++checked_new;
              CHECK(p.velocity[i * dim + 0] == 0.0);
              CHECK(p.velocity[i * dim + 1] == 1.0);
              CHECK(p.position[i * dim + 1] >= 2.5e-4);
              CHECK(p.position[i * dim + 1] <= 0.005 - 2.5e-4 + 1.0e-4);  // (moved up by at most one step)
            }
          }
        }
      }
      CHECK(checked_new > 0);
      CHECK(worst <= 0.0);  // hard spheres never overlap; soft spheres fed clear of all (and pushed apart at 1 m/s)
      const Ledger l = sim->ledger();
      const double t = steps * 1.0e-4;
      CHECK(l.open.carried == 0);
      CHECK(std::abs(static_cast<double>(l.open.fed) - rate * t) <= 1.0);
      CHECK(l.open.fed_mass == Approx(l.open.fed * bead_mass()).epsilon(1e-12));
      // the balance of the count
      CHECK(l.particles == l.open.fed - l.open.removed);
      CHECK(l.particles == sim->particle_count());
      CHECK(l.open.removed > 0);
      // every id is unique and the ids ascend with the index
      const HostParticles p = sim->snapshot();
      for (long i = 1; i < p.size(); ++i) CHECK(p.id[i] > p.id[i - 1]);
    }
  }
}

TEST_CASE("outlet: a particle that crosses it is gone after the step; the others keep order and ids",
          "[open][outlet]") {
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    INFO(model);
    const Scene s = parse_scene_text(box_scene(model, 2, 1, kTop), "outlet scene");
    // particle 1 leaves through the top in the first step (5e-5 m below it
    // at 1 m/s over DT = 1e-4 s); 0 and 2 stay
    const HostParticles hp = one_by_one(
        s, {{0.005, 0.01, 0, 0.0, 0.0, 0}, {0.01, 0.05 - 5.0e-5, 0, 0.0, 1.0, 0}, {0.015, 0.02, 0, 0.3, 0.0, 0}});
    auto sim = make_simulation(s, hp, "serial");
    sim->advance();
    const HostParticles p = sim->snapshot();
    REQUIRE(p.size() == 2);
    CHECK(p.id[0] == 0);
    CHECK(p.id[1] == 2);
    CHECK(p.position[2 * 1 + 0] == Approx(0.015 + 0.3e-4).epsilon(1e-12));
    const Ledger l = sim->ledger();
    CHECK(l.open.removed == 1);
    CHECK(l.open.removed_mass == bead_mass());
    CHECK(l.open.removed_momentum[1] == bead_mass() * 1.0);
    CHECK(l.open.removed_energy == Approx(0.5 * bead_mass()).epsilon(1e-12));
    CHECK(l.particles == 2);
    // the top wall is open: nothing bounced, and energy is kept by the ledger
    CHECK(l.total == Approx(0.5 * bead_mass() * (1.0 + 0.09)).epsilon(1e-12));
  }
}

TEST_CASE("outlet segment: the wall is open over the segment only", "[open][outlet]") {
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    INFO(model);
    // the right wall open for 0.03 <= y < 0.04
    const Scene s = parse_scene_text(
        box_scene(model, 2, 1, "[[particles.outlets]]\nwall = \"right\"\nfrom = 0.03\nto = 0.04\n"), "segment");
    // two particles moving right at 1 m/s, one at y = 0.035 (open), one at y = 0.01 (closed)
    const HostParticles hp = one_by_one(s, {{0.0195, 0.01, 0, 1.0, 0.0, 0}, {0.0195, 0.035, 0, 1.0, 0.0, 0}});
    auto sim = make_simulation(s, hp, "serial");
    for (int k = 0; k < 20; ++k) sim->advance();  // 2 mm of travel: both reach the wall
    const HostParticles p = sim->snapshot();
    REQUIRE(p.size() == 1);
    CHECK(p.id[0] == 0);
    CHECK(p.velocity[0] < 0.0);  // bounced off the closed part
    CHECK(sim->ledger().open.removed == 1);
  }
}

TEST_CASE("outlet: after a removal the survivors move as in the run without the removed particle",
          "[open][outlet][soft-sphere]") {
  // Two beads resting on the floor under gravity and sliding along it in
  // opposite directions (floor contacts with friction); a third bead, of
  // smaller index, leaves through the top in the first step and so shifts
  // their indices. Every per-particle array and the contact list must follow
  // the shift: the two move bit for bit as in the run without the third
  // (the histories themselves: tests/kernels/test_kernels.cpp, "a change of
  // the particle set ...").
  const Scene s = parse_scene_text(box_scene("soft-sphere", 2, 1, kTop, 1.0, true), "history");
  const std::vector<double> a = {0.005, 2.5e-4, 0, 0.05, 0.0, 0}, b = {0.015, 2.5e-4, 0, -0.05, 0.0, 0};
  const std::vector<double> leaver = {0.002, 0.05 - 5.0e-5, 0, 0.0, 1.0, 0};
  HostParticles with = one_by_one(s, {leaver, a, b});
  HostParticles without = one_by_one(s, {a, b});
  without.id = {1, 2};
  auto s1 = make_simulation(s, with, "serial");
  auto s2 = make_simulation(s, without, "serial");
  for (int k = 0; k < 10; ++k) {
    s1->advance();
    s2->advance();
  }
  const HostParticles p1 = s1->snapshot(), p2 = s2->snapshot();
  REQUIRE(p1.size() == 2);
  CHECK(p1.id == p2.id);
  CHECK(p1.position == p2.position);
  CHECK(p1.velocity == p2.velocity);
  CHECK(p1.angular_velocity == p2.angular_velocity);
  CHECK(p1.angular_velocity[0] != 0.0);  // (friction acted)
  CHECK(s1->ledger().open.removed == 1);
}

TEST_CASE("feed: a feed with no room carries its particles over and counts them", "[open][feed]") {
  for (const std::string model : {"hard-sphere", "soft-sphere"}) {
    INFO(model);
    // the feed region [0, 0.02] x [0.02, 0.04] is filled by a lattice of beads at rest
    std::string feed = kFeed;
    feed.replace(feed.find("0.0, 0.005]"), 11, "0.02, 0.04]");
    feed += "max_tries = 20\n";
    // (the lattice's pitch 1.05 D: 38 x 38 sites, 5 % of D apart)
    const Scene s = parse_scene_text(box_scene(model, 2, 1444, feed, 0.01), "full feed");
    const HostParticles hp = place_particles(s);
    auto sim = make_simulation(s, hp, "serial");
    const double rate = 25.0 * 0.02 * 5.0e-4 / bead_mass();
    for (int k = 0; k < 100; ++k) sim->advance();
    const Ledger l = sim->ledger();
    CHECK(l.open.fed + l.open.carried == static_cast<long>(std::floor(rate * 0.01)));
    CHECK(l.open.carried > 0);
    CHECK(l.particles == 1444 + l.open.fed);
  }
}
