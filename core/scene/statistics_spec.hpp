#pragma once
// The validated [[statistics]] of a scene (docs/scenes.md): time averages
// taken during the run on a grid of cells over a region of the domain.
// Host-only, no Kokkos.
#include <string>
#include <vector>

#include "core/scene/choices.hpp"

namespace dpm {

enum class StatisticsKind { Eulerian, Frame, Particle, Segregation, Tracking };
template <>
struct Choices<StatisticsKind> {
  static constexpr std::array<Choice<StatisticsKind>, 5> all{{{StatisticsKind::Eulerian, "eulerian"},
                                                              {StatisticsKind::Frame, "frame"},
                                                              {StatisticsKind::Particle, "particle"},
                                                              {StatisticsKind::Segregation, "segregation"},
                                                              {StatisticsKind::Tracking, "tracking"}}};
};

// kind = "eulerian": per cell of an nx x ny grid over the region
// [x0, x1] x [y0, y1] (averaged over the depth in 3-D), the particles' solids
// fraction, mass-weighted velocity, granular temperature and mass flux, per
// species too, their occupancy, and on the gas grid the gas' void fraction
// and velocity. An axial profile is a grid of 1 x ny cells, a radial one at
// height h a grid of nx x 1 cells over a band around h.
// kind = "frame": per sample, the mass fraction of one species among the
// particles in the region, kept as a histogram of `bins` bins over [0, 1]
// (thesis Fig 6.7); with `cells`, in each cell of the grid (the variance of
// a profile over slices, Figs 6.6 and 6.9).
// kind = "particle": per particle, the time averages of its velocity, speed
// and position (thesis ch. 8 §4).
// kind = "segregation": per sample, the degree of segregation s of a jetsam
// and a flotsam species among the particles in the region (Goldschmidt et
// al., Powder Technol. 138 (2003) 135-159; kernels/statistics/segregation.hpp),
// kept as a histogram of `bins` bins over [-1, 1], its mean and spread and the
// species' mean heights; and the series column s_<name> at every row.
// kind = "tracking": the analysis of a positron emission particle tracking
// (PEPT) experiment (thesis ch. 8 §4) applied to every particle, or to the
// particles of `ids`, as if each were a tracer: per cell the occupancy (the
// share of the tracked particle-samples), the number-weighted mean velocity
// and speed, and the histogram of the particles' speeds over [0, speed_max]
// (kernels/statistics/tracking.hpp).
struct StatisticsSpec {
  StatisticsKind kind = StatisticsKind::Eulerian;
  std::string name;             // the group /statistics/<name> of the output file
  int species = 0;              // frame: the species whose mass fraction is taken
  int jetsam = 0, flotsam = 1;  // segregation: the sinking and the floating species
  int bins = 20;  // frame: histogram bins over [0, 1]; segregation: over [-1, 1]; tracking: speeds over [0, speed_max]
  double speed_max = 1.0;                             // tracking: m/s, the upper edge of the speed histogram
  std::vector<long> ids;                              // tracking: the particles tracked, ascending (empty: all)
  double start = 0.0;                                 // s: the first sample (the thesis discards the first 2 s)
  double interval = 0.0;                              // s between samples (scene default: time.dt, every step)
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;      // the region, m
  int nx = 1, ny = 1;                                 // its cells
  bool gas_grid = false;                              // the grid is the gas grid: the gas fields are averaged too
  bool per_cell = false;                              // frame: a histogram in each of the nx x ny cells (`cells` given)
  std::string column() const { return "s_" + name; }  // segregation: its series column
};

}  // namespace dpm
