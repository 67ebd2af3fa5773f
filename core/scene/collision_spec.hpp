#pragma once
// The validated [collisions] table of a scene: the three collision
// parameters of every pair kind (thesis ch. 2 §2.1), resolved per species
// pair and species-wall pair (docs/scenes.md). Host-only, no Kokkos.
#include <vector>

namespace dpm {

struct CollisionSpec {
  double restitution = 1.0;             // e
  double friction = 0.0;                // mu
  double tangential_restitution = 0.0;  // beta0
};

struct CollisionTables {
  std::vector<CollisionSpec> pair;  // pair[a * S + b], symmetric
  std::vector<CollisionSpec> wall;  // wall[a]
};

}  // namespace dpm
