// The [collisions] table (docs/scenes.md): the default collision parameters
// of particle pairs and of walls, and per-pair entries ([[collisions.pair]])
// for species pairs and species-wall pairs.
#include <utility>

#include "core/scene/readers.hpp"

namespace dpm {

namespace {

CollisionSpec read_collision(TableReader& r, const CollisionSpec& def) {
  CollisionSpec c;
  c.restitution = r.number("restitution", def.restitution, 0.0, 1.0);
  c.friction = r.number("friction", def.friction, 0.0, 1e6);
  c.tangential_restitution = r.number("tangential_restitution", def.tangential_restitution, 0.0, 1.0);
  return c;
}

// One [[collisions.pair]] entry into the tables.
void read_pair(TableReader& p, Scene& s, const CollisionSpec& def_pair, const CollisionSpec& def_wall) {
  const int S = s.species_count();
  const std::optional<std::vector<std::string>> names = p.string_pair("species");
  if (!names) p.fail("species", "is required: two species names, or a species and \"wall\"");
  std::string a = (*names)[0], b = (*names)[1];
  if (a == "wall") std::swap(a, b);
  if (a == "wall") p.fail("species", "names no species: walls do not collide with walls (use [collisions.wall])");
  const int ia = s.species_index(a);
  if (ia < 0) p.fail("species", "unknown species \"" + a + "\"");
  if (b == "wall") {
    s.collisions.wall[ia] = read_collision(p, def_wall);
  } else {
    const int ib = s.species_index(b);
    if (ib < 0) p.fail("species", "unknown species \"" + b + "\"");
    const CollisionSpec c = read_collision(p, def_pair);
    s.collisions.pair[ia * S + ib] = c;
    s.collisions.pair[ib * S + ia] = c;
  }
  p.finish();
}

}  // namespace

void read_collisions(TableReader& top, Scene& s) {
  const int S = s.species_count();
  CollisionTables& c = s.collisions;
  c.pair.assign(static_cast<size_t>(S * S), CollisionSpec{});
  c.wall.assign(static_cast<size_t>(S), CollisionSpec{});
  std::optional<TableReader> t = top.table("collisions", false);
  if (!t) return;
  TableReader& r = *t;
  const CollisionSpec def_pair = read_collision(r, CollisionSpec{});
  CollisionSpec def_wall = def_pair;
  if (std::optional<TableReader> w = r.table("wall", false)) {
    def_wall = read_collision(*w, def_pair);
    w->finish();
  }
  c.pair.assign(static_cast<size_t>(S * S), def_pair);
  c.wall.assign(static_cast<size_t>(S), def_wall);
  for (TableReader& p : r.tables("pair", "must be an array of tables ([[collisions.pair]])"))
    read_pair(p, s, def_pair, def_wall);
  r.finish();
}

}  // namespace dpm
