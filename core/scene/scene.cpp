// Scene parsing and validation (docs/scenes.md is the user-facing schema).
#include "core/scene/scene.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include <toml++/toml.h>

#include "kernels/laws/soft_sphere_params.hpp"

namespace dpm {

long Scene::particle_count() const {
  long n = 0;
  for (const auto& s : species) n += s.count;
  return n;
}
double Scene::max_diameter() const {
  double d = 0.0;
  for (const auto& s : species) d = std::max(d, s.max_diameter());
  return d;
}
double Scene::min_diameter() const {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& s : species) d = std::min(d, s.min_diameter());
  return d;
}
int Scene::species_index(const std::string& n) const {
  for (size_t i = 0; i < species.size(); ++i)
    if (species[i].name == n) return static_cast<int>(i);
  return -1;
}

const char* integrator_name(Integrator i) {
  return i == Integrator::Euler ? "euler" : i == Integrator::Verlet ? "verlet" : "discrete-gradient";
}

namespace {

std::string fmt(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// A view of one TOML table that records which keys were read, so that every
// key left unread at finish() is reported as unknown.
class TableReader {
 public:
  TableReader(const toml::table& t, std::string prefix, const std::string& file)
      : t_(t), prefix_(std::move(prefix)), file_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& msg, const toml::node* n = nullptr) const {
    long line = 0;
    if (n) line = static_cast<long>(n->source().begin.line);
    else if (!prefix_.empty()) line = static_cast<long>(t_.source().begin.line);
    std::ostringstream o;
    o << file_;
    if (line > 0) o << ":" << line;
    o << ": key '" << full(key) << "': " << msg;
    throw SceneError(o.str());
  }
  std::string full(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  const toml::node* node(const std::string& key) {
    used_.insert(key);
    return t_.get(key);
  }
  bool has(const std::string& key) const { return t_.contains(key); }

  double number(const std::string& key, std::optional<double> def, double lo, double hi, bool lo_open = false,
                const char* unit = "") {
    const toml::node* n = node(key);
    if (!n) {
      if (!def) fail(key, "is required");
      return *def;
    }
    double v;
    if (auto f = n->as_floating_point()) v = f->get();
    else if (auto i = n->as_integer()) v = static_cast<double>(i->get());
    else fail(key, std::string("must be a number, got ") + type_name(*n), n);
    if (!std::isfinite(v)) fail(key, "must be finite", n);
    if (v < lo || (lo_open && v == lo) || v > hi) {
      std::string range = std::string(lo_open ? "(" : "[") + fmt(lo) + ", " +
                          (hi == std::numeric_limits<double>::max() ? std::string("inf") : fmt(hi)) + "]";
      fail(key, "must lie in " + range + (unit[0] ? std::string(" ") + unit : "") + ", got " + fmt(v), n);
    }
    return v;
  }
  long integer(const std::string& key, std::optional<long> def, long lo, long hi) {
    const toml::node* n = node(key);
    if (!n) {
      if (!def) fail(key, "is required");
      return *def;
    }
    auto i = n->as_integer();
    if (!i) fail(key, std::string("must be an integer, got ") + type_name(*n), n);
    long v = static_cast<long>(i->get());
    if (v < lo || v > hi)
      fail(key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v), n);
    return v;
  }
  bool boolean(const std::string& key, bool def) {
    const toml::node* n = node(key);
    if (!n) return def;
    auto b = n->as_boolean();
    if (!b) fail(key, std::string("must be true or false, got ") + type_name(*n), n);
    return b->get();
  }
  std::string string(const std::string& key, std::optional<std::string> def,
                     const std::vector<std::string>& choices = {}) {
    const toml::node* n = node(key);
    if (!n) {
      if (!def) fail(key, "is required");
      return *def;
    }
    auto s = n->as_string();
    if (!s) fail(key, std::string("must be a string, got ") + type_name(*n), n);
    std::string v = s->get();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
      std::string c;
      for (auto& x : choices) c += (c.empty() ? "\"" : ", \"") + x + "\"";
      fail(key, "must be one of " + c + ", got \"" + v + "\"", n);
    }
    if (choices.empty() && v.empty()) fail(key, "must not be empty", n);
    return v;
  }
  std::vector<double> numbers(const std::string& key, size_t count_a, size_t count_b) {
    const toml::node* n = node(key);
    if (!n) fail(key, "is required");
    auto a = n->as_array();
    if (!a) fail(key, std::string("must be an array of numbers, got ") + type_name(*n), n);
    std::vector<double> v;
    for (auto& e : *a) {
      if (auto f = e.as_floating_point()) v.push_back(f->get());
      else if (auto i = e.as_integer()) v.push_back(static_cast<double>(i->get()));
      else fail(key, "must contain numbers only", n);
      if (!std::isfinite(v.back())) fail(key, "must contain finite numbers", n);
    }
    if (v.size() != count_a && v.size() != count_b) {
      std::string want = std::to_string(count_a) + (count_b != count_a ? " or " + std::to_string(count_b) : "");
      fail(key, "must have " + want + " entries, got " + std::to_string(v.size()), n);
    }
    return v;
  }
  std::vector<long> integers(const std::string& key, size_t count, long lo, long hi) {
    const toml::node* n = node(key);
    if (!n) fail(key, "is required");
    auto a = n->as_array();
    if (!a) fail(key, std::string("must be an array of integers, got ") + type_name(*n), n);
    std::vector<long> v;
    for (auto& e : *a) {
      auto i = e.as_integer();
      if (!i) fail(key, "must contain integers only", n);
      v.push_back(static_cast<long>(i->get()));
      if (v.back() < lo || v.back() > hi)
        fail(key,
             "entries must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                 std::to_string(v.back()),
             n);
    }
    if (v.size() != count)
      fail(key, "must have " + std::to_string(count) + " entries, got " + std::to_string(v.size()), n);
    return v;
  }
  const toml::table* table(const std::string& key, bool required) {
    const toml::node* n = node(key);
    if (!n) {
      if (required) fail(key, "is required (a table)");
      return nullptr;
    }
    auto t = n->as_table();
    if (!t) fail(key, std::string("must be a table, got ") + type_name(*n), n);
    return t;
  }
  void finish() const {
    for (auto& [k, v] : t_) {
      std::string key(k.str());
      if (!used_.count(key)) fail(key, "unknown key (see docs/scenes.md for the schema)", &v);
    }
  }
  static const char* type_name(const toml::node& n) {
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
  const std::string& file() const { return file_; }
  const toml::table& raw() const { return t_; }

 private:
  const toml::table& t_;
  std::string prefix_;
  std::string file_;
  std::set<std::string> used_;
};

// ---- --set overrides -------------------------------------------------------

void apply_override(toml::table& root, const std::string& spec) {
  auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) throw SceneError("--set '" + spec + "': expected key.path=value");
  std::string path = spec.substr(0, eq);
  std::string value = spec.substr(eq + 1);
  std::vector<std::string> parts;
  {
    std::stringstream ss(path);
    std::string p;
    while (std::getline(ss, p, '.')) {
      if (p.empty()) throw SceneError("--set '" + spec + "': empty component in key path");
      parts.push_back(p);
    }
  }
  // value as TOML; bare words become strings
  toml::table parsed;
  bool is_toml = true;
  try {
    std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    is_toml = false;
  }
  toml::node* cur = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    if (auto t = cur->as_table()) {
      toml::node* next = t->get(p);
      if (!next) {
        t->insert(p, toml::table{});
        next = t->get(p);
      }
      cur = next;
    } else if (auto a = cur->as_array()) {
      char* end = nullptr;
      long idx = std::strtol(p.c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || static_cast<size_t>(idx) >= a->size())
        throw SceneError("--set '" + spec + "': '" + p + "' is not a valid index of '" + parts[i - 1] + "'");
      cur = a->get(static_cast<size_t>(idx));
    } else {
      throw SceneError("--set '" + spec + "': '" + parts[i - 1] + "' is not a table");
    }
  }
  if (auto t = cur->as_table()) {
    if (is_toml) parsed.get("v")->visit([&](auto&& v) { t->insert_or_assign(parts.back(), v); });
    else t->insert_or_assign(parts.back(), value);
  } else if (auto a = cur->as_array(); a && parts.size() >= 2) {
    // one entry of an array, e.g. particles.species.0.placement.region.1=0.1
    const std::string& p = parts.back();
    char* end = nullptr;
    long idx = std::strtol(p.c_str(), &end, 10);
    if (p.empty() || *end != '\0' || idx < 0 || static_cast<size_t>(idx) >= a->size())
      throw SceneError("--set '" + spec + "': '" + p + "' is not a valid index of '" + parts[parts.size() - 2] + "'");
    auto pos = a->cbegin() + idx;
    if (is_toml) parsed.get("v")->visit([&](auto&& v) { a->replace(pos, v); });
    else a->replace(pos, value);
  } else {
    throw SceneError("--set '" + spec + "': the parent of '" + parts.back() + "' is not a table");
  }
}

