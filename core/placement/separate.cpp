// Pushing overlapping particles apart before a run (placement key
// `separate`; core/placement/particles.hpp, separate_overlaps).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/common/format.hpp"
#include "core/placement/particles.hpp"
#include "core/placement/placement_grid.hpp"

namespace dpm {

namespace {

constexpr double kPush = 1e-9, kAccept = 5e-10;  // relative clearance pushed to, and accepted

class Separation {
 public:
  Separation(const Scene& s, HostParticles& p) : s_(s), p_(p), D_(s.dimension), N_(p.size()) {
    L_[0] = s.domain.width;
    L_[1] = s.domain.height;
    L_[2] = s.domain.depth;
    for (long i = 0; i < N_; ++i) dmax_ = std::max(dmax_, 2.0 * p.radius[i]);
    moved_.assign(static_cast<size_t>(N_), 0);
    order_.resize(static_cast<size_t>(N_));
    rank_.resize(static_cast<size_t>(N_));
  }

  void check_sizes() const {
    for (long i = 0; i < N_; ++i)
      for (int k = 0; k < D_; ++k)
        if (2.0 * p_.radius[i] * (1.0 + kPush) >= L_[k])
          throw SceneError(placement_where(s_, static_cast<size_t>(p_.species[i])) + ": key 'particles.species[" +
                           std::to_string(p_.species[i]) + "].placement.separate': particle " +
                           std::to_string(p_.id[i]) + " is as wide as the domain");
  }

  // the largest overlap of a pair, m
  double largest_overlap() const {
    const PlacementGrid grid = binned();
    double worst = 0.0;
    for (long i = 0; i < N_; ++i)
      grid.any_near(&p_.position[i * D_], 1, [&](int j) {
        if (j == i) return false;
        const double d = std::sqrt(distance2(&p_.position[i * D_], &p_.position[j * D_], D_));
        worst = std::max(worst, p_.radius[i] + p_.radius[j] - d);
        return false;
      });
    return worst;
  }

  // One bottom-up sweep: the particles in order of height, each pair once
  // from its lower member; the upper one takes the vertical part of the
  // push, so that one sweep lifts a column compressed by its own weight (a
  // gravity-loaded bed) instead of passing the correction up a layer per
  // sweep. Returns whether anything moved.
  bool sweep() {
    std::iota(order_.begin(), order_.end(), 0L);
    std::sort(order_.begin(), order_.end(), [&](long a, long b) {
      const double ya = p_.position[a * D_ + 1], yb = p_.position[b * D_ + 1];
      return ya < yb || (ya == yb && a < b);
    });
    for (long q = 0; q < N_; ++q) rank_[order_[q]] = q;
    const PlacementGrid grid = binned();
    bool any = false;
    for (long q = 0; q < N_; ++q) {
      const long i = order_[q];
      if (put_inside(i)) {
        any = true;
        moved_[i] = 1;
      }
      grid.any_near(&p_.position[i * D_], 1, [&](int j) {
        if (rank_[j] <= q) return false;  // each pair once, from its lower member
        if (push_apart(i, j)) any = true;
        return false;
      });
    }
    return any;
  }

  void finish(const std::vector<double>& start, SeparationStats& st) const {
    for (long i = 0; i < N_; ++i) {
      st.max_displacement =
          std::max(st.max_displacement, std::sqrt(distance2(&p_.position[i * D_], &start[i * D_], D_)));
      st.moved += moved_[i] ? 1 : 0;
    }
  }

 private:
  // every particle in the cell grid of the largest diameter
  PlacementGrid binned() const {
    PlacementGrid grid(s_, std::max(dmax_, 1e-300), N_);
    for (long i = 0; i < N_; ++i) grid.cells[grid.index_of(&p_.position[i * D_])].push_back(static_cast<int>(i));
    return grid;
  }
  // a particle beyond a wall goes to the clearance inside it
  bool put_inside(long i) {
    bool out = false;
    const double R = p_.radius[i];
    for (int k = 0; k < D_; ++k) {
      double& x = p_.position[i * D_ + k];
      if (x < R * (1.0 + kAccept)) x = R * (1.0 + kPush), out = true;
      else if (L_[k] - x < R * (1.0 + kAccept)) x = L_[k] - R * (1.0 + kPush), out = true;
    }
    return out;
  }
  // the pair i (lower) and j apart along their line of centres, when closer
  // than the accepted clearance
  bool push_apart(long i, int j) {
    double* xi = &p_.position[i * D_];
    double* xj = &p_.position[static_cast<size_t>(j) * D_];
    double d2 = 0.0, n[3] = {0, 0, 0};
    for (int k = 0; k < D_; ++k) {
      n[k] = xj[k] - xi[k];
      d2 += n[k] * n[k];
    }
    const double rs = p_.radius[i] + p_.radius[j];
    const double accept = rs * (1.0 + kAccept);
    if (d2 >= accept * accept) return false;
    const double d = std::sqrt(d2);
    if (d > 0.0)
      for (int k = 0; k < D_; ++k) n[k] /= d;
    else n[0] = 0.0, n[1] = 1.0, n[2] = 0.0;  // coincident centres: the upper one up
    // the upper particle takes the share 1/2 + |n_y|/2 of the push: all of
    // it along the vertical, half of it (each its half) across
    const double push = rs * (1.0 + kPush) - d, up = 0.5 + 0.5 * std::fabs(n[1]);
    for (int k = 0; k < D_; ++k) {
      xj[k] += up * push * n[k];
      xi[k] -= (1.0 - up) * push * n[k];
    }
    moved_[i] = moved_[j] = 1;
    return true;
  }

  const Scene& s_;
  HostParticles& p_;
  const int D_;
  const long N_;
  double L_[3];
  double dmax_ = 0.0;
  std::vector<char> moved_;
  std::vector<long> order_, rank_;
};

}  // namespace

SeparationStats separate_overlaps(const Scene& s, HostParticles& p, long max_sweeps) {
  SeparationStats st;
  Separation sep(s, p);
  const std::vector<double> start = p.position;
  sep.check_sizes();
  st.max_overlap_before = sep.largest_overlap();
  for (st.sweeps = 1; st.sweeps <= max_sweeps; ++st.sweeps)
    if (!sep.sweep()) break;
  if (st.sweeps > max_sweeps)
    throw SceneError(s.path + ": placement.separate could not push the overlapping particles apart in " +
                     std::to_string(max_sweeps) +
                     " sweeps: they do not fit the domain without overlaps (largest overlap at the start " +
                     fmt(st.max_overlap_before) + " m)");
  sep.finish(start, st);
  return st;
}

}  // namespace dpm
