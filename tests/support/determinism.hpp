#pragma once
// Bitwise determinism checks shared by the run tests of both particle
// models: one scene on 1 and 2 OpenMP threads and on the Serial backend.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "tests/support/h5read.hpp"
#include "tests/support/helpers.hpp"

namespace dpm::test {

// The two files hold the same snapshots (more than two) and the same bits
// in every listed dataset; unwritten capacity holds NaN in both.
inline void require_bitwise_equal(const std::string& a, const std::string& b, const std::vector<std::string>& columns) {
  REQUIRE(read_count(a, "snapshots/count") == read_count(b, "snapshots/count"));
  REQUIRE(read_count(a, "snapshots/count") > 2);
  for (const auto& name : columns) {
    auto va = read_doubles(a, name), vb = read_doubles(b, name);
    REQUIRE(va.size() == vb.size());
    long diff = 0;
    for (size_t i = 0; i < va.size(); ++i)
      if (!(va[i] == vb[i]) && !(std::isnan(va[i]) && std::isnan(vb[i]))) ++diff;
    INFO(name);
    CHECK(diff == 0);
  }
}

// Runs scene `text` (scene.name = name) in `dir` with --threads 1, --threads
// 2 and --backend serial and requires the listed datasets bitwise equal.
// Returns the path of the 1-thread output file.
inline std::string check_determinism(const ScratchDir& dir, const std::string& text, const std::string& name,
                                     const std::vector<std::string>& columns) {
  std::string scene = dir.write(name + ".toml", text);
  auto r1 = run_dpm("run " + scene + " -q --threads 1 --out " + dir.file("t1"));
  auto r2 = run_dpm("run " + scene + " -q --threads 2 --out " + dir.file("t2"));
  auto rs = run_dpm("run " + scene + " -q --backend serial --out " + dir.file("serial"));
  INFO(r1.output + r2.output + rs.output);
  REQUIRE(r1.exit_code == 0);
  REQUIRE(r2.exit_code == 0);
  REQUIRE(rs.exit_code == 0);
  const std::string f = "/" + name + ".h5";
  require_bitwise_equal(dir.file("t1") + f, dir.file("t2") + f, columns);
  require_bitwise_equal(dir.file("t1") + f, dir.file("serial") + f, columns);
  return dir.file("t1") + f;
}

}  // namespace dpm::test
