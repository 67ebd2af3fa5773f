// One table of a scene file, read key by key (core/scene/table_reader.hpp).
#include "core/scene/table_reader.hpp"

#include <cmath>
#include <sstream>
#include <utility>

#include "core/common/format.hpp"
#include "core/scene/toml_node.hpp"

namespace dpm {

namespace {

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

// A key or value as a message quotes it: at most 100 characters.
std::string shortened(const std::string& v) {
  if (v.size() <= 100) return v;
  return v.substr(0, 60) + "... (" + std::to_string(v.size()) + " characters)";
}

const toml::table& as_table(const TableReader::Node* t) { return *toml_node(t)->as_table(); }

}  // namespace

TableReader::TableReader(const Node* table, std::string prefix, std::string file)
    : t_(table), prefix_(std::move(prefix)), file_(std::move(file)) {}

void TableReader::fail_node(const std::string& key, const std::string& msg, const Node* n) const {
  long line = 0;
  if (n) line = static_cast<long>(toml_node(n)->source().begin.line);
  else if (!prefix_.empty()) line = this->line();
  std::ostringstream o;
  o << file_;
  if (line > 0) o << ":" << line;
  o << ": key '" << shortened(full(key)) << "': " << msg;
  throw SceneError(o.str());
}

void TableReader::fail(const std::string& key, const std::string& msg) const { fail_node(key, msg, peek(key)); }

void TableReader::fail_at_entry(const std::string& key, std::size_t index, const std::string& msg) const {
  const toml::node* a = toml_node(peek(key));
  const toml::node* at = a && a->as_array() ? a->as_array()->get(index) : a;
  const TableReader entry(t_, "", file_);
  entry.fail_node(full(key) + "[" + std::to_string(index) + "]", msg, reader_node(at));
}

long TableReader::line() const { return static_cast<long>(as_table(t_).source().begin.line); }
long TableReader::line_of(const std::string& key) const {
  const Node* n = peek(key);
  return n ? static_cast<long>(toml_node(n)->source().begin.line) : 0;
}

const TableReader::Node* TableReader::peek(const std::string& key) const { return reader_node(as_table(t_).get(key)); }
const TableReader::Node* TableReader::node(const std::string& key) {
  used_.insert(key);
  return peek(key);
}
bool TableReader::has(const std::string& key) const { return as_table(t_).contains(key); }

double TableReader::number(const std::string& key, std::optional<double> def, double lo, double hi, bool lo_open,
                           const char* unit) {
  const Node* nn = node(key);
  if (!nn) {
    if (!def) fail(key, "is required");
    return *def;
  }
  const toml::node* n = toml_node(nn);
  double v;
  if (auto f = n->as_floating_point()) v = f->get();
  else if (auto i = n->as_integer()) v = static_cast<double>(i->get());
  else fail_node(key, std::string("must be a number, got ") + type_name(*n), nn);
  if (!std::isfinite(v)) fail_node(key, "must be finite", nn);
  if (v < lo || (lo_open && v == lo) || v > hi) {
    std::string range = std::string(lo_open ? "(" : "[") + fmt(lo) + ", " +
                        (hi == std::numeric_limits<double>::max() ? std::string("inf") : fmt(hi)) + "]";
    fail_node(key, "must lie in " + range + (unit[0] ? std::string(" ") + unit : "") + ", got " + fmt(v), nn);
  }
  return v;
}

long TableReader::integer(const std::string& key, std::optional<long> def, long lo, long hi) {
  const Node* nn = node(key);
  if (!nn) {
    if (!def) fail(key, "is required");
    return *def;
  }
  auto i = toml_node(nn)->as_integer();
  if (!i) fail_node(key, std::string("must be an integer, got ") + type_name(*toml_node(nn)), nn);
  long v = static_cast<long>(i->get());
  if (v < lo || v > hi)
    fail_node(key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v),
              nn);
  return v;
}

bool TableReader::boolean(const std::string& key, bool def) {
  const Node* nn = node(key);
  if (!nn) return def;
  auto b = toml_node(nn)->as_boolean();
  if (!b) fail_node(key, std::string("must be true or false, got ") + type_name(*toml_node(nn)), nn);
  return b->get();
}

