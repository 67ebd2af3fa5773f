// Post-processing tools (tools/plot_snapshot.py, tools/plot_energy.py) on the
// output of short 2-D and 3-D runs: every colour mode yields a real PNG, and
// bad input gives exit code 2 with a message. tools/plot_bubbles.py and
// tools/plot_pressure.py on short coupled runs of both particle models: the
// PNGs, the values they print against the stored series, the errors.
// tools/pressure_signal.py on made-up series of known RMS, frequency and
// dissipation rate (tests/tools/write_signal.py) and on a short coupled run.
// tools/layer_mixing.py and tools/plot_layers.py against a brute-force count
// of the same snapshots. The shared reader of a snapshot's own particles
// (tools/dpm_output.py) and the tools on a file of varying particle counts
// written by the output file itself (docs/output.md, "Particle counts").
// tools/plot_riser.py and tools/plot_segregation.py against the series,
// statistics and snapshots of short runs of their scenes. tools/plot_pept.py
// on a made-up tracer on a circle (tests/tools/write_tracer.py) and on a
// run's tracer against the run's tracking statistics of that particle.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/output/output_file.hpp"
#include "core/placement/particles.hpp"
#include "core/scene/scene.hpp"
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

TEST_CASE("layer_mixing.py gives the layer persistence of a brute-force count over every snapshot", "[tools]") {
  ScratchDir dir("mixing");
  const std::string scene = dir.write("tools_2d.toml", kScene2d);
  // 0.2 s: the pour lands and reorders some of its particles
  auto run = run_dpm("run " + quoted(scene) + " --threads 1 --set scene.duration=0.2 --out " + quoted(dir.file("out")));
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string h5 = dir.file("out/tools_2d.h5");
  const int layers = 4;
  auto r = run_command(tool("layer_mixing.py") + " " + quoted(h5) + " --layers 4 --json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);

  // brute force: rank the particles by (height, id) in each snapshot, cut
  // the ranks into 4 equal layers, and count those in their t = 0 layer
  const long snaps = read_count(h5, "snapshots/count");
  REQUIRE(snaps == 21);
  const auto pos = read_doubles(h5, "particles/position");
  const auto ids = read_doubles(h5, "particles/id");
  const size_t n = 200;
  REQUIRE(ids.size() >= static_cast<size_t>(snaps) * n);
  REQUIRE(pos.size() >= static_cast<size_t>(snaps) * n * 2);
  auto layer_of = [&](long k) {
    std::vector<std::pair<std::pair<double, long>, long>> v;  // ((y, id), id)
    for (size_t i = 0; i < n; ++i) {
      const long id = static_cast<long>(ids[k * n + i]);
      v.push_back({{pos[(k * n + i) * 2 + 1], id}, id});  // 2-D positions: (x, y)
    }
    std::sort(v.begin(), v.end());
    std::map<long, int> layer;
    for (size_t rank = 0; rank < n; ++rank) layer[v[rank].second] = static_cast<int>(rank * layers / n);
    return layer;
  };
  const auto first = layer_of(0);
  size_t at = 0;
  double last = 1.0;
  for (long k = 0; k < snaps; ++k) {
    const auto now = layer_of(k);
    size_t same = 0;
    for (const auto& [id, l] : now) same += first.at(id) == l;
    const double expected = static_cast<double>(same) / n;
    at = r.output.find("\"persistence\": ", at);
    REQUIRE(at != std::string::npos);
    at += 15;
    const double p = std::stod(r.output.substr(at));
    INFO("snapshot " << k);
    CHECK(p == Approx(expected).epsilon(1e-15));
    last = p;
  }
  CHECK(r.output.find("\"persistence\": ", at) == std::string::npos);
  // the first snapshot is intact; the landed pour has reordered some
  // particles but is far from shuffled
  CHECK(r.output.find("\"persistence\": 1.0, \"mixing\": 0.0") != std::string::npos);
  CHECK(last < 1.0);
  CHECK(last > 1.0 / layers);

  // the table, a snapshot chosen by time, and refusals
  r = run_command(tool("layer_mixing.py") + " " + quoted(h5) + " --time 0.02 --time last");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("random heights: persistence 0.167 on average") != std::string::npos);
  r = run_command(tool("layer_mixing.py") + " " + quoted(h5) + " --time 9");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("outside the run") != std::string::npos);
  r = run_command(tool("layer_mixing.py") + " " + quoted(h5) + " --layers 1");
  CHECK(r.exit_code == 2);
  r = run_command(tool("layer_mixing.py") + " " + quoted(dir.file("none.h5")));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("no such file") != std::string::npos);

  // plot_layers.py (the panels of Fig 4.1): two rows (the same run twice)
  // by two columns; each panel's mixing index is the brute-force count's,
  // M = (1 - P) / (1 - 1/N), printed to three decimals
  const std::string png = dir.file("layers.png");
  r = run_command(tool("plot_layers.py") + " " + quoted(h5) + " " + quoted(h5) +
                  " --time 0 --time last --layers 4 --label first --label second -o " + quoted(png));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_png(png);
  CHECK(r.output.find("2 run(s) x 2 time(s)") != std::string::npos);
  for (const char* row : {"first", "second"}) {
    const auto line = r.output.find(std::string("\n") + row + " ");
    REQUIRE(line != std::string::npos);
    std::istringstream in(r.output.substr(line + 1 + std::string(row).size()));
    double t0 = -1.0, m0 = -1.0, t1 = -1.0, m1 = -1.0;
    in >> t0 >> m0 >> t1 >> m1;
    CHECK(t0 == 0.0);
    CHECK(m0 == 0.0);
    CHECK(t1 == Approx(0.2));
    CHECK(m1 == Approx((1.0 - last) / (1.0 - 1.0 / layers)).margin(5e-4));
  }
  // refusals: a label count that does not match, a time outside the run
  r = run_command(tool("plot_layers.py") + " " + quoted(h5) + " --time 0 --label a --label b -o " +
                  quoted(dir.file("bad.png")));
  CHECK(r.exit_code == 2);
  r = run_command(tool("plot_layers.py") + " " + quoted(h5) + " --time 9 -o " + quoted(dir.file("bad.png")));
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("outside the run") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.file("bad.png")));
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

