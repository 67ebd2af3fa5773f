#pragma once
// The time series of a run (docs/output.md, "Time-series columns"): one
// table of columns, each with its name, unit, meaning and value, from which
// the output file's datasets, every row, and the column lists of
// docs/output.md all come (`dpm info --series-columns` prints those lists;
// a test keeps the document equal to them).
#include <iosfwd>
#include <string>
#include <vector>

#include "core/scene/scene.hpp"
#include "core/steppers/simulation.hpp"

namespace dpm {

class GasSolver;

// The scenes a column appears in.
enum class SeriesGroup {
  Always,              // every scene
  ParallelHardSphere,  // hard_sphere.processor = "parallel" (with "auto" the choice depends on the thread count)
  Gas,                 // an enabled [gas]
  Coupled,             // particles and an enabled [gas]
  Open,                // [[particles.feeds]] or [[particles.outlets]]
  Probes,              // one column per [[probes]] entry
  Segregation,         // one column per [[statistics]] entry of kind = "segregation"
};

// What the interval columns of a row compare with: the previous row's time
// and cumulative masses through the open boundaries.
struct SeriesMemory {
  double time = 0.0;
  double fed_mass = 0.0, removed_mass = 0.0;  // kg
};

// What one row is made of.
struct SeriesRow {
  const Scene& scene;
  const Ledger& ledger;
  long substeps;                           // contact sub-steps since the start
  const GasSolver* gas;                    // nullptr in a dry scene
  const SeriesMemory* previous = nullptr;  // the previous row (nullptr: none, the first row)
};

struct SeriesColumn {
  const char* name;
  const char* unit;  // "–": a count or a ratio
  SeriesGroup group;
  const char* meaning;  // docs/output.md
  double (*value)(const SeriesRow&);
};

// Every fixed column, in output order (the probes' and the segregation
// statistics' columns follow them).
const std::vector<SeriesColumn>& series_table();

// The columns of a scene, and the values of one row in the same order.
std::vector<std::string> series_columns(const Scene& s);
std::vector<double> series_row(const SeriesRow& r);

// The column lists of docs/output.md, each group's markdown table between
// the markers <!-- series:GROUP --> and <!-- /series:GROUP -->.
void write_series_docs(std::ostream& out);

}  // namespace dpm
