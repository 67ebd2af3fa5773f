// The [particles] table (docs/scenes.md): the contact model and the
// species, each with its size distribution and placement.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

constexpr std::size_t kMaxSpecies = 1000;  // docs/scenes.md, [particles]

PlacementSpec read_placement(TableReader& sp, int dim, double max_diameter) {
  PlacementSpec p;
  TableReader r = *sp.table("placement", true);
  p.line = r.line();
  p.kind = r.choice<PlacementKind>("kind", std::nullopt);
  if (p.kind == PlacementKind::File) {
    p.file = r.string("file", std::nullopt);
    p.snapshot = r.integer("snapshot", -1, -1, std::numeric_limits<int>::max());
    p.separate = r.boolean("separate", false);
  } else {
    p.region = r.numbers("region", 2 * dim, 2 * dim);
    for (int k = 0; k < dim; ++k)
      if (!(p.region[2 * k] < p.region[2 * k + 1]))
        r.fail("region", "each lower bound must be below its upper bound (entries " + std::to_string(2 * k) + ", " +
                             std::to_string(2 * k + 1) + ")");
    if (p.kind == PlacementKind::Lattice) {
      p.spacing = r.number("spacing", 0.0, 0.0, 1e3, false, "m");
      if (p.spacing > 0.0 && p.spacing < max_diameter)
        r.fail("spacing", "the lattice pitch " + fmt(p.spacing) + " m is smaller than the largest particle diameter " +
                              fmt(max_diameter) + " m: neighbours would overlap at t = 0");
    }
  }
  r.finish();
  return p;
}

void read_size_distribution(TableReader& sp, SpeciesSpec& spec) {
  std::optional<TableReader> t = sp.table("size_distribution", false);
  if (!t) return;
  if (t->choice<SizeKind>("kind", std::nullopt) == SizeKind::Lognormal) {
    spec.size_kind = SizeKind::Lognormal;
    spec.geometric_std = t->number("geometric_std", std::nullopt, 0.0, 10.0, true, "m");
    if (spec.geometric_std >= spec.diameter)
      t->fail("geometric_std", "must be smaller than the diameter (sieving keeps diameter +- geometric_std)");
  }
  t->finish();
}

void read_initial_motion(TableReader& sp, int dim, SpeciesSpec& spec) {
  if (sp.has("initial_velocity")) {
    auto v = sp.numbers("initial_velocity", dim, dim);
    for (int k = 0; k < dim; ++k) spec.initial_velocity[k] = v[k];
  }
  if (sp.has("initial_angular_velocity")) {
    if (dim == 2) {
      spec.initial_angular_velocity[2] = sp.number("initial_angular_velocity", 0.0, -1e9, 1e9, false, "1/s");
    } else {
      auto w = sp.numbers("initial_angular_velocity", 3, 3);
      for (int k = 0; k < 3; ++k) spec.initial_angular_velocity[k] = w[k];
    }
  }
}

SpeciesSpec read_species(TableReader& sp, const Scene& s) {
  SpeciesSpec spec;
  spec.name = sp.string("name", std::nullopt);
  if (spec.name == "wall") sp.fail("name", "\"wall\" is reserved (it names the walls in [[collisions.pair]])");
  for (auto& other : s.particles.species)
    if (other.name == spec.name) sp.fail("name", "duplicate species name \"" + spec.name + "\"");
  spec.density = sp.number("density", std::nullopt, 0.0, 1e6, true, "kg/m^3");
  // from 1 nm: below it the masses and contact times underflow (docs/scenes.md)
  spec.diameter = sp.number("diameter", std::nullopt, 1e-9, 10.0, false, "m");
  read_size_distribution(sp, spec);
  double lim = std::min(s.domain.width, s.domain.height);
  if (s.dimension == 3) lim = std::min(lim, s.domain.depth);
  if (spec.max_diameter() >= lim)
    sp.fail("diameter",
            "particles of " + fmt(spec.max_diameter()) + " m do not fit in the domain (" + fmt(lim) + " m)");
  // count = 0: a species that only a feed brings in ([[particles.feeds]]),
  // whose placement may then be left out
  const long count = sp.has("count") ? sp.integer("count", std::nullopt, 0, 100000000) : -1;
  if (count == 0 && !sp.has("placement")) {
    spec.count = 0;
    spec.placement.kind = PlacementKind::Lattice;
    spec.placement.region.clear();
  } else {
    spec.placement = read_placement(sp, s.dimension, spec.max_diameter());
    if (spec.placement.kind == PlacementKind::File) spec.count = count < 0 ? 0 : count;
    else if (count < 0) spec.count = sp.integer("count", std::nullopt, 1, 100000000);  // (fails: required)
    else spec.count = count;
  }
  read_initial_motion(sp, s.dimension, spec);
  sp.finish();
  return spec;
}

