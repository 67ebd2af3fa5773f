// The output file (core/output/output_file.hpp): a snapshot writes the same
// number of bytes whatever the number of snapshots before it, and the XDMF
// index stays a complete document that lists each counted snapshot once.
// The bytes are counted by the kernel (/proc/self/io, "wchar": every byte
// this process hands to write(2) and its kin), independently of the code.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/gas/gas_solver.hpp"
#include "core/output/output_file.hpp"
#include "tests/support/helpers.hpp"

using namespace dpm;

namespace {

// bytes written by this process so far; -1 where the kernel does not say
long bytes_written() {
  std::ifstream io("/proc/self/io");
  std::string key;
  long value = -1;
  while (io >> key >> value)
    if (key == "wchar:") return value;
  return -1;
}

Scene output_scene(int snapshots) {
  Scene s;
  s.name = "out_test";
  s.dimension = 2;
  s.domain.width = 0.15;
  s.domain.height = 0.25;
  s.duration = 1.0;
  s.time.output_interval = s.duration / snapshots;
  s.time.series_interval = s.time.output_interval / 2;
  s.particles.species.resize(1);
  s.particles.species[0].name = "glass";
  s.particles.species[0].density = 2500.0;
  s.gas.enabled = true;
  s.gas.nx = 15;
  s.gas.ny = 25;
  return s;
}

HostParticles particles(long n) {
  HostParticles p;
  p.dimension = 2;
  for (long i = 0; i < n; ++i) {
    p.position.push_back(0.01 + 1e-4 * i);
    p.position.push_back(0.02);
    p.velocity.push_back(0.0);
    p.velocity.push_back(-0.5);
    p.angular_velocity.push_back(1.0);
    p.radius.push_back(1e-3);
    p.mass.push_back(1e-5);
    p.species.push_back(0);
    p.id.push_back(static_cast<int>(i));
  }
  return p;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

long count_of(const std::string& text, const std::string& what) {
  long n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("a snapshot writes as many bytes as the first ones, however many came before", "[output]") {
  if (bytes_written() < 0) {
    WARN("/proc/self/io is not readable here: the byte count is not checked");
    return;
  }
  const int C = 1000;
  const Scene s = output_scene(C);
  test::ScratchDir dir("output-bytes");
  GasSpec g = s.gas;
  GasSolver gas(g, s.domain.width, s.domain.height, 1e-4, 0.0);
  const HostParticles p = particles(200);
  const std::vector<std::string> columns = {"time", "kinetic"};
  std::vector<long> bytes;
  {
    OutputFile out(dir.path.string(), s, RunInfo{}, p.size(), columns);
    REQUIRE(out.snapshot_capacity() >= C);
    for (int k = 0; k < C; ++k) {
      const double t = k * s.time.output_interval;
      out.append_series({t, 1.0});
      out.append_series({t + 0.5 * s.time.output_interval, 1.0});
      const long before = bytes_written();
      out.write_snapshot(t, 10L * k, p, &gas);
      bytes.push_back(bytes_written() - before);
    }
    CHECK(out.snapshots_written() == C);
  }
  // the records of a snapshot: 200 particles x (2 + 2 + 1 + 1) doubles and
  // 2 ints, and the gas fields of 15 x 25 cells; the rest is the counts, the
  // metadata of the flushes and the snapshot's grid in the XDMF index
  const long records = 200 * (6 * 8 + 2 * 4) + 16 + (15 * 25 * (2 + 2) + 16 * 25 + 15 * 26) * 8;
  INFO("snapshot 10: " << bytes[10] << " B, 500: " << bytes[500] << " B, 990: " << bytes[990] << " B");
  CHECK(bytes[10] >= records);
  // the snapshot's number and time have more digits later on: a few bytes
  // per hyperslab of its XDMF grid, nothing that grows with the history
  CHECK(std::labs(bytes[500] - bytes[10]) <= 128);
  CHECK(std::labs(bytes[990] - bytes[10]) <= 128);
  CHECK(bytes[990] < 2 * records);
}

TEST_CASE("the XDMF index is a complete document with each counted snapshot once", "[output]") {
  const Scene s = output_scene(8);
  test::ScratchDir dir("output-xdmf");
  GasSpec g = s.gas;
  GasSolver gas(g, s.domain.width, s.domain.height, 1e-4, 0.0);
  const HostParticles p = particles(3);
  OutputFile out(dir.path.string(), s, RunInfo{}, p.size(), {"time"});
  const std::string tail = "</Grid>\n</Domain>\n</Xdmf>\n";
  for (int k = 0; k <= 3; ++k) {
    const std::string x = read_text(out.xdmf_path());
    // before snapshot k is written: k grids, then the closing tags
    CHECK(count_of(x, "<Time ") == k);
    CHECK(count_of(x, "CollectionType=\"Spatial\"") == k);
    CHECK(count_of(x, "<Grid Name=\"particles\" GridType=\"Uniform\">") == k);
    CHECK(count_of(x, "<Grid Name=\"gas\" GridType=\"Uniform\">") == k);
    CHECK(count_of(x, "CollectionType=\"Temporal\"") == 1);
    REQUIRE(x.size() > tail.size());
    CHECK(x.substr(x.size() - tail.size()) == tail);
    CHECK(count_of(x, "</Xdmf>") == 1);
    if (k > 0) {
      // the last grid is snapshot k - 1 at its time, pointing at record k - 1
      const std::string name = "<Grid Name=\"snapshot_" + std::to_string(k - 1) + "\"";
      CHECK(count_of(x, name) == 1);
      const size_t at = x.find(name);
      REQUIRE(at != std::string::npos);
      std::ostringstream time;
      time.precision(17);
      time << (k - 1) * 0.125;
      CHECK(x.find("<Time Value=\"" + time.str() + "\"/>", at) != std::string::npos);
      CHECK(x.find(">" + std::to_string(k - 1) + " 0 0 1 1 1 1 3 2<", at) != std::string::npos);  // position slab
    }
    if (k < 3) out.write_snapshot(k * 0.125, k, p, &gas);
  }
}
