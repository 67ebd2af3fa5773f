// Checkpoints and exact resume through the dpm binary (docs/output.md): a
// run stopped by SIGINT at a step (fault injection DPM_FAULT_SIGNAL_AT_STEP)
// and resumed from its checkpoint, once or twice, writes the same bits in
// every dataset of its output file as the run that was not stopped: both
// particle models, with and without gas, 2-D and 3-D, the serial and the
// parallel hard-sphere processor, a gas-only scene; stopped right after a
// neighbour-list rebuild and right before one. A kill -9 at a random moment
// leaves a readable file and a checkpoint that resumes to the same bits. A
// checkpoint that does not fit the scene or the build is refused with exit
// code 2; a checkpoint that cannot be written stops the run with exit code 1
// and leaves the last one intact.
#include <catch2/catch.hpp>

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tests/support/determinism.hpp"
#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm::test;
namespace fs = std::filesystem;

namespace {

// Every dataset of an HDF5 file, by path, as its raw bytes.
std::map<std::string, std::vector<unsigned char>> all_datasets(const std::string& file) {
  std::map<std::string, std::vector<unsigned char>> out;
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  struct Ctx {
    hid_t f;
    std::map<std::string, std::vector<unsigned char>>* out;
  } ctx{f, &out};
#if H5_VERSION_GE(1, 12, 0)
  using Info = H5O_info2_t;
#else
  using Info = H5O_info_t;
#endif
  auto visit = [](hid_t, const char* name, const Info* info, void* data) -> herr_t {
    if (info->type != H5O_TYPE_DATASET) return 0;
    auto* c = static_cast<Ctx*>(data);
    hid_t d = H5Dopen2(c->f, name, H5P_DEFAULT);
    hid_t t = H5Dget_type(d);
    hid_t s = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(s);
    std::vector<unsigned char> buf(static_cast<size_t>(n) * H5Tget_size(t));
    if (n > 0) H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
    (*c->out)[name] = std::move(buf);
    H5Sclose(s);
    H5Tclose(t);
    H5Dclose(d);
    return 0;
  };
#if H5_VERSION_GE(1, 12, 0)
  H5Ovisit3(f, H5_INDEX_NAME, H5_ITER_NATIVE, visit, &ctx, H5O_INFO_BASIC);
#else
  H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_NATIVE, visit, &ctx, H5O_INFO_BASIC);
#endif
  H5Fclose(f);
  return out;
}

// The two output files hold the same datasets with the same bytes.
void require_same_file(const std::string& a, const std::string& b) {
  const auto da = all_datasets(a), db = all_datasets(b);
  REQUIRE(da.size() == db.size());
  REQUIRE(da.size() > 10);
  long differing = 0;
  for (const auto& [name, bytes] : da) {
    INFO(name);
    REQUIRE(db.count(name) == 1);
    const bool same = bytes == db.at(name);
    CHECK(same);
    differing += same ? 0 : 1;
  }
  REQUIRE(differing == 0);
}

struct Case {
  std::string label;
  std::string scene;  // a scene file (a case) or the text of one (written to the scratch folder)
  std::string sets;   // --set arguments
  std::string name;   // the scene name (the output file)
  std::string run;    // further run options (threads, backend)
};

std::string scene_arg(const ScratchDir& dir, const Case& c) {
  if (c.scene.find('\n') == std::string::npos) return source_file(c.scene);
  return dir.write(c.name + ".toml", c.scene);
}

CommandResult run_env(const std::string& env, const std::string& args) {
  return run_command(env + " " + std::string(DPM_BINARY) + " " + args);
}

