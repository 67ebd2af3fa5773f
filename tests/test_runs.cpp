// Whole runs through the dpm binary: determinism across thread counts and
// backends, the HDF5 round trip (restart from the final snapshot), survival of
// reported snapshots after kill -9, and the energy ledger.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "h5read.hpp"
#include "helpers.hpp"

using namespace dpm::test;

namespace {

// A short polydisperse 2-D pour with friction and rotation: every code path
// of the soft-sphere stepper (pairs, walls, sliding, sticking, rebuilds).
std::string pour_2d(const std::string& name, double duration) {
  return R"([scene]
name = ")" + name + R"("
dimension = 2
duration = )" + std::to_string(duration) + R"(
seed = 42
[domain]
width = 0.06
height = 0.12
[time]
dt = 1.0e-4
contact_substeps = 10
output_interval = 0.02
[particles]
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
size_distribution = { kind = "lognormal", geometric_std = 0.2e-3 }
count = 500
placement = { kind = "random", region = [0.0, 0.06, 0.0, 0.12] }
initial_angular_velocity = 5.0
[[particles.species]]
name = "steel"
density = 7800.0
diameter = 3.0e-3
count = 60
placement = { kind = "random", region = [0.0, 0.06, 0.06, 0.12] }
[collisions]
restitution = 0.9
friction = 0.3
tangential_restitution = 0.2
wall = { restitution = 0.8, friction = 0.4 }
[[collisions.pair]]
species = ["glass", "steel"]
friction = 0.1
[soft_sphere]
normal_stiffness = 2000.0
)";
}

std::string pour_3d(const std::string& name, double duration) {
  return R"([scene]
name = ")" + name + R"("
dimension = 3
duration = )" + std::to_string(duration) + R"(
seed = 7
[domain]
width = 0.04
height = 0.08
depth = 0.012
[time]
dt = 1.0e-4
contact_substeps = 10
output_interval = 0.02
[particles]
[[particles.species]]
name = "glass"
density = 2500.0
diameter = 2.0e-3
size_distribution = { kind = "lognormal", geometric_std = 0.2e-3 }
count = 800
placement = { kind = "random", region = [0.0, 0.04, 0.0, 0.08, 0.0, 0.012] }
initial_angular_velocity = [1.0, -2.0, 3.0]
[collisions]
restitution = 0.9
friction = 0.3
tangential_restitution = 0.2
[soft_sphere]
normal_stiffness = 2000.0
)";
}

const std::vector<std::string> kCompared = {"particles/position", "particles/velocity", "particles/angular_velocity",
                                            "series/total",       "series/dissipated", "series/elastic"};

void require_bitwise_equal(const std::string& a, const std::string& b) {
  REQUIRE(read_count(a, "snapshots/count") == read_count(b, "snapshots/count"));
  REQUIRE(read_count(a, "snapshots/count") > 2);
  for (const auto& name : kCompared) {
    auto va = read_doubles(a, name), vb = read_doubles(b, name);
    REQUIRE(va.size() == vb.size());
    long diff = 0;
    for (size_t i = 0; i < va.size(); ++i)
      if (!(va[i] == vb[i]) && !(std::isnan(va[i]) && std::isnan(vb[i]))) ++diff;
    INFO(name);
    CHECK(diff == 0);
  }
}

void check_determinism(const std::string& text, const std::string& name) {
  ScratchDir dir("det");
  std::string scene = dir.write(name + ".toml", text);
  auto r1 = run_dpm("run " + scene + " -q --threads 1 --out " + dir.file("t1"));
  auto r2 = run_dpm("run " + scene + " -q --threads 2 --out " + dir.file("t2"));
  auto rs = run_dpm("run " + scene + " -q --backend serial --out " + dir.file("serial"));
  INFO(r1.output + r2.output + rs.output);
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  REQUIRE(rs.exit_code == 0);
  const std::string f = "/" + name + ".h5";
  require_bitwise_equal(dir.file("t1") + f, dir.file("t2") + f);
  require_bitwise_equal(dir.file("t1") + f, dir.file("serial") + f);
}

}  // namespace

TEST_CASE("same scene and seed: same bits on 1 and 2 threads and on Serial (2-D)", "[determinism]") {
  check_determinism(pour_2d("det2d", 0.1), "det2d");
}

TEST_CASE("same scene and seed: same bits on 1 and 2 threads and on Serial (3-D)", "[determinism]") {
  check_determinism(pour_3d("det3d", 0.06), "det3d");
}

