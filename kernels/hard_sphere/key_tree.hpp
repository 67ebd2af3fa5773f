#pragma once
// A tournament tree over event keys (kernels/hard_sphere/event_order.hpp),
// host code.
#include <vector>

#include "kernels/hard_sphere/event_order.hpp"

namespace dpm {

// Leaf k holds a key, node k the earliest key of its subtree, node 1 the
// earliest of all; the nodes hold the keys themselves, so that an update
// reads only the tree. One of the serial processor's searches
// (hard_sphere.event_search = "tree", one leaf per particle), and the
// crowded mode of KeyCalendar.
class KeyTree {
 public:
  // m leaves, leaf k with key(k); the buffer is kept from build to build.
  template <class F>
  void build(long m, F&& key) {
    leaves_ = 1;
    while (leaves_ < m) leaves_ *= 2;
    node_.resize(static_cast<size_t>(2 * leaves_));
    for (long k = 0; k < m; ++k) node_[leaves_ + k] = key(k);
    for (long k = m; k < leaves_; ++k) node_[leaves_ + k] = no_event_key();
    for (long k = leaves_ - 1; k >= 1; --k) node_[k] = earlier(&node_[2 * k]);
  }
  void set(long leaf, const EventKey& key) {
    EventKey* tree = node_.data();
    long k = leaves_ + leaf;
    tree[k] = key;
    for (k /= 2; k >= 1; k /= 2) {
      const EventKey w = earlier(tree + 2 * k);
      if (w.t == tree[k].t && w.tie == tree[k].tie) break;  // nothing above changes
      tree[k] = w;
    }
  }
  // The earliest key (no_event_key() when there is none).
  EventKey root() const { return node_.size() > 1 ? node_[1] : no_event_key(); }

 private:
  std::vector<EventKey> node_;
  long leaves_ = 1;
};

}  // namespace dpm