// The uninterrupted run, then runs stopped at each of `stops` (steps, in
// order) and resumed; the last resume runs to the end.
void check_resume(const Case& c, const std::vector<long>& stops) {
  ScratchDir dir("resume");
  const std::string scene = scene_arg(dir, c);
  const std::string common = " -q " + c.sets + " " + c.run;
  auto full = run_dpm("run " + scene + common + " --out " + dir.file("full"));
  INFO(c.label << "\n" << full.output);
  REQUIRE(full.exit_code == 0);
  const std::string out = dir.file("cut");
  auto first =
      run_env("DPM_FAULT_SIGNAL_AT_STEP=" + std::to_string(stops[0]), "run " + scene + common + " --out " + out);
  INFO(first.output);
  REQUIRE(first.exit_code == 130);
  const std::string ckpt = out + "/" + c.name + ".checkpoint.h5";
  REQUIRE(fs::exists(ckpt));
  for (size_t k = 1; k <= stops.size(); ++k) {
    const std::string env = k < stops.size() ? "DPM_FAULT_SIGNAL_AT_STEP=" + std::to_string(stops[k]) : "";
    // the first resume names the folder, the next ones the file, with no scene
    auto r = run_env(env, "run -q " + c.run + " --resume " + (k == 1 ? out : ckpt));
    INFO("resume " << k << ":\n" << r.output);
    REQUIRE(r.exit_code == (k < stops.size() ? 130 : 0));
  }
  require_same_file(dir.file("full") + "/" + c.name + ".h5", out + "/" + c.name + ".h5");
  // the rewritten XDMF index is the uninterrupted run's
  auto text = [](const std::string& f) {
    std::ifstream in(f);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  CHECK(text(dir.file("full") + "/" + c.name + ".xdmf") == text(out + "/" + c.name + ".xdmf"));
}

// The steps of a run (series every step) after which the list was rebuilt.
std::vector<long> rebuild_steps(const Case& c, long limit) {
  ScratchDir dir("rebuilds");
  auto r = run_dpm("run " + scene_arg(dir, c) + " -q " + c.sets + " " + c.run + " --out " + dir.file("o"));
  REQUIRE(r.exit_code == 0);
  const auto rb = read_doubles(dir.file("o") + "/" + c.name + ".h5", "series/list_rebuilds");
  std::vector<long> steps;
  for (long i = 2; i < static_cast<long>(rb.size()) && i <= limit; ++i)
    if (rb[i] > rb[i - 1]) steps.push_back(i);
  return steps;
}

const char* kEverySet = " --set time.series_interval=1.0e-4";

std::string pour(const std::string& name, int dimension, const std::string& model) {
  const bool three = dimension == 3;
  return std::string("[scene]\nname = \"") + name + "\"\ndimension = " + std::to_string(dimension) +
         "\nduration = 0.03\nseed = 11\n[domain]\nwidth = 0.04\nheight = 0.06\n" + (three ? "depth = 0.012\n" : "") +
         "[time]\ndt = 1.0e-4\ncontact_substeps = 10\noutput_interval = 0.01\n"
         "[particles]\nmodel = \"" +
         model +
         "\"\n[[particles.species]]\nname = \"glass\"\ndensity = 2500.0\ndiameter = 2.0e-3\n"
         "size_distribution = { kind = \"lognormal\", geometric_std = 0.2e-3 }\ncount = " +
         (three ? "300" : "250") + "\nplacement = { kind = \"random\", region = [0.0, 0.04, 0.0, 0.06" +
         (three ? ", 0.0, 0.012" : "") + "] }\ninitial_velocity = " + (three ? "[0.3, -0.2, 0.1]" : "[0.3, -0.2]") +
         "\ninitial_angular_velocity = " + (three ? "[1.0, -2.0, 3.0]" : "5.0") +
         "\n[collisions]\nrestitution = 0.9\nfriction = 0.3\ntangential_restitution = 0.2\n"
         "[soft_sphere]\nnormal_stiffness = 2000.0\n";
}

// A gas-only scene with a jet switched on and off.
std::string jet(const std::string& name, double output_interval) {
  return "[scene]\nname = \"" + name +
         "\"\ndimension = 2\nduration = 0.02\n[domain]\nwidth = 0.1\nheight = 0.15\n"
         "[time]\ndt = 1.0e-4\noutput_interval = " +
         std::to_string(output_interval) +
         "\n[gas]\nenabled = true\ncells = [20, 30]\n"
         "boundaries = [\n  { side = \"bottom\", kind = \"influx\", x = [0.0, 0.04], velocity = 0.3 },\n"
         "  { side = \"bottom\", kind = \"influx\", x = [0.04, 0.055], velocity = 2.5, from = 0.005, until = 0.015, "
         "inactive_velocity = 0.3 },\n  { side = \"bottom\", kind = \"influx\", x = [0.055, 0.1], velocity = 0.3 },\n"
         "  { side = \"top\", kind = \"pressure\" },\n]\n";
}

}  // namespace

