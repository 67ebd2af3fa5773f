// The regression corpus of the scene reader's fuzz target
// (docs/architecture.md, Testing): every file in tests/fuzz/corpus/ (seeds,
// hostile inputs, the inputs that once crashed it, minimised, and a
// coverage-minimised set of what the fuzzer found) and in its other seed
// folders is a valid scene or ends in a SceneError, through the same
// function as the fuzz target. Any other
// exception fails here; a crash or a sanitizer report (the debug preset)
// fails the test process.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/machine_memory.hpp"
#include "tests/fuzz/scene_input.hpp"

namespace fs = std::filesystem;

TEST_CASE("every input of the fuzz corpus is a valid scene or a SceneError", "[scenes][fuzz]") {
  // the corpus and the other seeds of the fuzz target
  std::vector<fs::path> files;
  for (const char* dir : {"tests/fuzz/corpus", "cases", "tests/data/scenes"})
    for (const auto& e : fs::directory_iterator(std::string(DPM_SOURCE_DIR) + "/" + dir))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 100);
  long valid = 0, refused = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    INFO(f.filename().string());
    try {
      dpm::fuzz::check_scene_input(ss.str());
      ++valid;
    } catch (const dpm::SceneError&) {
      ++refused;
    } catch (const std::exception& e) {
      FAIL("escaped the reader: " << e.what());
    } catch (...) {
      FAIL("escaped the reader: an exception that is not a std::exception");
    }
  }
  // the corpus holds both kinds: valid seeds (cases/, docs/scenes.md) and
  // refused inputs
  CHECK(valid > 0);
  CHECK(refused > 0);
}

// ---- hostile inputs made here (too large for files in the corpus) --------