// ---- tools/pressure_signal.py: RMS, dominant frequency, dissipation rate ----

namespace {

// A dpm-like file of made-up series with known properties
// (tests/tools/write_signal.py documents the options).
std::string signal_file(const ScratchDir& dir, const std::string& name, const std::string& options) {
  const std::string h5 = dir.file(name + ".h5");
  auto r = run_command(std::string(DPM_PYTHON) + " " + quoted(source_file("tests/tools/write_signal.py")) + " " +
                       quoted(h5) + " " + options);
  INFO("write_signal.py " << options << ": " << r.output);
  REQUIRE(r.exit_code == 0);
  return h5;
}

CommandResult pressure_signal(const std::string& h5, const std::string& options) {
  return run_command(tool("pressure_signal.py") + " " + quoted(h5) + " " + options);
}

}  // namespace

TEST_CASE("pressure_signal.py finds the RMS, frequency and dissipation rate of known signals", "[tools][signal]") {
  ScratchDir dir("signal");

  SECTION("a sine of known amplitude and frequency about a mean, a linear dissipation") {
    // 10 s at 1 ms: 10001 rows; the default segment is a quarter of them,
    // 2500 rows = 2.5 s, so the resolution is 0.4 Hz and 3.3 Hz (33 whole
    // periods in the record) lies 0.1 Hz from the bin at 3.2 Hz
    const std::string h5 = signal_file(dir, "sine",
                                       "--duration 10 --interval 0.001 --mean 101325 --sine 120:3.3 "
                                       "--rate 0.25 --normal-fraction 0.7");
    const std::string png = dir.file("sine.png");
    auto r = pressure_signal(h5, "-o " + quoted(png));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    check_png(png);
    CHECK(number_after(r.output, "mean ") == Approx(101325.0).epsilon(1e-12));
    // the samples span whole periods plus the first one's phase again: an
    // RMS of A/sqrt(2) to 1/(2 x 10000) relative
    CHECK(number_after(r.output, "RMS of the fluctuation ") == Approx(120.0 / std::sqrt(2.0)).epsilon(1e-4));
    CHECK(r.output.find("7 Hann segments of 2500 rows (2.5 s)") != std::string::npos);
    const double resolution = number_after(r.output, "frequency resolution ");
    CHECK(resolution == Approx(0.4).epsilon(1e-9));
    const double f = number_after(r.output, "dominant frequency ");
    CHECK(std::abs(f - 3.3) <= resolution / 2 + 1e-9);
    CHECK(f == Approx(3.2).epsilon(1e-9));
    CHECK(number_after(r.output, "mean collisional dissipation rate ") == Approx(0.25).epsilon(1e-12));
    CHECK(number_after(r.output, "(normal ") == Approx(0.175).epsilon(1e-12));
    CHECK(number_after(r.output, "tangential ") == Approx(0.075).epsilon(1e-12));

    // a longer segment: 4 s, a resolution of 0.25 Hz, 3.3 Hz nearest to 3.25 Hz
    r = pressure_signal(h5, "--segment 4 --no-plot");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(number_after(r.output, "frequency resolution ") == Approx(0.25).epsilon(1e-9));
    CHECK(number_after(r.output, "dominant frequency ") == Approx(3.25).epsilon(1e-9));
    CHECK(r.output.find("wrote") == std::string::npos);

    // --json: one JSON object with the same numbers
    const std::string json = dir.file("sine.json");
    r = run_command(tool("pressure_signal.py") + " " + quoted(h5) + " --json --no-plot > " + quoted(json));
    REQUIRE(r.exit_code == 0);
    std::ifstream in(json);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    INFO(text);
    CHECK(text.front() == '{');
    CHECK(text.find('\n') == text.size() - 1);
    CHECK(text[text.size() - 2] == '}');
    CHECK(number_after(text, "\"rms_pa\": ") == Approx(120.0 / std::sqrt(2.0)).epsilon(1e-4));
    CHECK(number_after(text, "\"dominant_frequency_hz\": ") == Approx(3.2).epsilon(1e-9));
    CHECK(number_after(text, "\"frequency_resolution_hz\": ") == Approx(0.4).epsilon(1e-9));
    CHECK(number_after(text, "\"dissipation_rate_w\": ") == Approx(0.25).epsilon(1e-12));
    CHECK(number_after(text, "\"dissipation_rate_tangential_w\": ") == Approx(0.075).epsilon(1e-12));
    CHECK(text.find("\"spectrum_png\": null") != std::string::npos);
    r = run_command(std::string(DPM_PYTHON) + " -m json.tool " + quoted(json));
    INFO(r.output);
    CHECK(r.exit_code == 0);
  }

  SECTION("of two sines the stronger one is the dominant frequency") {
    for (const auto& [sines, expect] : {std::pair<std::string, double>{"--sine 100:3.3 --sine 60:7.7", 3.2},
                                        std::pair<std::string, double>{"--sine 60:3.3 --sine 100:7.7", 7.6}}) {
      const std::string h5 = signal_file(dir, "two", "--duration 10 --interval 0.001 " + sines);
      auto r = pressure_signal(h5, "--no-plot");
      INFO(sines << ": " << r.output);
      REQUIRE(r.exit_code == 0);
      CHECK(number_after(r.output, "dominant frequency ") == Approx(expect).epsilon(1e-9));
      CHECK(number_after(r.output, "RMS of the fluctuation ") ==
            Approx(std::sqrt((100.0 * 100.0 + 60.0 * 60.0) / 2.0)).epsilon(1e-4));
      // a ledger without dissipation: 0 W
      CHECK(number_after(r.output, "mean collisional dissipation rate ") == 0.0);
    }
  }

  SECTION("--skip removes a start-up transient from every number") {
    // for t < 2 s: +800 Pa and a 1 Hz swing of 1500 Pa, dissipation at 2 W;
    // after it a 3.3 Hz sine of 100 Pa and 0.25 W
    const std::string h5 = signal_file(dir, "startup",
                                       "--duration 12 --interval 0.001 --mean 2.0e4 --sine 100:3.3 "
                                       "--transient 2:800:1500:1 --rate 0.25 --rate-before 2");
    auto r = pressure_signal(h5, "--skip 2 --no-plot");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("10001 rows with t >= 2 s (t = 2 s to 12 s)") != std::string::npos);
    // the sine's whole periods average out; the extra sample at the end
    // shifts the mean by at most A / 10001
    CHECK(number_after(r.output, "mean ") == Approx(2.0e4).margin(100.0 / 10000));
    CHECK(number_after(r.output, "RMS of the fluctuation ") == Approx(100.0 / std::sqrt(2.0)).epsilon(1e-4));
    CHECK(number_after(r.output, "dominant frequency ") == Approx(3.2).epsilon(1e-9));
    CHECK(number_after(r.output, "mean collisional dissipation rate ") == Approx(0.25).epsilon(1e-12));
    CHECK(r.output.find("split not recorded") != std::string::npos);

    // without the skip the start-up dominates: its 1 Hz, its swing, its dissipation
    r = pressure_signal(h5, "--no-plot");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(number_after(r.output, "RMS of the fluctuation ") > 300.0);
    CHECK(number_after(r.output, "dominant frequency ") == Approx(1.0).epsilon(1e-9));
    CHECK(number_after(r.output, "mean collisional dissipation rate ") ==
          Approx((2.0 * 2.0 + 0.25 * 10.0) / 12.0).epsilon(1e-9));
  }

  SECTION("the row at a run's last step is left out of the spectrum only") {
    // 1 s of rows plus one 0.4 ms after the last; 30 Hz, resolution 4 Hz
    const std::string h5 =
        signal_file(dir, "last", "--duration 1 --interval 0.001 --sine 10:30 --rate 1 --final-row 0.0004");
    auto r = pressure_signal(h5, "--no-plot");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("1002 rows with t >= 0 s") != std::string::npos);
    CHECK(r.output.find("Welch spectrum of 1001 rows (the last row, at the run's last step, left out)") !=
          std::string::npos);
    CHECK(number_after(r.output, "frequency resolution ") == Approx(4.0).epsilon(1e-9));
    CHECK(number_after(r.output, "dominant frequency ") == Approx(32.0).epsilon(1e-9));
    CHECK(number_after(r.output, "mean collisional dissipation rate ") == Approx(1.0).epsilon(1e-12));
  }

  SECTION("bad input: exit 2 with a message, no PNG") {
    const std::string png = dir.file("bad.png");
    const std::string h5 = signal_file(dir, "ok", "--duration 1 --interval 0.001 --sine 1:5");
    const std::vector<std::pair<std::string, std::string>> cases = {
        {quoted(h5) + " --probe nope", "no series column p_nope; its pressure probes are: mid"},
        {quoted(h5) + " --skip 5", "--skip 5 s leaves no row: the run's series ends at t = 1 s"},
        {quoted(h5) + " --skip 0.95", "too few rows for a spectrum: 51 rows with t >= 0.95 s"},
        {quoted(signal_file(dir, "short", "--duration 0.05 --interval 0.001 --sine 1:5")),
         "too few rows for a spectrum: 51 rows with t >= 0 s"},
        {quoted(signal_file(dir, "uneven", "--duration 1 --interval 0.001 --sine 1:5 --jitter")),
         "the series rows are not uniformly spaced"},
        {quoted(h5) + " --segment 2", "--segment 2 s is longer than the analysed signal"},
        {quoted(h5) + " --segment 0.01", "--segment 0.01 s holds 10 rows of 0.001 s: a segment needs at least 16"},
        {quoted(h5) + " --segment 0", "--segment must be a time of more than 0 s"},
        {quoted(dir.file("none.h5")), "no such file"},
        {quoted(dir.write("text.h5", "not HDF5\n")), "not a dpm output file"},
    };
    for (const auto& [args, message] : cases) {
      auto r = run_command(tool("pressure_signal.py") + " " + args + " -o " + quoted(png));
      INFO(args << ": " << r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(message) != std::string::npos);
      CHECK(r.output.find("Traceback") == std::string::npos);
    }
    CHECK_FALSE(std::filesystem::exists(png));
  }
}

