#include "core/steppers/simulation.hpp"

#include <sstream>
#include "core/steppers/backends.hpp"

namespace dpm {

std::size_t particle_bytes(const Scene& s);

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

std::size_t estimate_bytes(const Scene& s) {
  // gas: about 30 doubles per cell of fields, the pressure matrix (10
  // entries per cell with its copy) and its sparse factor (measured with
  // GasSolver::bytes(): ~16 entries per cell on 39 x 60, ~34 on 200 x 400)
  const double cells = s.gas.enabled ? (s.gas.nx + 2.0) * (s.gas.ny + 2.0) : 0.0;
  const double gas = cells * (30.0 * sizeof(double) + 45.0 * (sizeof(double) + sizeof(int)));
  return static_cast<std::size_t>(gas) + particle_bytes(s);
}

std::size_t particle_bytes(const Scene& s) {
  const double n = static_cast<double>(s.particle_count());
  const int D = s.dimension, R = D == 2 ? 1 : 3;
  if (s.hard_sphere_model()) {
    // state: x, v, f (D), w, t (R), radius, mass, work, t_ref, event time
    // (double), species, id, event partner, cell, slot (int), x at the build
    // (D); list entries: the particles of a dense packing in the square of
    // side D_nblist (about 0.9 D_nblist^2 in 2-D, 0.74 D_nblist^3 in 3-D)
    const double state = sizeof(double) * (4 * D + 2 * R + 5) + 5 * sizeof(int);
    const double L = s.hard_sphere.neighbor_list_size;
    const double entries = D == 2 ? 0.9 * L * L : 0.74 * L * L * L;
    return static_cast<std::size_t>(n * (state + 1.2 * entries * sizeof(int)));
  }
  // state: x, v, f (D), w, t (R), radius, mass, work (double), species, id (int)
  const double state = sizeof(double) * (3 * D + 2 * R + 3) + 2 * sizeof(int);
  // per particle: x at the list build, list offset, cell index and slot in the cell list
  const double fixed = sizeof(double) * D + 4 * sizeof(int);
  // list entries per particle in a dense packing with the default skin
  // (measured: ~6 in 2-D, ~12 in 3-D): partner and slot (int); half of them
  // own a slot: history (D), sqrt(m_eff), force (D) and arm (R) doubles
  const double entries = D == 2 ? 6.0 : 12.0;
  const double per_entry = 2 * sizeof(int) + 0.5 * sizeof(double) * (2 * D + 1 + R);
  return static_cast<std::size_t>(n * (state + fixed + entries * per_entry));
}

}  // namespace dpm
