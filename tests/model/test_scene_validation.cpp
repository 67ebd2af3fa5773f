// Scene validation (docs/scenes.md): every malformed scene in tests/data/scenes/
// gives exit code 2 from `dpm check` and `dpm run`, with a message that names
// the file, the line (where the parser knows it) and the offending key;
// --set overrides change values, also inside arrays; every scene in cases/
// passes `dpm check`.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm::test;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string scene_file(const std::string& name) { return std::string(DPM_TEST_SCENES) + "/" + name; }

struct Malformed {
  const char* file;    // under tests/data/scenes/
  const char* key;     // the key the message must name ("" for a TOML syntax error)
  int line;            // the line the message must give (0: the parser knows none)
  const char* detail;  // a further part of the message
};

// One entry per file in tests/data/scenes/ (a test below checks the two agree).
const std::vector<Malformed> kMalformed = {
    {"unknown_top_key.toml", "verbose", 2, "unknown key"},
    {"unknown_table_key.toml", "time.output_intrval", 14, "unknown key"},
    {"unknown_inline_key.toml", "particles.species[0].placement.spcing", 23, "unknown key"},
    {"wrong_type.toml", "particles.species[0].diameter", 21, "must be a number, got a string"},
    {"negative_diameter.toml", "particles.species[0].diameter", 21, "got -0.002"},
    {"zero_diameter.toml", "particles.species[0].diameter", 21, "must lie in [1e-09, 10] m, got 0"},
    {"tiny_diameter.toml", "particles.species[0].diameter", 21, "must lie in [1e-09, 10] m, got 4e-300"},
    {"restitution_range.toml", "collisions.restitution", 26, "must lie in [0, 1], got 1.2"},
    {"wall_restitution_range.toml", "collisions.wall.restitution", 28, "got -0.1"},
    {"dimension_4.toml", "scene.dimension", 4, "must lie in [2, 3], got 4"},
    {"missing_density.toml", "particles.species[0].density", 18, "is required"},
    {"missing_table.toml", "domain", 0, "is required (a table)"},
    {"depth_in_2d.toml", "domain.depth", 10, "a 2-D scene has no depth"},
    {"missing_depth_3d.toml", "domain.depth", 7, "is required"},
    {"outside_domain.toml", "particles.species[0].placement.region", 23,
     "the x range [0, 0.08] lies outside the domain"},
    {"outside_domain_3d.toml", "particles.species[0].placement.region", 24,
     "the z range [0, 0.02] lies outside the domain"},
    {"overlap_lattice.toml", "particles.species[0].placement.spacing", 23, "overlap at t = 0"},
    {"overlap_two_species.toml", "particles.species[1].placement", 30, "overlap at t = 0"},
    {"stiffness_too_high.toml", "soft_sphere.normal_stiffness", 30, "eq 2.55, pair glass-glass"},
    {"unknown_pair_species.toml", "collisions.pair[0].species", 33, "unknown species \"steel\""},
    {"pair_wall_wall.toml", "collisions.pair[0].species", 33, "walls do not collide with walls"},
    {"geometric_std_too_large.toml", "particles.species[0].size_distribution.geometric_std", 22,
     "must be smaller than the diameter"},
    {"syntax_error.toml", "", 11, "TOML syntax error"},
    {"duplicate_key.toml", "", 13, "TOML syntax error"},
    {"duplicate_species.toml", "particles.species[1].name", 26, "duplicate species name \"glass\""},
    {"reserved_species_name.toml", "particles.species[0].name", 19, "\"wall\" is reserved"},
    {"random_too_dense.toml", "particles.species[0].placement.region", 23, "random attempts"},
    {"lattice_too_small.toml", "particles.species[0].placement", 23, "fewer than count = 20"},
    {"bad_integrator.toml", "time.integrator", 14,
     "must be one of \"euler\", \"verlet\", \"discrete-gradient\", got \"rk4\""},
    {"iteration_tolerance_range.toml", "time.iteration_tolerance", 15, "must lie in"},
    {"hard_sphere_list_size.toml", "hard_sphere.neighbor_list_size", 29, "must lie in (2, 1000] diameters, got 2"},
    {"hard_sphere_interval_type.toml", "hard_sphere.neighbor_list_interval", 29, "must be an integer, got a float"},
    {"hard_sphere_unknown_key.toml", "hard_sphere.max_collisions_per_particel", 29, "unknown key"},
    {"hard_sphere_max_collisions.toml", "hard_sphere.max_collisions_per_particle", 29,
     "must lie in [1, 1000000000], got 0"},
    {"hard_sphere_elastic_below.toml", "hard_sphere.elastic_below", 29, "must lie in [0, 1000] m/s, got -0.0001"},
    {"hard_sphere_event_search.toml", "hard_sphere.event_search", 29,
     "must be one of \"calendar\", \"tree\", \"heap\", got \"list\""},
    {"hard_sphere_processor.toml", "hard_sphere.processor", 29,
     "must be one of \"auto\", \"serial\", \"parallel\", got \"cells\""},
    {"hard_sphere_regions.toml", "hard_sphere.regions", 29, "must lie in [1, 4096], got -1"},
    {"hard_sphere_region_cuts.toml", "hard_sphere.region_cuts", 29,
     "must be one of \"balanced\", \"equal\", got \"quantile\""},
    {"region_entries.toml", "particles.species[0].placement.region", 23, "must have 4 entries, got 6"},
    {"too_big.toml", "particles.species[0].diameter", 21, "do not fit in the domain"},
    {"dt_too_long.toml", "time.dt", 12, "longer than scene.duration"},
    {"bad_name.toml", "scene.name", 3, "may contain only"},
    {"velocity_entries.toml", "particles.species[0].initial_velocity", 23, "must have 2 entries, got 3"},
    {"riser_pressure_gradient.toml", "effects.pressure_gradient", 29, "not a term of the riser's equation of motion"},
    {"feed_unknown_species.toml", "particles.feeds[0].species", 24, "names no species"},
    {"feed_without_region.toml", "particles.feeds[0].region", 23, "is required in a scene without [gas]"},
    {"count_zero_without_feed.toml", "particles.species[0].count", 21, "no [[particles.feeds]] entry brings"},
    {"outlet_wall.toml", "particles.outlets[0].wall", 25, "must be one of"},
    {"capacity_without_feed.toml", "particles.capacity", 16, "this scene has none"},
    {"statistics_particle_open.toml", "statistics[0].kind", 28, "averages over a fixed set of particles"},
    {"lift_shear_without_saffman.toml", "effects.lift_shear", 29, "applies to the Saffman lift only"},
    {"lift_reaction_without_lift.toml", "effects.lift_reaction", 29, "needs a lift force"},
};

