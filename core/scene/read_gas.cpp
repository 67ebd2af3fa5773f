// The [gas] table (docs/scenes.md): the grid, the gas, the solver and the
// boundary segments, validated against the domain and the time step.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

// The range of a segment along its side: the whole side unless given, its
// ends on cell faces (`h` wide cells), inside the side of `length`.
void read_segment_range(TableReader& b, GasBoundarySpec& seg, double length, double h) {
  const bool horizontal = seg.side == GasSide::Bottom || seg.side == GasSide::Top;
  const std::string side = name_of(seg.side);
  const std::string along = horizontal ? "x" : "y", other = horizontal ? "y" : "x";
  if (b.has(other))
    b.fail(other, "a " + side + " segment is given by its " + along + " range along the side, not by " + other);
  seg.lo = 0.0;
  seg.hi = length;
  if (!b.has(along)) return;
  const auto range = b.numbers(along, 2, 2);
  if (!(range[0] < range[1])) b.fail(along, "the lower end must be below the upper end");
  const double slack = 1e-9 * length;
  if (range[0] < -slack || range[1] > length + slack)
    b.fail(along, "the segment [" + fmt(range[0]) + ", " + fmt(range[1]) + "] m lies outside the " + side +
                      " side, which runs from 0 to " + fmt(length) + " m (domain." + (horizontal ? "width" : "height") +
                      ")");
  for (double e : range) {
    const double cells = e / h;
    if (std::fabs(cells - std::round(cells)) > 1e-6)
      b.fail(along, "the segment end " + fmt(e) + " m is not on a cell face: the gas cells are " + fmt(h) +
                        " m wide (gas.cells), so ends must be multiples of it");
  }
  seg.lo = std::round(range[0] / h) * h;
  seg.hi = std::round(range[1] / h) * h;
}

// The keys of one kind of segment: influx velocities and their schedule,
// or a pressure; keys of the other kinds are errors.
void read_segment_values(TableReader& b, GasBoundarySpec& seg, double reference_pressure) {
  const std::string kind = name_of(seg.kind);
  seg.pressure = reference_pressure;
  if (seg.kind == CellFlag::Influx) {
    seg.velocity = b.number("velocity", std::nullopt, 0.0, 1e3, false, "m/s");
    seg.void_fraction = b.number("void_fraction", 0.4, 0.0, 1.0, true, "");
    seg.from = b.number("from", 0.0, 0.0, 1e6, false, "s");
    seg.until = b.number("until", std::numeric_limits<double>::infinity(), 0.0, 1e6, true, "s");
    if (!(seg.until > seg.from)) b.fail("until", "must be later than from (" + fmt(seg.from) + " s)");
    seg.inactive_velocity = b.number("inactive_velocity", 0.0, 0.0, 1e3, false, "m/s");
    if (b.has("ramp_to")) {
      seg.ramp = true;
      seg.ramp_to = b.number("ramp_to", std::nullopt, 0.0, 1e3, false, "m/s");
      if (!std::isfinite(seg.until)) b.fail("ramp_to", "needs an end: set until (the ramp reaches ramp_to there)");
    }
  } else if (seg.kind == CellFlag::Pressure) {
    seg.pressure = b.number("pressure", reference_pressure, 0.0, 1e9, true, "Pa");
  }
  for (const char* k2 : {"velocity", "void_fraction", "from", "until", "inactive_velocity", "ramp_to"})
    if (seg.kind != CellFlag::Influx && b.has(k2))
      b.fail(k2, "applies only to segments of kind \"influx\" (this one is \"" + kind + "\")");
  if (seg.kind != CellFlag::Pressure && b.has("pressure"))
    b.fail("pressure", "applies only to segments of kind \"pressure\" (this one is \"" + kind + "\")");
}

// The segments read so far, per side by their lower end (they do not
// overlap), as indices into GasSpec::boundaries: a side of 1e5 cells may
// hold 1e5 segments, which must not be compared pair by pair.
using SidesByStart = std::array<std::map<double, std::size_t>, 4>;

// One entry of gas.boundaries; it may not overlap the segments before it.
GasBoundarySpec read_segment(TableReader& b, const GasSpec& g, const DomainSpec& d, SidesByStart& sides) {
  GasBoundarySpec seg;
  seg.key = b.prefix();
  seg.side = b.choice<GasSide>("side", std::nullopt);
  seg.kind = b.choice<CellFlag>(
      "kind", std::nullopt,
      {CellFlag::NoSlip, CellFlag::FreeSlip, CellFlag::Influx, CellFlag::Pressure, CellFlag::Outflow});
  const bool horizontal = seg.side == GasSide::Bottom || seg.side == GasSide::Top;
  read_segment_range(b, seg, horizontal ? d.width : d.height, horizontal ? d.width / g.nx : d.height / g.ny);
  read_segment_values(b, seg, g.pressure);
  b.finish();
  const std::string along = horizontal ? "x" : "y";
  // the segments that overlap [lo, hi) are those just before the first that
  // starts at or after hi; the message names the earliest of them
  std::map<double, std::size_t>& side = sides[static_cast<int>(seg.side)];
  std::size_t first = g.boundaries.size();
  for (auto it = side.lower_bound(seg.hi); it != side.begin();) {
    --it;
    if (!(g.boundaries[it->second].hi > seg.lo)) break;
    first = std::min(first, it->second);
  }
  if (first < g.boundaries.size()) {
    const GasBoundarySpec& o = g.boundaries[first];
    const std::string what = "overlaps " + o.key + " (" + name_of(seg.side) + ", " + along + " = [" + fmt(o.lo) + ", " +
                             fmt(o.hi) + "] m): every part of a side has one kind";
    if (b.has(along)) b.fail(along, what);
    b.fail("side", what + " (without " + along + " the segment is the whole side)");
  }
  side.emplace(seg.lo, g.boundaries.size());
  return seg;
}

