#include "simulation.hpp"

#include "backends.hpp"
#include <sstream>

namespace dpm {

// Defined in the instance files, one per execution space.
std::unique_ptr<Simulation> make_soft_sphere_default(const Scene&, const HostParticles&);
#if defined(DPM_HAVE_SERIAL_BACKEND)
std::unique_ptr<Simulation> make_soft_sphere_serial(const Scene&, const HostParticles&);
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
  if (backend == "default") return make_soft_sphere_default(scene, particles);
#if defined(DPM_HAVE_SERIAL_BACKEND)
  if (backend == "serial") return make_soft_sphere_serial(scene, particles);
#endif
  std::ostringstream o;
  o << "unknown backend '" << backend << "'; this build has:";
  for (auto& b : available_backends()) o << " " << b;
  throw SceneError(o.str());
}

std::size_t estimate_bytes(const Scene& s) {
  const long n = s.particle_count();
  const int D = s.dimension, R = D == 2 ? 1 : 3;
  // state: x, v, f, (D) w, t (R), radius, mass, work (double), species, id (int)
  std::size_t state = n * (sizeof(double) * (3 * D + 2 * R + 3) + 2 * sizeof(int));
  // list: offsets + entries of partner (int) and xi (D doubles) + x_build;
  // about 3^D/2 partners per particle in a dense packing with the default skin
  const double partners = D == 2 ? 6.5 : 13.0;
  std::size_t list = n * (sizeof(int) + D * sizeof(double)) +
                     static_cast<std::size_t>(n * partners) * (sizeof(int) + D * sizeof(double));
  std::size_t cells = n * 3 * sizeof(int);
  return state + list + cells;
}

}  // namespace dpm
