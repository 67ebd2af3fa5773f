// The [gas] table of a scene (docs/scenes.md) and single-phase gas runs
// through the dpm CLI: invalid boundary specifications give exit code 2
// with a message naming the key and line; a scene with gas and no particles
// runs and writes the gas fields with their grid to the HDF5 and XDMF files,
// with the global mass balance closed to the solver tolerance and the same
// bits on 1 and 2 threads and the Serial backend; a dry scene has no gas in
// its output; tools/plot_fields.py draws the fields.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"
#include "tests/support/determinism.hpp"
#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm::test;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// 1-based line of the first occurrence of `needle` in `text`
int line_of(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
  return line;
}

// a gas-only scene: 20 x 30 cells of 5 mm over 0.1 x 0.15 m; `gas` is the
// rest of the [gas] table after `cells`
std::string gas_scene(const std::string& gas, const std::string& name = "gas_scene", double duration = 0.02) {
  std::ostringstream o;
  o << "[scene]\nname = \"" << name << "\"\ndimension = 2\nduration = " << duration << "\n\n"
    << "[domain]\nwidth = 0.1\nheight = 0.15\n\n"
    << "[time]\ndt = 1.0e-4\noutput_interval = 0.005\n\n"
    << "[gas]\nenabled = true\ncells = [20, 30]\n"
    << gas;
  return o.str();
}

const char* kJet = R"(boundaries = [
  { side = "bottom", kind = "influx", x = [0.0, 0.04], velocity = 0.3 },
  { side = "bottom", kind = "influx", x = [0.04, 0.055], velocity = 2.5, from = 0.005, until = 0.015, inactive_velocity = 0.3 },
  { side = "bottom", kind = "influx", x = [0.055, 0.1], velocity = 0.3 },
  { side = "top", kind = "pressure" },
]
)";

struct Bad {
  const char* what;
  std::string gas;     // [gas] body after cells
  const char* key;     // the key the message must name
  const char* needle;  // the text on the line the message must give ("" : no line check)
  const char* detail;  // a further part of the message
};

}  // namespace

