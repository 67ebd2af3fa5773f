#pragma once
// Where the parallel hard-sphere processor cuts the box into slabs
// (hard_sphere.region_cuts = "balanced"; kernels/hard_sphere/
// region_processor.hpp). Host code.
#include <cmath>
#include <vector>

namespace dpm {
// Slab borders for K slabs of a box of width `width` along x, placed so
// that each slab holds an equal share of the particles' weights: particle i
// at x(i) weighs 1 + count(i), count(i) its collisions in the last step
// (the 1 stands for its share of the per-step work, and places the cuts by
// particle numbers when nothing collided). The weights are summed over 1024
// bins of equal width (at least 16 per slab); cut k is the first bin edge
// at which the running sum reaches k/K of the total, held at least
// width / (2K) from the previous cut and from the box's far side, so that
// no slab gets so thin that most of its particles are border particles.
// Integer sums and bin edges: the same cuts on any machine. Returns the
// K - 1 cuts, ascending; particle i lies in slab r = the number of cuts
// <= x(i).
template <class X, class C>
std::vector<double> balanced_slab_cuts(long n, const X& x, const C& count, double width, int K) {
  std::vector<double> cuts;
  if (K <= 1 || !(width > 0.0)) return cuts;
  const int bins = 16 * K > 1024 ? 16 * K : 1024;
  std::vector<long long> w(static_cast<size_t>(bins), 0);
  long long total = 0;
  for (long i = 0; i < n; ++i) {
    int b = static_cast<int>(std::floor(x(i) / width * bins));
    b = b < 0 ? 0 : b >= bins ? bins - 1 : b;
    const long long wi = 1 + static_cast<long long>(count(i));
    w[static_cast<size_t>(b)] += wi;
    total += wi;
  }
  const double min_width = width / (2.0 * K);
  long long run = 0;
  int b = 0;
  double prev = 0.0;
  for (int k = 1; k < K; ++k) {
    // the first edge (b + 1) with run(0..b) * K >= k * total
    while (b < bins && (run + w[static_cast<size_t>(b)]) * K < k * total) run += w[static_cast<size_t>(b++)];
    double cut = b < bins ? (b + 1) * (width / bins) : width;
    if (cut < prev + min_width) cut = prev + min_width;
    if (cut > width - (K - k) * min_width) cut = width - (K - k) * min_width;
    cuts.push_back(cut);
    prev = cut;
  }
  return cuts;
}

}  // namespace dpm