TEST_CASE("a run restarted from its own final snapshot reproduces the positions", "[output]") {
  ScratchDir dir("restart");
  std::string scene = dir.write("a.toml", pour_2d("first", 0.05));
  auto r = run_dpm("run " + scene + " -q --out " + dir.file("a"));
  REQUIRE(r.exit_code == 0);
  const std::string first = dir.file("a") + "/first.h5";
  const long n_first = read_count(first, "snapshots/count");
  // second run: both species from the file
  std::string text = pour_2d("second", 0.01);
  auto replace = [&](const std::string& from, const std::string& to) {
    auto p = text.find(from);
    REQUIRE(p != std::string::npos);
    text.replace(p, from.size(), to);
  };
  replace("placement = { kind = \"random\", region = [0.0, 0.06, 0.0, 0.12] }",
          "placement = { kind = \"file\", file = \"" + first + "\" }");
  replace("placement = { kind = \"random\", region = [0.0, 0.06, 0.06, 0.12] }",
          "placement = { kind = \"file\", file = \"" + first + "\", snapshot = -1 }");
  replace("count = 500\n", "");
  replace("count = 60\n", "");
  std::string scene2 = dir.write("b.toml", text);
  auto r2 = run_dpm("run " + scene2 + " -q --out " + dir.file("b"));
  INFO(r2.output);
  REQUIRE(r2.exit_code == 0);
  const std::string second = dir.file("b") + "/second.h5";
  auto p1 = read_doubles(first, "particles/position");
  auto p2 = read_doubles(second, "particles/position");
  auto v1 = read_doubles(first, "particles/velocity");
  auto v2 = read_doubles(second, "particles/velocity");
  const size_t per = 560 * 2;
  REQUIRE(p1.size() >= per * n_first);
  long diff = 0;
  for (size_t i = 0; i < per; ++i) {
    if (p2[i] != p1[(n_first - 1) * per + i]) ++diff;
    if (v2[i] != v1[(n_first - 1) * per + i]) ++diff;
  }
  CHECK(diff == 0);  // snapshot 0 of the restart is the last snapshot of the first run, bit for bit
}

TEST_CASE("snapshots reported as written survive kill -9", "[output]") {
  ScratchDir dir("kill");
  std::string scene = dir.write("k.toml", pour_2d("killed", 2.0));
  // reference: an uninterrupted run of the first snapshots
  auto ref = run_dpm("run " + scene + " -q --set scene.duration=0.06 --out " + dir.file("ref"));
  REQUIRE(ref.exit_code == 0);
  const std::string log = dir.file("progress.log");
  const std::string cmd = std::string(DPM_BINARY) + " run " + scene + " --out " + dir.file("k") + " > " + log +
                          " 2>&1 & echo $!";
  auto started = run_command(cmd);
  const int pid = std::stoi(started.output);
  // wait until the progress output reports snapshot 3
  bool seen = false;
  for (int i = 0; i < 600 && !seen; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    seen = ss.str().find("snapshot 3 written") != std::string::npos;
  }
  REQUIRE(seen);
  kill(pid, SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::string f = dir.file("k") + "/killed.h5";
  const long count = read_count(f, "snapshots/count");
  CHECK(count >= 4);
  // the reported snapshots are complete and identical to the uninterrupted run
  auto a = read_doubles(f, "particles/position");
  auto b = read_doubles(dir.file("ref") + "/killed.h5", "particles/position");
  const size_t per = 560 * 2;
  long diff = 0;
  for (size_t i = 0; i < 4 * per; ++i)
    if (a[i] != b[i]) ++diff;
  CHECK(diff == 0);
}

TEST_CASE("energy ledger closes for the default scene", "[ledger]") {
  ScratchDir dir("ledger");
  SECTION("full default run: total energy at rest equals the initial total to 1e-6") {
    auto r = run_dpm("run " + source_file("cases/settle_2d.toml") + " -q --out " + dir.file("d"));
    REQUIRE(r.exit_code == 0);
    const std::string f = dir.file("d") + "/settle_2d.h5";
    const long n = read_count(f, "series/count");
    auto total = read_doubles(f, "series/total");
    auto kin = read_doubles(f, "series/kinetic");
    auto diss = read_doubles(f, "series/dissipated");
    REQUIRE(n > 100);
    CHECK(kin[n - 1] < 1e-9 * total[0]);  // the bed has come to rest
    CHECK(diss[n - 1] > 0.3 * total[0]);  // a real ledger: most of the energy went into dissipation
    CHECK(std::abs(total[n - 1] - total[0]) <= 1e-6 * std::abs(total[0]));
  }
  SECTION("with dissipation: kinetic + potential + rotational + elastic + dissipated constant at every instant") {
    // The ledger's error is the velocity-Verlet work-energy defect
    // (DT_contact^2 / 8m) |F|^2, bounded and ~DT_contact^2: at the default
    // 10 sub-steps it peaks at 1e-5 during the impacts of the pour, at 40
    // sub-steps below 1e-6 (docs/performance.md has the cost of each).
    auto r = run_dpm("run " + source_file("cases/settle_2d.toml") +
                     " -q --set scene.duration=0.35 --set time.contact_substeps=40 --out " + dir.file("e"));
    REQUIRE(r.exit_code == 0);
    const std::string f = dir.file("e") + "/settle_2d.h5";
    const long n = read_count(f, "series/count");
    auto total = read_doubles(f, "series/total");
    double worst = 0.0;
    for (long i = 0; i < n; ++i) worst = std::max(worst, std::abs(total[i] - total[0]) / std::abs(total[0]));
    CHECK(worst <= 1e-6);
  }
}