TEST_CASE("a run stopped by SIGINT and resumed writes the bits of the uninterrupted run (soft spheres, gas)",
          "[resume]") {
  const Case c{"homogeneous bed, soft spheres", "cases/homogeneous_bed.toml",
               "--set scene.duration=0.03 --set time.output_interval=0.01 --set particles.model=\"soft-sphere\"" +
                   std::string(kEverySet) + " --set 'statistics=[{name=\"bed\"}]'",
               "homogeneous_bed", "--threads 2"};
  const auto rb = rebuild_steps(c, 250);
  REQUIRE(rb.size() >= 1);
  INFO("rebuild after step " << rb[0]);
  check_resume(c, {rb[0] - 1, rb[0], 277});
}

TEST_CASE("a run stopped by SIGINT and resumed writes the bits of the uninterrupted run (hard spheres, gas)",
          "[resume]") {
  const Case c{"homogeneous bed, hard spheres", "cases/homogeneous_bed.toml",
               "--set scene.duration=0.03 --set time.output_interval=0.01 --set particles.model=\"hard-sphere\"" +
                   std::string(kEverySet),
               "homogeneous_bed", "--threads 1"};
  const auto rb = rebuild_steps(c, 250);
  REQUIRE(rb.size() >= 1);
  INFO("rebuild after step " << rb[0]);
  check_resume(c, {rb[0] - 1, rb[0], 150});
}

TEST_CASE("resume is exact for the parallel hard-sphere processor with balanced slabs (2 threads)", "[resume]") {
  const Case c{
      "pour, parallel processor", pour("hs_par", 2, "hard-sphere"),
      "--set hard_sphere.processor=\"parallel\" --set hard_sphere.regions=2" + std::string(kEverySet) +
          " --set 'statistics=[{name=\"all\",cells=[3,5],start=0.004},{name=\"f\",kind=\"frame\",species=\"glass\","
          "region=[0.0,0.04,0.0,0.02]},{name=\"p\",kind=\"particle\",interval=0.0005}]'",
      "hs_par", "--threads 2"};
  check_resume(c, {1, 101, 217});
}

TEST_CASE("resume is exact for the tracking statistics and the tracers (soft spheres, 2 threads)", "[resume]") {
  // the tracers every 2 steps: a stop between two samples and one right after a sample
  const Case c{"pour, tracking and tracers", pour("trk", 2, "soft-sphere"),
               std::string(kEverySet) +
                   " --set 'statistics=[{name=\"t\",kind=\"tracking\",cells=[3,5],interval=0.0005,bins=5,"
                   "speed_max=0.5},{name=\"one\",kind=\"tracking\",cells=[2,2],ids=[7]}]'"
                   " --set 'tracers={ids=[17,3],interval=0.0002,start=0.001}'",
               "trk", "--threads 2"};
  check_resume(c, {13, 54, 200});
}

TEST_CASE("resume is exact for the segregation statistics and their series columns (ternary bed)", "[resume]") {
  // cases/segregation_ternary.toml cut to 0.02 s, its statistics sampled every step from t = 0
  std::string sets = "--set scene.duration=0.02 --set time.output_interval=0.01" + std::string(kEverySet);
  for (int k = 0; k < 4; ++k)
    sets += " --set statistics." + std::to_string(k) + ".start=0.0 --set statistics." + std::to_string(k) +
            ".interval=1.0e-4";
  check_resume({"ternary bed", "cases/segregation_ternary.toml", sets, "segregation_ternary", "--threads 2"}, {57});
}