TEST_CASE("invalid gas boundary specifications give exit code 2 naming the key", "[gas][scenes]") {
  const std::vector<Bad> cases = {
      {"overlapping segments",
       "boundaries = [\n  { side = \"bottom\", kind = \"influx\", x = [0.0, 0.06], velocity = 0.3 },\n"
       "  { side = \"bottom\", kind = \"influx\", x = [0.05, 0.1], velocity = 2.5 },\n"
       "  { side = \"top\", kind = \"pressure\" },\n]\n",
       "gas.boundaries[1].x", "x = [0.05, 0.1]", "overlaps gas.boundaries[0] (bottom, x = [0, 0.06] m)"},
      {"a whole-side segment over another",
       "boundaries = [\n  { side = \"left\", kind = \"free-slip\", y = [0.0, 0.05] },\n"
       "  { side = \"left\", kind = \"no-slip\" },\n]\n",
       "gas.boundaries[1].side", "kind = \"no-slip\"", "without y the segment is the whole side"},
      {"influx without any outlet",
       "boundaries = [\n  { side = \"bottom\", kind = \"influx\", velocity = 0.3 },\n"
       "  { side = \"top\", kind = \"no-slip\" },\n]\n",
       "gas.boundaries[0]", "kind = \"influx\"", "influx into a closed box"},
      {"a segment outside the side",
       "boundaries = [\n  { side = \"bottom\", kind = \"influx\", x = [0.05, 0.12], velocity = 0.3 },\n"
       "  { side = \"top\", kind = \"pressure\" },\n]\n",
       "gas.boundaries[0].x", "x = [0.05, 0.12]", "lies outside the bottom side, which runs from 0 to 0.1 m"},
      {"a segment with a negative end",
       "boundaries = [\n  { side = \"left\", kind = \"pressure\", y = [-0.01, 0.05] },\n]\n", "gas.boundaries[0].y",
       "y = [-0.01", "lies outside the left side"},
      {"a segment end between cell faces",
       "boundaries = [\n  { side = \"top\", kind = \"pressure\", x = [0.0, 0.0525] },\n]\n", "gas.boundaries[0].x",
       "x = [0.0, 0.0525]", "is not on a cell face: the gas cells are 0.005 m wide"},
      {"the wrong axis for the side",
       "boundaries = [\n  { side = \"bottom\", kind = \"no-slip\", y = [0.0, 0.05] },\n]\n", "gas.boundaries[0].y",
       "y = [0.0, 0.05]", "a bottom segment is given by its x range"},
      {"a reversed segment", "boundaries = [\n  { side = \"top\", kind = \"pressure\", x = [0.05, 0.0] },\n]\n",
       "gas.boundaries[0].x", "x = [0.05, 0.0]", "the lower end must be below the upper end"},
      {"an influx key on a wall", "boundaries = [\n  { side = \"left\", kind = \"no-slip\", velocity = 1.0 },\n]\n",
       "gas.boundaries[0].velocity", "velocity = 1.0", "applies only to segments of kind \"influx\""},
      {"an influx without velocity",
       "boundaries = [\n  { side = \"bottom\", kind = \"influx\" },\n  { side = \"top\", kind = \"pressure\" },\n]\n",
       "gas.boundaries[0].velocity", "kind = \"influx\" }", "is required"},
      {"until before from",
       "boundaries = [\n  { side = \"bottom\", kind = \"influx\", velocity = 1.0, from = 0.2, until = 0.1 },\n"
       "  { side = \"top\", kind = \"pressure\" },\n]\n",
       "gas.boundaries[0].until", "until = 0.1", "must be later than from"},
      {"an unknown kind", "boundaries = [\n  { side = \"top\", kind = \"open\" },\n]\n", "gas.boundaries[0].kind",
       "kind = \"open\"", "must be one of \"no-slip\", \"free-slip\", \"influx\", \"pressure\", \"outflow\""},
      {"an unknown side", "boundaries = [\n  { side = \"front\", kind = \"no-slip\" },\n]\n", "gas.boundaries[0].side",
       "side = \"front\"", "must be one of \"left\", \"right\", \"bottom\", \"top\""},
      {"an unknown key in a segment", "boundaries = [\n  { side = \"top\", kind = \"pressure\", pressur = 1e5 },\n]\n",
       "gas.boundaries[0].pressur", "pressur = 1e5", "unknown key"},
      {"a void fraction of 0",
       "boundaries = [\n  { side = \"bottom\", kind = \"influx\", velocity = 1.0, void_fraction = 0.0 },\n"
       "  { side = \"top\", kind = \"pressure\" },\n]\n",
       "gas.boundaries[0].void_fraction", "void_fraction = 0.0", "must lie in (0, 1]"},
      {"boundaries not an array of tables", "boundaries = \"walls\"\n", "gas.boundaries",
       "boundaries = ", "must be an array of tables"},
      {"cells of the wrong length", "", "", "", ""},  // replaced below
      {"an unknown convection scheme", "convection = \"quick\"\n", "gas.convection",
       "convection = ", "must be one of \"upwind\", \"van-leer\""},
      {"a tolerance out of range", "tolerance = 0.5\n", "gas.tolerance", "tolerance = ", "must lie in [1e-13, 0.01]"},
      {"an unknown key in [gas]", "viscosty = 1e-5\n", "gas.viscosty", "viscosty = ", "unknown key"},
  };
  ScratchDir dir("gas-bad");
  for (const Bad& b0 : cases) {
    std::string text = gas_scene(b0.gas);
    Bad b = b0;
    if (std::string(b.what) == "cells of the wrong length") {
      text = gas_scene("");
      text.replace(text.find("cells = [20, 30]"), 16, "cells = [20, 30, 4]");
      b.key = "gas.cells";
      b.needle = "cells = [20, 30, 4]";
      b.detail = "must have 2 entries, got 3";
    }
    const std::string file = dir.write("bad.toml", text);
    for (const std::string& cmd : {"check " + file, "run " + file + " -q --out " + dir.file("out")}) {
      auto r = run_dpm(cmd);
      INFO(b.what << " (" << cmd << ")\n" << text << "\n" << r.output);
      CHECK(r.exit_code == 2);
      CHECK(contains(r.output, "key '" + std::string(b.key) + "'"));
      CHECK(contains(r.output, b.detail));
      if (b.needle[0]) CHECK(contains(r.output, file + ":" + std::to_string(line_of(text, b.needle)) + ": "));
    }
  }
  CHECK_FALSE(fs::exists(dir.file("out/gas_scene.h5")));
}

