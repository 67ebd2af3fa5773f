#pragma once
// The validated [soft_sphere] table of a scene (thesis ch. 2 §3,
// docs/scenes.md). Host-only, no Kokkos.

namespace dpm {

struct SoftSphereSpec {
  double normal_stiffness = 0.0;                  // k_n, N/m
  double tangential_stiffness_ratio = 2.0 / 7.0;  // k_t / k_n (eq 2.59 with e = beta0)
  double neighbor_skin = 0.25;                    // fraction of the largest diameter
  double max_overlap = 0.1;                       // fraction of the smaller diameter: beyond it the run stops (exit 3)
};

}  // namespace dpm
