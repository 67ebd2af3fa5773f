// The bubble-injection scene of thesis ch. 5 (cases/bubble_injection.toml,
// table 5.1) with the collision parameters of Fig 5.6 (e = 0.96, e_w = 0.86,
// mu = mu_w = 0.15) and with ideal collisions (e = e_w = 1, mu = mu_w = 0,
// Fig 5.7): the thesis finds a bubble in the bed at 0.2 s with the former
// and none with the latter ("the bubble seems to have disappeared", in both
// models). Soft spheres, 0.2 s each.
//
// Three departures from the scene file, the same in both runs so that they
// differ only in e and mu: the thesis' background of u_mf = 0.5 m/s (the
// scene runs 0.3 m/s, at which its settled bed rests; the lattice's looser
// packing carries 0.5 m/s for the 0.2 s), the lattice start of the file's
// header (no preparation step, no overlaps) and k_n = 1000 N/m, because without
// damping the thesis' 100 N/m lets a contact pass 10 % of D before 0.2 s
// (the header; table 5.2 also runs 1000 N/m with DT_contact = 1e-5 s, and
// the thesis finds the results insensitive to k_n).
//
// The bubble at 0.2 s has left the orifice, so the measure is the largest
// region of cells with void fraction above 0.8 in the whole bed
// (find_bubbles, core/gas/bubbles.hpp): every region except the freeboard, the
// cells connected to the top row, which are above 0.8 too.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/gas/bubbles.hpp"
#include "core/gas/gas_solver.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kThreshold = 0.8;  // a bubble: void fraction above 0.8 (the run summary's measure, docs/output.md)

Scene bubble_scene(bool ideal) {
  std::vector<std::string> o = {
      "scene.duration=0.2",
      "time.output_interval=0.2",
      "soft_sphere.normal_stiffness=1000.0",
      "gas.boundaries.0.velocity=0.5",
      "gas.boundaries.1.inactive_velocity=0.5",
      "gas.boundaries.2.velocity=0.5",
      "particles.species.0.placement={kind=\"lattice\", region=[0.0, 0.195, 0.0, 0.17], spacing=0.9e-3}"};
  if (ideal)
    o.insert(o.end(), {"collisions.restitution=1.0", "collisions.friction=0.0",
                       "collisions.wall={restitution=1.0, friction=0.0}"});
  return parse_scene(dpm::test::source_file("cases/bubble_injection.toml"), o);
}

struct BedState {
  BubbleRegion largest;  // cells 0: no bubble
  double freeboard_bottom = 0.0;
};

BedState bed_state(const GasSolver& g) {
  const BedBubbles b = find_bubbles(g, kThreshold);
  BedState s;
  if (!b.bubbles.empty()) s.largest = b.bubbles.front();
  s.freeboard_bottom = b.freeboard.cells ? b.freeboard.bottom : g.ny() * g.dy();
  return s;
}

struct BubbleRun {
  BedState at_01, at_02;       // t = 0.1 s, 0.2 s
  double surface = 0.0;        // top of the highest particle at t = 0, m
  double cell_diameter = 0.0;  // equivalent diameter of one gas cell, m
};

BubbleRun run_bubble(bool ideal) {
  const Scene s = bubble_scene(ideal);
  // the thesis scene (table 5.1), soft spheres with DT_contact = 1e-5 s
  REQUIRE(s.particle_count() == 40000);
  REQUIRE(s.particles.model == ParticleModel::SoftSphere);
  REQUIRE(s.time.contact_dt() == Approx(1e-5));
  REQUIRE(s.collisions.pair[0].restitution == (ideal ? 1.0 : 0.96));
  REQUIRE(s.collisions.pair[0].friction == (ideal ? 0.0 : 0.15));
  REQUIRE(s.collisions.wall[0].restitution == (ideal ? 1.0 : 0.86));
  REQUIRE(s.collisions.wall[0].friction == (ideal ? 0.0 : 0.15));
  REQUIRE(s.collisions.pair[0].tangential_restitution == 0.0);
  const HostParticles p = place_particles(s);
  BubbleRun r;
  for (long i = 0; i < p.size(); ++i)
    r.surface = std::max(r.surface, p.position[static_cast<size_t>(i) * p.dimension + 1] + p.radius[i]);
  auto sim = make_simulation(s, p);
  const GasSolver& g = *sim->gas();
  r.cell_diameter = std::sqrt(4.0 * g.dx() * g.dy() / kPi);
  const long half = std::lround(0.1 / s.time.dt), steps = std::lround(0.2 / s.time.dt);
  for (long k = 1; k <= steps; ++k) {
    sim->advance();
    if (k == half) r.at_01 = bed_state(g);
  }
  REQUIRE(sim->time() == Approx(0.2));
  r.at_02 = bed_state(g);
  return r;
}

