#pragma once
// The running sums of one [[statistics]] entry (core/scene/statistics_spec.hpp)
// as the output file takes them (core/output/output_file.hpp,
// write_statistics): host arrays, no Kokkos.
#include <vector>

#include "core/scene/statistics_spec.hpp"

namespace dpm {

struct StatisticsResult {
  StatisticsSpec spec;
  int dimension = 2, species = 1;
  long particles = 0;                         // in the scene
  double depth = 0.0;                         // 3-D: the domain's depth (the cells' volume dx dy depth)
  long samples = 0;                           // samples taken
  double first = 0.0, last = 0.0;             // their times, s
  std::vector<double> sums;                   // [cell][q], kernels/statistics/eulerian.hpp
  std::vector<double> gas_eps, gas_u, gas_v;  // on the gas grid: sums over the samples per cell, else empty
  // kind = "frame", per cell (one without `cells`): the histogram of the
  // species' mass fraction (cell-major, `bins` per cell), the frames with no
  // particle in the cell, and the sums of the fraction and its square;
  // kind = "segregation" (one cell): the same of the degree of segregation s
  // (the frames where s is undefined are the empty ones), and the sums of the
  // jetsam's and the flotsam's mean heights over the other frames
  std::vector<long> histogram;
  std::vector<long> empty_frames;
  std::vector<double> fraction_sums, fraction_squares;
  double height_sums[2] = {0.0, 0.0};
  // kind = "particle": per particle (N x (2 D + 1)): the sums of v, |v|, x;
  // and the particles' ids
  std::vector<double> particle_sums;
  std::vector<int> ids;
};

}  // namespace dpm