TEST_CASE("resume is exact in 3-D, both models, and with the discrete-gradient and euler integrators", "[resume]") {
  check_resume({"soft 3-D", pour("ss3", 3, "soft-sphere"), kEverySet, "ss3", "--threads 2"}, {73, 188});
  check_resume({"hard 3-D", pour("hs3", 3, "hard-sphere"), kEverySet, "hs3", "--threads 1"}, {64});
  check_resume({"soft 2-D discrete-gradient", pour("dg2", 2, "soft-sphere"),
                "--set time.integrator=\"discrete-gradient\" --set scene.duration=0.01" + std::string(kEverySet), "dg2",
                "--threads 1"},
               {41});
  check_resume({"soft 2-D euler, serial backend", pour("eu2", 2, "soft-sphere"),
                "--set time.integrator=\"euler\"" + std::string(kEverySet), "eu2", "--backend serial"},
               {99});
}

TEST_CASE("resume is exact for a gas-only scene", "[resume]") {
  check_resume({"gas only", jet("jet", 0.005), kEverySet, "jet", "--threads 2"}, {33, 120});
}

TEST_CASE("resume refuses a checkpoint of another scene or another build with exit code 2", "[resume]") {
  ScratchDir dir("refuse");
  const std::string scene = dir.write("r.toml", pour("refuse", 2, "soft-sphere"));
  auto a = run_env("DPM_FAULT_SIGNAL_AT_STEP=20", "run " + scene + " -q --out " + dir.file("o"));
  REQUIRE(a.exit_code == 130);
  INFO(a.output);
  CHECK(a.output.find("dpm run --resume") != std::string::npos);
  // another scene: a --set that changes it, and the scene file edited
  auto b = run_dpm("run " + scene + " -q --set collisions.restitution=0.8 --resume " + dir.file("o"));
  INFO(b.output);
  CHECK(b.exit_code == 2);
  CHECK(b.output.find("the scene differs from the checkpoint's") != std::string::npos);
  CHECK(b.output.find("restitution") != std::string::npos);
  // an output folder without the run's output file
  auto f = run_dpm("run -q --resume " + dir.file("o") + " --out " + dir.file("elsewhere"));
  INFO(f.output);
  CHECK(f.exit_code == 2);
  CHECK(f.output.find("cannot resume into the output file") != std::string::npos);
  // another build: the checkpoint's build record replaced
  const std::string ckpt = dir.file("o") + "/refuse.checkpoint.h5";
  {
    hid_t f = H5Fopen(ckpt.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    REQUIRE(H5Ldelete(f, "run/build", H5P_DEFAULT) >= 0);
    const std::string other = "dpm 0.0.0 (0000), another compiler, DPM_NATIVE=OFF";
    hsize_t n = other.size();
    hid_t sp = H5Screate_simple(1, &n, nullptr);
    hid_t d = H5Dcreate2(f, "run/build", H5T_NATIVE_UCHAR, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, other.data());
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(f);
  }
  auto c = run_dpm("run -q --resume " + ckpt);
  INFO(c.output);
  CHECK(c.exit_code == 2);
  CHECK(c.output.find("written by another build") != std::string::npos);
  CHECK(c.output.find("DPM_NATIVE=OFF") != std::string::npos);
  // not a checkpoint, and a folder without one
  auto d = run_dpm("run -q --resume " + dir.file("o") + "/refuse.h5");
  CHECK(d.exit_code == 2);
  auto e = run_dpm("run -q --resume " + dir.path.string());
  CHECK(e.exit_code == 2);
  CHECK(e.output.find("holds no checkpoint") != std::string::npos);
}

TEST_CASE("after kill -9 at a random moment the file is readable and the checkpoint resumes to the same bits",
          "[resume][output]") {
  ScratchDir dir("kill9");
  const Case c{"kill -9", pour("k9", 2, "soft-sphere"),
               "--set scene.duration=0.5 --set time.checkpoint_interval=0.002" + std::string(kEverySet), "k9",
               "--threads 1"};
  const std::string scene = scene_arg(dir, c);
  const std::string args = "run " + scene + " -q " + c.sets + " " + c.run;
  auto full = run_dpm(args + " --out " + dir.file("full"));
  REQUIRE(full.exit_code == 0);
  // the run in a child, killed after a random wait once a checkpoint exists
  const std::string out = dir.file("killed"), ckpt = out + "/k9.checkpoint.h5";
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(DPM_BINARY) + " " + args + " --out " + out + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::mt19937 rng(static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 400)(rng)));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));  // killed, not finished
  REQUIRE(fs::exists(ckpt));
  const std::string h5 = out + "/k9.h5";
  CHECK(read_count(h5, "snapshots/count") >= 1);
  auto r = run_dpm("run -q --resume " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  require_same_file(dir.file("full") + "/k9.h5", h5);
}

