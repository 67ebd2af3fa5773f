// The bubble probes' report times in the run summary (core/app/bubble_reports.hpp).
#include "core/app/bubble_reports.hpp"

#include <iomanip>
#include <ostream>

#include "core/steppers/simulation.hpp"

namespace dpm {

BubbleReports::BubbleReports(const Scene& s) : scene_(s), eps_(1e-9 * s.time.dt) {
  for (std::size_t k = 0; k < s.probes.size(); ++k)
    for (double tr : s.probes[k].report_times) reports_.push_back({k, tr});
}

void BubbleReports::take(const Simulation& sim) {
  for (Report& r : reports_)
    if (!r.done && sim.time() >= r.want - eps_) {
      const ProbeSpec& pr = scene_.probes[r.probe];
      if (pr.at == BubbleTarget::Largest) {
        r.bubble = largest_bubble(*sim.gas(), pr.threshold);
        r.diameter = r.bubble.equivalent_diameter;
      } else {
        r.diameter = bubble_equivalent_diameter(*sim.gas(), pr.x, pr.y, pr.threshold);
      }
      r.at = sim.time();
      r.done = true;
    }
}

void BubbleReports::print_probe(std::ostream& out, std::size_t k) const {
  const ProbeSpec& pr = scene_.probes[k];
  out << std::defaultfloat << std::setprecision(6);
  const bool largest = pr.at == BubbleTarget::Largest;
  if (largest)  // the bubble may have risen: its centre height and vertical extent too
    out << "  bubble " << pr.name << " (largest in the bed, void fraction > " << pr.threshold
        << "), equivalent diameter:";
  else
    out << "  bubble " << pr.name << " (void fraction > " << pr.threshold << " at (" << pr.x << ", " << pr.y
        << ") m), equivalent diameter:";
  const char* sep = " ";
  for (const Report& r : reports_) {
    if (r.probe != k) continue;
    out << sep;
    sep = largest ? "; " : ", ";
    if (!r.done) out << "t = " << r.want << " s not reached";
    else if (!largest) out << r.diameter << " m at t = " << r.at << " s";
    else if (r.bubble.cells == 0) out << "0 m (no bubble in the bed) at t = " << r.at << " s";
    else
      out << r.bubble.equivalent_diameter << " m, centre at y = " << r.bubble.y << " m (x = " << r.bubble.x
          << " m), from y = " << r.bubble.bottom << " to " << r.bubble.top << " m, at t = " << r.at << " s";
  }
  out << "\n";
}

void BubbleReports::print(std::ostream& out) const {
  for (std::size_t k = 0; k < scene_.probes.size(); ++k)
    if (!scene_.probes[k].report_times.empty()) print_probe(out, k);
}

void BubbleReports::save(StateWriter& w) const {
  std::vector<double> v;
  std::vector<long> c;
  for (const Report& r : reports_) {
    v.insert(v.end(),
             {r.at, r.diameter, r.bubble.equivalent_diameter, r.bubble.x, r.bubble.y, r.bubble.bottom, r.bubble.top});
    c.insert(c.end(), {r.done ? 1L : 0L, r.bubble.cells});
  }
  w.put("run/bubble_reports/values", v);
  w.put("run/bubble_reports/flags", c);
}

void BubbleReports::restore(const StateReader& r) {
  const auto v = r.vec<double>("run/bubble_reports/values");
  const auto c = r.vec<long>("run/bubble_reports/flags");
  if (v.size() != 7 * reports_.size() || c.size() != 2 * reports_.size())
    throw std::runtime_error("the checkpoint " + r.path() + " holds bubble reports of other probes");
  for (std::size_t k = 0; k < reports_.size(); ++k) {
    Report& q = reports_[k];
    q.at = v[7 * k];
    q.diameter = v[7 * k + 1];
    q.bubble.equivalent_diameter = v[7 * k + 2];
    q.bubble.x = v[7 * k + 3];
    q.bubble.y = v[7 * k + 4];
    q.bubble.bottom = v[7 * k + 5];
    q.bubble.top = v[7 * k + 6];
    q.done = c[2 * k] != 0;
    q.bubble.cells = c[2 * k + 1];
  }
}

}  // namespace dpm
