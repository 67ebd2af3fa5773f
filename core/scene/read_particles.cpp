// The [particles] table (docs/scenes.md): the contact model and the
// species, each with its size distribution and placement.
#include <algorithm>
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
  spec.placement = read_placement(sp, s.dimension, spec.max_diameter());
  if (spec.placement.kind == PlacementKind::File) spec.count = sp.integer("count", 0, 0, 100000000);
  else spec.count = sp.integer("count", std::nullopt, 1, 100000000);
  read_initial_motion(sp, s.dimension, spec);
  sp.finish();
  return spec;
}

}  // namespace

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
  r.finish();
}

}  // namespace dpm
