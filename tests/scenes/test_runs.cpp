// Whole runs through the dpm binary: determinism across thread counts and
// backends, the HDF5 round trip (restart from the final snapshot), survival of
// reported snapshots after kill -9, and the energy ledger.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "tests/support/determinism.hpp"
#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm::test;

namespace {

// A short polydisperse 2-D pour with friction and rotation: every code path
// of the soft-sphere stepper (pairs, walls, sliding, sticking, rebuilds).
std::string pour_2d(const std::string& name, double duration) {
  return R"([scene]
name = ")" +
         name + R"("
dimension = 2
duration = )" +
         std::to_string(duration) + R"(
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
name = ")" +
         name + R"("
dimension = 3
duration = )" +
         std::to_string(duration) + R"(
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
                                            "series/total",       "series/dissipated",  "series/elastic"};

void check_determinism(const std::string& text, const std::string& name) {
  ScratchDir dir("det");
  dpm::test::check_determinism(dir, text, name, kCompared);
}

}  // namespace

TEST_CASE("same scene and seed: same bits on 1 and 2 threads and on Serial (2-D)", "[determinism]") {
  check_determinism(pour_2d("det2d", 0.1), "det2d");
}

TEST_CASE("same scene and seed: same bits on 1 and 2 threads and on Serial (3-D)", "[determinism]") {
  check_determinism(pour_3d("det3d", 0.06), "det3d");
}

