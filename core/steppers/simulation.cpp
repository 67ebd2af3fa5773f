#include "core/steppers/simulation.hpp"

#include <sstream>
#include "core/steppers/backends.hpp"

namespace dpm {

// Defined in the instance files, one per execution space.
std::unique_ptr<Simulation> make_soft_sphere_default(const Scene&, const HostParticles&);
std::unique_ptr<Simulation> make_hard_sphere_default(const Scene&, const HostParticles&);
std::unique_ptr<Simulation> make_gas_only(const Scene&, bool parallel);  // core/steppers/gas_only.cpp
#if defined(DPM_HAVE_SERIAL_BACKEND)
std::unique_ptr<Simulation> make_soft_sphere_serial(const Scene&, const HostParticles&);
std::unique_ptr<Simulation> make_hard_sphere_serial(const Scene&, const HostParticles&);
#endif

std::vector<std::string> available_backends() {
  std::vector<std::string> b{"default"};
#if defined(DPM_HAVE_SERIAL_BACKEND)
  b.push_back("serial");
#endif
  return b;
}

std::string backend_description(const std::string& backend) {
  if (backend == "serial") return "Serial";
  return Kokkos::DefaultExecutionSpace::name();
}

int backend_concurrency(const std::string& backend) {
  if (backend == "serial") return 1;
  return Kokkos::DefaultExecutionSpace().concurrency();
}

std::unique_ptr<Simulation> make_simulation(const Scene& scene, const HostParticles& particles,
                                            const std::string& backend) {
  if (scene.gas.enabled && !scene.has_particles()) {
    // a single-phase gas flow: host code, the same for every backend
    if (backend != "default" && backend != "serial") {
      std::ostringstream o;
      o << "unknown backend '" << backend << "'";
      throw SceneError(o.str());
    }
    return make_gas_only(scene, backend == "default");
  }
  const bool hs = scene.hard_sphere_model();
  if (backend == "default")
    return hs ? make_hard_sphere_default(scene, particles) : make_soft_sphere_default(scene, particles);
#if defined(DPM_HAVE_SERIAL_BACKEND)
  if (backend == "serial")
    return hs ? make_hard_sphere_serial(scene, particles) : make_soft_sphere_serial(scene, particles);
#endif
  std::ostringstream o;
  o << "unknown backend '" << backend << "'; this build has:";
  for (auto& b : available_backends()) o << " " << b;
  throw SceneError(o.str());
}

}  // namespace dpm
