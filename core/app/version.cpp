// The version and source revision of the build (cmake/git_hash.cmake).
#include "core/app/commands.hpp"
#include "dpm_build_config.hpp"
#include "dpm_git_hash.hpp"

#ifndef DPM_VERSION
#define DPM_VERSION "0.0.0"
#endif

namespace dpm {

std::string dpm_version() { return DPM_VERSION; }
std::string dpm_git_hash() { return DPM_GIT_HASH; }
std::string dpm_build_id() { return "dpm " + dpm_version() + " (" + dpm_git_hash() + "), " + DPM_BUILD_CONFIG; }

}  // namespace dpm
