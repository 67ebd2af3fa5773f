// Post-processing tools (tools/plot_snapshot.py, tools/plot_energy.py) on the
// output of short 2-D and 3-D runs: every colour mode yields a real PNG, and
// bad input gives exit code 2 with a message. tools/plot_bubbles.py and
// tools/plot_pressure.py on short coupled runs of both particle models: the
// PNGs, the values they print against the stored series, the errors.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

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

// ---- tools/plot_bubbles.py and tools/plot_pressure.py on coupled runs ----

namespace {

// A jet into a small bed (both particle models), with a pressure probe and a
// bubble probe above the orifice.
std::string coupled_tools_scene(const std::string& name, const std::string& model) {
  return "[scene]\nname = \"" + name +
         "\"\ndimension = 2\nduration = 0.02\n"
         "[domain]\nwidth = 0.06\nheight = 0.12\n"
         "[time]\ndt = 1.0e-4\noutput_interval = 0.005\nintegrator = \"euler\"\n"
         "[particles]\nmodel = \"" +
         model +
         "\"\n"
         "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 1.5e-3\n"
         "count = 600\nplacement = { kind = \"lattice\", region = [0.0, 0.06, 0.0, 0.05] }\n"
         "[collisions]\nrestitution = 0.9\nfriction = 0.3\n"
         "[soft_sphere]\nnormal_stiffness = 1000.0\n"
         "[gas]\ncells = [12, 24]\n"
         "boundaries = [ { side = \"bottom\", kind = \"influx\", x = [0.0, 0.025], velocity = 0.8 },\n"
         "  { side = \"bottom\", kind = \"influx\", x = [0.025, 0.035], velocity = 4.0 },\n"
         "  { side = \"bottom\", kind = \"influx\", x = [0.035, 0.06], velocity = 0.8 },\n"
         "  { side = \"top\", kind = \"pressure\" } ]\n"
         "[[probes]]\nkind = \"pressure\"\nname = \"mid\"\nposition = [0.03, 0.03]\n"
         "[[probes]]\nkind = \"bubble\"\nname = \"jet\"\nposition = [0.03, 0.0075]\n";
}

const char* kGasOnly =
    "[scene]\nname = \"gas_only\"\ndimension = 2\nduration = 0.002\n[domain]\nwidth = 0.04\nheight = 0.04\n"
    "[time]\ndt = 1.0e-4\n[gas]\ncells = [4, 4]\n"
    "boundaries = [ { side = \"bottom\", kind = \"influx\", velocity = 0.5 }, { side = \"top\", kind = \"pressure\" } "
    "]\n";

// the number after `label` in `text` (e.g. "RMS of the fluctuation 12.5 Pa")
double number_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  REQUIRE(at != std::string::npos);
  return std::stod(text.substr(at + label.size()));
}

std::string run_scene(const ScratchDir& dir, const std::string& name, const std::string& text,
                      const std::string& extra = "") {
  const std::string scene = dir.write(name + ".toml", text);
  auto run = run_dpm("run " + quoted(scene) + " --threads 1 --out " + quoted(dir.file("out")) + " " + extra);
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  return dir.file("out/" + name + ".h5");
}

}  // namespace