TEST_CASE("gas scene rules: time step, particles, defaults", "[gas][scenes]") {
  ScratchDir dir("gas-rules");
  SECTION("a time step beyond the explicit viscous limit names time.dt") {
    std::string text = gas_scene("viscosity = 1.0\n");  // nu = 0.83 m^2/s: limit 7.5e-6 s on 5 mm cells
    auto r = run_dpm("check " + dir.write("visc.toml", text));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(contains(r.output, "key 'time.dt'"));
    CHECK(contains(r.output, "stability limit"));
    CHECK(contains(r.output, ":" + std::to_string(line_of(text, "dt = ")) + ": "));
  }
  SECTION("particles together with gas are a coupled scene") {
    std::string text = gas_scene(kJet) +
                       "\n[particles]\n[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2e-3\n"
                       "count = 10\nplacement = { kind = \"random\", region = [0.0, 0.1, 0.0, 0.05] }\n"
                       "[soft_sphere]\nnormal_stiffness = 1e3\n";
    auto r = run_dpm("check " + dir.write("both.toml", text));
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.output, "gas: 20 x 30 cells"));
    CHECK(contains(r.output, "coupling: two-way"));
    // the same scene with the gas switched off is a valid dry scene
    auto dry = run_dpm("check " + dir.file("both.toml") + " --set gas.enabled=false");
    INFO(dry.output);
    CHECK(dry.exit_code == 0);
    CHECK(!contains(dry.output, "gas:"));
    CHECK(!contains(dry.output, "coupling:"));
    // gas forces in a dry scene are an error naming the key
    auto drag = run_dpm("check " + dir.file("both.toml") + " --set gas.enabled=false --set effects.drag=true");
    INFO(drag.output);
    CHECK(drag.exit_code == 2);
    CHECK(contains(drag.output, "key 'effects.drag'"));
  }
  SECTION("neither particles nor gas") {
    auto r = run_dpm("check " + dir.write("empty.toml", gas_scene(kJet)) + " --set gas.enabled=false");
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(contains(r.output, "key 'particles': is required"));
  }
  SECTION("defaults") {
    const dpm::Scene s =
        dpm::parse_scene_text(gas_scene("boundaries = [ { side = \"top\", kind = \"pressure\" } ]\n"), "defaults.toml");
    CHECK(s.gas.enabled);
    CHECK(!s.has_particles());
    CHECK(s.gas.nx == 20);
    CHECK(s.gas.ny == 30);
    CHECK(s.gas.molar_mass == 28.8e-3);
    CHECK(s.gas.temperature == 293.0);
    CHECK(s.gas.pressure == 101325.0);
    CHECK(s.gas.viscosity == 1.8e-5);
    CHECK(s.gas.tolerance == 1e-8);
    CHECK(s.gas.max_iterations == 50);
    CHECK(s.gas.convection == dpm::GasConvection::Upwind);
    CHECK(s.gas.linear_solver == dpm::GasLinearSolver::Direct);
    REQUIRE(s.gas.boundaries.size() == 1);
    CHECK(s.gas.boundaries[0].lo == 0.0);
    CHECK(s.gas.boundaries[0].hi == 0.1);
    CHECK(s.gas.boundaries[0].pressure == 101325.0);
    // an influx segment's defaults and its time switch
    const dpm::Scene j = dpm::parse_scene_text(gas_scene(kJet), "jet.toml");
    const dpm::GasBoundarySpec& jet = j.gas.boundaries[1];
    CHECK(jet.void_fraction == 0.4);
    CHECK(jet.influx_velocity(0.0049, 1e-4) == 0.3);
    CHECK(jet.influx_velocity(0.005, 1e-4) == 2.5);
    CHECK(jet.influx_velocity(0.0149, 1e-4) == 2.5);
    CHECK(jet.influx_velocity(0.015, 1e-4) == 0.3);
    CHECK(j.gas.boundaries[0].until == std::numeric_limits<double>::infinity());
  }
}