TEST_CASE("pressure_signal.py on a short coupled run agrees with plot_pressure.py and the ledger", "[tools][signal]") {
  ScratchDir dir("signalrun");
  // a series row every step (1e-4 s): 201 rows in 0.02 s; hard spheres, so
  // that the ledger splits the dissipation into normal and tangential parts
  const std::string h5 =
      run_scene(dir, "sig", coupled_tools_scene("sig", "hard-sphere"), "--set time.series_interval=1.0e-4");
  const long nt = read_count(h5, "series/count");
  const auto t = read_doubles(h5, "series/time");
  const auto d = read_doubles(h5, "series/dissipated");
  const auto dn = read_doubles(h5, "series/dissipated_normal");
  REQUIRE(nt == 201);
  for (const double skip : {0.0, 0.005}) {
    std::ostringstream opt;
    opt << " --skip " << skip;
    const std::string png = dir.file("psd" + std::to_string(skip) + ".png");
    auto r = pressure_signal(h5, opt.str() + " -o " + quoted(png));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    check_png(png);
    auto p = run_command(tool("plot_pressure.py") + " " + quoted(h5) + opt.str() + " -o " + quoted(dir.file("p.png")));
    INFO(p.output);
    REQUIRE(p.exit_code == 0);
    const double rms = number_after(r.output, "RMS of the fluctuation ");
    CHECK(rms > 0.0);
    CHECK(rms == Approx(number_after(p.output, "RMS of the fluctuation ")).epsilon(1e-9));
    CHECK(number_after(r.output, "mean ") == Approx(number_after(p.output, "mean ")).epsilon(1e-9));
    // the rows after the skip, the segments of a quarter of them, the resolution
    long first = 0;
    while (t[first] < skip - 1e-12) ++first;
    const long rows = nt - first;
    CHECK(r.output.find(std::to_string(rows) + " rows with t >= ") != std::string::npos);
    const long nperseg = rows / 4;
    CHECK(r.output.find("Hann segments of " + std::to_string(nperseg) + " rows") != std::string::npos);
    CHECK(number_after(r.output, "frequency resolution ") == Approx(1.0 / (nperseg * 1.0e-4)).epsilon(1e-6));
    const double f = number_after(r.output, "dominant frequency ");
    CHECK(f > 0.0);
    CHECK(f <= 0.5 / 1.0e-4 + 1e-6);
    const double bins = f * nperseg * 1.0e-4;  // a bin of the spectrum: a multiple of the resolution
    CHECK(std::abs(bins - std::round(bins)) < 1e-4);
    // the dissipation rate from the ledger over the same rows
    const double span = t[nt - 1] - t[first];
    const double rate = (d[nt - 1] - d[first]) / span;
    CHECK(rate > 0.0);
    CHECK(number_after(r.output, "mean collisional dissipation rate ") == Approx(rate).epsilon(1e-9));
    CHECK(number_after(r.output, "(normal ") == Approx((dn[nt - 1] - dn[first]) / span).epsilon(1e-9));
  }
}

