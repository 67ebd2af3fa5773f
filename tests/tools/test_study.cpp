// tools/study.py (docs/studies.md) on tiny studies of a short coupled run:
// a 2 x 2 grid of restitution and friction with the metrics of thesis ch. 4
// (probe RMS, dominant frequency, dissipation rate) against what
// tools/pressure_signal.py and the output file give for each run; the CSV
// and the figures; done runs skipped; a run interrupted by a signal resumed
// from its checkpoint, to the CSV of an uninterrupted study; SIGINT and
// kill -9 of study.py itself; bad study files and a run that dpm refuses.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm::test;
namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string tool(const std::string& name) {
  return std::string(DPM_PYTHON) + " " + quoted(source_file("tools/" + name));
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A PNG with the right signature and more than a few kB of data (an empty
// figure compresses to much less).
void check_png(const std::string& path) {
  INFO("PNG " << path);
  REQUIRE(fs::exists(path));
  const std::string b = read_text(path);
  CHECK(b.size() > 8000);
  REQUIRE(b.size() > 24);
  CHECK(b.substr(1, 3) == "PNG");
  CHECK(b.substr(12, 4) == "IHDR");
}

// The CSV as rows of cells; study.py quotes no cell of these studies (no
// commas or quotes in the folder names or the values).
std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(path));
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    INFO("CSV line: " << line);
    CHECK(line.find('"') == std::string::npos);
    std::vector<std::string> cells;
    std::string c;
    std::istringstream ls(line);
    while (std::getline(ls, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  FAIL("no column " << name);
  return 0;
}

// The CSV without its wall_s column (the one cell that differs between an
// interrupted and an uninterrupted study).
std::vector<std::vector<std::string>> without_wall(std::vector<std::vector<std::string>> rows) {
  REQUIRE(!rows.empty());
  const size_t w = column(rows[0], "wall_s");
  for (auto& r : rows)
    if (r.size() > w) r.erase(r.begin() + static_cast<long>(w));
  return rows;
}

// the number after `label` in `text`
double number_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  REQUIRE(at != std::string::npos);
  return std::stod(text.substr(at + label.size()));
}

// A jet into a small bed of hard spheres with a pressure probe, a bubble
// probe and cell statistics: 0.02 s, a series row every step.
std::string study_scene() {
  return "[scene]\nname = \"study_bed\"\ndimension = 2\nduration = 0.02\n"
         "[domain]\nwidth = 0.06\nheight = 0.12\n"
         "[time]\ndt = 1.0e-4\noutput_interval = 0.005\nseries_interval = 1.0e-4\nintegrator = \"euler\"\n"
         "[particles]\nmodel = \"hard-sphere\"\n"
         "[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 1.5e-3\n"
         "count = 600\nplacement = { kind = \"lattice\", region = [0.0, 0.06, 0.0, 0.05] }\n"
         "[collisions]\nrestitution = 0.9\nfriction = 0.3\n"
         "[gas]\ncells = [12, 24]\n"
         "boundaries = [ { side = \"bottom\", kind = \"influx\", x = [0.0, 0.025], velocity = 0.8 },\n"
         "  { side = \"bottom\", kind = \"influx\", x = [0.025, 0.035], velocity = 4.0 },\n"
         "  { side = \"bottom\", kind = \"influx\", x = [0.035, 0.06], velocity = 0.8 },\n"
         "  { side = \"top\", kind = \"pressure\" } ]\n"
         "[[probes]]\nkind = \"pressure\"\nname = \"mid\"\nposition = [0.03, 0.03]\n"
         "[[probes]]\nkind = \"bubble\"\nname = \"jet\"\nposition = [0.03, 0.0075]\n"
         "[[statistics]]\nname = \"bed\"\nstart = 0.01\n";
}

// The 2 x 2 grid of e and mu (thesis Figs 4.3-4.4) with a metric of every kind.
const char* kGridStudy = R"(
[study]
name = "tiny"
scene = "scene.toml"

[[grid]]
key = "collisions.restitution"
name = "e"
values = [0.9, 0.95]

[[grid]]
key = "collisions.friction"
name = "mu"
values = [0.1, 0.3]

[[metrics]]
kind = "rms"
probe = "mid"
skip = 0.005

[[metrics]]
kind = "frequency"

[[metrics]]
kind = "dissipation_rate"
skip = 0.005

[[metrics]]
kind = "dissipation_rate"
part = "normal"

[[metrics]]
kind = "series"
column = "collisions"
reduce = "last"

[[metrics]]
kind = "bubble"
probe = "jet"
at = 0.01

[[metrics]]
kind = "statistic"
name = "solids"
statistics = "bed"
dataset = "solids_fraction"

[[metrics]]
kind = "series"
column = "collisions"
reduce = "max"
skip = 0.005
until = 0.01

[[figures]]
x = "e"
y = "rms_mid"
series = "mu"

[[figures]]
x = "dissipation_rate"
y = "rms_mid"
file = "rms_vs_rate.png"

[[figures]]
x = "folder"
y = "rms_mid"
file = "rms_by_run.png"
)";