std::string TableReader::string(const std::string& key, std::optional<std::string> def,
                                const std::vector<std::string>& choices) {
  const Node* nn = node(key);
  if (!nn) {
    if (!def) fail(key, "is required");
    return *def;
  }
  auto s = toml_node(nn)->as_string();
  if (!s) fail_node(key, std::string("must be a string, got ") + type_name(*toml_node(nn)), nn);
  std::string v = s->get();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string c;
    for (auto& x : choices) c += (c.empty() ? "\"" : ", \"") + x + "\"";
    fail_node(key, "must be one of " + c + ", got \"" + shortened(v) + "\"", nn);
  }
  if (choices.empty() && v.empty()) fail_node(key, "must not be empty", nn);
  return v;
}

std::vector<double> TableReader::numbers(const std::string& key, std::size_t count_a, std::size_t count_b) {
  const Node* nn = node(key);
  if (!nn) fail(key, "is required");
  auto a = toml_node(nn)->as_array();
  if (!a) fail_node(key, std::string("must be an array of numbers, got ") + type_name(*toml_node(nn)), nn);
  std::vector<double> v;
  for (auto& e : *a) {
    if (auto f = e.as_floating_point()) v.push_back(f->get());
    else if (auto i = e.as_integer()) v.push_back(static_cast<double>(i->get()));
    else fail_node(key, "must contain numbers only", nn);
    if (!std::isfinite(v.back())) fail_node(key, "must contain finite numbers", nn);
  }
  if (v.size() != count_a && v.size() != count_b) {
    std::string want = std::to_string(count_a) + (count_b != count_a ? " or " + std::to_string(count_b) : "");
    fail_node(key, "must have " + want + " entries, got " + std::to_string(v.size()), nn);
  }
  return v;
}

std::size_t TableReader::array_size(const std::string& key) const {
  const Node* nn = peek(key);
  if (!nn) return 0;
  auto a = toml_node(nn)->as_array();
  return a ? a->size() : 1;
}

std::vector<long> TableReader::integers(const std::string& key, std::size_t count, long lo, long hi) {
  const Node* nn = node(key);
  if (!nn) fail(key, "is required");
  auto a = toml_node(nn)->as_array();
  if (!a) fail_node(key, std::string("must be an array of integers, got ") + type_name(*toml_node(nn)), nn);
  std::vector<long> v;
  for (auto& e : *a) {
    auto i = e.as_integer();
    if (!i) fail_node(key, "must contain integers only", nn);
    v.push_back(static_cast<long>(i->get()));
    if (v.back() < lo || v.back() > hi)
      fail_node(key,
                "entries must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                    std::to_string(v.back()),
                nn);
  }
  if (v.size() != count)
    fail_node(key, "must have " + std::to_string(count) + " entries, got " + std::to_string(v.size()), nn);
  return v;
}

std::optional<std::vector<std::string>> TableReader::string_pair(const std::string& key) {
  const Node* nn = node(key);
  if (!nn) return std::nullopt;
  auto na = toml_node(nn)->as_array();
  if (!na || na->size() != 2 || !(*na)[0].is_string() || !(*na)[1].is_string())
    fail_node(key, "must be an array of two strings", nn);
  return std::vector<std::string>{*(*na)[0].value<std::string>(), *(*na)[1].value<std::string>()};
}

std::optional<TableReader> TableReader::table(const std::string& key, bool required) {
  const Node* nn = node(key);
  if (!nn) {
    if (required) fail(key, "is required (a table)");
    return std::nullopt;
  }
  if (!toml_node(nn)->as_table()) fail_node(key, std::string("must be a table, got ") + type_name(*toml_node(nn)), nn);
  return TableReader(nn, full(key), file_);
}

std::vector<TableReader> TableReader::tables(const std::string& key, const std::string& what) {
  std::vector<TableReader> out;
  const Node* nn = node(key);
  if (!nn) return out;
  auto arr = toml_node(nn)->as_array();
  if (!arr || !arr->is_array_of_tables()) fail_node(key, what, nn);
  for (std::size_t k = 0; k < arr->size(); ++k)
    out.emplace_back(reader_node(arr->get(k)), full(key) + "[" + std::to_string(k) + "]", file_);
  return out;
}

void TableReader::finish() const {
  for (auto& [k, v] : as_table(t_)) {
    std::string key(k.str());
    if (!used_.count(key)) fail_node(key, "unknown key (see docs/scenes.md for the schema)", reader_node(&v));
  }
}

}  // namespace dpm
