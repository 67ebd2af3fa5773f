// Steppers on Kokkos' default execution space (OpenMP here, CUDA on GPUs).
#include "core/steppers/soft_sphere_stepper.hpp"

namespace dpm {
std::unique_ptr<Simulation> make_soft_sphere_default(const Scene& s, const HostParticles& p) {
  using Space = Kokkos::DefaultExecutionSpace;
  if (s.dimension == 2) return std::make_unique<SoftSphereStepper<Space, 2>>(s, p, "default");
  return std::make_unique<SoftSphereStepper<Space, 3>>(s, p, "default");
}
}  // namespace dpm