CollisionSpec read_collision(TableReader& r, const CollisionSpec& def) {
  CollisionSpec c;
  c.restitution = r.number("restitution", def.restitution, 0.0, 1.0);
  c.friction = r.number("friction", def.friction, 0.0, 1e6);
  c.tangential_restitution = r.number("tangential_restitution", def.tangential_restitution, 0.0, 1.0);
  return c;
}

PlacementSpec read_placement(TableReader& sp, int dim, double max_diameter) {
  PlacementSpec p;
  const toml::table* t = sp.table("placement", true);
  p.line = static_cast<long>(t->source().begin.line);
  TableReader r(*t, sp.full("placement"), sp.file());
  std::string kind = r.string("kind", std::nullopt, {"lattice", "random", "file"});
  if (kind == "file") {
    p.kind = PlacementKind::File;
    p.file = r.string("file", std::nullopt);
    p.snapshot = r.integer("snapshot", -1, -1, std::numeric_limits<int>::max());
    p.separate = r.boolean("separate", false);
  } else {
    p.kind = kind == "lattice" ? PlacementKind::Lattice : PlacementKind::Random;
    p.region = r.numbers("region", 2 * dim, 2 * dim);
    for (int k = 0; k < dim; ++k)
      if (!(p.region[2 * k] < p.region[2 * k + 1]))
        r.fail("region",
               "each lower bound must be below its upper bound (entries " + std::to_string(2 * k) + ", " +
                   std::to_string(2 * k + 1) + ")",
               r.raw().get("region"));
    if (p.kind == PlacementKind::Lattice) {
      p.spacing = r.number("spacing", 0.0, 0.0, 1e3, false, "m");
      if (p.spacing > 0.0 && p.spacing < max_diameter)
        r.fail("spacing",
               "the lattice pitch " + fmt(p.spacing) + " m is smaller than the largest particle diameter " +
                   fmt(max_diameter) + " m: neighbours would overlap at t = 0",
               r.raw().get("spacing"));
    }
  }
  r.finish();
  return p;
}