TEST_CASE("a checkpoint that cannot be written stops the run with exit code 1 and keeps the last one",
          "[resume][output]") {
  ScratchDir dir("full_disk");
  // gas only, three snapshots: the checkpoint (every field of the solver)
  // is larger than the output file
  const std::string scene = dir.write("d.toml", jet("disk", 0.02));
  const std::string sets = " -q --threads 1 --set time.checkpoint_interval=0.005";
  auto full = run_dpm("run " + scene + sets + " --out " + dir.file("full"));
  REQUIRE(full.exit_code == 0);
  auto a = run_env("DPM_FAULT_SIGNAL_AT_STEP=50", "run " + scene + sets + " --out " + dir.file("o"));
  REQUIRE(a.exit_code == 130);
  const std::string ckpt = dir.file("o") + "/disk.checkpoint.h5", h5 = dir.file("o") + "/disk.h5";
  const auto ck_size = fs::file_size(ckpt), out_size = fs::file_size(h5);
  INFO("checkpoint " << ck_size << " bytes, output file " << out_size << " bytes");
  REQUIRE(ck_size > out_size + 16384);
  const auto before = all_datasets(ckpt);
  // a file-size limit between the two (ulimit -f counts KiB): the output
  // file is written, the next checkpoint fails
  const long kib = static_cast<long>((out_size + ck_size) / 2 / 1024);
  auto b = run_command("bash -c 'ulimit -f " + std::to_string(kib) + "; exec " + std::string(DPM_BINARY) +
                       " run -q --threads 1 --resume " + ckpt + "'");
  INFO(b.output);
  CHECK(b.exit_code == 1);
  CHECK(b.output.find("disk.checkpoint.h5") != std::string::npos);
  CHECK(b.output.find("is intact") != std::string::npos);
  CHECK(all_datasets(ckpt) == before);
  CHECK(!fs::exists(ckpt + ".tmp"));
  auto c = run_dpm("run -q --threads 1 --resume " + ckpt);
  INFO(c.output);
  REQUIRE(c.exit_code == 0);
  require_same_file(dir.file("full") + "/disk.h5", h5);
  // an output folder that cannot be made (a file in its place)
  dir.write("blocker", "x");
  auto d = run_dpm("run " + scene + " -q --out " + dir.file("blocker") + "/sub");
  INFO(d.output);
  CHECK(d.exit_code == 1);
  CHECK(d.output.find("blocker") != std::string::npos);
}