// ---- a file of varying particle counts (docs/output.md, "Particle counts") ----

namespace {

// particles (id, y) at x = 0.05 in a 2-D box
dpm::HostParticles column(const std::vector<std::pair<int, double>>& parts) {
  dpm::HostParticles p;
  p.dimension = 2;
  for (const auto& [id, y] : parts) {
    p.position.push_back(0.05);
    p.position.push_back(y);
    p.velocity.push_back(0.0);
    p.velocity.push_back(0.0);
    p.angular_velocity.push_back(0.0);
    p.radius.push_back(4e-4);
    p.mass.push_back(1e-6);
    p.species.push_back(0);
    p.id.push_back(id);
  }
  return p;
}

// The persistence of brute force: the particles of `now` that are in
// `first` too, ranked by (height, id) at t = 0 and now, cut into `layers`
// equal layers by rank; the fraction whose two layers agree.
double shared_persistence(const std::vector<std::pair<int, double>>& first,
                          const std::vector<std::pair<int, double>>& now, int layers) {
  std::map<int, double> y0(first.begin(), first.end());
  std::vector<std::pair<double, int>> a, b;
  for (const auto& [id, y] : now)
    if (y0.count(id)) {
      a.push_back({y0[id], id});
      b.push_back({y, id});
    }
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const size_t n = a.size();
  std::map<int, size_t> layer0, layer1;
  for (size_t r = 0; r < n; ++r) {
    layer0[a[r].second] = r * layers / n;
    layer1[b[r].second] = r * layers / n;
  }
  size_t same = 0;
  for (const auto& [id, l] : layer1) same += layer0.at(id) == l;
  return static_cast<double>(same) / n;
}

}  // namespace

