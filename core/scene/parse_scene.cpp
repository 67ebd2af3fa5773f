// Reading a scene file: the TOML text, the --set overrides, then the tables
// in order (core/scene/readers.hpp). docs/scenes.md is the user-facing schema.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/scene/readers.hpp"
#include "core/scene/toml_node.hpp"
#include "core/steppers/memory_estimate.hpp"

namespace dpm {

namespace {

// ---- --set overrides -------------------------------------------------------

// The components of "a.b.c" (none may be empty).
std::vector<std::string> key_path(const std::string& spec, const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string p;
  while (std::getline(ss, p, '.')) {
    if (p.empty()) throw SceneError("--set '" + spec + "': empty component in key path");
    parts.push_back(p);
  }
  return parts;
}

// Entry `p` of array `a`, which the path names as the child of `parent`.
std::size_t array_index(const std::string& spec, const toml::array& a, const std::string& p,
                        const std::string& parent) {
  char* end = nullptr;
  const long idx = std::strtol(p.c_str(), &end, 10);
  if (p.empty() || *end != '\0' || idx < 0 || static_cast<size_t>(idx) >= a.size())
    throw SceneError("--set '" + spec + "': '" + p + "' is not a valid index of '" + parent + "'");
  return static_cast<std::size_t>(idx);
}

// The node that holds the last component: tables along the path are created
// when missing, arrays are indexed by number.
toml::node* override_parent(toml::table& root, const std::string& spec, const std::vector<std::string>& parts) {
  toml::node* cur = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (auto t = cur->as_table()) {
      if (!t->get(p)) t->insert(p, toml::table{});
      cur = t->get(p);
    } else if (auto a = cur->as_array()) {
      cur = a->get(array_index(spec, *a, p, parts[i - 1]));
    } else {
      throw SceneError("--set '" + spec + "': '" + parts[i - 1] + "' is not a table");
    }
  }
  return cur;
}

// key.path=value: the value in TOML syntax, a bare word as a string.
void apply_override(toml::table& root, const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw SceneError("--set '" + spec + "': expected key.path=value");
  const std::string value = spec.substr(eq + 1);
  const std::vector<std::string> parts = key_path(spec, spec.substr(0, eq));
  if (parts.size() > 64)
    throw SceneError("--set '" + spec.substr(0, 80) + "...': a key path of more than 64 components");
  toml::table parsed;
  bool is_toml = true;
  try {
    const std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    is_toml = false;
  }
  toml::node* cur = override_parent(root, spec, parts);
  if (auto t = cur->as_table()) {
    if (is_toml) parsed.get("v")->visit([&](auto&& v) { t->insert_or_assign(parts.back(), v); });
    else t->insert_or_assign(parts.back(), value);
  } else if (auto a = cur->as_array(); a && parts.size() >= 2) {
    // one entry of an array, e.g. particles.species.0.placement.region.1=0.1
    auto pos = a->cbegin() + static_cast<long>(array_index(spec, *a, parts.back(), parts[parts.size() - 2]));
    if (is_toml) parsed.get("v")->visit([&](auto&& v) { a->replace(pos, v); });
    else a->replace(pos, value);
  } else {
    throw SceneError("--set '" + spec + "': the parent of '" + parts.back() + "' is not a table");
  }
}

// ---- nesting depth ----------------------------------------------------------

// A key of more components than any scene has ([a.b.c] or a.b.c = ...): the
// TOML library builds, prints and frees its tables recursively, and a
// dotted key of 1e5 components overflows the stack. Arrays and inline tables
// it limits itself (256 levels). Outside strings and comments, the dots of a
// run of key characters are counted; a float or a date has one at most.
void check_key_depth(const std::string& text, const std::string& label) {
  constexpr int kMaxDots = 63;
  int dots = 0;
  long line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (c == '#') {  // a comment, to the end of the line
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
      dots = 0;
    } else if (c == '"' || c == '\'') {  // a string (quoted key parts too): skipped whole
      const bool multi = text.compare(i, 3, std::string(3, c)) == 0;
      const std::string close = multi ? std::string(3, c) : std::string(1, c);
      std::size_t j = i + close.size();
      for (; j < text.size(); ++j) {
        if (text[j] == '\n') ++line;
        if (c == '"' && text[j] == '\\') {
          ++j;
          continue;
        }
        if (text.compare(j, close.size(), close) == 0) break;
        if (!multi && text[j] == '\n') break;  // unterminated: the parser reports it
      }
      i = std::min(text.size(), j + close.size()) - 1;
    } else if (c == '.') {
      if (++dots > kMaxDots) {
        std::ostringstream o;
        o << label << ":" << line << ": a key of more than " << kMaxDots + 1
          << " dotted components (no scene key nests deeper than 4)";
        throw SceneError(o.str());
      }
    } else if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == ' ' || c == '\t')) {
      dots = 0;
    }
  }
}

}  // namespace

Scene parse_scene_text(const std::string& text, const std::string& label, const std::vector<std::string>& overrides) {
  check_key_depth(text, label);
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(label));
  } catch (const toml::parse_error& e) {
    std::ostringstream o;
    o << label << ":" << e.source().begin.line << ": TOML syntax error: " << e.description();
    throw SceneError(o.str());
  }
  for (const auto& ov : overrides) apply_override(root, ov);

  Scene s;
  s.path = label;
  {
    std::ostringstream o;
    o << root;
    s.text = o.str();
  }
  TableReader top(reader_node(&root), "", label);
  read_scene_table(top, s);
  read_domain(top, s);
  const long dt_line = read_time(top, s);
  read_gas(top, s, dt_line);
  read_particles(top, s);
  read_collisions(top, s);
  read_soft_sphere(top, s);
  read_hard_sphere(top, s);
  read_effects(top, s);
  read_probes(top, s);
  read_statistics(top, s);
  read_tracers(top, s);
  top.finish();
  // last: a scene that needs more memory than the machine has is refused
  // before the placement or the run allocates it
  check_memory(s);
  return s;
}

Scene parse_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene_text(ss.str(), path, overrides);
}

}  // namespace dpm
