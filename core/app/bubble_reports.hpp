#pragma once
// The report_times of the bubble probes (docs/scenes.md, [[probes]]): the
// bubble's diameter (with at = "largest" the whole bubble) when the run
// first reaches each time, at the end of the step that ends at or after it,
// for the run summary.
#include <iosfwd>
#include <vector>

#include "core/gas/bubbles.hpp"
#include "core/output/state_file.hpp"
#include "core/scene/scene.hpp"

namespace dpm {

class Simulation;

class BubbleReports {
 public:
  explicit BubbleReports(const Scene& s);
  // Takes the reports due at the simulation's time.
  void take(const Simulation& sim);
  // One summary line per probe with report times.
  void print(std::ostream& out) const;
  // The reports taken so far, in a checkpoint (docs/output.md).
  void save(StateWriter& w) const;
  void restore(const StateReader& r);

 private:
  struct Report {
    std::size_t probe;
    double want, at = 0.0, diameter = 0.0;
    BubbleRegion bubble{};  // at = "largest"
    bool done = false;
  };
  void print_probe(std::ostream& out, std::size_t k) const;
  const Scene& scene_;
  double eps_;  // a step's time tolerance
  std::vector<Report> reports_;
};

}  // namespace dpm
