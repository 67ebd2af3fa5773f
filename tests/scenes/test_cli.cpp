// CLI behaviour: subcommands, exit codes, bad options.
#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/helpers.hpp"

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

TEST_CASE("docs/output.md lists the time-series columns of the series table", "[cli][docs]") {
  // the column lists are generated from core/output/series.hpp
  // (scripts/update-docs); a column added to the table without its
  // documentation, or a document edited by hand, fails here
  auto r = run_dpm("info --series-columns");
  REQUIRE(r.exit_code == 0);
  std::ifstream in(source_file("docs/output.md"));
  std::stringstream doc;
  doc << in.rdbuf();
  const std::regex block("<!-- series:(\\w+) -->[\\s\\S]*?<!-- /series:\\1 -->");
  int blocks = 0;
  for (std::sregex_iterator it(r.output.begin(), r.output.end(), block), end; it != end; ++it, ++blocks) {
    INFO("block " << (*it)[1] << ": run scripts/update-docs");
    CHECK(doc.str().find(it->str()) != std::string::npos);
  }
  CHECK(blocks == 4);  // particles, coupled, gas, probes
}