TEST_CASE("a coupled scene gives the same bits on 1, 2 and 3 threads, the Serial backend and resumed (both models)",
          "[resume][determinism]") {
  // 3 threads oversubscribe this machine's two cores: the bits must not
  // depend on how the threads are scheduled either
  // the third: the riser's equation of motion with both lift forces and
  // their reaction on the gas, which the checkpoint carries over a step
  const std::string riser =
      " --set effects.forces=\"riser\" --set effects.lift_saffman=true --set effects.lift_magnus=true";
  for (const auto& [model, extra] :
       {std::pair<std::string, std::string>{"soft-sphere", ""}, {"hard-sphere", ""}, {"soft-sphere", riser}}) {
    ScratchDir dir("det_all");
    const std::string sets =
        " -q --set scene.duration=0.02 --set time.output_interval=0.005 "
        "--set particles.model=\"" +
        model + "\"" + kEverySet + extra;
    const std::string scene = source_file("cases/homogeneous_bed.toml");
    const std::vector<std::string> runs = {"--threads 1", "--threads 2", "--threads 3", "--backend serial"};
    for (size_t k = 0; k < runs.size(); ++k) {
      auto r = run_dpm("run " + scene + sets + " " + runs[k] + " --out " + dir.file("r" + std::to_string(k)));
      INFO(model << extra << " " << runs[k] << "\n" << r.output);
      REQUIRE(r.exit_code == 0);
    }
    auto cut =
        run_env("DPM_FAULT_SIGNAL_AT_STEP=93", "run " + scene + sets + " --threads 3 --out " + dir.file("resumed"));
    REQUIRE(cut.exit_code == 130);
    auto rest = run_dpm("run -q --backend serial --resume " + dir.file("resumed"));
    INFO(rest.output);
    REQUIRE(rest.exit_code == 0);
    const std::string ref = dir.file("r0") + "/homogeneous_bed.h5";
    for (const std::string other : {"r1", "r2", "r3", "resumed"}) {
      INFO(model << extra << ": " << other << " against 1 thread");
      require_same_file(ref, dir.file(other) + "/homogeneous_bed.h5");
    }
  }
}

TEST_CASE("SIGINT from outside, in the middle of a hard-sphere step's events, stops at the step's end; resume is exact",
          "[resume]") {
  // the homogeneous bed with hard spheres: about 20 collisions per step
  // and most of a step's time in its events, where the signal lands
  ScratchDir dir("sigint");
  const std::string args = "run " + source_file("cases/homogeneous_bed.toml") +
                           " -q --threads 1 --set scene.duration=0.3 --set time.output_interval=0.05 "
                           "--set particles.model=\"hard-sphere\"" +
                           std::string(kEverySet);
  auto full = run_dpm(args + " --out " + dir.file("full"));
  REQUIRE(full.exit_code == 0);
  const std::string out = dir.file("stopped");
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(DPM_BINARY) + " " + args + " --out " + out + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::mt19937 rng(static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  const std::string h5 = out + "/homogeneous_bed.h5";
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(h5) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(100, 600)(rng)));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 130);
  auto r = run_dpm("run -q --threads 2 --resume " + out);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  require_same_file(dir.file("full") + "/homogeneous_bed.h5", h5);
}

namespace {

// A dry 2-D box with a feed at the bottom (1 m/s upward, no gravity) into a
// lattice of beads at rest, and an outlet at the top: particles are fed,
// collide, and leave in 0.06 s.
std::string open_box(const std::string& name, const std::string& model) {
  return "[scene]\nname = \"" + name +
         "\"\ndimension = 2\nduration = 0.06\nseed = 7\n[domain]\nwidth = 0.02\nheight = 0.03\n"
         "[time]\ndt = 1.0e-4\ncontact_substeps = 50\noutput_interval = 0.01\nseries_interval = 1.0e-4\n"
         "[particles]\nmodel = \"" +
         model +
         "\"\n[[particles.species]]\nname = \"glass\"\ndensity = 2620.0\ndiameter = 5.0e-4\ncount = 150\n"
         "placement = { kind = \"random\", region = [0.0, 0.02, 0.01, 0.02] }\n"
         "[[particles.feeds]]\nmass_flux = 40.0\nregion = [0.0, 0.02, 0.0, 0.004]\nvelocity = [0.1, 1.0]\n"
         "[[particles.outlets]]\nwall = \"top\"\n"
         "[collisions]\nrestitution = 0.9\nfriction = 0.3\ntangential_restitution = 0.0\n"
         "[soft_sphere]\nnormal_stiffness = 1000.0\n[effects]\ngravity = false\n";
}

}  // namespace

