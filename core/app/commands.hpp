#pragma once
// What the CLI's subcommands do, as library functions (the CLI stays thin).
#include <iosfwd>
#include <string>
#include <vector>

namespace dpm {

struct RunOptions {
  std::string scene_file;
  std::vector<std::string> overrides;  // --set key=value
  std::string out_dir = "out";
  std::string backend = "default";
  bool quiet = false;
  double status_interval = 5.0;  // s of wall time between status lines (no terminal)
};

// Exit codes (DESIGN §1): 0 ok, 2 invalid input, 3 numerically invalid.
int run_command(const RunOptions& o, std::ostream& out, std::ostream& err);
int check_command(const RunOptions& o, bool name_only, std::ostream& out, std::ostream& err);
int info_command(std::ostream& out, const std::string& default_backend = "default");

std::string dpm_version();
std::string dpm_git_hash();

}  // namespace dpm
