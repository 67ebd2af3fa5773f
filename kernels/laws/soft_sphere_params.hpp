#pragma once
// Host-only part of the soft-sphere law (kernels/laws/soft_sphere.hpp): the
// parameters of a pair kind and the formulas that derive them. No Kokkos, so
// that host-only code (core/scene/, toml++) compiles without the CUDA front end.
#include <cmath>

namespace dpm {

// Parameters of one pair kind (species-species or species-wall). Damping is
// stored as a factor c with eta = c * sqrt(m_eff), m_eff = 1/B2, so that each
// contact of a polydisperse bed gets exactly its restitution.
struct SoftSphereParams {
  double normal_stiffness = 0.0;           // k_n, N/m
  double tangential_stiffness = 0.0;       // k_t, N/m
  double normal_damping_factor = 0.0;      // c_n, sqrt(N/m)
  double tangential_damping_factor = 0.0;  // c_t, sqrt(N/m)
  double friction = 0.0;                   // mu
};

// eq 2.56 with eq 2.55 inserted: eta_n = -2 ln e sqrt(k_n / B2) / sqrt(pi^2 + ln^2 e);
// e = 0 gives the critical form eq 2.57, eta_n = 2 sqrt(k_n / B2).
inline double normal_damping_factor(double restitution, double normal_stiffness) {
  if (restitution <= 0.0) return 2.0 * std::sqrt(normal_stiffness);
  const double l = std::log(restitution);
  return -2.0 * l * std::sqrt(normal_stiffness) / std::sqrt(M_PI * M_PI + l * l);
}

// eq 2.60 with eq 2.58 and B1 = 7/2 B2 (eq 2.15-2.16, solid spheres):
// eta_t = -2 ln b0 sqrt(k_t / B1) / sqrt(pi^2 + ln^2 b0); b0 = 0 gives the
// critically damped form eta_t = 2 sqrt(k_t / B1). (The OCR of eq 2.61 reads
// "4/7"; the form used here is the b0 -> 0 limit of eq 2.60, i.e. critical
// damping of the tangential oscillator of eq 2.58.)
inline double tangential_damping_factor(double tangential_restitution, double tangential_stiffness) {
  const double inv_sqrt_b1_ratio = std::sqrt(2.0 / 7.0);
  if (tangential_restitution <= 0.0) return 2.0 * inv_sqrt_b1_ratio * std::sqrt(tangential_stiffness);
  const double l = std::log(tangential_restitution);
  return -2.0 * l * inv_sqrt_b1_ratio * std::sqrt(tangential_stiffness) / std::sqrt(M_PI * M_PI + l * l);
}

inline SoftSphereParams make_soft_sphere_params(double restitution, double friction, double tangential_restitution,
                                                double normal_stiffness, double tangential_stiffness) {
  SoftSphereParams p;
  p.normal_stiffness = normal_stiffness;
  p.tangential_stiffness = tangential_stiffness;
  p.normal_damping_factor = normal_damping_factor(restitution, normal_stiffness);
  p.tangential_damping_factor = tangential_damping_factor(tangential_restitution, tangential_stiffness);
  p.friction = friction;
  return p;
}

// Normal contact time, eq 2.55: t = sqrt((pi^2 + ln^2 e) / (B2 k_n)); for
// e = 0 (infinite contact time) the undamped half period pi / sqrt(B2 k_n)
// is returned, the time scale that limits the explicit integration.
inline double normal_contact_time(double restitution, double b2, double normal_stiffness) {
  const double l = restitution > 0.0 ? std::log(restitution) : 0.0;
  return std::sqrt((M_PI * M_PI + l * l) / (b2 * normal_stiffness));
}
// Tangential contact time, eq 2.58 with B1 = 7/2 B2.
inline double tangential_contact_time(double tangential_restitution, double b2, double tangential_stiffness) {
  const double l = tangential_restitution > 0.0 ? std::log(tangential_restitution) : 0.0;
  return std::sqrt((M_PI * M_PI + l * l) / (3.5 * b2 * tangential_stiffness));
}

}  // namespace dpm
