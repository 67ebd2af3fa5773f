// CLI behaviour: subcommands, exit codes, bad options.
#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <sstream>

#include "core/app/thread_count.hpp"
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
  CHECK(blocks == 6);  // particles, coupled, open, gas, probes, segregation
}

TEST_CASE("run's default thread count: the cores idle at its start, rounded, at least 1, at most the cores", "[cli]") {
  // the rule: a core more than half busy counts as busy
  CHECK(dpm::threads_for_idle_cores(2.0, 2) == 2);
  CHECK(dpm::threads_for_idle_cores(1.6, 2) == 2);
  CHECK(dpm::threads_for_idle_cores(1.4, 2) == 1);
  CHECK(dpm::threads_for_idle_cores(0.95, 2) == 1);  // one CPU-bound process beside the run
  CHECK(dpm::threads_for_idle_cores(0.0, 2) == 1);
  CHECK(dpm::threads_for_idle_cores(3.9, 2) == 2);  // idle cores outside the affinity mask
  CHECK(dpm::threads_for_idle_cores(11.7, 16) == 12);
  // the measurement: /proc/stat read, the count within the rule's range
  const dpm::ThreadChoice c = dpm::choose_thread_count(0.05);
  INFO("idle " << c.idle << " of " << c.cores << " cores");
  CHECK(c.cores >= 1);
  CHECK(c.threads >= 1);
  CHECK(c.threads <= c.cores);
  CHECK(c.idle >= 0.0);
  CHECK(c.threads == dpm::threads_for_idle_cores(c.idle, c.cores));
  CHECK(c.note.empty() == (c.threads == c.cores));
}
