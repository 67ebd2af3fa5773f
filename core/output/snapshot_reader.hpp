#pragma once
// Reading one snapshot of an output file written by dpm
// (docs/output.md), for placement kind = "file" (core/placement/).
#include <string>
#include <vector>

namespace dpm {

struct SnapshotData {
  int dimension = 2;
  double time = 0.0;
  std::vector<double> position, velocity, angular_velocity, radius;
  std::vector<int> species, id;
  long count() const { return static_cast<long>(radius.size()); }
};

// Reads snapshot `index` (-1: the last written) of `file`, keeping only the
// particles of species `species_name` among the snapshot's own
// /snapshots/particle_count[index] (all N rows of the records in files
// written before that dataset existed). Throws SceneError on any problem.
SnapshotData read_snapshot(const std::string& file, long index, const std::string& species_name, int dimension);

}  // namespace dpm
