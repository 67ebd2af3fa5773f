#pragma once
// A calendar of event keys (kernels/hard_sphere/event_order.hpp), host code:
// the serial processor's default search (hard_sphere.event_search =
// "calendar") and each slab's search in the parallel processor.
#include <vector>

#include "kernels/hard_sphere/event_order.hpp"
#include "kernels/hard_sphere/key_tree.hpp"

namespace dpm {
// A calendar of the same keys (hard_sphere.event_search = "calendar"): the
// step [0, horizon] cut into buckets of equal width, each bucket a doubly
// linked list of the leaves whose key falls in it; root() is the least key
// of the lowest non-empty bucket, found by a scan of that bucket and kept
// until a change may have made it stale. A key's bucket is monotone in its
// time, so the least key of the lowest non-empty bucket is the least of
// all (the key order is total): root() is KeyTree's, bit for bit. set() is
// O(1) (unlink, link); the scan is O(keys per bucket), a few, with one
// bucket per two leaves. Keys beyond the horizon (no_event()) are not
// stored. A key may also go below the lowest bucket scanned so far (the
// parallel processor's undo): the scan then starts from its bucket.
class KeyCalendar {
 public:
  // A scan longer than this marks the calendar crowded: many keys at
  // nearly one time (the particles of a dense bed touching at the start of
  // a step), for which scans would cost O(keys) per event. The calendar
  // then hands its keys to a KeyTree for the rest of the step (until the
  // next build): the same roots, O(log m) per change.
  static constexpr int kCrowded = 64;
  bool crowded() const { return tree_mode_; }

  template <class F>
  void build(long m, double horizon, F&& key) {
    tree_mode_ = false;
    long nb = 16;
    while (nb < m / 2) nb *= 2;  // about two leaves per bucket (1 to 8 measured level in bench_hard_sphere)
    buckets_ = static_cast<int>(nb);
    inv_width_ = horizon > 0.0 ? nb / horizon : 0.0;
    head_.assign(static_cast<size_t>(nb), -1);
    key_.resize(static_cast<size_t>(m));
    bucket_.assign(static_cast<size_t>(m), -1);
    next_.resize(static_cast<size_t>(m));
    prev_.resize(static_cast<size_t>(m));
    low_ = buckets_;
    least_ = -1;
    for (long k = m - 1; k >= 0; --k) {  // pushed in front: the lists in leaf order (any order is right)
      key_[k] = key(k);
      link(static_cast<int>(k));
    }
  }
  void set(long leaf, const EventKey& key) {
    const int l = static_cast<int>(leaf);
    if (tree_mode_) {
      key_[l] = key;
      tree_.set(leaf, key);
      return;
    }
    const int b = bucket_of(key);
    if (b == bucket_[l]) {
      const EventKey old = key_[l];
      key_[l] = key;
      if (b < 0 || b != low_ || least_ < 0) return;
      if (least_ == l) {
        if (key_before(old, key)) least_ = -1;  // it grew: another may be least now
      } else if (key_before(key, key_[least_])) {
        least_ = l;
      }
      return;
    }
    unlink(l);
    key_[l] = key;
    link(l);
  }
  EventKey root() const {
    if (tree_mode_) return tree_.root();
    if (least_ >= 0) return key_[least_];
    while (low_ < buckets_ && head_[low_] < 0) ++low_;
    if (low_ >= buckets_) return no_event_key();
    int best = head_[low_], scanned = 1;
    for (int l = next_[best]; l >= 0; l = next_[l], ++scanned)
      if (key_before(key_[l], key_[best])) best = l;
    least_ = best;
    if (scanned > kCrowded) {
      tree_mode_ = true;
      tree_.build(static_cast<long>(key_.size()), [&](long k) { return key_[k]; });
    }
    return key_[best];
  }

 private:
  int bucket_of(const EventKey& key) const {
    if (key.t == no_event()) return -1;
    const double x = key.t * inv_width_;
    return x < buckets_ - 1 ? static_cast<int>(x) : buckets_ - 1;  // t <= horizon; t >= 0
  }
  void link(int l) {
    const int b = bucket_of(key_[l]);
    bucket_[l] = b;
    if (b < 0) return;
    prev_[l] = -1;
    next_[l] = head_[b];
    if (head_[b] >= 0) prev_[head_[b]] = l;
    head_[b] = l;
    if (b < low_) {  // no key lies below low_: the bucket held none before
      low_ = b;
      least_ = l;
    } else if (b == low_ && least_ >= 0 && key_before(key_[l], key_[least_])) {
      least_ = l;
    }
  }
  void unlink(int l) {
    const int b = bucket_[l];
    if (b < 0) return;
    if (prev_[l] >= 0) next_[prev_[l]] = next_[l];
    else head_[b] = next_[l];
    if (next_[l] >= 0) prev_[next_[l]] = prev_[l];
    bucket_[l] = -1;
    if (least_ == l) least_ = -1;
  }
  std::vector<int> head_;
  std::vector<EventKey> key_;
  std::vector<int> bucket_, next_, prev_;
  int buckets_ = 16;
  double inv_width_ = 0.0;
  mutable int low_ = 16;    // no bucket below holds a key
  mutable int least_ = -1;  // the least leaf of bucket low_, or -1: not known
  mutable bool tree_mode_ = false;
  mutable KeyTree tree_;
};

}  // namespace dpm