// The message of a failed command names the file, the line and the key.
void check_message(const CommandResult& r, const Malformed& m) {
  const std::string path = scene_file(m.file);
  const std::string where = m.line > 0 ? path + ":" + std::to_string(m.line) + ": " : path + ": ";
  CHECK(r.exit_code == 2);
  CHECK(contains(r.output, "error: " + where));
  if (m.key[0]) CHECK(contains(r.output, "key '" + std::string(m.key) + "'"));
  CHECK(contains(r.output, m.detail));
}

}  // namespace

TEST_CASE("every file in tests/data/scenes is a listed malformed scene", "[scenes]") {
  std::set<std::string> on_disk, listed;
  for (const auto& e : fs::directory_iterator(DPM_TEST_SCENES))
    if (e.path().extension() == ".toml") on_disk.insert(e.path().filename().string());
  for (const auto& m : kMalformed) {
    INFO(m.file);
    CHECK(listed.insert(m.file).second);  // listed once
  }
  CHECK(on_disk == listed);
  CHECK(listed.size() >= 14);
}

TEST_CASE("dpm check rejects each malformed scene with exit code 2, naming file, line and key", "[scenes]") {
  for (const auto& m : kMalformed) {
    auto r = run_dpm("check " + scene_file(m.file));
    INFO(m.file << "\n" << r.output);
    check_message(r, m);
    CHECK(!contains(r.output, "valid"));
  }
}