// An influx needs an outlet: a segment of kind "pressure" or "outflow".
void check_outlet(const TableReader& r, const GasSpec& g) {
  const GasBoundarySpec* first_influx = nullptr;
  bool outlet = false;
  for (const GasBoundarySpec& b : g.boundaries) {
    if (b.kind == CellFlag::Influx && !first_influx) first_influx = &b;
    if (b.kind == CellFlag::Pressure || b.kind == CellFlag::Outflow) outlet = true;
  }
  if (first_influx && !outlet)
    r.fail_at_entry(
        "boundaries", static_cast<std::size_t>(first_influx - g.boundaries.data()),
        "influx into a closed box: no segment of kind \"pressure\" or \"outflow\" lets the gas out "
        "(uncovered parts of the sides are no-slip walls); add one, e.g. { side = \"top\", kind = \"pressure\" }");
}

// The explicit viscous term limits time.dt (gas_viscous_dt_limit).
void check_viscous_limit(const Scene& s, const GasSpec& g, const std::string& file, long dt_line) {
  const double limit = gas_viscous_dt_limit(g, s.domain.width, s.domain.height);
  if (!(s.time.dt > limit)) return;
  const double dx = s.domain.width / g.nx, dy = s.domain.height / g.ny;
  std::ostringstream o;
  o << file;
  if (dt_line > 0) o << ":" << dt_line;
  o << ": key 'time.dt': " << fmt(s.time.dt) << " s exceeds the stability limit " << fmt(limit)
    << " s of the explicit viscous term on the gas grid (dt nu (2/dx^2 + 2/dy^2) <= 1 with dx = " << fmt(dx)
    << " m, dy = " << fmt(dy) << " m): lower time.dt or use fewer gas.cells";
  throw SceneError(o.str());
}

}  // namespace

void read_gas(TableReader& top, Scene& s, long dt_line) {
  std::optional<TableReader> t = top.table("gas", false);
  if (!t) return;
  TableReader& r = *t;
  GasSpec g;
  g.enabled = r.boolean("enabled", true);
  const auto cells = r.integers("cells", 2, 2, 100000);
  g.nx = static_cast<int>(cells[0]);
  g.ny = static_cast<int>(cells[1]);
  if (static_cast<double>(g.nx) * g.ny > 1e8) r.fail("cells", "more than 1e8 cells");
  g.molar_mass = r.number("molar_mass", 28.8e-3, 0.0, 1.0, true, "kg/mol");
  g.temperature = r.number("temperature", 293.0, 0.0, 1e4, true, "K");
  g.pressure = r.number("pressure", 101325.0, 0.0, 1e9, true, "Pa");
  g.viscosity = r.number("viscosity", 1.8e-5, 0.0, 1e3, false, "Pa s");
  g.tolerance = r.number("tolerance", 1e-8, 1e-13, 1e-2, false, "");
  g.max_iterations = static_cast<int>(r.integer("max_iterations", 50, 1, 10000));
  g.linear_solver = r.choice<GasLinearSolver>("linear_solver", GasLinearSolver::Direct);
  g.linear_tolerance = r.number("linear_tolerance", 1e-6, 1e-14, 0.5, false, "");
  g.linear_max_iterations = static_cast<int>(r.integer("linear_max_iterations", 2000, 1, 10000000));
  g.coupling = r.choice<CouplingMode>("coupling", CouplingMode::TwoWay);
  g.drag = r.choice<DragLaw>("drag", DragLaw::ErgunWenYu);
  g.void_fraction_floor = r.number("void_fraction_floor", 0.1, 0.0, 1.0, true, "");
  g.convection = r.choice<GasConvection>("convection", GasConvection::Upwind);
  SidesByStart sides;
  for (TableReader& b :
       r.tables("boundaries", "must be an array of tables (inline { side = ..., kind = ... } or [[gas.boundaries]])"))
    g.boundaries.push_back(read_segment(b, g, s.domain, sides));
  check_outlet(r, g);
  r.finish();
  check_viscous_limit(s, g, top.file(), dt_line);
  s.gas = g;
}

}  // namespace dpm
