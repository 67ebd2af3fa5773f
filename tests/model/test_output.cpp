// The output file (core/output/output_file.hpp): a snapshot writes the same
// number of bytes whatever the number of snapshots before it, and the XDMF
// index stays a complete document that lists each counted snapshot once.
// Snapshots of varying particle counts (docs/output.md, "Particle counts"):
// their counts, their fill rows, their XDMF grids (parsed by a small XML
// reader of the test's own), a resume, and a count above the capacity.
// The bytes are counted by the kernel (/proc/self/io, "wchar": every byte
// this process hands to write(2) and its kin), independently of the code.
#include <catch2/catch.hpp>

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/gas/gas_solver.hpp"
#include "core/output/output_file.hpp"
#include "tests/support/h5read.hpp"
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

// n particles of ids first, first + 1, ...; particle `id` at x = 0.01 + 1e-4 id
HostParticles particles(long n, int first = 0) {
  HostParticles p;
  p.dimension = 2;
  for (long i = 0; i < n; ++i) {
    const int id = first + static_cast<int>(i);
    p.position.push_back(0.01 + 1e-4 * id);
    p.position.push_back(0.02);
    p.velocity.push_back(0.0);
    p.velocity.push_back(-0.5);
    p.angular_velocity.push_back(1.0);
    p.radius.push_back(1e-3);
    p.mass.push_back(1e-5);
    p.species.push_back(0);
    p.id.push_back(id);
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

// An element of an XML document: its name, attributes, children and text.
struct XmlNode {
  std::string name, text;
  std::map<std::string, std::string> attr;
  std::vector<XmlNode> children;
  std::vector<const XmlNode*> all(const std::string& child) const {
    std::vector<const XmlNode*> v;
    for (const auto& c : children)
      if (c.name == child) v.push_back(&c);
    return v;
  }
  const XmlNode& one(const std::string& child) const {
    const auto v = all(child);
    if (v.size() != 1) throw std::runtime_error("<" + name + "> has " + std::to_string(v.size()) + " <" + child + ">");
    return *v[0];
  }
};

// A small XML reader, enough for the XDMF index: an optional declaration,
// one root element, elements with double-quoted attributes and text. It
// throws on a document that is not well-formed: a tag that is not closed
// or is closed out of order, an attribute without a quoted value or given
// twice, anything after the root element.
class XmlReader {
 public:
  explicit XmlReader(const std::string& s) : s_(s) {}
  XmlNode document() {
    space();
    if (s_.compare(i_, 5, "<?xml") == 0) {
      const size_t e = s_.find("?>", i_);
      if (e == std::string::npos) fail("the declaration does not end");
      i_ = e + 2;
    }
    space();
    XmlNode root = element();
    space();
    if (i_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("not well-formed XML at byte " + std::to_string(i_) + ": " + why);
  }
  void space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  std::string name() {
    const size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == ':')) ++i_;
    if (b == i_) fail("a name expected");
    return s_.substr(b, i_ - b);
  }
  XmlNode element() {
    if (i_ >= s_.size() || s_[i_] != '<') fail("'<' expected");
    ++i_;
    XmlNode n;
    n.name = name();
    for (;;) {  // attributes
      space();
      if (i_ >= s_.size()) fail("the tag <" + n.name + " does not end");
      if (s_.compare(i_, 2, "/>") == 0) {
        i_ += 2;
        return n;
      }
      if (s_[i_] == '>') {
        ++i_;
        break;
      }
      const std::string a = name();
      space();
      if (i_ >= s_.size() || s_[i_] != '=') fail("the attribute " + a + " has no value");
      ++i_;
      space();
      if (i_ >= s_.size() || s_[i_] != '"') fail("the value of " + a + " is not quoted");
      const size_t e = s_.find('"', i_ + 1);
      if (e == std::string::npos) fail("the value of " + a + " does not end");
      if (!n.attr.emplace(a, s_.substr(i_ + 1, e - i_ - 1)).second) fail("the attribute " + a + " is repeated");
      i_ = e + 1;
    }
    for (;;) {  // text and children up to the closing tag
      const size_t lt = s_.find('<', i_);
      if (lt == std::string::npos) fail("<" + n.name + "> is not closed");
      const std::string text = s_.substr(i_, lt - i_);
      if (text.find_first_of(">&") != std::string::npos) fail("a '>' or '&' in the text of <" + n.name + ">");
      n.text += text;
      i_ = lt;
      if (s_.compare(i_, 2, "</") == 0) {
        i_ += 2;
        const std::string c = name();
        if (c != n.name) fail("</" + c + "> closes <" + n.name + ">");
        space();
        if (i_ >= s_.size() || s_[i_] != '>') fail("the closing tag </" + c + " does not end");
        ++i_;
        return n;
      }
      n.children.push_back(element());
    }
  }
  const std::string& s_;
  size_t i_ = 0;
};

// The snapshots (spatial collections) of an XDMF index, after checking it
// is well-formed, with the frame Xdmf > Domain > one temporal collection,
// each snapshot k named snapshot_k and holding its time before its grids.
std::vector<XmlNode> xdmf_snapshots(const std::string& path) {
  const std::string text = read_text(path);
  const XmlNode root = XmlReader(text).document();
  REQUIRE(root.name == "Xdmf");
  const XmlNode& series = root.one("Domain").one("Grid");
  REQUIRE(series.attr.at("CollectionType") == "Temporal");
  std::vector<XmlNode> snaps = series.children;
  for (size_t k = 0; k < snaps.size(); ++k) {
    const XmlNode& g = snaps[k];
    INFO("snapshot " << k);
    REQUIRE(g.name == "Grid");
    CHECK(g.attr.at("Name") == "snapshot_" + std::to_string(k));
    CHECK(g.attr.at("GridType") == "Collection");
    CHECK(g.attr.at("CollectionType") == "Spatial");
    REQUIRE_FALSE(g.children.empty());
    CHECK(g.children[0].name == "Time");  // the schema's order: Time, then the grids
    for (size_t c = 1; c < g.children.size(); ++c) CHECK(g.children[c].name == "Grid");
  }
  return snaps;
}

// The uniform grid `name` of snapshot `g`, nullptr when it has none.
const XmlNode* grid_of(const XmlNode& g, const std::string& name) {
  for (const XmlNode* c : g.all("Grid"))
    if (c->attr.at("Name") == name) return c;
  return nullptr;
}

// Checks that the particle grid `pg` of snapshot k lists the first n rows
// of the records of a 2-D file of capacity C x N: the topology, and every
// hyperslab (the geometry's and each attribute's) with its start, count
// and the dataset's full extent.
void check_particle_grid(const XmlNode& pg, long k, long n, long C, long N) {
  INFO("particle grid of snapshot " << k << ", " << n << " particles");
  const XmlNode& topo = pg.one("Topology");
  CHECK(topo.attr.at("TopologyType") == "Polyvertex");
  CHECK(topo.attr.at("NumberOfElements") == std::to_string(n));
  std::vector<const XmlNode*> slabs = {&pg.one("Geometry").one("DataItem")};
  for (const XmlNode* a : pg.all("Attribute")) slabs.push_back(&a->one("DataItem"));
  CHECK(slabs.size() == 7);  // position; velocity_x, velocity_y, angular_velocity, radius, species, id
  for (const XmlNode* slab : slabs) {
    CHECK(slab->attr.at("ItemType") == "HyperSlab");
    REQUIRE(slab->children.size() == 2);
    const std::string dims = slab->attr.at("Dimensions");
    const std::string sel = slab->children[0].text, data = slab->children[1].attr.at("Dimensions");
    INFO(dims << " | " << sel << " | " << data << " | " << slab->children[1].text);
    std::istringstream d(dims);
    long rows = -1;
    d >> rows;
    CHECK(rows == n);
    std::istringstream ds(data);
    long c = -1, extent = -1;
    ds >> c >> extent;
    CHECK(c == C);
    CHECK(extent == N);
    // start (k, 0, ...), stride 1, count (1, n, ...)
    std::istringstream ss(sel);
    std::vector<long> v;
    for (long x; ss >> x;) v.push_back(x);
    REQUIRE((v.size() == 9 || v.size() == 6));
    const size_t r = v.size() / 3;
    CHECK(v[0] == k);
    CHECK(v[1] == 0);
    CHECK(v[2 * r] == 1);
    CHECK(v[2 * r + 1] == n);
  }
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

TEST_CASE("snapshots of varying particle counts hold their own particles, the rest fill", "[output]") {
  const Scene s = output_scene(8);
  test::ScratchDir dir("output-varying");
  GasSpec g = s.gas;
  GasSolver gas(g, s.domain.width, s.domain.height, 1e-4, 0.0);
  const long N = 5;
  // snapshot k: counts[k] particles with ids from first[k]
  const std::vector<long> counts = {5, 3, 0, 4};
  const std::vector<int> first = {0, 10, 0, 20};
  std::string path, xdmf_after_3;
  long C = 0;
  {
    OutputFile out(dir.path.string(), s, RunInfo{}, N, {"time"});
    CHECK(out.particle_capacity() == N);
    C = out.snapshot_capacity();
    path = out.path();
    for (size_t k = 0; k < counts.size(); ++k) {
      out.write_snapshot(0.125 * k, static_cast<long>(k), particles(counts[k], first[k]), &gas);
      if (k == 2) xdmf_after_3 = read_text(out.xdmf_path());
    }
    // more particles than the capacity: refused, naming it, and nothing counted
    CHECK_THROWS_WITH(out.write_snapshot(0.5, 4, particles(N + 1), &gas),
                      Catch::Contains("6 particles") && Catch::Contains("particle capacity is 5"));
    CHECK(out.snapshots_written() == 4);
  }
  REQUIRE(C == 10);  // floor(1 / 0.125) + 2

  // the counts, 0 beyond the snapshots written
  const auto pc = test::read_doubles(path, "snapshots/particle_count");
  REQUIRE(pc.size() == static_cast<size_t>(C));
  for (long k = 0; k < C; ++k) CHECK(pc[k] == (k < 4 ? counts[k] : 0));
  CHECK(test::read_count(path, "snapshots/count") == 4);

  // rows 0 .. n_k - 1 the particles, the rest the fill: NaN, -1 for ids and species
  const auto pos = test::read_doubles(path, "particles/position");
  const auto rad = test::read_doubles(path, "particles/radius");
  const auto ids = test::read_doubles(path, "particles/id");
  const auto spc = test::read_doubles(path, "particles/species");
  const auto spin = test::read_doubles(path, "particles/angular_velocity");
  REQUIRE(pos.size() == static_cast<size_t>(C * N * 2));
  for (size_t k = 0; k < counts.size(); ++k)
    for (long i = 0; i < N; ++i) {
      INFO("snapshot " << k << ", row " << i);
      const size_t at = k * N + i;
      if (i < counts[k]) {
        const int id = first[k] + static_cast<int>(i);
        CHECK(ids[at] == id);
        CHECK(spc[at] == 0);
        CHECK(pos[2 * at] == 0.01 + 1e-4 * id);
        CHECK(pos[2 * at + 1] == 0.02);
        CHECK(rad[at] == 1e-3);
        CHECK(spin[at] == 1.0);
      } else {
        CHECK(ids[at] == -1);
        CHECK(spc[at] == -1);
        CHECK(std::isnan(pos[2 * at]));
        CHECK(std::isnan(pos[2 * at + 1]));
        CHECK(std::isnan(rad[at]));
        CHECK(std::isnan(spin[at]));
      }
    }

  // the XDMF index: snapshot k lists its n_k particles; the one without
  // particles keeps its gas grid and has no particle grid
  auto check_index = [&](const std::vector<long>& want) {
    const std::vector<XmlNode> snaps = xdmf_snapshots(dir.file("out_test.xdmf"));
    REQUIRE(snaps.size() == want.size());
    for (size_t k = 0; k < want.size(); ++k) {
      INFO("snapshot " << k);
      CHECK(grid_of(snaps[k], "gas") != nullptr);
      const XmlNode* pg = grid_of(snaps[k], "particles");
      if (want[k] == 0) {
        CHECK(pg == nullptr);
        CHECK(snaps[k].all("Grid").size() == 1);
      } else {
        REQUIRE(pg != nullptr);
        check_particle_grid(*pg, static_cast<long>(k), want[k], C, N);
      }
    }
  };
  check_index(counts);

  // resume after snapshot 2: the index rebuilt from the file's counts is the
  // one the run had written then; snapshot 3 written again with 2 particles
  // (it had 4) leaves no row of the earlier record
  {
    OutputResume at;
    at.snapshots = 3;
    OutputFile out(dir.path.string(), s, N, {"time"}, at);
    CHECK(read_text(out.xdmf_path()) == xdmf_after_3);
    check_index({5, 3, 0});
    out.write_snapshot(0.375, 3, particles(2, 30), &gas);
  }
  check_index({5, 3, 0, 2});
  const auto pc2 = test::read_doubles(path, "snapshots/particle_count");
  CHECK(pc2[3] == 2);
  const auto ids2 = test::read_doubles(path, "particles/id");
  const auto pos2 = test::read_doubles(path, "particles/position");
  CHECK(ids2[3 * N + 0] == 30);
  CHECK(ids2[3 * N + 1] == 31);
  for (long i = 2; i < N; ++i) {
    CHECK(ids2[3 * N + i] == -1);
    CHECK(std::isnan(pos2[2 * (3 * N + i)]));
  }
  // a resume with a capacity other than the file's is refused
  OutputResume at;
  at.snapshots = 2;
  CHECK_THROWS_WITH(OutputFile(dir.path.string(), s, N + 1, {"time"}, at), Catch::Contains("layout"));
}

TEST_CASE("a dry scene's snapshot without particles is a time without grids in the XDMF index", "[output]") {
  Scene s = output_scene(8);
  s.gas.enabled = false;
  test::ScratchDir dir("output-dry-empty");
  OutputFile out(dir.path.string(), s, RunInfo{}, 3, {"time"});
  out.write_snapshot(0.0, 0, particles(3));
  out.write_snapshot(0.125, 1, particles(0));
  out.write_snapshot(0.25, 2, particles(1, 2));
  const std::vector<XmlNode> snaps = xdmf_snapshots(out.xdmf_path());
  REQUIRE(snaps.size() == 3);
  REQUIRE(grid_of(snaps[0], "particles") != nullptr);
  check_particle_grid(*grid_of(snaps[0], "particles"), 0, 3, out.snapshot_capacity(), 3);
  CHECK(snaps[1].children.size() == 1);  // its time only
  CHECK(snaps[1].one("Time").attr.at("Value") == "0.125");
  REQUIRE(grid_of(snaps[2], "particles") != nullptr);
  check_particle_grid(*grid_of(snaps[2], "particles"), 2, 1, out.snapshot_capacity(), 3);
  CHECK(grid_of(snaps[2], "gas") == nullptr);
}

TEST_CASE("the test's XML reader refuses documents that are not well-formed", "[output]") {
  // the reader above is what the XDMF checks rest on
  CHECK_NOTHROW(XmlReader("<?xml version=\"1.0\" ?>\n<a x=\"1\"><b/>t<c></c></a>\n").document());
  for (const char* bad :
       {"<a><b></a></b>", "<a>", "<a x=1></a>", "<a x=\"1\" x=\"2\"/>", "<a/><b/>", "<a>x > y</a>", "<a x=\"1></a>"}) {
    INFO(bad);
    CHECK_THROWS_WITH(XmlReader(bad).document(), Catch::Contains("not well-formed"));
  }
}