namespace {

std::string read_file(const std::string& rel) {
  std::ifstream in(std::string(DPM_SOURCE_DIR) + "/" + rel, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The complete example of docs/scenes.md.
std::string docs_example() {
  const std::string doc = read_file("docs/scenes.md");
  const std::size_t at = doc.find("```toml", doc.find("## Complete example"));
  const std::size_t begin = doc.find('\n', at) + 1;
  return doc.substr(begin, doc.find("```", begin) - begin);
}

// The positions and lengths of the numbers that are values (after '=', '['
// or ','), outside strings and comments.
std::vector<std::pair<std::size_t, std::size_t>> number_tokens(const std::string& t) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  char before = '\n';
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '#') {
      while (i < t.size() && t[i] != '\n') ++i;
      before = '\n';
    } else if (c == '"') {
      for (++i; i < t.size() && t[i] != '"'; ++i) {
      }
      before = '"';
    } else if ((std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+') &&
               (before == '=' || before == '[' || before == ',')) {
      std::size_t j = i;
      while (j < t.size() && (std::isalnum(static_cast<unsigned char>(t[j])) || std::strchr("+-._", t[j]))) ++j;
      out.emplace_back(i, j - i);
      i = j - 1;
      before = '0';
    } else if (c != ' ' && c != '\t') {
      before = c;
    }
  }
  return out;
}

bool refused(const std::string& text) {
  try {
    dpm::fuzz::check_scene_input(text);
  } catch (const dpm::SceneError&) {
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("NaN and inf in every numeric value of a scene are refused", "[scenes][fuzz]") {
  for (const std::string& base :
       {docs_example(), read_file("cases/bubble_injection.toml"), read_file("cases/settle_3d.toml")}) {
    REQUIRE_NOTHROW(dpm::fuzz::check_scene_input(base));
    const auto tokens = number_tokens(base);
    REQUIRE(tokens.size() >= 20);
    for (const auto& [at, len] : tokens)
      for (const char* v : {"nan", "inf", "-inf", "+nan"}) {
        std::string t = base;
        t.replace(at, len, v);
        INFO(base.substr(base.rfind('\n', at) + 1, 60) << " -> " << v);
        CHECK(refused(t));
      }
  }
}

TEST_CASE("deep nesting, huge strings and keys end in a SceneError with a short message", "[scenes][fuzz]") {
  const std::size_t n = 100000, big = 10 << 20;
  std::string dotted;
  for (std::size_t k = 0; k < n; ++k) dotted += k ? ".a" : "a";
  const std::vector<std::string> inputs = {
      dotted + " = 1\n",
      "[" + dotted + "]\nx = 1\n",
      "a = " + std::string(n, '[') + std::string(n, ']') + "\n",
      [&] {
        std::string t = "a = ";
        for (std::size_t k = 0; k < n; ++k) t += "{b = ";
        return t + "1" + std::string(n, '}') + "\n";
      }(),
      std::string(big, 'k') + " = 1\n",
      std::regex_replace(docs_example(), std::regex("model = \"soft-sphere\""),
                         "model = \"" + std::string(big, 'x') + "\""),
      std::regex_replace(docs_example(), std::regex("density = 2500.0"), "density = \"" + std::string(big, 'x') + "\""),
  };
  for (const std::string& t : inputs) {
    INFO(t.substr(0, 40));
    try {
      dpm::fuzz::check_scene_input(t);
      FAIL("accepted");
    } catch (const dpm::SceneError& e) {
      CHECK(std::string(e.what()).size() < 1000);
    }
  }
  // a 10 MB name of allowed characters is a valid scene
  CHECK_NOTHROW(dpm::fuzz::check_scene_input(std::regex_replace(docs_example(), std::regex("name = \"two_species\""),
                                                                "name = \"" + std::string(big, 'a') + "\"")));
}

TEST_CASE("a scene that needs more memory than the machine has is refused before it is placed", "[scenes][fuzz]") {
  const std::size_t machine = dpm::machine_memory_bytes();
  REQUIRE(machine > 0);
  // species of 1e8 particles each (the largest count), enough of them to
  // exceed the machine's memory
  std::string t = R"([scene]
name = "huge"
dimension = 2
duration = 1.0
[domain]
width = 1000.0
height = 1000.0
[time]
dt = 1e-3
[particles]
)";
  const std::size_t species = machine / (100000000ul * 100ul) + 2;
  for (std::size_t k = 0; k < species; ++k)
    t += "[[particles.species]]\nname = \"s" + std::to_string(k) +
         "\"\ndensity = 2500.0\ndiameter = 1e-3\ncount = 100000000\n"
         "placement = { kind = \"random\", region = [0.0, 1000.0, 0.0, 1000.0] }\n";
  t += "[soft_sphere]\nnormal_stiffness = 1.0\n";
  CHECK_THROWS_WITH(dpm::fuzz::check_scene_input(t),
                    Catch::Contains("key 'particles.species[0].count': the run would need about") &&
                        Catch::Contains("more than this machine has"));
}

TEST_CASE("statistics that need more memory than the machine has are refused, and at most 100 of them",
          "[scenes][fuzz]") {
  const std::size_t machine = dpm::machine_memory_bytes();
  REQUIRE(machine > 0);
  // 1000 species of one particle: an Eulerian grid of 4e6 cells keeps
  // three running sums per species and cell (solids fraction, mass flux x
  // and y), 4e6 x 3000 doubles = 96 GB per entry; enough entries to exceed
  // the machine (at most 100 entries: machines up to 9.6 TB)
  std::string t = R"([scene]
name = "stats"
dimension = 2
duration = 1.0
[domain]
width = 1.0
height = 1.0
[time]
dt = 1e-3
[particles]
)";
  for (int k = 0; k < 1000; ++k)
    t += "[[particles.species]]\nname = \"s" + std::to_string(k) +
         "\"\ndensity = 2500.0\ndiameter = 1e-3\ncount = 1\n"
         "placement = { kind = \"random\", region = [0.0, 1.0, 0.0, 1.0] }\n";
  t += "[soft_sphere]\nnormal_stiffness = 1.0\n";
  const std::string entry = "[[statistics]]\ncells = [2000, 2000]\n";
  const std::size_t per_entry = 4000000ul * 3000ul * sizeof(double);
  const std::size_t entries = machine / per_entry + 2;
  REQUIRE(entries <= 100);
  std::string stats = t;
  for (std::size_t k = 0; k < entries; ++k) stats += entry;
  CHECK_THROWS_WITH(dpm::fuzz::check_scene_input(stats),
                    Catch::Contains("key 'statistics': the run would need about") &&
                        Catch::Contains("[[statistics]]: ") && Catch::Contains("more than this machine has"));
  // one small grid is no memory to speak of; 101 entries are refused by count
  CHECK_NOTHROW(dpm::fuzz::check_scene_input(t + "[[statistics]]\ncells = [2, 2]\n"));
  std::string many = t;
  for (int k = 0; k < 101; ++k) many += "[[statistics]]\ncells = [2, 2]\n";
  CHECK_THROWS_WITH(dpm::fuzz::check_scene_input(many), Catch::Contains("holds 101 entries; at most 100"));
}

TEST_CASE("duplicates among many probes and overlaps among many boundary segments are found", "[scenes][fuzz]") {
  // (the readers keep sets of names and of segment ends: a pairwise
  // comparison of 1e5 entries took minutes)
  const std::size_t n = 20000;
  std::string probes = read_file("cases/gas_jet_2d.toml");
  for (std::size_t k = 0; k < n; ++k)
    probes += "[[probes]]\nkind = \"pressure\"\nname = \"p" + std::to_string(k) + "\"\nposition = [0.01, 0.01]\n";
  CHECK_NOTHROW(dpm::fuzz::check_scene_input(probes));
  CHECK_THROWS_WITH(dpm::fuzz::check_scene_input(probes + "[[probes]]\nkind = \"pressure\"\nname = \"p7\"\n"
                                                          "position = [0.01, 0.01]\n"),
                    Catch::Contains("duplicate probe name \"p7\""));
  std::ostringstream segs;
  segs << "[scene]\nname = \"segments\"\ndimension = 2\nduration = 1e-6\n[domain]\nwidth = 1.0\nheight = 0.1\n"
       << "[time]\ndt = 1e-10\n[gas]\ncells = [" << n << ", 2]\nboundaries = [\n";
  for (std::size_t k = 0; k < n; ++k)
    segs << "{ side = \"bottom\", kind = \"free-slip\", x = [" << std::setprecision(17) << k * (1.0 / n) << ", "
         << (k + 1) * (1.0 / n) << "] },\n";
  const std::string ok = segs.str() + "]\n";
  CHECK_NOTHROW(dpm::fuzz::check_scene_input(ok));
  segs << "{ side = \"bottom\", kind = \"no-slip\", x = [0.5, 0.6] },\n]\n";
  CHECK_THROWS_WITH(dpm::fuzz::check_scene_input(segs.str()), Catch::Contains("overlaps gas.boundaries[10000]"));
}