TEST_CASE("same scene and seed: same bits on 1 and 2 threads and on Serial (2-D, discrete-gradient)",
          "[determinism][discrete-gradient]") {
  std::string text = pour_2d("detdg", 0.03);
  const std::string from = "contact_substeps = 10\n";
  REQUIRE(text.find(from) != std::string::npos);
  text.replace(text.find(from), from.size(), from + "integrator = \"discrete-gradient\"\n");
  check_determinism(text, "detdg");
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

// Compares the first `count` snapshots' positions and velocities of two files.
long snapshot_differences(const std::string& a_file, const std::string& b_file, long count, size_t per) {
  long diff = 0;
  for (const char* what : {"particles/position", "particles/velocity"}) {
    auto a = read_doubles(a_file, what);
    auto b = read_doubles(b_file, what);
    if (a.size() < count * per || b.size() < count * per) return -1;
    for (size_t i = 0; i < count * per; ++i)
      if (a[i] != b[i]) ++diff;
  }
  return diff;
}

TEST_CASE("a crash while a snapshot is written keeps every counted snapshot (fault injected)", "[output]") {
  // DPM_FAULT_KILL_IN_SNAPSHOT=4: SIGKILL after snapshot 4's particle data,
  // before its count (docs/output.md), the worst moment for a crash.
  ScratchDir dir("crash");
  std::string scene = dir.write("k.toml", pour_2d("killed", 2.0));
  auto ref = run_dpm("run " + scene + " -q --set scene.duration=0.1 --out " + dir.file("ref"));
  REQUIRE(ref.exit_code == 0);
  auto r = run_command("DPM_FAULT_KILL_IN_SNAPSHOT=4 " + std::string(DPM_BINARY) + " run " + scene + " -q --out " +
                       dir.file("k"));
  INFO(r.output);
  REQUIRE(r.exit_code == 128 + SIGKILL);
  const std::string f = dir.file("k") + "/killed.h5";
  CHECK(read_count(f, "snapshots/count") == 4);
  CHECK(snapshot_differences(f, dir.file("ref") + "/killed.h5", 4, 560 * 2) == 0);
  // the XDMF lists the counted snapshots only
  std::ifstream x(dir.file("k") + "/killed.xdmf");
  std::stringstream ss;
  ss << x.rdbuf();
  const std::string xdmf = ss.str();
  size_t grids = 0;
  for (size_t at = xdmf.find("<Time "); at != std::string::npos; at = xdmf.find("<Time ", at + 1)) ++grids;
  CHECK(grids == 4);
  // and is a complete document
  REQUIRE(xdmf.size() > 26);
  CHECK(xdmf.substr(xdmf.size() - 26) == "</Grid>\n</Domain>\n</Xdmf>\n");
}

TEST_CASE("snapshots reported as written survive kill -9", "[output]") {
  ScratchDir dir("kill");
  std::string scene = dir.write("k.toml", pour_2d("killed", 2.0));
  auto ref = run_dpm("run " + scene + " -q --set scene.duration=0.06 --out " + dir.file("ref"));
  REQUIRE(ref.exit_code == 0);
  const std::string log = dir.file("progress.log");
  const std::string cmd =
      std::string(DPM_BINARY) + " run " + scene + " --out " + dir.file("k") + " > " + log + " 2>&1 & echo $!";
  auto started = run_command(cmd);
  const int pid = std::stoi(started.output);
  // the background run is killed however this test ends
  struct Killer {
    int pid;
    ~Killer() { kill(pid, SIGKILL); }
  } killer{pid};
  // wait (polling, no fixed deadline shorter than the run itself) until the
  // progress output reports snapshot 1, then kill at once
  bool seen = false, alive = true;
  for (int i = 0; i < 12000 && !seen && alive; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    seen = ss.str().find("snapshot 1 written") != std::string::npos;
    alive = kill(pid, 0) == 0;
  }
  REQUIRE(seen);
  kill(pid, SIGKILL);
  // it is not our child (the shell started it): wait, bounded, until it is gone
  for (int i = 0; i < 100 && kill(pid, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string f = dir.file("k") + "/killed.h5";
  const long count = read_count(f, "snapshots/count");
  CHECK(count >= 2);
  // the reported snapshots are complete and identical to the uninterrupted run
  CHECK(snapshot_differences(f, dir.file("ref") + "/killed.h5", 2, 560 * 2) == 0);
}

TEST_CASE("energy ledger closes for the default scene: at rest, total equals the initial total to 1e-6", "[ledger]") {
  ScratchDir dir("ledger");
  {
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
}

TEST_CASE(
    "energy ledger closes with dissipation: kinetic + potential + rotational + elastic + dissipated constant at every "
    "instant",
    "[ledger]") {
  ScratchDir dir("ledger-instant");
  {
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

namespace {
const char* const kElasticSmooth =
    " --set collisions.restitution=1 --set collisions.friction=0 --set collisions.wall.restitution=1"
    " --set collisions.wall.friction=0";
}  // namespace

TEST_CASE("elastic smooth contacts conserve total energy to 1e-6 over the default scene (discrete-gradient)",
          "[ledger][discrete-gradient]") {
  // The default scene with e = 1, mu = 0 (walls too): kinetic + potential +
  // rotational + elastic energy must stay at its initial value, and nothing
  // may be booked as dissipated, over the whole 1.5 s of the scene (the
  // elastic particles never settle: about 1e7 contacts). With "verlet" the
  // same run drifts by 2.4e-4 in its first 0.2 s. The overlap guard is
  // raised to 20 %: elastic particles falling 0.5 m meet at up to ~6 m/s,
  // about 10 % overlap at k_n = 1e4 N/m, and where exactly is chaotic (it
  // differs between a portable and a native build). The iteration tolerance
  // 1e-8 (default 1e-10) bounds the energy error near 1e-8 at 18 % less cost
  // (docs/performance.md).
  ScratchDir dir("elastic");
  auto r = run_dpm("run " + source_file("cases/settle_2d.toml") + " -q --threads 1 --set soft_sphere.max_overlap=0.2" +
                   " --set time.iteration_tolerance=1e-8" + " --set time.integrator=\"discrete-gradient\"" +
                   kElasticSmooth + " --out " + dir.file("e"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string f = dir.file("e") + "/settle_2d.h5";
  const long n = read_count(f, "series/count");
  REQUIRE(n > 250);
  auto kin = read_doubles(f, "series/kinetic");
  auto pot = read_doubles(f, "series/potential");
  auto rot = read_doubles(f, "series/rotational");
  auto el = read_doubles(f, "series/elastic");
  auto diss = read_doubles(f, "series/dissipated");
  auto contacts = read_doubles(f, "series/wall_contacts");
  const double e0 = kin[0] + pot[0] + rot[0] + el[0];
  double worst = 0.0, worst_diss = 0.0, most_contacts = 0.0;
  for (long i = 0; i < n; ++i) {
    worst = std::max(worst, std::abs(kin[i] + pot[i] + rot[i] + el[i] - e0) / std::abs(e0));
    worst_diss = std::max(worst_diss, std::abs(diss[i]) / std::abs(e0));
    most_contacts = std::max(most_contacts, contacts[i]);
  }
  INFO("worst relative energy error " << worst << ", booked dissipation " << worst_diss);
  CHECK(kin[n - 1] > 0.1 * e0);  // the particles did fall: energy moved from potential to kinetic
  CHECK(most_contacts > 20.0);   // and hit the floor
  CHECK(worst <= 1e-6);
  CHECK(worst_diss <= 1e-6);
}

TEST_CASE("discrete-gradient: with dissipation the ledger closes at every instant", "[ledger][discrete-gradient]") {
  ScratchDir dir("dg-ledger");
  auto r = run_dpm("run " + source_file("cases/settle_2d.toml") +
                   " -q --threads 1 --set scene.duration=0.15 --set time.integrator=\"discrete-gradient\" --out " +
                   dir.file("d"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string f = dir.file("d") + "/settle_2d.h5";
  const long n = read_count(f, "series/count");
  auto total = read_doubles(f, "series/total");
  auto diss = read_doubles(f, "series/dissipated");
  double worst = 0.0;
  for (long i = 0; i < n; ++i) worst = std::max(worst, std::abs(total[i] - total[0]) / std::abs(total[0]));
  CHECK(diss[n - 1] > 0.01 * total[0]);  // energy was dissipated
  CHECK(worst <= 1e-9);                  // and all of it is accounted for
}

TEST_CASE("discrete-gradient: an iteration that cannot converge stops with exit code 3 and names the key",
          "[discrete-gradient]") {
  ScratchDir dir("dg-fail");
  auto r =
      run_dpm("run " + source_file("cases/settle_2d.toml") +
              " -q --set scene.duration=0.1 --set time.integrator=\"discrete-gradient\" --set time.max_iterations=2"
              " --set time.iteration_tolerance=1e-15 --out " +
              dir.file("f"));
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("time.max_iterations") != std::string::npos);
  CHECK(r.output.find("contact_substeps") != std::string::npos);
}
