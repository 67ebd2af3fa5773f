#pragma once
// What the CLI's subcommands do, as library functions (the CLI stays thin).
#include <iosfwd>
#include <string>
#include <vector>

namespace dpm {

struct Scene;
struct HostParticles;

struct RunOptions {
  std::string scene_file;              // may be empty with `resume`: the checkpoint's scene
  std::vector<std::string> overrides;  // --set key=value
  std::string out_dir;                 // empty: "out", or with `resume` the checkpoint's folder
  std::string backend = "default";
  bool quiet = false;
  double status_interval = 5.0;  // s of wall time between status lines (no terminal)
  std::string threads_note;      // why `run` uses fewer threads than cores (core/app/thread_count.hpp), printed first
  // checkpoints (docs/output.md): a checkpoint file or an output folder to
  // resume from, and the wall time between checkpoints (s; 0: none by wall
  // time; time.checkpoint_interval adds them by simulated time)
  std::string resume;
  double checkpoint_every = 1800.0;
};

// Exit codes (README, docs/architecture.md): 0 ok, 1 the output or a
// checkpoint cannot be written, 2 invalid input (a checkpoint that does not
// match the scene or the build included), 3 numerically invalid, 130 and
// 143 stopped by SIGINT and SIGTERM after writing a checkpoint.
int run_command(const RunOptions& o, std::ostream& out, std::ostream& err);
// A wall time such as "30min", "90s", "2h" or "45" (seconds); false when
// the text is not one.
bool parse_wall_time(const std::string& text, double& seconds);
int check_command(const RunOptions& o, bool name_only, std::ostream& out, std::ostream& err);
// What `dpm check` prints for a validated scene and its placed particles.
void print_check(const Scene& s, const HostParticles& p, std::ostream& out);
// `series_columns`: print the time-series column lists of docs/output.md
// instead (core/output/series.hpp).
int info_command(std::ostream& out, const std::string& default_backend = "default", bool series_columns = false);

std::string dpm_version();
std::string dpm_git_hash();
// The version, revision and the build settings that change a run's bits
// (compiler, build type, DPM_NATIVE, Kokkos): a checkpoint records it and
// resumes only in a build with the same one.
std::string dpm_build_id();

}  // namespace dpm