TEST_CASE("dpm run rejects each malformed scene with exit code 2 and writes nothing", "[scenes]") {
  ScratchDir dir("scenes-run");
  for (const auto& m : kMalformed) {
    auto r = run_dpm("run " + scene_file(m.file) + " --quiet --out " + dir.file("out"));
    INFO(m.file << "\n" << r.output);
    check_message(r, m);
  }
  CHECK(!fs::exists(dir.file("out/bad.h5")));
}

TEST_CASE("a bad --set override gives exit code 2 and names the key or the override", "[scenes][set]") {
  const std::string scene = source_file("cases/settle_2d.toml");
  struct Case {
    const char* set;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"time.dt=abc", "key 'time.dt': must be a number, got a string"},
      {"time.contact_substeps=2.5", "key 'time.contact_substeps': must be an integer, got a float"},
      {"collisions.friction=-1", "key 'collisions.friction': must lie in"},
      {"nosuch.key=1", "key 'nosuch': unknown key"},
      {"time.dtt=1e-4", "key 'time.dtt': unknown key"},
      {"effects.gravity=yes", "key 'effects.gravity': must be true or false"},
      {"garbage", "--set 'garbage': expected key.path=value"},
      {"=1", "expected key.path=value"},
      {"time..dt=1", "empty component in key path"},
      {"particles.species.5.count=10", "'5' is not a valid index of 'species'"},
      {"particles.species.x.count=10", "'x' is not a valid index of 'species'"},
      {"particles.species.0.placement.region.9=0.1", "'9' is not a valid index of 'region'"},
      {"scene.name.x=1", "the parent of 'x' is not a table"},
      {"particles.species.0.placement.region.1=0.2",
       "key 'particles.species[0].placement.region': the x range [0, 0.2] lies outside the domain"},
  };
  for (const auto& c : cases) {
    auto r = run_dpm("check " + scene + " --set '" + c.set + "'");
    INFO(c.set << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(contains(r.output, "error: "));
    CHECK(contains(r.output, c.message));
  }
  // the file's own errors keep their file name when an override is given
  auto r = run_dpm("check " + scene + " --set scene.duration=0");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(contains(r.output, scene + ": key 'scene.duration'"));
}

TEST_CASE("overrides given with --set change scene values, seen in dpm check", "[scenes][set]") {
  const std::string scene = source_file("cases/settle_2d.toml");
  SECTION("scalars in tables") {
    auto r = run_dpm("check " + scene + " --set scene.duration=0.5 --set time.dt=5e-5");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "duration 0.5 s"));
    CHECK(contains(r.output, "DT = 5e-05 s"));
  }
  SECTION("several values after one --set") {
    auto r = run_dpm("check " + scene + " --set time.contact_substeps=20 domain.width=0.2");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "(20 sub-steps)"));
    CHECK(contains(r.output, "domain 0.2 x 0.5 m"));
  }
  SECTION("a key of an array entry: particles.species.0.count") {
    auto r = run_dpm("check " + scene + " --set particles.species.0.count=100");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "particles: 100,"));
    CHECK(contains(r.output, "aluminium: 100 particles"));
  }
  SECTION("one entry of an array value: particles.species.0.placement.region.3") {
    auto r =
        run_dpm("check " + scene + " --set particles.species.0.count=10 particles.species.0.placement.region.3=0.1");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "particles: 10,"));
    // and an entry set out of the domain is caught, which shows it was applied
    auto bad = run_dpm("check " + scene + " --set particles.species.0.placement.region.3=0.6");
    INFO(bad.output);
    CHECK(bad.exit_code == 2);
    CHECK(contains(bad.output, "the y range [0.02, 0.6] lies outside the domain"));
  }
  SECTION("a table that the file lacks is created") {
    auto r = run_dpm("check " + scene +
                     " --set particles.species.0.size_distribution.kind=lognormal"
                     " particles.species.0.size_distribution.geometric_std=2e-4");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "log-normal, sigma 0.2 mm"));
  }
  SECTION("strings: bare words and quoted TOML strings") {
    auto bare = run_dpm("check " + scene + " --name-only --set scene.name=renamed");
    CHECK(bare.exit_code == 0);
    CHECK(bare.output == "renamed\n");
    auto quoted = run_dpm("check " + scene + " --name-only --set 'scene.name=\"quoted\"'");
    CHECK(quoted.exit_code == 0);
    CHECK(quoted.output == "quoted\n");
  }
  SECTION("booleans") {
    auto on = run_dpm("check " + scene);
    auto off = run_dpm("check " + scene + " --set effects.gravity=false");
    CHECK(on.exit_code == 0);
    CHECK(off.exit_code == 0);
    CHECK(contains(on.output, "u_mf"));
    CHECK(!contains(off.output, "u_mf"));
  }
}