TEST_CASE("tools read a snapshot's own particles in a file of varying particle counts", "[tools]") {
  ScratchDir dir("varying");
  dpm::Scene s;
  s.name = "varying";
  s.dimension = 2;
  s.domain.width = 0.1;
  s.domain.height = 0.1;
  s.duration = 1.0;
  s.time.output_interval = 0.1;
  s.time.series_interval = 0.1;
  s.particles.species.resize(1);
  s.particles.species[0].name = "glass";
  s.particles.species[0].density = 2500.0;
  // snapshot 0: 40 particles stacked by id; 1: the top 10 removed; 2: the
  // 30 left upside down, under 10 fed in (ids 100-109, written first); 3: 2
  // of the first ones and the 10 new; 4: none
  std::vector<std::vector<std::pair<int, double>>> snaps(5);
  for (int i = 0; i < 40; ++i) snaps[0].push_back({i, 0.001 * (i + 1)});
  for (int i = 0; i < 30; ++i) snaps[1].push_back({i, 0.001 * (i + 1)});
  for (int i = 0; i < 10; ++i) snaps[2].push_back({100 + i, 0.05 + 0.001 * i});
  for (int i = 0; i < 30; ++i) snaps[2].push_back({i, 0.001 * (30 - i)});
  snaps[3] = {{0, 0.01}, {1, 0.02}};
  for (int i = 0; i < 10; ++i) snaps[3].push_back({100 + i, 0.06 + 0.001 * i});
  const std::string h5 = [&] {
    dpm::OutputFile out(dir.file("out"), s, dpm::RunInfo{}, 40, {"time"});
    for (size_t k = 0; k < snaps.size(); ++k) out.write_snapshot(0.1 * k, static_cast<long>(k), column(snaps[k]));
    return out.path();
  }();

  // the helper of tools/dpm_output.py: the counts, and only that many rows
  const std::string probe = dir.write("probe.py",
                                      "import sys\nsys.path.insert(0, sys.argv[1])\nimport h5py\n"
                                      "from dpm_output import particle_count, snapshot_particles\n"
                                      "with h5py.File(sys.argv[2], 'r') as f:\n"
                                      "    for k in range(5):\n"
                                      "        p = snapshot_particles(f, k, 'position')\n"
                                      "        i = snapshot_particles(f, k, 'id')\n"
                                      "        print(k, particle_count(f, k), p.shape[0], p.shape[1], len(i), "
                                      "int(i.min()) if len(i) else -9, bool((p == p).all()))\n");
  auto probe_rows = [&](const std::string& file) {
    auto r = run_command(std::string(DPM_PYTHON) + " " + quoted(probe) + " " + quoted(source_file("tools")) + " " +
                         quoted(file));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return r.output;
  };
  // snapshot k: count, rows, columns, ids, smallest id, every value finite
  CHECK(probe_rows(h5) ==
        "0 40 40 2 40 0 True\n1 30 30 2 30 0 True\n2 40 40 2 40 0 True\n3 12 12 2 12 0 True\n"
        "4 0 0 2 0 -9 True\n");
  // a file written before /snapshots/particle_count: the whole extent (here
  // with the fill rows, -1 and NaN, of this file)
  const std::string older = dir.file("older.h5");
  std::filesystem::copy_file(h5, older);
  {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    hid_t f = H5Fopen(older.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    CHECK(H5Ldelete(f, "snapshots/particle_count", H5P_DEFAULT) >= 0);
    H5Fclose(f);
  }
  CHECK(probe_rows(older) ==
        "0 40 40 2 40 0 True\n1 40 40 2 40 -1 False\n2 40 40 2 40 0 True\n3 40 40 2 40 -1 False\n"
        "4 40 40 2 40 -1 False\n");

  // layer_mixing.py over the particles shared with snapshot 0
  const int layers = 4;
  auto r =
      run_command(tool("layer_mixing.py") + " " + quoted(h5) + " --layers 4 --json --time 0 --time 0.1 --time 0.2");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  size_t at = 0;
  const std::vector<long> shared = {40, 30, 30};
  for (int k = 0; k < 3; ++k) {
    INFO("snapshot " << k);
    at = r.output.find("\"persistence\": ", at);
    REQUIRE(at != std::string::npos);
    at += 15;
    const double p = std::stod(r.output.substr(at));
    CHECK(p == Approx(shared_persistence(snaps[0], snaps[k], layers)).epsilon(1e-15));
    CHECK(number_after(r.output.substr(at), "\"particles\": ") == shared[k]);
  }
  // removing the top 10 leaves the layers of the 30 others intact; turning
  // them upside down mixes them (1 - P)/(1 - 1/4) = 1 + 1/3
  CHECK(shared_persistence(snaps[0], snaps[1], layers) == 1.0);
  CHECK(shared_persistence(snaps[0], snaps[2], layers) == 0.0);
  CHECK(r.output.find("\"persistence\": 1.0, \"mixing\": 0.0, \"particles\": 30") != std::string::npos);
  // snapshot 3 shares 2 particles with snapshot 0: too few for 4 layers
  r = run_command(tool("layer_mixing.py") + " " + quoted(h5) + " --layers 4");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("snapshot 3 shares 2 particles with snapshot 0, too few for 4 layers") != std::string::npos);
  // the older file's fill rows (id -1) are not particles: refused
  r = run_command(tool("layer_mixing.py") + " " + quoted(older) + " --layers 4 --time 0.1");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("invalid or repeated particle ids") != std::string::npos);

  // plot_snapshot.py draws the snapshot's own particles in every mode, the
  // empty one too
  for (const char* mode : {"layer", "species", "speed"})
    for (const auto& [time, n] : std::vector<std::pair<std::string, int>>{{"0.2", 40}, {"0.3", 12}, {"0.4", 0}}) {
      const std::string png = dir.file(std::string("snap_") + mode + time + ".png");
      r = run_command(tool("plot_snapshot.py") + " " + quoted(h5) + " --time " + time + " --color-by " + mode + " -o " +
                      quoted(png));
      INFO(mode << " at " << time << ": " << r.output);
      CHECK(r.exit_code == 0);
      CHECK(r.output.find("(t = " + time + " s), " + std::to_string(n) + " particles") != std::string::npos);
      CHECK(std::filesystem::exists(png));
    }
  // plot_layers.py: the mixing index of layer_mixing.py
  const std::string png = dir.file("layers.png");
  r = run_command(tool("plot_layers.py") + " " + quoted(h5) + " --time 0.1 --time 0.2 --layers 4 --label v -o " +
                  quoted(png));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_png(png);
  const auto line = r.output.find("\nv ");
  REQUIRE(line != std::string::npos);
  std::istringstream in(r.output.substr(line + 3));
  double t1 = -1.0, m1 = -1.0, t2 = -1.0, m2 = -1.0;
  in >> t1 >> m1 >> t2 >> m2;
  CHECK(t1 == Approx(0.1));
  CHECK(m1 == 0.0);
  CHECK(t2 == Approx(0.2));
  CHECK(m2 == Approx(4.0 / 3.0).margin(5e-4));
}