const char* const kWallNames[6] = {"left", "right", "bottom", "top", "back", "front"};

// The domain's extent along axis k.
double extent(const Scene& s, int k) { return k == 0 ? s.domain.width : k == 1 ? s.domain.height : s.domain.depth; }

FeedSpec read_feed(TableReader& r, const Scene& s, std::size_t index) {
  FeedSpec f;
  f.key = "particles.feeds[" + std::to_string(index) + "]";
  const int dim = s.dimension;
  if (s.species_count() == 1 && !r.has("species")) {
    f.species = 0;
  } else {
    const std::string name = r.string("species", std::nullopt);
    f.species = s.species_index(name);
    if (f.species < 0) r.fail("species", "names no species of [[particles.species]]: \"" + name + "\"");
  }
  const SpeciesSpec& sp = s.particles.species[f.species];
  f.mass_flux = r.number("mass_flux", std::nullopt, 0.0, 1e6, true, "kg/(m^2 s)");
  if (r.has("region")) {
    f.region = r.numbers("region", 2 * dim, 2 * dim);
  } else if (s.gas.enabled) {  // the bottom row of gas cells (thesis ch. 7 §2)
    f.region = {0.0, s.domain.width, 0.0, s.domain.height / s.gas.ny};
    if (dim == 3) f.region.insert(f.region.end(), {0.0, s.domain.depth});
  } else {
    r.fail("region", "is required in a scene without [gas] (its default is the bottom row of gas cells)");
  }
  for (int k = 0; k < dim; ++k) {
    if (!(f.region[2 * k] < f.region[2 * k + 1]))
      r.fail("region", "each lower bound must be below its upper bound (entries " + std::to_string(2 * k) + ", " +
                           std::to_string(2 * k + 1) + ")");
    if (f.region[2 * k] < 0.0 || f.region[2 * k + 1] > extent(s, k) * (1 + 1e-12))
      r.fail("region", "lies outside the domain on axis " + std::to_string(k));
    if (f.region[2 * k + 1] - f.region[2 * k] < sp.max_diameter())
      r.fail("region", "is narrower than a particle of species \"" + sp.name + "\" (" + fmt(sp.max_diameter()) +
                           " m) on axis " + std::to_string(k));
  }
  // the thesis' cross-section: the region's width times one diameter (2-D:
  // a layer one particle deep), or times the region's depth (3-D)
  const double across = f.region[1] - f.region[0];
  const double def = dim == 2 ? across * sp.diameter : across * (f.region[5] - f.region[4]);
  f.cross_section = r.number("cross_section", def, 0.0, 1e6, true, "m^2");
  if (r.has("velocity")) {
    const auto v = r.numbers("velocity", dim, dim);
    for (int k = 0; k < dim; ++k) f.velocity[k] = v[k];
  }
  f.start = r.number("start", 0.0, 0.0, 1e9, false, "s");
  f.end = r.number("end", std::numeric_limits<double>::infinity(), 0.0, std::numeric_limits<double>::infinity(), false,
                   "s");
  if (!(f.end > f.start)) r.fail("end", "must be after start (" + fmt(f.start) + " s)");
  f.max_tries = r.integer("max_tries", 100, 1, 1000000);
  r.finish();
  return f;
}