TEST_CASE("every scene in cases/ passes dpm check", "[scenes]") {
  // Scenes run from the repository root with the default --out folder; a
  // scene that restarts from another's output (placement kind "file", e.g.
  // cases/bubble_injection.toml from out/bubble_injection_prepare.h5) is
  // checked in a folder where each *_prepare.toml scene has run one step.
  ScratchDir dir("cases");
  std::vector<fs::path> scenes;
  for (const auto& e : fs::directory_iterator(source_file("cases")))
    if (e.path().extension() == ".toml") scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  const std::string cd = "cd '" + dir.path.string() + "' && ";
  for (const fs::path& p : scenes) {
    const std::string stem = p.stem().string();
    if (stem.size() < 8 || stem.compare(stem.size() - 8, 8, "_prepare") != 0) continue;
    auto r = run_command(cd + DPM_BINARY + " run '" + p.string() + "' -q --threads 1 --set scene.duration=1e-4");
    INFO(p.string() << " (one step)\n" << r.output);
    CHECK(r.exit_code == 0);
  }
  int n = 0;
  for (const fs::path& p : scenes) {
    ++n;
    auto r = run_command(cd + DPM_BINARY + " check '" + p.string() + "'");
    INFO(p.string() << "\n" << r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "): valid"));
  }
  CHECK(n >= 1);
}

// ---- the parser as a library -------------------------------------------------

namespace {
const char* kSmall = R"(
[scene]
name = "small"
dimension = 2
duration = 0.01

[domain]
width = 0.05
height = 0.05

[time]
dt = 1.0e-4

[particles]

[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
count = 20
placement = { kind = "lattice", region = [0.0, 0.05, 0.0, 0.05] }

[[particles.species]]
name = "steel"
density = 7800.0
diameter = 1.0e-3
count = 10
placement = { kind = "random", region = [0.0, 0.05, 0.03, 0.05] }

[collisions]
restitution = 0.9
friction = 0.3
wall = { restitution = 0.8 }

[[collisions.pair]]
species = ["steel", "glass"]
friction = 0.1

[[collisions.pair]]
species = ["wall", "steel"]
restitution = 0.5

[soft_sphere]
normal_stiffness = 1.0e3
)";
}  // namespace