TEST_CASE("plot_riser.py reports the hold-up, the fluxes and the profiles of a riser run", "[tools][open]") {
  // cases/riser.toml cut to 0.1 m (5 rows of 20 mm cells) for 0.3 s, the
  // statistics on the gas grid from 0.1 s
  ScratchDir dir("riser_tool");
  auto run = run_dpm("run " + source_file("cases/riser.toml") +
                     " -q --set scene.duration=0.3 --set domain.height=0.1 --set 'gas.cells=[20, 5]'"
                     " --set time.output_interval=0.1 --set time.checkpoint_interval=0.0"
                     " --set particles.capacity=5000 --set statistics.0.start=0.1 --set statistics.0.interval=0.001"
                     " --threads 2 --out " +
                     dir.file("out"));
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string h5 = dir.file("out/riser.h5"), png = dir.file("riser.png");
  auto r = run_command(tool("plot_riser.py") + " " + quoted(h5) + " --heights 0.05 -o " + quoted(png));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_png(png);
  // the hold-up: the mean of the series rows from the statistics' first sample (0.1 s)
  const auto t = read_doubles(h5, "series/time"), n = read_doubles(h5, "series/particles"),
             removed = read_doubles(h5, "series/removed_mass"), fed = read_doubles(h5, "series/fed_mass");
  const long rows = read_count(h5, "series/count");
  double sum = 0.0;
  long count = 0, first = -1;
  for (long i = 0; i < rows; ++i)
    if (t[i] >= 0.1 - 1e-12) {
      sum += n[i];
      ++count;
      if (first < 0) first = i;
    }
  REQUIRE(count > 10);
  std::ostringstream hold;
  hold.precision(6);
  hold << "hold-up: " << sum / count << " particles";
  CHECK(r.output.find(hold.str()) != std::string::npos);
  // the fluxes: the masses through the boundaries over (t_first, t_end] per
  // second and per cross-section width x D_p (equal intervals: the mean of
  // the interval fluxes is the flux over the whole span)
  const double area = 0.08 * 500e-6, span = t[rows - 1] - t[first];
  auto printed = [&](const std::string& label) {
    const auto at = r.output.find(label);
    REQUIRE(at != std::string::npos);
    return std::stod(r.output.substr(at + label.size()));
  };
  CHECK(printed("outlet mass flux: ") == Approx((removed[rows - 1] - removed[first]) / span / area).epsilon(1e-4));
  CHECK(printed("; fed: ") == Approx((fed[rows - 1] - fed[first]) / span / area).epsilon(1e-4));
  CHECK(printed("; fed: ") == Approx(25.0).epsilon(0.02));  // G_s to within the rounding to whole particles
  CHECK(removed[rows - 1] > 0.0);
  // the radial profile at 0.05 m: row 2 of the statistics' solids fraction
  const auto solids = read_doubles(h5, "statistics/riser/solids_fraction");
  REQUIRE(solids.size() == 100);
  std::ostringstream row;
  for (int i = 0; i < 20; ++i) row << (i ? " " : "") << std::setprecision(4) << solids[2 * 20 + i];
  CHECK(r.output.find("solids fraction " + row.str() + ";") != std::string::npos);
  // a run without open boundaries is refused
  auto bad = run_command(tool("plot_riser.py") + " " + quoted(dir.file("out/riser.h5")) + " --stats nothing -o " +
                         quoted(dir.file("x.png")));
  CHECK(bad.exit_code == 2);
}

namespace {

// The numbers printed after `label` on its line.
std::vector<double> numbers_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  REQUIRE(at != std::string::npos);
  std::istringstream line(text.substr(at + label.size(), text.find('\n', at) - at - label.size()));
  std::vector<double> v;
  std::string word;
  while (line >> word) v.push_back(word == "nan" ? NAN : std::stod(word));
  return v;
}

bool near(double a, double b, double rel) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::fabs(a - b) <= rel * std::max(std::fabs(b), 1e-3);
}

}  // namespace

