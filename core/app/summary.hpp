#pragma once
// The summary that `dpm run` prints at the end of a run (README,
// docs/output.md): throughput, where the time went, the gas, the energy
// ledger, the contacts, the bubble reports and the output files.
#include <iosfwd>
#include <string>

#include "core/app/bubble_reports.hpp"
#include "core/output/output_file.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

struct RunTimes {
  double wall = 0;    // s of the whole run (of this process, when resumed)
  double output = 0;  // s of it writing snapshots
  // checkpoints written by this process, their time and the size of the last
  long checkpoints = 0;
  double checkpoint = 0;
  double checkpoint_bytes = 0;
  std::string checkpoint_path;
  // where this process started: t = 0, or the checkpoint it resumed from
  // (the throughput counts this process's work only)
  double start_time = 0;
  long start_substeps = 0, start_events = 0;
  // open particle boundaries (core/app/flow_balance.hpp): when the outlet
  // flux first matched the feed (negative: not in this run), and the masses
  // fed and removed in the last window
  double steady_from = -1, window_fed = 0, window_removed = 0;
};

void print_summary(std::ostream& out, const Scene& s, const Simulation& sim, const Ledger& last, const RunTimes& t,
                   const BubbleReports& reports, const OutputFile& file);

}  // namespace dpm
