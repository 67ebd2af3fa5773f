// Post-processing tools (tools/plot_snapshot.py, tools/plot_energy.py) on the
// output of short 2-D and 3-D runs: every colour mode yields a real PNG, and
// bad input gives exit code 2 with a message.
#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "helpers.hpp"

using namespace dpm::test;

namespace {

const char* kScene2d = R"(
[scene]
name = "tools_2d"
dimension = 2
duration = 0.05
seed = 3

[domain]
width = 0.06
height = 0.12

[time]
dt = 1.0e-4
contact_substeps = 10
output_interval = 0.01

[particles]
model = "soft-sphere"

[[particles.species]]
name = "glass"
density = 2500.0
diameter = 3.0e-3
count = 150
placement = { kind = "random", region = [0.0, 0.06, 0.0, 0.08] }

[[particles.species]]
name = "steel"
density = 7800.0
diameter = 4.0e-3
count = 50
placement = { kind = "random", region = [0.0, 0.06, 0.08, 0.12] }

[collisions]
restitution = 0.9
friction = 0.3

[soft_sphere]
normal_stiffness = 1.0e4
)";

const char* kScene3d = R"(
[scene]
name = "tools_3d"
dimension = 3
duration = 0.05
seed = 4

[domain]
width = 0.04
height = 0.08
depth = 0.02

[time]
dt = 1.0e-4
contact_substeps = 10
output_interval = 0.01

[particles]
model = "soft-sphere"

[[particles.species]]
name = "glass"
density = 2500.0
diameter = 3.0e-3
count = 150
placement = { kind = "random", region = [0.0, 0.04, 0.0, 0.04, 0.0, 0.02] }

[[particles.species]]
name = "steel"
density = 7800.0
diameter = 4.0e-3
count = 50
placement = { kind = "random", region = [0.0, 0.04, 0.04, 0.08, 0.0, 0.02] }

[collisions]
restitution = 0.9
friction = 0.3

[soft_sphere]
normal_stiffness = 1.0e4
)";

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string tool(const std::string& name) {
  return std::string(DPM_PYTHON) + " " + quoted(source_file("tools/" + name));
}

std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::uint32_t be32(const std::vector<unsigned char>& b, size_t at) {
  return (std::uint32_t(b[at]) << 24) | (std::uint32_t(b[at + 1]) << 16) | (std::uint32_t(b[at + 2]) << 8) |
         std::uint32_t(b[at + 3]);
}

// A PNG with the right signature, an IHDR chunk of a sensible size, and more
// than a few kB of data (an empty figure compresses to much less).
void check_png(const std::string& path) {
  INFO("PNG " << path);
  REQUIRE(std::filesystem::exists(path));
  const auto b = read_bytes(path);
  CHECK(b.size() > 8000);
  REQUIRE(b.size() > 24);
  const unsigned char magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  CHECK(std::equal(magic, magic + 8, b.begin()));
  CHECK(std::string(b.begin() + 12, b.begin() + 16) == "IHDR");
  CHECK(be32(b, 16) >= 200);  // width in pixels
  CHECK(be32(b, 20) >= 200);  // height
}

// Runs the scene, then every plot on its output.
void run_and_plot(const ScratchDir& dir, const std::string& scene_text, const std::string& name) {
  const std::string scene = dir.write(name + ".toml", scene_text);
  auto run = run_dpm("run " + quoted(scene) + " --out " + quoted(dir.file("out")));
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string h5 = dir.file("out/" + name + ".h5");
  REQUIRE(std::filesystem::exists(h5));

  // each colour mode on the last snapshot, and one earlier snapshot picked by time
  const std::vector<std::pair<std::string, std::string>> plots = {
      {"layer", "last"}, {"species", "last"}, {"speed", "last"}, {"layer", "0.02"}};
  for (const auto& [mode, time] : plots) {
    const std::string png = dir.file(name + "_" + mode + "_" + time + ".png");
    auto r = run_command(tool("plot_snapshot.py") + " " + quoted(h5) + " --time " + time + " --color-by " + mode +
                         " -o " + quoted(png));
    INFO("plot_snapshot.py --color-by " << mode << " --time " << time << ": " << r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find(std::string("t = ") + (time == "last" ? "0.05" : "0.02")) != std::string::npos);
    check_png(png);
  }
  const std::string png = dir.file(name + "_energy.png");
  auto r = run_command(tool("plot_energy.py") + " " + quoted(h5) + " -o " + quoted(png));
  INFO("plot_energy.py: " << r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("largest relative drift of total") != std::string::npos);
  check_png(png);
}

}  // namespace

TEST_CASE("plot tools draw a 2-D run in every colour mode", "[tools]") {
  ScratchDir dir("tools2d");
  run_and_plot(dir, kScene2d, "tools_2d");

  // a time outside the run is refused with exit code 2
  auto r = run_command(tool("plot_snapshot.py") + " " + quoted(dir.file("out/tools_2d.h5")) + " --time 7 -o " +
                       quoted(dir.file("late.png")));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("outside the run") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.file("late.png")));
}

TEST_CASE("plot tools draw a 3-D run (front view) in every colour mode", "[tools]") {
  ScratchDir dir("tools3d");
  run_and_plot(dir, kScene3d, "tools_3d");
}

TEST_CASE("plot tools reject missing files and files that are not dpm output", "[tools]") {
  ScratchDir dir("toolsbad");
  const std::string png = dir.file("x.png");
  for (const char* t : {"plot_snapshot.py", "plot_energy.py"}) {
    auto r = run_command(tool(t) + " " + quoted(dir.file("no-such-file.h5")) + " -o " + quoted(png));
    INFO(t << ": " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("no such file") != std::string::npos);

    const std::string text = dir.write("not-hdf5.h5", "this is not HDF5\n");
    r = run_command(tool(t) + " " + quoted(text) + " -o " + quoted(png));
    INFO(t << ": " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("not a dpm output file") != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(png));
}