// "A bubble" and "no bubble" on the 5 mm cells. A single cell above 0.8 (6
// particle diameters across) is a gap that particle-scale fluctuations open
// and close, not a bubble: no bubble means no region of two cells or more
// (equivalent diameter 8.0 mm). A bubble means at least 20 mm, 13 cells,
// about 4 cells across. The thesis gives no diameter in its text: its
// bubble at 0.2 s is made by 0.2 s of injection at 5 u_mf, and its size "is
// fairly well predicted" against the experiment's; all the gas injected
// above u_mf would make a bubble of 87 mm (two-phase theory, below). 20 mm is
// a quarter of that and still 13 cells: well clear of single-cell gaps, and
// well below a bubble that holds a fair part of the injected gas. The
// scene's header documents 30.4 mm at 0.1 s and 55.3 mm at 0.2 s for this
// run.
double no_bubble_below(const BubbleRun& r) { return std::sqrt(2.0) * r.cell_diameter; }
constexpr double kBubbleAtLeast = 20e-3;

// Two-phase theory (an upper bound, not the thesis' number): the bubble holds
// no more than the gas injected through the orifice above u_mf, (5 u_mf -
// u_mf) 15 mm t per unit depth (6.0e-3 m^2 at 0.2 s: 87 mm), and each of its
// cells is at least 80 % gas (98 mm at 0.2 s, 69 mm at 0.1 s).
double two_phase_bound(double t) { return std::sqrt(4.0 * (2.5 - 0.5) * 0.015 * t / kThreshold / kPi); }

// The freeboard stays above the bed: it reaches no deeper below the initial
// surface than a bubble that had just broken through the surface would leave
// (20 mm) plus one cell. Without this check a bubble that had escaped
// through the top, or a channel from the jet to the surface, would also
// count as "no bubble".
void check_freeboard(const BubbleRun& r, const BedState& at) {
  INFO("freeboard reaches down to " << at.freeboard_bottom << " m; bed surface at t = 0: " << r.surface << " m");
  CHECK(at.freeboard_bottom > r.surface - kBubbleAtLeast - 5e-3);
}

std::string describe(const char* when, const BedState& at) {
  std::ostringstream o;
  o << when << ": largest bubble " << at.largest.equivalent_diameter * 1e3 << " mm (" << at.largest.cells
    << " cells, centre (" << at.largest.x << ", " << at.largest.y << ") m, from " << at.largest.bottom << " to "
    << at.largest.top << " m); freeboard from " << at.freeboard_bottom << " m";
  return o.str();
}

}  // namespace

TEST_CASE("bubble injection, e = 0.96, mu = 0.15: a bubble of at least 20 mm in the bed at 0.2 s (thesis Fig 5.6)",
          "[coupling][bed][bubble]") {
  const BubbleRun r = run_bubble(false);
  INFO(describe("t = 0.1 s", r.at_01));
  INFO(describe("t = 0.2 s", r.at_02));
  // formed at the orifice in the first 0.1 s
  CHECK(r.at_01.largest.equivalent_diameter >= kBubbleAtLeast);
  CHECK(r.at_01.largest.equivalent_diameter < two_phase_bound(0.1));
  // at 0.2 s it is still there, risen off the distributor ("after 0.1 s the
  // bubble detaches from the distributor plate and starts to rise")
  CHECK(r.at_02.largest.equivalent_diameter >= kBubbleAtLeast);
  CHECK(r.at_02.largest.equivalent_diameter < two_phase_bound(0.2));
  CHECK(r.at_02.largest.bottom > 0.0);
  check_freeboard(r, r.at_02);
}

TEST_CASE("bubble injection, ideal collisions (e = 1, mu = 0): no bubble left in the bed at 0.2 s (thesis Fig 5.7)",
          "[coupling][bed][bubble]") {
  const BubbleRun r = run_bubble(true);
  INFO(describe("t = 0.1 s", r.at_01));
  INFO(describe("t = 0.2 s", r.at_02));
  // At 0.1 s the jet has opened a void (Fig 5.7a: the bubble is still
  // there): more than the "no bubble" gap, so that the check at 0.2 s is of
  // a bubble that went away. Only that is asserted, not the thesis' "quite
  // similar" to Fig 5.6: here it is smaller than with e = 0.96 (about 20 mm
  // against 30 mm, see the scene's header).
  CHECK(r.at_01.largest.equivalent_diameter >= no_bubble_below(r));
  // at 0.2 s: gone
  CHECK(r.at_02.largest.equivalent_diameter < no_bubble_below(r));
  check_freeboard(r, r.at_02);
}
