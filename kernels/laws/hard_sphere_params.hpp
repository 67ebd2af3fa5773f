#pragma once
// Host-side part of the hard-sphere collision law (kernels/laws/hard_sphere.hpp):
// the three collision parameters of one pair kind (species-species or
// species-wall, thesis ch. 2 §2.1) and the elastic threshold MINCO. No Kokkos,
// so that host-only code (core/scene/, toml++) can include it.

namespace dpm {

struct HardSphereParams {
  double restitution = 1.0;             // e, 0 <= e <= 1 (eq 2.17)
  double friction = 0.0;                // mu >= 0 (eq 2.18, 2.24)
  double tangential_restitution = 0.0;  // beta0, 0 <= beta0 <= 1 (eq 2.19)
  // MINCO (§2.1, text after eq 2.19): a collision whose normal impact
  // velocity is below this is treated with e = 1; mu and beta0 still apply.
  double elastic_below = 1.0e-4;  // m/s
};

}  // namespace dpm