// [gas] (docs/scenes.md): the grid, the gas, the solver and the boundary
// segments, validated against the domain and the time step.
GasSpec read_gas(const toml::table& t, const std::string& label, double width, double height, double dt,
                 const toml::node* dt_node, const std::string& time_file) {
  GasSpec g;
  TableReader r(t, "gas", label);
  g.enabled = r.boolean("enabled", true);
  {
    const auto cells = r.integers("cells", 2, 2, 100000);
    g.nx = static_cast<int>(cells[0]);
    g.ny = static_cast<int>(cells[1]);
    if (static_cast<double>(g.nx) * g.ny > 1e8) r.fail("cells", "more than 1e8 cells", t.get("cells"));
  }
  g.molar_mass = r.number("molar_mass", 28.8e-3, 0.0, 1.0, true, "kg/mol");
  g.temperature = r.number("temperature", 293.0, 0.0, 1e4, true, "K");
  g.pressure = r.number("pressure", 101325.0, 0.0, 1e9, true, "Pa");
  g.viscosity = r.number("viscosity", 1.8e-5, 0.0, 1e3, false, "Pa s");
  g.tolerance = r.number("tolerance", 1e-8, 1e-13, 1e-2, false, "");
  g.max_iterations = static_cast<int>(r.integer("max_iterations", 50, 1, 10000));
  g.linear_solver = r.string("linear_solver", "direct", {"direct", "iterative"}) == "direct"
                        ? GasLinearSolver::Direct
                        : GasLinearSolver::Iterative;
  g.linear_tolerance = r.number("linear_tolerance", 1e-6, 1e-14, 0.5, false, "");
  g.linear_max_iterations = static_cast<int>(r.integer("linear_max_iterations", 2000, 1, 10000000));
  g.two_way = r.string("coupling", "two-way", {"two-way", "one-way"}) == "two-way";
  g.drag = r.string("drag", "ergun-wen-yu", {"ergun-wen-yu", "richardson-zaki"});
  g.void_fraction_floor = r.number("void_fraction_floor", 0.1, 0.0, 1.0, true, "");
  g.convection = r.string("convection", "upwind", {"upwind", "van-leer"}) == "upwind" ? GasConvection::Upwind
                                                                                      : GasConvection::VanLeer;
  const double dx = width / g.nx, dy = height / g.ny;
  if (const toml::node* bn = r.node("boundaries")) {
    auto arr = bn->as_array();
    if (!arr || !arr->is_array_of_tables())
      r.fail("boundaries", "must be an array of tables (inline { side = ..., kind = ... } or [[gas.boundaries]])", bn);
    for (size_t k = 0; k < arr->size(); ++k) {
      const toml::table& bt = *arr->get(k)->as_table();
      const std::string key = "gas.boundaries[" + std::to_string(k) + "]";
      TableReader b(bt, key, label);
      GasBoundarySpec seg;
      seg.key = key;
      const std::string side = b.string("side", std::nullopt, {"left", "right", "bottom", "top"});
      seg.side = side == "left"     ? GasSide::Left
                 : side == "right"  ? GasSide::Right
                 : side == "bottom" ? GasSide::Bottom
                                    : GasSide::Top;
      const std::string kind =
          b.string("kind", std::nullopt, {"no-slip", "free-slip", "influx", "pressure", "outflow"});
      seg.kind = kind == "no-slip"     ? CellFlag::NoSlip
                 : kind == "free-slip" ? CellFlag::FreeSlip
                 : kind == "influx"    ? CellFlag::Influx
                 : kind == "pressure"  ? CellFlag::Pressure
                                       : CellFlag::Outflow;
      const bool horizontal = seg.side == GasSide::Bottom || seg.side == GasSide::Top;
      const std::string along = horizontal ? "x" : "y", other = horizontal ? "y" : "x";
      const double length = horizontal ? width : height, h = horizontal ? dx : dy;
      if (b.has(other))
        b.fail(other, "a " + side + " segment is given by its " + along + " range along the side, not by " + other,
               bt.get(other));
      seg.lo = 0.0;
      seg.hi = length;
      if (b.has(along)) {
        const auto range = b.numbers(along, 2, 2);
        const toml::node* rn = bt.get(along);
        if (!(range[0] < range[1])) b.fail(along, "the lower end must be below the upper end", rn);
        const double slack = 1e-9 * length;
        if (range[0] < -slack || range[1] > length + slack)
          b.fail(along,
                 "the segment [" + fmt(range[0]) + ", " + fmt(range[1]) + "] m lies outside the " + side +
                     " side, which runs from 0 to " + fmt(length) + " m (domain." + (horizontal ? "width" : "height") +
                     ")",
                 rn);
        for (double e : range) {
          const double cells = e / h;
          if (std::fabs(cells - std::round(cells)) > 1e-6)
            b.fail(along,
                   "the segment end " + fmt(e) + " m is not on a cell face: the gas cells are " + fmt(h) +
                       " m wide (gas.cells), so ends must be multiples of it",
                   rn);
        }
        seg.lo = std::round(range[0] / h) * h;
        seg.hi = std::round(range[1] / h) * h;
      }
      seg.pressure = g.pressure;
      if (seg.kind == CellFlag::Influx) {
        seg.velocity = b.number("velocity", std::nullopt, 0.0, 1e3, false, "m/s");
        seg.void_fraction = b.number("void_fraction", 0.4, 0.0, 1.0, true, "");
        seg.from = b.number("from", 0.0, 0.0, 1e6, false, "s");
        seg.until = b.number("until", std::numeric_limits<double>::infinity(), 0.0, 1e6, true, "s");
        if (!(seg.until > seg.from))
          b.fail("until", "must be later than from (" + fmt(seg.from) + " s)", bt.get("until"));
        seg.inactive_velocity = b.number("inactive_velocity", 0.0, 0.0, 1e3, false, "m/s");
        if (b.has("ramp_to")) {
          seg.ramp = true;
          seg.ramp_to = b.number("ramp_to", std::nullopt, 0.0, 1e3, false, "m/s");
          if (!std::isfinite(seg.until))
            b.fail("ramp_to", "needs an end: set until (the ramp reaches ramp_to there)", bt.get("ramp_to"));
        }
      } else if (seg.kind == CellFlag::Pressure) {
        seg.pressure = b.number("pressure", g.pressure, 0.0, 1e9, true, "Pa");
      }
      for (const char* k2 : {"velocity", "void_fraction", "from", "until", "inactive_velocity", "ramp_to"})
        if (seg.kind != CellFlag::Influx && b.has(k2))
          b.fail(k2, "applies only to segments of kind \"influx\" (this one is \"" + kind + "\")", bt.get(k2));
      if (seg.kind != CellFlag::Pressure && b.has("pressure"))
        b.fail("pressure", "applies only to segments of kind \"pressure\" (this one is \"" + kind + "\")",
               bt.get("pressure"));
      b.finish();
      for (const GasBoundarySpec& o : g.boundaries)
        if (o.side == seg.side && seg.lo < o.hi && o.lo < seg.hi) {
          const std::string what = "overlaps " + o.key + " (" + side + ", " + along + " = [" + fmt(o.lo) + ", " +
                                   fmt(o.hi) + "] m): every part of a side has one kind";
          if (b.has(along)) b.fail(along, what, bt.get(along));
          b.fail("side", what + " (without " + along + " the segment is the whole side)", bt.get("side"));
        }
      g.boundaries.push_back(seg);
    }
  }
  {
    const GasBoundarySpec* first_influx = nullptr;
    bool outlet = false;
    for (const GasBoundarySpec& b : g.boundaries) {
      if (b.kind == CellFlag::Influx && !first_influx) first_influx = &b;
      if (b.kind == CellFlag::Pressure || b.kind == CellFlag::Outflow) outlet = true;
    }
    if (first_influx && !outlet) {
      const size_t k = static_cast<size_t>(first_influx - g.boundaries.data());
      const toml::node* bn = t.get("boundaries");
      const toml::node* at = bn && bn->as_array() ? bn->as_array()->get(k) : bn;
      TableReader whole(t, "", label);
      whole.fail(
          first_influx->key,
          "influx into a closed box: no segment of kind \"pressure\" or \"outflow\" lets the gas out "
          "(uncovered parts of the sides are no-slip walls); add one, e.g. { side = \"top\", kind = \"pressure\" }",
          at);
    }
  }
  r.finish();
  const double limit = gas_viscous_dt_limit(g, width, height);
  if (dt > limit) {
    std::ostringstream o;
    o << time_file;
    if (dt_node) o << ":" << dt_node->source().begin.line;
    o << ": key 'time.dt': " << fmt(dt) << " s exceeds the stability limit " << fmt(limit)
      << " s of the explicit viscous term on the gas grid (dt nu (2/dx^2 + 2/dy^2) <= 1 with dx = " << fmt(dx)
      << " m, dy = " << fmt(dy) << " m): lower time.dt or use fewer gas.cells";
    throw SceneError(o.str());
  }
  return g;
}

}  // namespace

