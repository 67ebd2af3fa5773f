// Hard-sphere steppers on the Serial execution space (the determinism oracle).
#include "core/steppers/backends.hpp"
#include "core/steppers/hard_sphere_stepper.hpp"

namespace dpm {
#if defined(DPM_HAVE_SERIAL_BACKEND)
std::unique_ptr<Simulation> make_hard_sphere_serial(const Scene& s, const HostParticles& p) {
  using Space = Kokkos::Serial;
  if (s.dimension == 2) return std::make_unique<HardSphereStepper<Space, 2>>(s, p, "serial");
  return std::make_unique<HardSphereStepper<Space, 3>>(s, p, "serial");
}
#endif
}  // namespace dpm
