#pragma once
// The validated [domain] and [time] tables of a scene (docs/scenes.md).
// Host-only, no Kokkos.
#include "core/scene/choices.hpp"

namespace dpm {

struct DomainSpec {
  double width = 0.0, height = 0.0, depth = 0.0;  // m; depth 0 in 2-D
};

enum class Integrator { Euler, Verlet, DiscreteGradient };
template <>
struct Choices<Integrator> {
  static constexpr std::array<Choice<Integrator>, 3> all{{{Integrator::Euler, "euler"},
                                                          {Integrator::Verlet, "verlet"},
                                                          {Integrator::DiscreteGradient, "discrete-gradient"}}};
};

struct TimeSpec {
  double dt = 0.0;            // DT, s: the external forces' step
  int contact_substeps = 10;  // soft sphere: DT_contact = DT / contact_substeps
  double output_interval = 0.0;
  double series_interval = 0.0;
  double checkpoint_interval = 0.0;  // s of simulated time between checkpoints (docs/output.md); 0: none by time
  Integrator integrator = Integrator::Verlet;
  double iteration_tolerance = 1e-10;  // discrete-gradient: relative velocity change
  int max_iterations = 30;             // discrete-gradient: per contact sub-step
  double contact_dt() const { return dt / contact_substeps; }
};

}  // namespace dpm