Scene parse_scene_text(const std::string& text, const std::string& label, const std::vector<std::string>& overrides) {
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
  TableReader top(root, "", label);

  {  // [scene]
    TableReader r(*top.table("scene", true), "scene", label);
    s.name = r.string("name", std::nullopt);
    for (char c : s.name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
        r.fail("name", "may contain only letters, digits, '_', '-' and '.' (it names the output file)",
               r.raw().get("name"));
    s.dimension = static_cast<int>(r.integer("dimension", std::nullopt, 2, 3));
    s.duration = r.number("duration", std::nullopt, 0.0, 1e6, true, "s");
    s.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, std::numeric_limits<long>::max()));
    r.finish();
  }
  {  // [domain]
    TableReader r(*top.table("domain", true), "domain", label);
    s.width = r.number("width", std::nullopt, 0.0, 1e3, true, "m");
    s.height = r.number("height", std::nullopt, 0.0, 1e3, true, "m");
    if (s.dimension == 3) {
      s.depth = r.number("depth", std::nullopt, 0.0, 1e3, true, "m");
    } else if (r.has("depth")) {
      s.depth = r.number("depth", 0.0, 0.0, 1e3, false, "m");
      if (s.depth != 0.0)
        r.fail("depth", "a 2-D scene has no depth: remove the key (or set it to 0) or make scene.dimension = 3",
               r.raw().get("depth"));
    }
    r.finish();
  }
  {  // [time]
    TableReader r(*top.table("time", true), "time", label);
    s.dt = r.number("dt", std::nullopt, 0.0, 1.0, true, "s");
    s.contact_substeps = static_cast<int>(r.integer("contact_substeps", 10, 1, 1000000));
    s.output_interval = r.number("output_interval", s.duration / 10.0, 0.0, 1e6, true, "s");
    s.series_interval =
        r.number("series_interval", std::min(s.output_interval, s.duration) / 10.0, 0.0, 1e6, true, "s");
    std::string integ = r.string("integrator", "verlet", {"euler", "verlet", "discrete-gradient"});
    s.integrator = integ == "euler"    ? Integrator::Euler
                   : integ == "verlet" ? Integrator::Verlet
                                       : Integrator::DiscreteGradient;
    s.iteration_tolerance = r.number("iteration_tolerance", 1e-10, 1e-15, 1e-3, false, "");
    s.max_iterations = static_cast<int>(r.integer("max_iterations", 30, 2, 10000));
    if (s.dt > s.duration) r.fail("dt", "is longer than scene.duration (" + fmt(s.duration) + " s)", r.raw().get("dt"));
    r.finish();
  }
  const toml::node* dt_node = nullptr;
  if (auto tt = root.get("time"); tt && tt->as_table()) dt_node = tt->as_table()->get("dt");
  if (const toml::table* gt = top.table("gas", false))  // [gas]
    s.gas = read_gas(*gt, label, s.width, s.height, s.dt, dt_node, label);
  const toml::table* pt = top.table("particles", !s.gas.enabled);
  if (pt) {  // [particles]
    TableReader r(*pt, "particles", label);
    s.model = r.string("model", "soft-sphere", {"soft-sphere", "hard-sphere"});
    const toml::node* sn = r.node("species");
    if (!sn) r.fail("species", "is required: at least one [[particles.species]] table");
    auto arr = sn->as_array();
    if (!arr || arr->empty() || !arr->is_array_of_tables())
      r.fail("species", "must be an array of tables ([[particles.species]]) with at least one entry", sn);
    for (size_t i = 0; i < arr->size(); ++i) {
      const toml::table& t = *arr->get(i)->as_table();
      std::string pre = "particles.species[" + std::to_string(i) + "]";
      TableReader sp(t, pre, label);
      SpeciesSpec spec;
      spec.name = sp.string("name", std::nullopt);
      if (spec.name == "wall")
        sp.fail("name", "\"wall\" is reserved (it names the walls in [[collisions.pair]])", t.get("name"));
      for (auto& other : s.species)
        if (other.name == spec.name) sp.fail("name", "duplicate species name \"" + spec.name + "\"", t.get("name"));
      spec.density = sp.number("density", std::nullopt, 0.0, 1e6, true, "kg/m^3");
      spec.diameter = sp.number("diameter", std::nullopt, 0.0, 10.0, true, "m");
      if (const toml::table* dt = sp.table("size_distribution", false)) {
        TableReader d(*dt, pre + ".size_distribution", label);
        std::string kind = d.string("kind", std::nullopt, {"uniform", "lognormal"});
        if (kind == "lognormal") {
          spec.size_kind = SizeKind::Lognormal;
          spec.geometric_std = d.number("geometric_std", std::nullopt, 0.0, 10.0, true, "m");
          if (spec.geometric_std >= spec.diameter)
            d.fail("geometric_std", "must be smaller than the diameter (sieving keeps diameter +- geometric_std)",
                   dt->get("geometric_std"));
        }
        d.finish();
      }
      {
        double lim = std::min(s.width, s.height);
        if (s.dimension == 3) lim = std::min(lim, s.depth);
        if (spec.max_diameter() >= lim)
          sp.fail("diameter",
                  "particles of " + fmt(spec.max_diameter()) + " m do not fit in the domain (" + fmt(lim) + " m)",
                  t.get("diameter"));
      }
      spec.placement = read_placement(sp, s.dimension, spec.max_diameter());
      if (spec.placement.kind == PlacementKind::File) spec.count = sp.integer("count", 0, 0, 100000000);
      else spec.count = sp.integer("count", std::nullopt, 1, 100000000);
      if (sp.has("initial_velocity")) {
        auto v = sp.numbers("initial_velocity", s.dimension, s.dimension);
        for (int k = 0; k < s.dimension; ++k) spec.initial_velocity[k] = v[k];
      }
      if (sp.has("initial_angular_velocity")) {
        if (s.dimension == 2) {
          spec.initial_angular_velocity[2] = sp.number("initial_angular_velocity", 0.0, -1e9, 1e9, false, "1/s");
        } else {
          auto w = sp.numbers("initial_angular_velocity", 3, 3);
          for (int k = 0; k < 3; ++k) spec.initial_angular_velocity[k] = w[k];
        }
      }
      sp.finish();
      s.species.push_back(spec);
    }
    r.finish();
  }
  const int S = s.species_count();
  {  // [collisions]
    CollisionSpec def_pair, def_wall;
    const toml::table* ct = top.table("collisions", false);
    s.pair.assign(static_cast<size_t>(S * S), def_pair);
    s.wall.assign(static_cast<size_t>(S), def_wall);
    if (ct) {
      TableReader r(*ct, "collisions", label);
      def_pair = read_collision(r, CollisionSpec{});
      def_wall = def_pair;
      if (const toml::table* wt = r.table("wall", false)) {
        TableReader w(*wt, "collisions.wall", label);
        def_wall = read_collision(w, def_pair);
        w.finish();
      }
      s.pair.assign(static_cast<size_t>(S * S), def_pair);
      s.wall.assign(static_cast<size_t>(S), def_wall);
      if (const toml::node* pn = r.node("pair")) {
        auto arr = pn->as_array();
        if (!arr || !arr->is_array_of_tables()) r.fail("pair", "must be an array of tables ([[collisions.pair]])", pn);
        for (size_t i = 0; i < arr->size(); ++i) {
          const toml::table& t = *arr->get(i)->as_table();
          TableReader p(t, "collisions.pair[" + std::to_string(i) + "]", label);
          const toml::node* names = p.node("species");
          if (!names) p.fail("species", "is required: two species names, or a species and \"wall\"");
          auto na = names->as_array();
          if (!na || na->size() != 2 || !(*na)[0].is_string() || !(*na)[1].is_string())
            p.fail("species", "must be an array of two strings", names);
          std::string a = *(*na)[0].value<std::string>(), b = *(*na)[1].value<std::string>();
          if (a == "wall") std::swap(a, b);
          if (a == "wall")
            p.fail("species", "names no species: walls do not collide with walls (use [collisions.wall])", names);
          int ia = s.species_index(a);
          if (ia < 0) p.fail("species", "unknown species \"" + a + "\"", names);
          if (b == "wall") {
            s.wall[ia] = read_collision(p, def_wall);
          } else {
            int ib = s.species_index(b);
            if (ib < 0) p.fail("species", "unknown species \"" + b + "\"", names);
            CollisionSpec c = read_collision(p, def_pair);
            s.pair[ia * S + ib] = c;
            s.pair[ib * S + ia] = c;
          }
          p.finish();
        }
      }
      r.finish();
    }
  }
  {  // [soft_sphere]
    const toml::table* st = top.table("soft_sphere", s.model == "soft-sphere" && s.has_particles());
    if (st) {
      TableReader r(*st, "soft_sphere", label);
      s.normal_stiffness = r.number("normal_stiffness", std::nullopt, 0.0, 1e12, true, "N/m");
      s.tangential_stiffness_ratio = r.number("tangential_stiffness_ratio", 2.0 / 7.0, 0.0, 100.0);
      s.neighbor_skin = r.number("neighbor_skin", 0.25, 0.0, 10.0, true);
      s.max_overlap = r.number("max_overlap", 0.1, 0.0, 1.0, true);
      // the contact-time check concerns the soft-sphere model only: a scene
      // that also runs with the hard-sphere model keeps its [soft_sphere]
      // table, validated key by key but not against the time step
      if (s.model == "soft-sphere" && s.has_particles()) {
        // eq 2.55 / 2.58 with B2 per pair kind: the smallest contact time in the
        // scene must span at least 3 contact steps (thesis §5.3).
        const double dtc = s.contact_dt();
        double worst = std::numeric_limits<double>::infinity();
        std::string worst_pair;
        for (const PairContactTime& c : contact_times(s))
          if (c.shortest() < worst) {
            worst = c.shortest();
            worst_pair = c.pair;
          }
        if (!(worst / dtc > 3.0)) {
          std::ostringstream o;
          o << "contact time " << fmt(worst) << " s (eq 2.55, pair " << worst_pair << ") spans only "
            << fmt(worst / dtc) << " contact steps of " << fmt(dtc)
            << " s; the thesis needs more than 3 (§5.3). Raise time.contact_substeps to at least "
            << static_cast<long>(std::floor(3.0 * s.dt / worst)) + 1 << " or lower the stiffness";
          r.fail("normal_stiffness", o.str(), st->get("normal_stiffness"));
        }
      }
      r.finish();
    }
  }
  {  // [hard_sphere]: optional; validated whatever the model, so that one scene runs with both
    if (const toml::table* ht = top.table("hard_sphere", false)) {
      TableReader r(*ht, "hard_sphere", label);
      s.hs_neighbor_list_size = r.number("neighbor_list_size", 3.0, 2.0, 1000.0, true, "diameters");
      s.hs_neighbor_list_interval = static_cast<int>(r.integer("neighbor_list_interval", 0, 0, 1000000));
      s.hs_elastic_below = r.number("elastic_below", 1.0e-4, 0.0, 1e3, false, "m/s");
      s.hs_max_collisions_per_particle = r.integer("max_collisions_per_particle", 1000, 1, 1000000000);
      s.hs_overlap_tolerance = r.number("overlap_tolerance", 1.0e-6, 0.0, 0.1, true);
      s.hs_event_search = r.string("event_search", "calendar", {"calendar", "tree", "heap"});
      s.hs_processor = r.string("processor", "auto", {"auto", "serial", "parallel"});
      s.hs_regions = static_cast<int>(r.integer("regions", 2, 1, 4096));
      s.hs_region_cuts = r.string("region_cuts", "balanced", {"balanced", "equal"});
      r.finish();
    }
  }
  {  // [effects]
    if (const toml::table* et = top.table("effects", false)) {
      TableReader r(*et, "effects", label);
      s.gravity = r.boolean("gravity", true);
      s.gravity_acceleration = r.number("gravity_acceleration", 9.81, 0.0, 1e4, false, "m/s^2");
      // forces of the gas on the particles (eq 2.66): they exist only in a
      // scene with particles and an enabled [gas]
      // (the Scene members hold the defaults)
      const std::pair<const char*, bool*> gas_forces[] = {{"drag", &s.drag},
                                                          {"pressure_gradient", &s.pressure_gradient},
                                                          {"lift_saffman", &s.lift_saffman},
                                                          {"lift_magnus", &s.lift_magnus},
                                                          {"rotational_drag", &s.rotational_drag}};
      for (const auto& [key, value] : gas_forces) {
        if (!r.has(key)) continue;
        *value = r.boolean(key, *value);
        if (*value && !s.coupled())
          r.fail(key, "needs particles and an enabled [gas] (this scene has no gas-particle coupling)",
                 r.raw().get(key));
      }
      r.finish();
    }
  }
  if (const toml::node* pn = top.node("probes")) {  // [[probes]]
    auto arr = pn->as_array();
    if (!arr || !arr->is_array_of_tables()) top.fail("probes", "must be an array of tables ([[probes]])", pn);
    if (!s.gas.enabled) top.fail("probes", "probes (gas pressure, bubbles) need an enabled [gas]", pn);
    for (size_t k = 0; k < arr->size(); ++k) {
      const toml::table& t = *arr->get(k)->as_table();
      TableReader r(t, "probes[" + std::to_string(k) + "]", label);
      ProbeSpec pr;
      pr.kind =
          r.string("kind", std::nullopt, {"pressure", "bubble"}) == "bubble" ? ProbeKind::Bubble : ProbeKind::Pressure;
      pr.name = r.string("name", "probe" + std::to_string(k + 1));
      for (char c : pr.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
          r.fail("name", "may hold letters, digits and '_' only (it names a series column)", t.get("name"));
      for (const ProbeSpec& o : s.probes)
        if (o.name == pr.name) r.fail("name", "duplicate probe name \"" + pr.name + "\"", t.get("name"));
      if (pr.kind == ProbeKind::Bubble)  // which bubble (core/bubble.hpp)
        pr.at = r.string("at", "position", {"position", "largest"}) == "largest" ? BubbleTarget::Largest
                                                                                 : BubbleTarget::Position;
      if (pr.at == BubbleTarget::Largest) {
        if (const toml::node* pp = t.get("position"))
          r.fail("position",
                 "is not used with at = \"largest\" (the probe measures the largest bubble in the bed, wherever "
                 "it is); remove it, or set at = \"position\" to measure the bubble that holds this point",
                 pp);
      } else {
        if (pr.kind == ProbeKind::Bubble && !t.contains("position"))
          r.fail("position",
                 "is required: the point whose bubble is measured (or at = \"largest\": the largest bubble in the "
                 "bed, no position)");
        const auto pos = r.numbers("position", 2, 2);
        if (!(pos[0] >= 0.0 && pos[0] <= s.width && pos[1] >= 0.0 && pos[1] <= s.height))
          r.fail("position", "lies outside the domain [0, " + fmt(s.width) + "] x [0, " + fmt(s.height) + "] m",
                 t.get("position"));
        pr.x = pos[0];
        pr.y = pos[1];
      }
      if (pr.kind == ProbeKind::Bubble) {  // core/bubble.hpp
        pr.threshold = r.number("threshold", 0.8, 0.0, 1.0, true);
        if (pr.threshold >= 1.0)
          r.fail("threshold", "must be below 1: no void fraction exceeds 1, the bubble would always be empty",
                 t.get("threshold"));
        if (const toml::node* rt = t.get("report_times")) {
          const size_t len = rt->as_array() ? rt->as_array()->size() : 1;  // not an array: numbers() says so
          pr.report_times = r.numbers("report_times", len, len);
          for (double tr : pr.report_times)
            if (!(tr >= 0.0 && tr <= 1e6))
              r.fail("report_times", "each time must lie in [0, 1e6] s, got " + fmt(tr), rt);
        }
      }
      r.finish();
      s.probes.push_back(pr);
    }
  }
  top.finish();
  return s;
}

std::vector<PairContactTime> contact_times(const Scene& s) {
  const int S = s.species_count();
  const double kn = s.normal_stiffness, kt = s.tangential_stiffness_ratio * kn;
  auto mass_of = [](const SpeciesSpec& sp) { return sp.density * M_PI / 6.0 * std::pow(sp.min_diameter(), 3); };
  std::vector<PairContactTime> out;
  for (int a = 0; a < S; ++a)
    for (int b = a; b <= S; ++b) {
      const bool wall = b == S;
      const CollisionSpec& c = wall ? s.wall[a] : s.pair[a * S + b];
      const double b2 = 1.0 / mass_of(s.species[a]) + (wall ? 0.0 : 1.0 / mass_of(s.species[b]));
      PairContactTime t;
      t.pair = s.species[a].name + "-" + (wall ? std::string("wall") : s.species[b].name);
      t.normal = normal_contact_time(c.restitution, b2, kn);
      t.tangential = kt > 0.0 ? tangential_contact_time(c.tangential_restitution, b2, kt)
                              : std::numeric_limits<double>::infinity();
      out.push_back(t);
    }
  return out;
}

Scene parse_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene_text(ss.str(), path, overrides);
}

}  // namespace dpm
