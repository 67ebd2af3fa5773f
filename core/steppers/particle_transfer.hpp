#pragma once
// Host particles (core/placement/particles.hpp) to and from the Kokkos state
// (kernels/common/particle_views.hpp), shared by the steppers.
#include "core/placement/particles.hpp"
#include "kernels/common/particle_views.hpp"

namespace dpm {

// Allocates p for hp's particles and copies positions, velocities, angular
// velocities, radii, masses, species and ids in.
template <class Space, int D>
void upload_particles(const HostParticles& hp, ParticleViews<Space, D>& p) {
  constexpr int R = SpinDim<D>::value;
  const long n = hp.size();
  p.allocate(n);
  auto x = Kokkos::create_mirror_view(p.x);
  auto v = Kokkos::create_mirror_view(p.v);
  auto w = Kokkos::create_mirror_view(p.w);
  auto r = Kokkos::create_mirror_view(p.radius);
  auto m = Kokkos::create_mirror_view(p.mass);
  auto sp = Kokkos::create_mirror_view(p.species);
  auto id = Kokkos::create_mirror_view(p.id);
  for (long i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) x(i, k) = hp.position[i * D + k];
    for (int k = 0; k < D; ++k) v(i, k) = hp.velocity[i * D + k];
    for (int k = 0; k < R; ++k) w(i, k) = hp.angular_velocity[i * R + k];
    r(i) = hp.radius[i];
    m(i) = hp.mass[i];
    sp(i) = hp.species[i];
    id(i) = hp.id[i];
  }
  Kokkos::deep_copy(p.x, x);
  Kokkos::deep_copy(p.v, v);
  Kokkos::deep_copy(p.w, w);
  Kokkos::deep_copy(p.radius, r);
  Kokkos::deep_copy(p.mass, m);
  Kokkos::deep_copy(p.species, sp);
  Kokkos::deep_copy(p.id, id);
}

// The state of p as host particles (a snapshot).
template <class Space, int D>
HostParticles download_particles(const ParticleViews<Space, D>& p) {
  constexpr int R = SpinDim<D>::value;
  HostParticles hp;
  hp.dimension = D;
  const long n = p.size();
  auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.x);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
  auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.w);
  auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.radius);
  auto m = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.mass);
  auto sp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.species);
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.id);
  hp.position.resize(n * D);
  hp.velocity.resize(n * D);
  hp.angular_velocity.resize(n * R);
  for (long i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) hp.position[i * D + k] = x(i, k);
    for (int k = 0; k < D; ++k) hp.velocity[i * D + k] = v(i, k);
    for (int k = 0; k < R; ++k) hp.angular_velocity[i * R + k] = w(i, k);
    hp.radius.push_back(r(i));
    hp.mass.push_back(m(i));
    hp.species.push_back(sp(i));
    hp.id.push_back(id(i));
  }
  return hp;
}

}  // namespace dpm
