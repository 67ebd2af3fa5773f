#pragma once
// What the CLI's subcommands do, as library functions (the CLI stays thin).
#include <iosfwd>
#include <string>
#include <vector>

namespace dpm {

struct Scene;
struct HostParticles;

struct RunOptions {
  std::string scene_file;
  std::vector<std::string> overrides;  // --set key=value
  std::string out_dir = "out";
  std::string backend = "default";
  bool quiet = false;
  double status_interval = 5.0;  // s of wall time between status lines (no terminal)
  std::string threads_note;      // why `run` uses fewer threads than cores (core/app/thread_count.hpp), printed first
};

// Exit codes (README, docs/architecture.md): 0 ok, 1 the output cannot be
// written, 2 invalid input, 3 numerically invalid.
int run_command(const RunOptions& o, std::ostream& out, std::ostream& err);
int check_command(const RunOptions& o, bool name_only, std::ostream& out, std::ostream& err);
// What `dpm check` prints for a validated scene and its placed particles.
void print_check(const Scene& s, const HostParticles& p, std::ostream& out);
// `series_columns`: print the time-series column lists of docs/output.md
// instead (core/output/series.hpp).
int info_command(std::ostream& out, const std::string& default_backend = "default", bool series_columns = false);

std::string dpm_version();
std::string dpm_git_hash();

}  // namespace dpm