TEST_CASE("plot_segregation.py reports the slices, the frame PDF and the index of a mixture's run",
          "[tools][segregation]") {
  // cases/segregation_binary.toml for 0.03 s: its statistics, every 0.01 s
  // from t = 0, sample the snapshot times
  ScratchDir dir("segregation_tool");
  auto run = run_dpm("run " + source_file("cases/segregation_binary.toml") +
                     " -q --set scene.duration=0.03 --set time.output_interval=0.01"
                     " --threads 2 --out " +
                     dir.file("out"));
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string h5 = dir.file("out/segregation_binary.h5"), png = dir.file("seg.png");
  auto r = run_command(tool("plot_segregation.py") + " " + quoted(h5) + " -o " + quoted(png));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_png(png);
  // brute force from the snapshots: the slices' masses per species, summed
  // over the snapshots (the statistics' samples), and the last one alone
  const long snaps = read_count(h5, "snapshots/count");
  REQUIRE(snaps == 4);
  const auto pos = read_doubles(h5, "particles/position"), rad = read_doubles(h5, "particles/radius");
  const auto spc = read_doubles(h5, "particles/species"), dens = read_doubles(h5, "species/density");
  const long N = static_cast<long>(rad.size() / read_doubles(h5, "snapshots/time").size());
  const int ny = 10;
  std::vector<double> all(2 * ny, 0.0), last(2 * ny, 0.0), f1(ny, 0.0), f2(ny, 0.0);
  std::vector<long> framed(ny, 0);
  std::vector<long> hist(20, 0);
  double frame_sum = 0.0;
  for (long k = 0; k < snaps; ++k) {
    double in = 0.0, big = 0.0;
    std::vector<double> slice(2 * ny, 0.0);
    for (long i = 0; i < N; ++i) {
      const long a = k * N + i;
      const double y = pos[2 * a + 1], r0 = rad[a];
      const int s = static_cast<int>(spc[a]);
      const double m = dens[s] * 4.0 / 3.0 * 3.14159265358979323846 * r0 * r0 * r0;
      const int j = std::min(ny - 1, static_cast<int>(y / 0.025));
      all[s * ny + j] += m;
      slice[s * ny + j] += m;
      if (k == snaps - 1) last[s * ny + j] += m;
      if (y >= 0.0625 && y < 0.0875) {
        in += m;
        big += s == 0 ? m : 0.0;
      }
    }
    for (int j = 0; j < ny; ++j) {
      const double t = slice[j] + slice[ny + j];
      if (!(t > 0.0)) continue;
      ++framed[j];
      f1[j] += slice[j] / t;
      f2[j] += (slice[j] / t) * (slice[j] / t);
    }
    REQUIRE(in > 0.0);
    ++hist[std::min(19, static_cast<int>(big / in * 20))];
    frame_sum += big / in;
  }
  for (int s = 0; s < 2; ++s) {
    const std::string name = s == 0 ? "big" : "small";
    const auto got = numbers_after(r.output, "    mass fraction " + name + ": ");  // the time average
    const auto one = numbers_after(r.output.substr(r.output.find("single frame")), "    mass fraction " + name + ": ");
    REQUIRE(got.size() == static_cast<size_t>(ny));
    REQUIRE(one.size() == static_cast<size_t>(ny));
    long bad = 0;
    for (int j = 0; j < ny; ++j) {
      const double t = all[j] + all[ny + j], l = last[j] + last[ny + j];
      bad += !near(got[j], t > 0 ? all[s * ny + j] / t : NAN, 1e-3);
      bad += !near(one[j], l > 0 ? last[s * ny + j] / l : NAN, 1e-3);
    }
    INFO(name);
    CHECK(bad == 0);
  }
  // the spread over the frames per slice ("spread", cells = [1, 10]): the
  // mean and standard deviation of each frame's fraction
  {
    const auto mean = numbers_after(r.output, "    mean mass fraction: "),
               sd = numbers_after(r.output, "    standard deviation: ");
    REQUIRE(mean.size() == static_cast<size_t>(ny));
    REQUIRE(sd.size() == static_cast<size_t>(ny));
    long bad = 0;
    for (int j = 0; j < ny; ++j) {
      const double m = framed[j] > 0 ? f1[j] / framed[j] : NAN;
      const double v = framed[j] > 0 ? std::sqrt(std::max(0.0, f2[j] / framed[j] - m * m)) : NAN;
      bad += !near(mean[j], m, 1e-3) + !(std::isnan(v) ? std::isnan(sd[j]) : std::fabs(sd[j] - v) <= 1e-3 * m + 1e-6);
    }
    CHECK(bad == 0);
  }
  // the PDF of the big particles' mass fraction around 0.075 m: the
  // histogram over the samples and the bins' width 0.05
  const auto pdf = numbers_after(r.output, "probability density over [0, 1]: ");
  REQUIRE(pdf.size() == 20);
  for (int b = 0; b < 20; ++b) CHECK(pdf[b] == Approx(hist[b] / (snaps * 0.05)).epsilon(1e-3));
  CHECK(number_after(r.output, "0 empty): mean ") == Approx(frame_sum / snaps).epsilon(1e-3));
  // the index: the statistic's mean and the series' last row
  CHECK(number_after(r.output, "(big against small): mean ") ==
        Approx(read_doubles(h5, "statistics/segregation/mean_index")[0]).epsilon(1e-3));
  const long rows = read_count(h5, "series/count");
  CHECK(number_after(r.output, "; last row ") ==
        Approx(read_doubles(h5, "series/s_segregation")[rows - 1]).epsilon(1e-3));
  // a run of two species without slices needs --slice; one of one species is refused
  auto two = run_dpm("run " + dir.write("two.toml", kScene2d) + " -q --out " + dir.file("two"));
  REQUIRE(two.exit_code == 0);
  auto no_slices = run_command(tool("plot_segregation.py") + " " + quoted(dir.file("two/tools_2d.h5")) + " -o " +
                               quoted(dir.file("x.png")));
  INFO(no_slices.output);
  CHECK(no_slices.exit_code == 2);
  CHECK(no_slices.output.find("give --slice") != std::string::npos);
  auto sliced = run_command(tool("plot_segregation.py") + " " + quoted(dir.file("two/tools_2d.h5")) +
                            " --slice 0.02 -o " + quoted(dir.file("x.png")));
  CHECK(sliced.exit_code == 0);
  CHECK(numbers_after(sliced.output, "slice centres (m): ").size() == 6);  // 0.12 m in slices of 0.02 m
  const std::string single =
      "[scene]\nname = \"one\"\ndimension = 2\nduration = 0.001\n[domain]\nwidth = 0.06\nheight = 0.12\n"
      "[time]\ndt = 1.0e-4\noutput_interval = 0.001\n[particles]\nmodel = \"hard-sphere\"\n"
      "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 3.0e-3\ncount = 10\n"
      "placement = { kind = \"random\", region = [0.0, 0.06, 0.0, 0.06] }\n";
  auto one = run_dpm("run " + dir.write("one.toml", single) + " -q --out " + dir.file("one"));
  REQUIRE(one.exit_code == 0);
  auto bad = run_command(tool("plot_segregation.py") + " " + quoted(dir.file("one/one.h5")) + " -o " +
                         quoted(dir.file("x.png")));
  INFO(bad.output);
  CHECK(bad.exit_code == 2);
  CHECK(bad.output.find("holds one species (glass)") != std::string::npos);
}