const std::vector<std::string> kFolders = {"e=0.9_mu=0.1", "e=0.9_mu=0.3", "e=0.95_mu=0.1", "e=0.95_mu=0.3"};

// The study file and its scene in `dir`; returns the study file.
std::string write_study(const ScratchDir& dir, const std::string& study) {
  dir.write("scene.toml", study_scene());
  return dir.write("study.toml", study);
}

CommandResult study(const std::string& file, const std::string& options = "") {
  return run_command(tool("study.py") + " " + quoted(file) + " --dpm " + quoted(DPM_BINARY) + " " + options);
}

// study.py in a child process with its output in `log`, for signals from the test.
pid_t start_study(const std::string& file, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + tool("study.py") + " " + quoted(file) + " --dpm " + quoted(DPM_BINARY) + " > " +
                            quoted(log) + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits (at most a minute) until `file` holds `text`.
bool wait_for(const std::string& file, const std::string& text) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    if (contains(read_text(file), text)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST_CASE("study.py runs a grid of variants, writes the CSV of their metrics and the figures, skips done runs",
          "[tools][study]") {
  ScratchDir dir("study");
  const std::string file = write_study(dir, kGridStudy);
  auto r = study(file);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string out = dir.file("tiny");
  const auto rows = read_csv(out + "/tiny.csv");
  REQUIRE(rows.size() == 5);
  const std::vector<std::string> header = {"folder",
                                           "e",
                                           "mu",
                                           "status",
                                           "exit_code",
                                           "wall_s",
                                           "rms_mid",
                                           "frequency",
                                           "dissipation_rate",
                                           "dissipation_rate_normal",
                                           "collisions_last",
                                           "d_jet_at_0.01",
                                           "solids",
                                           "collisions_max_until_0.01"};
  CHECK(rows[0] == header);
  const std::vector<std::string> es = {"0.9", "0.9", "0.95", "0.95"}, mus = {"0.1", "0.3", "0.1", "0.3"};
  std::vector<double> rms_values;
  for (size_t k = 0; k < 4; ++k) {
    const auto& row = rows[k + 1];
    INFO("row " << k + 1);
    REQUIRE(row.size() == header.size());
    CHECK(row[0] == kFolders[k]);
    CHECK(row[1] == es[k]);
    CHECK(row[2] == mus[k]);
    CHECK(row[3] == "done");
    CHECK(row[4] == "0");
    CHECK(std::stod(row[5]) > 0.0);
    // the run's own folder holds its output, its log and run.json with its overrides
    const std::string folder = out + "/runs/" + kFolders[k];
    const std::string h5 = folder + "/study_bed.h5";
    REQUIRE(fs::exists(h5));
    CHECK(fs::exists(folder + "/dpm.log"));
    const std::string json = read_text(folder + "/run.json");
    CHECK(contains(json, "\"collisions.restitution=" + es[k] + "\""));
    CHECK(contains(json, "\"collisions.friction=" + mus[k] + "\""));
    CHECK(contains(json, "\"status\": \"done\""));
    // the metrics as pressure_signal.py finds them in the run's output file
    auto p = run_command(tool("pressure_signal.py") + " " + quoted(h5) + " --skip 0.005 --json --no-plot");
    INFO(p.output);
    REQUIRE(p.exit_code == 0);
    CHECK(std::stod(row[6]) == Approx(number_after(p.output, "\"rms_pa\": ")).epsilon(1e-14));
    CHECK(std::stod(row[8]) == Approx(number_after(p.output, "\"dissipation_rate_w\": ")).epsilon(1e-14));
    p = run_command(tool("pressure_signal.py") + " " + quoted(h5) + " --json --no-plot");
    REQUIRE(p.exit_code == 0);
    CHECK(std::stod(row[7]) == Approx(number_after(p.output, "\"dominant_frequency_hz\": ")).epsilon(1e-14));
    CHECK(std::stod(row[9]) == Approx(number_after(p.output, "\"dissipation_rate_normal_w\": ")).epsilon(1e-14));
    // and the series and statistics as stored
    const long nt = read_count(h5, "series/count");
    REQUIRE(nt == 201);
    CHECK(std::stod(row[10]) == read_doubles(h5, "series/collisions")[nt - 1]);
    CHECK(std::abs(read_doubles(h5, "series/time")[100] - 0.01) < 1e-12);
    CHECK(std::stod(row[11]) == read_doubles(h5, "series/d_jet")[100]);
    const auto solids = read_doubles(h5, "statistics/bed/solids_fraction");
    double sum = 0.0;
    for (const double x : solids) sum += x;
    CHECK(std::stod(row[12]) == Approx(sum / solids.size()).epsilon(1e-12));
    CHECK(std::stod(row[12]) > 0.0);
    // the window [skip, until] of a reduction: the cumulative count's largest value in it is the one at until
    CHECK(std::stod(row[13]) == read_doubles(h5, "series/collisions")[100]);
    CHECK(std::stod(row[13]) < read_doubles(h5, "series/collisions")[nt - 1]);
    rms_values.push_back(std::stod(row[6]));
  }
  // the overrides reached the runs: four different signals
  for (size_t i = 0; i < 4; ++i)
    for (size_t j = i + 1; j < 4; ++j) CHECK(rms_values[i] != rms_values[j]);
  check_png(out + "/rms_mid_vs_e.png");
  check_png(out + "/rms_vs_rate.png");
  check_png(out + "/rms_by_run.png");
  CHECK(contains(r.output, "rms_by_run.png (4 points)"));
  CHECK(contains(r.output, "rms_mid_vs_e.png (4 points)"));
  CHECK(contains(r.output, "e=0.95_mu=0.3  done"));

  // again: nothing runs, run.json and the CSV stay as they are
  std::vector<std::string> jsons;
  for (const auto& f : kFolders) jsons.push_back(read_text(out + "/runs/" + f + "/run.json"));
  const std::string csv = read_text(out + "/tiny.csv");
  r = study(file);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK_FALSE(contains(r.output, "study.py: start"));
  CHECK_FALSE(contains(r.output, "study.py: resume"));
  for (size_t k = 0; k < 4; ++k) CHECK(read_text(out + "/runs/" + kFolders[k] + "/run.json") == jsons[k]);
  CHECK(read_text(out + "/tiny.csv") == csv);

  // --dry-run lists them as done
  r = study(file, "--dry-run");
  CHECK(r.exit_code == 0);
  CHECK(contains(r.output, "e=0.9_mu=0.1: done, skip"));
}

TEST_CASE("study.py resumes a run stopped by a signal, skips the done ones, and gives the uninterrupted CSV",
          "[tools][study]") {
  ScratchDir ref("studyref");
  auto r = study(write_study(ref, kGridStudy), "--no-figures");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto expect = read_csv(ref.file("tiny/tiny.csv"));

  ScratchDir dir("studyresume");
  const std::string file = write_study(dir, kGridStudy);
  const std::string out = dir.file("tiny");
  // two runs, then the third stopped by SIGINT after step 100 of 200 (dpm's
  // test hook): it writes its checkpoint and exits 130
  r = study(file, "--max-runs 2 --no-figures");
  INFO(r.output);
  CHECK(r.exit_code == 4);
  CHECK(contains(r.output, "2 run(s) left to do"));
  auto rows = read_csv(out + "/tiny.csv");
  REQUIRE(rows.size() == 5);
  CHECK(rows[3][3] == "pending");
  CHECK(rows[4][3] == "pending");
  const std::string json0 = read_text(out + "/runs/" + kFolders[0] + "/run.json");
  const std::string json1 = read_text(out + "/runs/" + kFolders[1] + "/run.json");
  r = run_command("DPM_FAULT_SIGNAL_AT_STEP=100 " + tool("study.py") + " " + quoted(file) + " --dpm " +
                  quoted(DPM_BINARY) + " --max-runs 1 --no-figures");
  INFO(r.output);
  CHECK(r.exit_code == 4);
  CHECK(contains(r.output, "interrupted e=0.95_mu=0.1 (exit 130"));
  const std::string third = out + "/runs/" + kFolders[2];
  CHECK(fs::exists(third + "/study_bed.checkpoint.h5"));
  CHECK(contains(read_text(third + "/run.json"), "\"status\": \"interrupted\""));
  rows = read_csv(out + "/tiny.csv");
  CHECK(rows[3][3] == "interrupted");
  CHECK(rows[3][4] == "130");

  // the next call resumes the third, starts the fourth and leaves the first two alone
  r = study(file, "--no-figures");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(contains(r.output, "resume e=0.95_mu=0.1"));
  CHECK(contains(r.output, "start e=0.95_mu=0.3"));
  CHECK_FALSE(contains(r.output, "start e=0.9_"));
  CHECK(read_text(out + "/runs/" + kFolders[0] + "/run.json") == json0);
  CHECK(read_text(out + "/runs/" + kFolders[1] + "/run.json") == json1);
  const std::string json2 = read_text(third + "/run.json");
  CHECK(contains(json2, "\"resumed\": true"));
  CHECK(contains(json2, "\"--resume\""));
  CHECK(contains(read_text(third + "/dpm.log"), "resumed from the checkpoint at t = 0.01 s"));
  // the same table as the uninterrupted study's, but for the wall times
  CHECK(without_wall(read_csv(out + "/tiny.csv")) == without_wall(expect));
}

TEST_CASE("SIGINT to study.py stops its dpm run with a checkpoint; after kill -9 of study.py the run resumes too",
          "[tools][study]") {
  // two explicit runs of 0.1 s, a checkpoint every 2 ms of simulated time
  const std::string text = R"(
[study]
name = "signals"
scene = "scene.toml"
sets = ["scene.duration=0.1", "time.series_interval=1e-3", "time.checkpoint_interval=0.002"]

[[runs]]
label = "e90"
sets = ["collisions.restitution=0.9"]

[[runs]]
sets = ["collisions.restitution=0.95", 'particles.model="hard-sphere"']

[[metrics]]
kind = "rms"
)";
  ScratchDir dir("studysig");
  const std::string file = write_study(dir, text);
  const std::string out = dir.file("signals"), first = out + "/runs/e90";
  const std::string second = out + "/runs/collisions.restitution=0.95_particles.model=hard-sphere";
  const std::string log = dir.file("study.log");
  const pid_t pid = start_study(file, log);
  REQUIRE(pid > 0);
  // the run is past its first checkpoint: dpm has its signal handlers
  REQUIRE(wait_for(first + "/dpm.log", "checkpoint written at t = 0.002 s"));
  bool killed = false;
  SECTION("SIGINT") {
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string text_log = read_text(log);
    INFO(text_log);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 130);
    CHECK(contains(text_log, "interrupted e90 (exit 130"));
    CHECK(contains(text_log, "stopped by SIGINT: call it again to resume"));
    CHECK(contains(read_text(first + "/dpm.log"), "stopped by SIGINT"));
    CHECK(contains(read_text(first + "/run.json"), "\"exit_code\": 130"));
  }
  SECTION("kill -9") {
    // dpm gets SIGTERM when study.py dies, writes its checkpoint and exits 143
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status));
    CHECK(contains(read_text(first + "/run.json"), "\"status\": \"running\""));
    killed = true;
  }
  CHECK_FALSE(fs::exists(second));  // not started
  // the next call waits for the runs of a killed study.py, then resumes
  auto r = study(file);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(contains(r.output, "resume e90"));
  CHECK(contains(r.output, "start collisions.restitution=0.95_particles.model=hard-sphere"));
  const std::string dpm_log = read_text(first + "/dpm.log");
  CHECK(contains(dpm_log, killed ? "stopped by SIGTERM" : "stopped by SIGINT"));
  CHECK(contains(dpm_log, "resumed from the checkpoint"));
  const auto rows = read_csv(out + "/signals.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0] == std::vector<std::string>{"folder", "collisions.restitution", "particles.model", "status",
                                            "exit_code", "wall_s", "rms"});
  CHECK(rows[1] == std::vector<std::string>{"e90", "0.9", "", "done", "0", rows[1][5], rows[1][6]});
  CHECK(rows[2][2] == "hard-sphere");
  CHECK(rows[2][3] == "done");
  CHECK(std::stod(rows[1][6]) > 0.0);
}

