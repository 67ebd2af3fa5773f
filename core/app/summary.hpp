#pragma once
// The summary that `dpm run` prints at the end of a run (README,
// docs/output.md): throughput, where the time went, the gas, the energy
// ledger, the contacts, the bubble reports and the output files.
#include <iosfwd>

#include "core/app/bubble_reports.hpp"
#include "core/output/output_file.hpp"
#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

struct RunTimes {
  double wall = 0;    // s of the whole run
  double output = 0;  // s of it writing snapshots
};

void print_summary(std::ostream& out, const Scene& s, const Simulation& sim, const Ledger& last, const RunTimes& t,
                   const BubbleReports& reports, const OutputFile& file);

}  // namespace dpm