TEST_CASE("defaults and collision parameters resolve as documented", "[scenes]") {
  const dpm::Scene s = dpm::parse_scene_text(kSmall, "small.toml");
  CHECK(s.seed == 1);
  CHECK(s.time.contact_substeps == 10);
  CHECK(s.time.output_interval == Approx(0.001));
  CHECK(s.time.series_interval == Approx(0.0001));
  CHECK(s.time.integrator == dpm::Integrator::Verlet);
  CHECK(s.particles.model == dpm::ParticleModel::SoftSphere);
  CHECK(s.soft_sphere.tangential_stiffness_ratio == Approx(2.0 / 7.0));
  CHECK(s.soft_sphere.neighbor_skin == Approx(0.25));
  CHECK(s.soft_sphere.max_overlap == Approx(0.1));
  CHECK(s.effects.gravity);
  CHECK(s.effects.gravity_acceleration == Approx(9.81));
  REQUIRE(s.species_count() == 2);
  const int glass = s.species_index("glass"), steel = s.species_index("steel");
  const int S = 2;
  // [collisions] for every pair, [[collisions.pair]] symmetric
  CHECK(s.collisions.pair[glass * S + glass].friction == Approx(0.3));
  CHECK(s.collisions.pair[glass * S + steel].friction == Approx(0.1));
  CHECK(s.collisions.pair[steel * S + glass].friction == Approx(0.1));
  CHECK(s.collisions.pair[steel * S + glass].restitution == Approx(0.9));  // unset keys from [collisions]
  // walls: [collisions.wall] over [collisions]; "wall" in either position of a pair
  CHECK(s.collisions.wall[glass].restitution == Approx(0.8));
  CHECK(s.collisions.wall[glass].friction == Approx(0.3));
  CHECK(s.collisions.wall[steel].restitution == Approx(0.5));
  CHECK(s.collisions.wall[steel].friction == Approx(0.3));
}

TEST_CASE("overrides are applied before validation and recorded in the scene text", "[scenes][set]") {
  const dpm::Scene s = dpm::parse_scene_text(
      kSmall, "small.toml",
      {"particles.species.1.count=7", "particles.species.0.placement.region.1=0.04", "collisions.pair.0.friction=0.2"});
  CHECK(s.particles.species[1].count == 7);
  CHECK(s.particles.species[0].placement.region[1] == Approx(0.04));
  CHECK(s.collisions.pair[1].friction == Approx(0.2));
  CHECK(contains(s.text, "count = 7"));
  CHECK_THROWS_AS(dpm::parse_scene_text(kSmall, "small.toml", {"particles.species.2.count=7"}), dpm::SceneError);
  CHECK_THROWS_WITH(dpm::parse_scene_text(kSmall, "small.toml", {"soft_sphere.normal_stiffness=1e5"}),
                    Catch::Contains("small.toml:") && Catch::Contains("key 'soft_sphere.normal_stiffness'") &&
                        Catch::Contains("eq 2.55"));
}

TEST_CASE("the contact-time check uses B2 per pair kind (eq 2.55)", "[scenes]") {
  // one species of 2 mm glass, e = 0.9, beta0 = 0, k_t = 2/7 k_n: particle
  // pairs (B2 = 2/m) have the shortest contact, the wall (B2 = 1/m) a sqrt(2)
  // longer one; of a pair, the tangential time (eq 2.58, B1 = 7/2 B2) is the
  // shorter since ln(beta0) is taken as 0.
  const double m = 2500.0 * M_PI / 6.0 * 8e-9, b2 = 2.0 / m, kn = 1e5;
  const double tn = std::sqrt((M_PI * M_PI + std::log(0.9) * std::log(0.9)) / (b2 * kn));
  const double tt = std::sqrt(M_PI * M_PI / (3.5 * b2 * (2.0 / 7.0) * kn));
  const double tpair = std::min(tn, tt);
  const std::string one =
      std::string(kSmall).substr(0, std::string(kSmall).find("[[particles.species]]\nname = \"steel\""));
  const std::string rest = "[collisions]\nrestitution = 0.9\n[soft_sphere]\nnormal_stiffness = 1.0e5\n";
  try {
    dpm::parse_scene_text(one + rest, "k.toml");
    FAIL("no error");
  } catch (const dpm::SceneError& e) {
    const std::string msg = e.what();
    INFO(msg);
    CHECK(contains(msg, "pair glass-glass"));
    CHECK(contains(msg, "Raise time.contact_substeps to at least " +
                            std::to_string(static_cast<long>(std::floor(3.0 * 1e-4 / tpair)) + 1)));
  }
  // with enough sub-steps the same stiffness is accepted
  CHECK_NOTHROW(dpm::parse_scene_text(
      one + rest, "k.toml",
      {"time.contact_substeps=" + std::to_string(static_cast<long>(std::floor(3.0 * 1e-4 / tpair)) + 1)}));
}