TEST_CASE("study.py refuses bad study files with exit 2 and records a run that dpm refuses as failed",
          "[tools][study]") {
  ScratchDir dir("studybad");
  dir.write("scene.toml", study_scene());
  const std::string base = "[study]\nname = \"bad\"\nscene = \"scene.toml\"\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"[study]\nname = \"bad\"\nscene = \"nope.toml\"\n", "scene 'nope.toml': no such file"},
      {base + "[[metrics]]\nkind = \"rms_of_everything\"\n", "unknown metric kind 'rms_of_everything'"},
      {base + "[[metrics]]\nkind = \"series\"\n", "the key 'column' is required"},
      {base + "[[metrics]]\nkind = \"rms\"\nskip = -1\n", "'skip' must be a time of 0 s or more"},
      {base + "[[metrics]]\nkind = \"series\"\ncolumn = \"time\"\nskip = 1\nuntil = 0.5\n",
       "'until' must be a time after 'skip'"},
      {base + "jobz = 2\n", "unknown key 'jobz'"},
      {base + "[[grid]]\nkey = \"collisions.friction\"\nvalues = []\n", "'values' is empty"},
      {base + "[[figures]]\nx = \"collisions.friction\"\ny = \"rms\"\n",
       "x = 'collisions.friction' is neither a variant key nor a metric"},
      {base + "sets = [\"scene.duration\"]\n", "'scene.duration': expected key.path=value"},
      {"[study\nname = 1\n", "not a valid TOML file"},
  };
  for (const auto& [text, message] : cases) {
    const std::string file = dir.write("bad.toml", text);
    auto r = study(file);
    INFO(text << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(contains(r.output, message));
    CHECK_FALSE(contains(r.output, "Traceback"));
    CHECK_FALSE(fs::exists(dir.file("bad")));  // nothing ran
  }
  auto r = study(dir.file("none.toml"));
  CHECK(r.exit_code == 2);
  CHECK(contains(r.output, "none.toml: no such file"));
  const std::string ok = dir.write("ok.toml", base);
  r = run_command(tool("study.py") + " " + quoted(ok) + " --dpm " + quoted(dir.file("no-dpm")));
  CHECK(r.exit_code == 2);
  CHECK(contains(r.output, "no dpm binary there"));

  // a grid key that the scene schema lacks: dpm refuses the run (exit 2), the
  // study records it as failed with dpm's message and exits 3
  const std::string file = dir.write("typo.toml", base +
                                                      "[[grid]]\nkey = \"collisions.restitutio\"\nname = \"e\"\n"
                                                      "values = [0.9]\n[[metrics]]\nkind = \"rms\"\n");
  r = study(file);
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(contains(r.output, "failed e=0.9 (exit 2"));
  CHECK(contains(r.output, "key 'collisions.restitutio': unknown key"));
  auto rows = read_csv(dir.file("bad/bad.csv"));
  REQUIRE(rows.size() == 2);
  CHECK(rows[1][0] == "e=0.9");
  CHECK(rows[1][2] == "failed");
  CHECK(rows[1][3] == "2");
  CHECK(rows[1][5] == "");  // no metric
  const std::string json = read_text(dir.file("bad/runs/e=0.9/run.json"));
  CHECK(contains(json, "unknown key"));
  // not retried, unless asked
  r = study(file);
  CHECK(r.exit_code == 3);
  CHECK_FALSE(contains(r.output, "study.py: start"));
  CHECK(read_text(dir.file("bad/runs/e=0.9/run.json")) == json);
  r = study(file, "--retry-failed");
  CHECK(r.exit_code == 3);
  CHECK(contains(r.output, "study.py: start e=0.9"));
  // other common overrides than the runs had: refused unless --rerun-changed
  dir.write("typo.toml", base +
                             "sets = [\"scene.duration=0.01\"]\n[[grid]]\nkey = \"collisions.restitutio\"\n"
                             "name = \"e\"\nvalues = [0.9]\n");
  r = study(file);
  CHECK(r.exit_code == 2);
  CHECK(contains(r.output, "--rerun-changed"));
  r = study(file, "--rerun-changed");
  CHECK(r.exit_code == 3);
  CHECK(contains(r.output, "the scene file or the overrides changed: it runs again"));
}
