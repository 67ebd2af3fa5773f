// Hard-sphere steppers on Kokkos' default execution space.
#include "core/steppers/hard_sphere_stepper.hpp"

namespace dpm {
std::unique_ptr<Simulation> make_hard_sphere_default(const Scene& s, const HostParticles& p) {
  using Space = Kokkos::DefaultExecutionSpace;
  if (s.dimension == 2) return std::make_unique<HardSphereStepper<Space, 2>>(s, p, "default");
  return std::make_unique<HardSphereStepper<Space, 3>>(s, p, "default");
}
}  // namespace dpm