TEST_CASE("the complete example of docs/scenes.md passes dpm check", "[scenes]") {
  std::ifstream in(source_file("docs/scenes.md"));
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const size_t section = doc.find("## Complete example");
  REQUIRE(section != std::string::npos);
  const size_t begin = doc.find("```toml\n", section);
  REQUIRE(begin != std::string::npos);
  const size_t end = doc.find("```", begin + 8);
  REQUIRE(end != std::string::npos);
  ScratchDir dir("scenes-doc");
  const std::string file = dir.write("example.toml", doc.substr(begin + 8, end - begin - 8));
  auto r = run_dpm("check " + file);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(contains(r.output, "particles: 500,"));
}

TEST_CASE("the hard-sphere model: [hard_sphere] defaults, and [soft_sphere] is optional and not checked against dt",
          "[scenes][hard-sphere]") {
  const std::string text = std::string(kSmall);
  const dpm::Scene h = dpm::parse_scene_text(text, "small.toml", {"particles.model=\"hard-sphere\""});
  CHECK(h.hard_sphere_model());
  CHECK(h.hard_sphere.neighbor_list_size == 3.0);    // thesis §2.4: D_nblist = 3 D_p for bubbling beds
  CHECK(h.hard_sphere.neighbor_list_interval == 0);  // rebuilt by displacement only (the thesis' every second step: 2)
  CHECK(h.hard_sphere.elastic_below == 1.0e-4);      // MINCO
  CHECK(h.hard_sphere.max_collisions_per_particle == 1000);
  CHECK(h.hard_sphere.overlap_tolerance == 1.0e-6);
  CHECK(h.hard_sphere.event_search == dpm::EventSearch::Calendar);  // the fastest of the three (docs/performance.md)
  CHECK(h.hard_sphere.processor ==
        dpm::EventProcessor::Auto);  // parallel from 10,000 particles on 2+ threads (docs/performance.md)
  CHECK(h.hard_sphere.regions == 2);
  CHECK(h.hard_sphere.region_cuts ==
        dpm::RegionCuts::Balanced);  // 11-13 % less event time in the bubble bed (docs/performance.md)
  // a stiffness far too high for the contact sub-step is an error for the
  // soft-sphere model only
  const std::vector<std::string> stiff = {"soft_sphere.normal_stiffness=1e12"};
  CHECK_THROWS_AS(dpm::parse_scene_text(text, "small.toml", stiff), dpm::SceneError);
  auto hs = stiff;
  hs.push_back("particles.model=\"hard-sphere\"");
  CHECK_NOTHROW(dpm::parse_scene_text(text, "small.toml", hs));
  // but its keys are still validated
  CHECK_THROWS_AS(
      dpm::parse_scene_text(text, "small.toml", {"particles.model=\"hard-sphere\"", "soft_sphere.stiffnes=1"}),
      dpm::SceneError);
  // and the soft-sphere model accepts (and validates) a [hard_sphere] table
  CHECK_NOTHROW(dpm::parse_scene_text(text, "small.toml", {"hard_sphere.neighbor_list_size=8"}));
  CHECK_THROWS_AS(dpm::parse_scene_text(text, "small.toml", {"hard_sphere.neighbor_list_size=1"}), dpm::SceneError);
}

TEST_CASE("dpm check prints the hard-sphere derived quantities", "[scenes][hard-sphere]") {
  auto r = run_dpm("check " + source_file("cases/settle_2d.toml") + " --set particles.model=hard-sphere");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(contains(r.output, "model hard-sphere"));
  CHECK(contains(r.output, "aluminium-aluminium 12 mm"));  // 3 x 4 mm square
  CHECK(contains(r.output, "list margin (D_nblist/2 - 1) D_min = 2 mm"));
  CHECK(contains(r.output, "elastic below (MINCO) 0.0001 m/s"));
}