TEST_CASE("a gas-only scene runs through the CLI and writes the gas fields", "[gas][run]") {
  ScratchDir dir("gas-run");
  const std::string text = gas_scene(kJet, "gas_run", 0.02);
  const std::string h5 = check_determinism(
      dir, text, "gas_run",
      {"gas/pressure", "gas/void_fraction", "gas/u", "gas/v", "gas/cell_velocity", "series/gas_mass"});
  // 0.02 s at 5 ms intervals: t = 0, 0.005, ..., 0.02
  CHECK(read_count(h5, "snapshots/count") == 5);
  const auto p = read_doubles(h5, "gas/pressure"), u = read_doubles(h5, "gas/u"), v = read_doubles(h5, "gas/v");
  const auto eps = read_doubles(h5, "gas/void_fraction"), flag = read_doubles(h5, "gas/flag");
  const size_t C = 6;  // capacity floor(0.02 / 0.005) + 2
  CHECK(p.size() == C * 30 * 20);
  CHECK(u.size() == C * 30 * 21);
  CHECK(v.size() == C * 31 * 20);
  CHECK(flag.size() == 32 * 22);
  CHECK(read_doubles(h5, "gas/x_faces").size() == 21);
  CHECK(read_doubles(h5, "gas/y_centres").size() == 30);
  // flags: corner, influx below, pressure above, no-slip sides
  CHECK(flag[0] == 7);
  CHECK(flag[5] == 4);
  CHECK(flag[31 * 22 + 5] == 5);
  CHECK(flag[10 * 22 + 0] == 3);
  // snapshot 2 (t = 0.01 s) has the jet on: the three jet faces at 2.5 / 0.4
  const size_t k = 2;
  for (int i = 8; i <= 10; ++i) CHECK(v[k * 31 * 20 + i] == Approx(6.25));
  CHECK(v[k * 31 * 20 + 7] == Approx(0.75));
  CHECK(eps[k * 600 + 300] == 1.0);
  // pressure near the reference, higher at the bottom
  CHECK(p[k * 600 + 10] > p[k * 600 + 29 * 20 + 10]);
  CHECK(std::fabs(p[k * 600 + 10] - 101325.0) < 100.0);
  // mass balance from the series: gas mass change = inflow - outflow, to the tolerance
  const long rows = read_count(h5, "series/count");
  const auto mass = read_doubles(h5, "series/gas_mass"), in = read_doubles(h5, "series/gas_inflow"),
             out = read_doubles(h5, "series/gas_outflow");
  const double imbalance = mass[rows - 1] - mass[0] - (in[rows - 1] - out[rows - 1]);
  CHECK(in[rows - 1] > 0.0);
  CHECK(std::fabs(imbalance) <= 200 * 1e-8 * mass[0]);  // 200 steps of at most tol x mass each
  // the XDMF holds the gas grid next to the (empty) particle set
  std::ifstream xf(dir.file("t1/gas_run.xdmf"));
  std::string xdmf((std::istreambuf_iterator<char>(xf)), std::istreambuf_iterator<char>());
  CHECK(contains(xdmf, "<Grid Name=\"gas_run\" GridType=\"Collection\" CollectionType=\"Temporal\">"));
  CHECK(contains(xdmf, "<Grid Name=\"gas\" GridType=\"Uniform\">"));
  CHECK(contains(xdmf, "TopologyType=\"2DCoRectMesh\" Dimensions=\"31 21\""));
  CHECK(contains(xdmf, "gas_run.h5:/gas/pressure"));
  CHECK(contains(xdmf, "Name=\"gas_velocity_y\""));
  CHECK(contains(xdmf, "<Grid Name=\"snapshot_4\" GridType=\"Collection\" CollectionType=\"Spatial\">"));
  CHECK(!contains(xdmf, "<Grid Name=\"snapshot_5\""));
  CHECK(xdmf.size() > 26);
  CHECK(xdmf.substr(xdmf.size() - 26) == "</Grid>\n</Domain>\n</Xdmf>\n");
  CHECK(!contains(xdmf, "Polyvertex"));  // no particles
  // the summary reports the gas
  auto r = run_dpm("run " + dir.file("gas_run.toml") + " --out " + dir.file("again"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(contains(r.output, "gas: 20 x 30 cells"));
  CHECK(contains(r.output, "cell-updates/s"));
}

TEST_CASE("a dry scene builds no gas solver and writes no gas fields", "[gas][run]") {
  ScratchDir dir("gas-dry");
  const std::string text = gas_scene(kJet, "dry_run", 0.002) +
                           "\n[particles]\n[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2e-3\n"
                           "count = 10\nplacement = { kind = \"random\", region = [0.0, 0.1, 0.0, 0.05] }\n"
                           "[soft_sphere]\nnormal_stiffness = 1e3\n";
  auto r = run_dpm("run " + dir.write("dry.toml", text) + " --set gas.enabled=false --out " + dir.file("out"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(!contains(r.output, "gas:"));
  const std::string h5 = dir.file("out/dry_run.h5");
  CHECK_THROWS(read_doubles(h5, "gas/pressure"));
  CHECK_THROWS(read_doubles(h5, "series/gas_mass"));
  CHECK(read_doubles(h5, "particles/radius").size() > 0);
}

TEST_CASE("a gas run that fails numerically exits with code 3", "[gas][run]") {
  ScratchDir dir("gas-fail");
  // 40 m/s through the 0.4 distributor: 100 m/s in 5 mm cells at 1e-4 s, Courant number 2
  std::string text = gas_scene(kJet, "gas_fail", 0.02);
  text.replace(text.find("velocity = 2.5"), 14, "velocity = 40.0");
  auto r = run_dpm("run " + dir.write("fail.toml", text) + " -q --out " + dir.file("out"));
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(contains(r.output, "Courant number"));
  CHECK(contains(r.output, "snapshots before it are in"));
  // a pressure correction held to one iteration and a tolerance below what one reaches
  auto nc = run_dpm("run " + dir.write("nc.toml", gas_scene(kJet, "gas_nc", 0.02)) +
                    " -q --set gas.max_iterations=1 gas.tolerance=1e-13 --out " + dir.file("out"));
  INFO(nc.output);
  CHECK(nc.exit_code == 3);
  CHECK(contains(nc.output, "did not converge in 1 iterations (gas.max_iterations)"));
}

TEST_CASE("tools/plot_fields.py draws void fraction, pressure and speed maps", "[gas][tools]") {
  ScratchDir dir("gas-plot");
  auto run =
      run_dpm("run " + dir.write("plot.toml", gas_scene(kJet, "gas_plot", 0.01)) + " -q --out " + dir.file("out"));
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const std::string h5 = dir.file("out/gas_plot.h5");
  for (const char* field : {"void_fraction", "pressure", "speed"}) {
    const std::string png = dir.file(std::string(field) + ".png");
    auto r = run_command(std::string(DPM_PYTHON) + " " + source_file("tools/plot_fields.py") + " " + h5 + " --field " +
                         field + " --time 0.01 -o " + png);
    INFO(field << ": " << r.output);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(png));
    CHECK(fs::file_size(png) > 8000);
  }
  // a file without gas fields is refused with exit code 2
  auto dry =
      run_command(std::string(DPM_PYTHON) + " " + source_file("tools/plot_fields.py") + " " + dir.file("nope.h5"));
  CHECK(dry.exit_code == 2);
  CHECK(contains(dry.output, "no such file"));
}
