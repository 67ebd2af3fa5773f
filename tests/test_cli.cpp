// CLI behaviour: subcommands, exit codes, bad options.
#include <catch2/catch.hpp>

#include "helpers.hpp"

using namespace dpm::test;

TEST_CASE("dpm info names version, backends and precision", "[cli]") {
  auto r = run_dpm("info");
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("dpm ") != std::string::npos);
  CHECK(r.output.find("backends:") != std::string::npos);
  CHECK(r.output.find("double") != std::string::npos);
}

TEST_CASE("dpm check accepts the default scene and prints derived quantities", "[cli]") {
  auto r = run_dpm("check " + source_file("cases/settle_2d.toml"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("particles: 2400") != std::string::npos);
  CHECK(r.output.find("contact time") != std::string::npos);
  CHECK(r.output.find("expected memory") != std::string::npos);
}

TEST_CASE("unknown options and missing scenes give exit code 2", "[cli]") {
  CHECK(run_dpm("run --no-such-option x.toml").exit_code == 2);
  CHECK(run_dpm("frobnicate").exit_code == 2);
  auto r = run_dpm("check /nonexistent/scene.toml");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("cannot open") != std::string::npos);
}
