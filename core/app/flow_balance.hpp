#pragma once
// The balance of a scene with open particle boundaries ([[particles.feeds]],
// [[particles.outlets]]; docs/output.md) as the run loop follows it from
// series row to series row: the previous row, which the interval columns
// of the next compare with (core/output/series.hpp), and the steady state
// of thesis ch. 7 §3 (the outlet flux equals the inlet flux on average):
// the first row at which the mass removed over the last kWindow seconds is
// within kTolerance of the mass fed over them.
#include <deque>

#include "core/output/series.hpp"
#include "core/output/state_file.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

class FlowBalance {
 public:
  static constexpr double kWindow = 1.0;     // s
  static constexpr double kTolerance = 0.1;  // relative

  // The previous row (nullptr before the first).
  const SeriesMemory* previous() const { return rows_.empty() ? nullptr : &rows_.back(); }
  // A row has been written with this ledger.
  void add(const Ledger& l);
  // The time at which the steady state was first reached; negative: not yet.
  double steady_from() const { return steady_; }
  // The fed and removed mass over the window before the last row, kg (the
  // summary's figures; 0 while the run is shorter than the window).
  double window_fed() const { return window_fed_; }
  double window_removed() const { return window_removed_; }

  void save(StateWriter& w) const;
  void restore(const StateReader& r);

 private:
  std::deque<SeriesMemory> rows_;  // the rows of the last window and the one before it (the last: the previous row)
  double steady_ = -1.0;
  double window_fed_ = 0.0, window_removed_ = 0.0;
};

}  // namespace dpm