TEST_CASE("plot_pept.py makes the maps of a tracer on a circle, and of a run's tracer as the run does",
          "[tools][tracking]") {
  ScratchDir dir("pept_tool");
  // a tracer on a circle of 30 mm at 0.31 m/s, one revolution in 20,000
  // samples, beside the maps of the continuous circle as the ensemble
  // (tests/tools/write_tracer.py): the sampled maps approach them to O(1/M)
  const std::string circle = dir.file("circle.h5");
  auto w = run_command(std::string(DPM_PYTHON) + " " + quoted(source_file("tests/tools/write_tracer.py")) + " " +
                       quoted(circle) + " --radius 0.03 --centre 0.05 0.05 --speed 0.31 --samples 20000 --spare 5");
  INFO(w.output);
  REQUIRE(w.exit_code == 0);
  auto r = run_command(tool("plot_pept.py") + " " + quoted(circle) + " --tracer 3 -o " + quoted(dir.file("c.png")));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  check_png(dir.file("c.png"));
  CHECK(number_after(r.output, "tracer 3: ") == 20000);
  CHECK(number_after(r.output, "against the ensemble: occupancy distance ") < 1e-3);
  CHECK(number_after(r.output, "velocity rms difference ") < 1e-3 * 0.31);
  CHECK(number_after(r.output, ", speed mean ") == Approx(0.31).epsilon(1e-9));
  // the circle's columns: down on the left, up on the right, symmetric
  const auto cols = numbers_after(r.output.substr(r.output.find("tracer 3:")), "vertical velocity by column (m/s): ");
  REQUIRE(cols.size() == 4);
  CHECK(cols[0] < 0);
  CHECK(cols[3] > 0);
  CHECK(cols[0] == Approx(-cols[3]).epsilon(1e-6));

  // a run's tracer: the pour of two species with particle 7 as a tracer
  // every 0.5 ms and a tracking entry of that one particle at the same
  // times: the tool's maps of the trajectory are the run's to round-off
  const std::string extra =
      "\n[[statistics]]\nname = \"one\"\nkind = \"tracking\"\ncells = [3, 4]\ninterval = 5.0e-4\nids = [7]\n"
      "bins = 10\nspeed_max = 0.5\n[[statistics]]\nname = \"all\"\nkind = \"tracking\"\ncells = [3, 4]\n"
      "[tracers]\nids = [7, 11]\ninterval = 5.0e-4\n";
  const std::string h5 = run_scene(dir, "tools_2d", std::string(kScene2d) + extra);
  auto t =
      run_command(tool("plot_pept.py") + " " + quoted(h5) + " --stats one --tracer 7 -o " + quoted(dir.file("t.png")));
  INFO(t.output);
  REQUIRE(t.exit_code == 0);
  CHECK(number_after(t.output, "tools_2d: ") == 101);  // 0.05 s at 0.5 ms, from t = 0
  CHECK(number_after(t.output, "tracer 7: ") == 101);
  CHECK(number_after(t.output, "against the ensemble: occupancy distance ") < 1e-12);
  CHECK(number_after(t.output, "velocity rms difference ") < 1e-12);
  CHECK(number_after(t.output, ", speed mean ") ==
        Approx(read_doubles(h5, "statistics/one/speed_mean")[0]).epsilon(1e-5));  // (printed to 6 digits)
  // two runs side by side (the second labelled by its file stem), the default entry (the first)
  auto two =
      run_command(tool("plot_pept.py") + " " + quoted(h5) + " " + quoted(h5) + " -o " + quoted(dir.file("two.png")));
  INFO(two.output);
  CHECK(two.exit_code == 0);
  check_png(dir.file("two.png"));
  // refusals: an unknown entry or tracer, a run without a tracking entry
  for (const auto& [args, needle] :
       std::vector<std::pair<std::string, std::string>>{{quoted(h5) + " --stats nope", "nope"},
                                                        {quoted(h5) + " --tracer 12", "12"},
                                                        {quoted(circle) + " --stats pept --tracer 4", "4"}}) {
    auto b = run_command(tool("plot_pept.py") + " " + args + " -o " + quoted(dir.file("x.png")));
    INFO(args << ": " << b.output);
    CHECK(b.exit_code == 2);
    CHECK(b.output.find(needle) != std::string::npos);
  }
  auto plain = run_dpm("run " + dir.write("plain.toml", kScene2d) + " -q --out " + dir.file("plain"));
  REQUIRE(plain.exit_code == 0);
  auto none = run_command(tool("plot_pept.py") + " " + quoted(dir.file("plain/tools_2d.h5")) + " -o " +
                          quoted(dir.file("x.png")));
  INFO(none.output);
  CHECK(none.exit_code == 2);
  CHECK(none.output.find("tracking") != std::string::npos);
}
