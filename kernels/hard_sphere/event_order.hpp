#pragma once
// The order of hard-sphere events (thesis ch. 2 §2.3). Each particle stores
// its earliest event within the step, (ev_time_i, ev_partner_i): partner
// j >= 0 a particle, -1 - w a wall w (kernels/common/box.hpp), kNoEvent with
// ev_time = +inf. It is a pure function of the stored states of i and of
// its list partners: the minimum over its partners of the event key
//     (time, min(i, j), max(i, j))      (a wall counts as index N + w),
// compared lexicographically. Predictions (kernels/laws/
// hard_sphere_prediction.hpp) depend only on the two stored states and are
// symmetric in the pair. The key is a strict total order, so "the next
// event" is defined independently of how the minima are searched (calendar,
// tournament tree or heap; per-slab minima in the parallel processor), and
// ties of equal times (a lattice, the three-body case of Fig 2.15) are
// broken canonically by the particle indices.
#include <Kokkos_Macros.hpp>

#include <cstdint>

#include "kernels/common/box.hpp"
#include "kernels/laws/hard_sphere_prediction.hpp"

namespace dpm {
// Event order: (time, low index, high index), a wall as index n + wall.
KOKKOS_INLINE_FUNCTION long event_high(int i, int partner, long n) {
  return partner >= 0 ? (partner > i ? partner : i) : n + partner_wall(partner);
}
KOKKOS_INLINE_FUNCTION long event_low(int i, int partner) { return partner >= 0 && partner < i ? partner : i; }
KOKKOS_INLINE_FUNCTION bool event_before(double ta, long la, long ha, double tb, long lb, long hb) {
  if (ta != tb) return ta < tb;
  if (la != lb) return la < lb;
  return ha < hb;
}

// The event key (time, low index, high index) in two words: the time, and
// the two indices in one unsigned integer (low in the high 32 bits), so
// that the key order is (t, tie) lexicographically. "No event": (+inf, max).
struct EventKey {
  double t;
  std::uint64_t tie;
};
KOKKOS_INLINE_FUNCTION EventKey event_key(double t, long lo, long hi) {
  return EventKey{t, (static_cast<std::uint64_t>(lo) << 32) | static_cast<std::uint64_t>(hi)};
}
KOKKOS_INLINE_FUNCTION EventKey no_event_key() { return EventKey{no_event(), ~std::uint64_t(0)}; }
KOKKOS_INLINE_FUNCTION bool key_before(const EventKey& a, const EventKey& b) {
  return (a.t < b.t) | ((a.t == b.t) & (a.tie < b.tie));  // times are never NaN; no branches
}
// The earlier of the keys pair[0] and pair[1], selected by address without
// branches (which of two subtrees holds the earlier event is a coin toss for
// a branch predictor; compilers turn a ?: of two keys into a branch).
KOKKOS_INLINE_FUNCTION const EventKey& earlier(const EventKey* pair) {
  return pair[key_before(pair[1], pair[0]) ? 1 : 0];
}

}  // namespace dpm