TEST_CASE("plot_bubbles.py draws hard- and soft-sphere runs side by side in time", "[tools][bubble]") {
  ScratchDir dir("toolsbub");
  const std::string hs = run_scene(dir, "bub_hs", coupled_tools_scene("bub_hs", "hard-sphere"));
  const std::string ss = run_scene(dir, "bub_ss", coupled_tools_scene("bub_ss", "soft-sphere"));
  const std::string png = dir.file("bubbles.png");
  auto r = run_command(tool("plot_bubbles.py") + " --hs " + quoted(hs) + " --ss " + quoted(ss) +
                       " --times 0.005,0.01,0.02 -o " + quoted(png));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  check_png(png);
  CHECK(r.output.find(hs + " (hard-sphere): snapshots at t = 0.005, 0.01, 0.02 s") != std::string::npos);
  CHECK(r.output.find(ss + " (soft-sphere): snapshots at t = 0.005, 0.01, 0.02 s") != std::string::npos);
  CHECK(r.output.find("(2 x 3 panels)") != std::string::npos);
  // the bubble probe's values as stored in the series, at the row of t = 0.02 s
  const long nt = read_count(ss, "series/count");
  const auto t = read_doubles(ss, "series/time");
  const auto d = read_doubles(ss, "series/d_jet");
  REQUIRE(nt > 0);
  REQUIRE(std::abs(t[nt - 1] - 0.02) < 1e-9);
  const auto line = r.output.find("d_jet:", r.output.find(ss + " (soft-sphere)"));
  REQUIRE(line != std::string::npos);
  const auto last = r.output.find(" m at t = 0.02 s", line);
  REQUIRE(last != std::string::npos);
  const auto start = r.output.rfind(' ', last - 1) + 1;
  CHECK(std::stod(r.output.substr(start, last - start)) == Approx(d[nt - 1]).epsilon(1e-3).margin(1e-12));

  // one positional file, without particles; a time after the end of the run is left empty
  const std::string png1 = dir.file("one.png");
  r = run_command(tool("plot_bubbles.py") + " " + quoted(ss) + " --no-particles --times 0.01,0.5 -o " + quoted(png1));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  check_png(png1);
  CHECK(r.output.find("no snapshot at t = 0.5 s (the run ends at t = 0.02 s)") != std::string::npos);
  CHECK(r.output.find("(1 x 2 panels)") != std::string::npos);

  // every time after the end, a time before the start, bad --times: exit 2, no PNG
  const std::string bad = dir.file("bad.png");
  for (const std::string& times : {std::string("0.5,0.6"), std::string("-1"), std::string("a,b")}) {
    r = run_command(tool("plot_bubbles.py") + " " + quoted(ss) + " --times " + times + " -o " + quoted(bad));
    INFO("--times " << times << ": " << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("error:") != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(bad));
}

TEST_CASE("plot_pressure.py draws a probe's pressure and prints the RMS of its fluctuation", "[tools][bubble]") {
  ScratchDir dir("toolsp");
  const std::string h5 = run_scene(dir, "press", coupled_tools_scene("press", "soft-sphere"));
  const long nt = read_count(h5, "series/count");
  const auto t = read_doubles(h5, "series/time");
  const auto p = read_doubles(h5, "series/p_mid");
  REQUIRE(nt > 10);
  // the RMS over t >= skip, from the stored series
  auto rms_after = [&](double skip, double* mean_out) {
    double sum = 0.0;
    long n = 0;
    for (long k = 0; k < nt; ++k)
      if (t[k] >= skip - 1e-12) {
        sum += p[k];
        ++n;
      }
    const double mean = sum / n;
    double sq = 0.0;
    for (long k = 0; k < nt; ++k)
      if (t[k] >= skip - 1e-12) sq += (p[k] - mean) * (p[k] - mean);
    *mean_out = mean;
    return std::sqrt(sq / n);
  };
  for (const double skip : {0.0, 0.01}) {
    const std::string png = dir.file("p" + std::to_string(skip) + ".png");
    std::ostringstream cmd;
    cmd << tool("plot_pressure.py") << " " << quoted(h5) << " --skip " << skip << " -o " << quoted(png);
    auto r = run_command(cmd.str() + (skip > 0 ? " --probe mid --absolute" : ""));
    INFO(r.output);
    CHECK(r.exit_code == 0);
    check_png(png);
    double mean = 0.0;
    const double rms = rms_after(skip, &mean);
    CHECK(rms > 0.0);
    CHECK(number_after(r.output, "RMS of the fluctuation ") == Approx(rms).epsilon(1e-8));
    CHECK(number_after(r.output, "mean ") == Approx(mean).epsilon(1e-9));
  }

  // a probe that is not there, a skip past the end, a run without pressure
  // probes, a missing file: exit 2 with a message, no PNG
  const std::string png = dir.file("bad.png");
  auto r = run_command(tool("plot_pressure.py") + " " + quoted(h5) + " --probe nope -o " + quoted(png));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no series column p_nope; its pressure probes are: mid") != std::string::npos);
  r = run_command(tool("plot_pressure.py") + " " + quoted(h5) + " --skip 5 -o " + quoted(png));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("leaves no row") != std::string::npos);
  const std::string gas = run_scene(dir, "gas_only", kGasOnly);
  r = run_command(tool("plot_pressure.py") + " " + quoted(gas) + " -o " + quoted(png));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("holds no pressure probe") != std::string::npos);
  r = run_command(tool("plot_pressure.py") + " " + quoted(dir.file("none.h5")) + " -o " + quoted(png));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no such file") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(png));
}

TEST_CASE("plot_bubbles.py refuses runs without gas fields and files that are not dpm output", "[tools][bubble]") {
  ScratchDir dir("toolsbubbad");
  const std::string dry = run_scene(dir, "tools_2d", kScene2d, "--set scene.duration=0.01");
  const std::string png = dir.file("x.png");
  auto r = run_command(tool("plot_bubbles.py") + " " + quoted(dry) + " -o " + quoted(png));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("holds no gas fields") != std::string::npos);
  r = run_command(tool("plot_bubbles.py") + " --ss " + quoted(dir.file("no-such-file.h5")) + " -o " + quoted(png));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no such file") != std::string::npos);
  const std::string text = dir.write("not-hdf5.h5", "this is not HDF5\n");
  r = run_command(tool("plot_bubbles.py") + " --hs " + quoted(text) + " -o " + quoted(png));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("not a dpm output file") != std::string::npos);
  r = run_command(tool("plot_bubbles.py") + " -o " + quoted(png));
  CHECK(r.exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(png));
}