OutletSpec read_outlet(TableReader& r, const Scene& s, std::size_t index) {
  OutletSpec o;
  o.key = "particles.outlets[" + std::to_string(index) + "]";
  std::vector<std::string> names(kWallNames, kWallNames + 2 * s.dimension);
  const std::string w = r.string("wall", std::nullopt, names);
  o.wall = static_cast<int>(std::find(names.begin(), names.end(), w) - names.begin());
  const int along = o.wall / 2 == 0 ? 1 : 0;  // the first tangential axis
  const double len = extent(s, along);
  o.from = r.number("from", 0.0, 0.0, len, false, "m");
  o.to = r.number("to", len, 0.0, len, false, "m");
  if (!(o.to > o.from)) r.fail("to", "must be above from (" + fmt(o.from) + " m)");
  r.finish();
  return o;
}

}  // namespace

double FeedSpec::rate(double density, double diameter) const {
  return mass_flux * cross_section / (density * M_PI / 6.0 * diameter * diameter * diameter);
}

void read_particles(TableReader& top, Scene& s) {
  std::optional<TableReader> t = top.table("particles", !s.gas.enabled);
  if (!t) return;
  TableReader& r = *t;
  s.particles.model = r.choice<ParticleModel>("model", ParticleModel::SoftSphere);
  if (!r.has("species")) r.fail("species", "is required: at least one [[particles.species]] table");
  std::vector<TableReader> species =
      r.tables("species", "must be an array of tables ([[particles.species]]) with at least one entry");
  // the collision tables hold every pair of species
  if (species.size() > kMaxSpecies)
    r.fail("species", "holds " + std::to_string(species.size()) + " species, more than " + std::to_string(kMaxSpecies));
  for (TableReader& sp : species) s.particles.species.push_back(read_species(sp, s));
  if (r.has("feeds")) {
    std::vector<TableReader> feeds = r.tables("feeds", "must be an array of tables ([[particles.feeds]])");
    for (std::size_t k = 0; k < feeds.size(); ++k) s.particles.feeds.push_back(read_feed(feeds[k], s, k));
  }
  if (r.has("outlets")) {
    std::vector<TableReader> outlets = r.tables("outlets", "must be an array of tables ([[particles.outlets]])");
    for (std::size_t k = 0; k < outlets.size(); ++k) {
      OutletSpec o = read_outlet(outlets[k], s, k);
      for (const OutletSpec& other : s.particles.outlets)
        if (other.wall == o.wall && o.from < other.to && other.from < o.to)
          outlets[k].fail("from", "overlaps " + other.key + " on the same wall");
      s.particles.outlets.push_back(o);
    }
  }
  for (std::size_t k = 0; k < s.particles.species.size(); ++k) {
    const SpeciesSpec& sp = s.particles.species[k];
    bool fed = false;
    for (const FeedSpec& f : s.particles.feeds) fed |= f.species == static_cast<int>(k);
    if (sp.count == 0 && sp.placement.kind != PlacementKind::File && !fed)
      species[k].fail("count", "is 0 and no [[particles.feeds]] entry brings species \"" + sp.name +
                                   "\" in: give it a count of at least 1");
  }
  if (r.has("capacity")) {
    if (s.particles.feeds.empty())
      r.fail("capacity", "sizes the output of a scene with [[particles.feeds]]: this scene has none");
    s.particles.capacity = r.integer("capacity", std::nullopt, 1, 2000000000);
    if (s.particles.capacity < s.particle_count())
      r.fail("capacity", "is below the scene's " + std::to_string(s.particle_count()) + " initial particles");
  }
  r.finish();
}

}  // namespace dpm
