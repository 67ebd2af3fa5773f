// The flow balance of an open scene (core/app/flow_balance.hpp).
#include "core/app/flow_balance.hpp"

#include <cmath>
#include <vector>

namespace dpm {

void FlowBalance::add(const Ledger& l) {
  SeriesMemory m;
  m.time = l.time;
  m.fed_mass = l.open.fed_mass;
  m.removed_mass = l.open.removed_mass;
  rows_.push_back(m);
  const double eps = 1e-9 * kWindow;
  // keep the latest row at or before t - window as the window's start
  while (rows_.size() > 2 && rows_[1].time <= m.time - kWindow + eps) rows_.pop_front();
  const SeriesMemory& a = rows_.front();
  if (!(a.time <= m.time - kWindow + eps)) return;
  window_fed_ = m.fed_mass - a.fed_mass;
  window_removed_ = m.removed_mass - a.removed_mass;
  if (steady_ < 0.0 && window_fed_ > 0.0 && std::abs(window_removed_ - window_fed_) <= kTolerance * window_fed_)
    steady_ = m.time;
}

void FlowBalance::save(StateWriter& w) const {
  std::vector<double> rows;
  for (const SeriesMemory& m : rows_) rows.insert(rows.end(), {m.time, m.fed_mass, m.removed_mass});
  w.put("flow/rows", rows);
  w.put("flow/steady", steady_);
  w.put("flow/window_fed", window_fed_);
  w.put("flow/window_removed", window_removed_);
}

void FlowBalance::restore(const StateReader& r) {
  const std::vector<double> rows = r.vec<double>("flow/rows");
  rows_.clear();
  for (std::size_t k = 0; k + 2 < rows.size(); k += 3) rows_.push_back({rows[k], rows[k + 1], rows[k + 2]});
  r.get("flow/steady", steady_);
  r.get("flow/window_fed", window_fed_);
  r.get("flow/window_removed", window_removed_);
}

}  // namespace dpm