TEST_CASE("feeds and outlets give the same bits on 1 and 2 threads, the Serial backend and resumed (both models)",
          "[resume][determinism][open]") {
  // a dry box for each model, and the riser (hard spheres, gas) cut to
  // 0.1 m so that its particles reach the top within the run
  const std::string riser_sets =
      " --set scene.duration=0.3 --set domain.height=0.1 --set 'gas.cells=[20, 5]' "
      "--set time.output_interval=0.05 --set time.series_interval=1.0e-4 --set time.checkpoint_interval=0.0 "
      "--set particles.capacity=5000";
  const std::vector<Case> cases = {
      {"open box, soft spheres", open_box("open_soft", "soft-sphere"), "", "open_soft", ""},
      {"open box, hard spheres", open_box("open_hard", "hard-sphere"), "", "open_hard", ""},
      {"riser", "cases/riser.toml", riser_sets, "riser", ""}};
  for (const Case& c : cases) {
    ScratchDir dir("open");
    const std::string scene = scene_arg(dir, c);
    const std::vector<std::string> runs = {"--threads 1", "--threads 2", "--backend serial"};
    for (size_t k = 0; k < runs.size(); ++k) {
      auto r =
          run_dpm("run " + scene + " -q " + c.sets + " " + runs[k] + " --out " + dir.file("r" + std::to_string(k)));
      INFO(c.label << " " << runs[k] << "\n" << r.output);
      REQUIRE(r.exit_code == 0);
    }
    // stopped in the middle of the feed and resumed on another thread count
    auto cut = run_env("DPM_FAULT_SIGNAL_AT_STEP=377",
                       "run " + scene + " -q " + c.sets + " --threads 2 --out " + dir.file("cut"));
    REQUIRE(cut.exit_code == 130);
    auto rest = run_dpm("run -q --threads 1 --resume " + dir.file("cut"));
    INFO(rest.output);
    REQUIRE(rest.exit_code == 0);
    const std::string ref = dir.file("r0") + "/" + c.name + ".h5";
    for (const std::string other : {"r1", "r2", "cut"}) {
      INFO(c.label << ": " << other << " against 1 thread");
      require_same_file(ref, dir.file(other) + "/" + c.name + ".h5");
    }
    if (c.label != "open box, soft spheres") {
      // hard spheres: the list carried through each change
      // (update_hard_sphere_list) against a list rebuilt after every step:
      // the same events, the same bits
      auto every = run_dpm("run " + scene + " -q " + c.sets + " --set hard_sphere.neighbor_list_interval=1 --out " +
                           dir.file("every"));
      INFO(every.output);
      REQUIRE(every.exit_code == 0);
      require_bitwise_equal(ref, dir.file("every") + "/" + c.name + ".h5",
                            {"particles/position", "particles/velocity", "particles/angular_velocity", "particles/id",
                             "series/particles", "series/kinetic", "series/dissipated"});
    }
    // the balance of the count at every row, and particles did come and go
    const auto n = read_doubles(ref, "series/particles"), fed = read_doubles(ref, "series/fed"),
               removed = read_doubles(ref, "series/removed");
    const long rows = read_count(ref, "series/count");
    REQUIRE(rows > 100);
    long bad = 0;
    for (long i = 0; i < rows; ++i) bad += n[i] == n[0] + fed[i] - removed[i] ? 0 : 1;
    CHECK(bad == 0);
    CHECK(fed[rows - 1] > 50);
    CHECK(removed[rows - 1] > 10);
  }
}
