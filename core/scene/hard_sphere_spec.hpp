#pragma once
// The validated [hard_sphere] table of a scene (thesis ch. 2 §2.3-2.4,
// docs/scenes.md). Host-only, no Kokkos.
#include "core/scene/choices.hpp"
#include "kernels/hard_sphere/event_search.hpp"

namespace dpm {

template <>
struct Choices<EventSearch> {
  static constexpr std::array<Choice<EventSearch>, 3> all{
      {{EventSearch::Calendar, "calendar"}, {EventSearch::Tree, "tree"}, {EventSearch::Heap, "heap"}}};
};

// hard_sphere.processor: the serial reference, the cell-parallel processor
// (kernels/hard_sphere/region_processor.hpp), or "auto": the parallel one
// from kAutoParallelParticles particles on two or more threads.
enum class EventProcessor { Auto, Serial, Parallel };
template <>
struct Choices<EventProcessor> {
  static constexpr std::array<Choice<EventProcessor>, 3> all{
      {{EventProcessor::Auto, "auto"}, {EventProcessor::Serial, "serial"}, {EventProcessor::Parallel, "parallel"}}};
};
// (docs/scenes.md: the crossover of the 2-D benchmark gas lies between
// 5,000 and 10,000 particles on 2 threads)
constexpr long kAutoParallelParticles = 10000;

// hard_sphere.region_cuts: the parallel processor's slab borders at equal
// shares of the last step's collisions, or at equal widths.
enum class RegionCuts { Balanced, Equal };
template <>
struct Choices<RegionCuts> {
  static constexpr std::array<Choice<RegionCuts>, 2> all{
      {{RegionCuts::Balanced, "balanced"}, {RegionCuts::Equal, "equal"}}};
};

struct HardSphereSpec {
  double neighbor_list_size = 3.0;          // D_nblist: side of the neighbour square in units of R_a + R_b
  int neighbor_list_interval = 0;           // dt_nblist in steps DT; 0: rebuilt only by displacement
  double elastic_below = 1.0e-4;            // MINCO, m/s
  long max_collisions_per_particle = 1000;  // per step DT: beyond it the run stops (exit 3)
  double overlap_tolerance = 1.0e-6;        // fraction of the smaller diameter: beyond it the run stops (exit 3)
  EventSearch event_search = EventSearch::Calendar;
  EventProcessor processor = EventProcessor::Auto;
  int regions = 2;  // parallel processor: slabs along x
  RegionCuts region_cuts = RegionCuts::Balanced;
  // The processor a run of n particles on `threads` threads takes.
  bool parallel(long n, int threads) const {
    return processor == EventProcessor::Parallel ||
           (processor == EventProcessor::Auto && n >= kAutoParallelParticles && threads >= 2);
  }
};

}  // namespace dpm
