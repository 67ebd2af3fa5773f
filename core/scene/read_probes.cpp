// The [[probes]] of a scene (docs/scenes.md): gas pressure at a point, the
// bubble that holds a point, or the largest bubble in the bed
// (core/gas/bubbles.hpp), each a series column.
#include <cctype>
#include <set>
#include <string>

#include "core/common/format.hpp"
#include "core/scene/readers.hpp"

namespace dpm {

namespace {

// The probe's position (at = "position"), inside the domain; none with
// at = "largest".
void read_probe_position(TableReader& r, const Scene& s, ProbeSpec& pr) {
  if (pr.at == BubbleTarget::Largest) {
    if (r.has("position"))
      r.fail("position",
             "is not used with at = \"largest\" (the probe measures the largest bubble in the bed, wherever "
             "it is); remove it, or set at = \"position\" to measure the bubble that holds this point");
    return;
  }
  if (pr.kind == ProbeKind::Bubble && !r.has("position"))
    r.fail("position",
           "is required: the point whose bubble is measured (or at = \"largest\": the largest bubble in the "
           "bed, no position)");
  const auto pos = r.numbers("position", 2, 2);
  const double w = s.domain.width, h = s.domain.height;
  if (!(pos[0] >= 0.0 && pos[0] <= w && pos[1] >= 0.0 && pos[1] <= h))
    r.fail("position", "lies outside the domain [0, " + fmt(w) + "] x [0, " + fmt(h) + "] m");
  pr.x = pos[0];
  pr.y = pos[1];
}

// A bubble probe's threshold and report times (core/gas/bubbles.hpp).
void read_bubble_settings(TableReader& r, ProbeSpec& pr) {
  pr.threshold = r.number("threshold", 0.8, 0.0, 1.0, true);
  if (pr.threshold >= 1.0)
    r.fail("threshold", "must be below 1: no void fraction exceeds 1, the bubble would always be empty");
  if (!r.has("report_times")) return;
  const std::size_t len = r.array_size("report_times");  // not an array: numbers() says so
  pr.report_times = r.numbers("report_times", len, len);
  for (double tr : pr.report_times)
    if (!(tr >= 0.0 && tr <= 1e6)) r.fail("report_times", "each time must lie in [0, 1e6] s, got " + fmt(tr));
}

// `names`: those of the probes before it (a set: a scene may hold many probes)
ProbeSpec read_probe(TableReader& r, const Scene& s, std::size_t k, std::set<std::string>& names) {
  ProbeSpec pr;
  pr.kind = r.choice<ProbeKind>("kind", std::nullopt);
  pr.name = r.string("name", "probe" + std::to_string(k + 1));
  for (char c : pr.name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      r.fail("name", "may hold letters, digits and '_' only (it names a series column)");
  if (!names.insert(pr.name).second) r.fail("name", "duplicate probe name \"" + pr.name + "\"");
  if (pr.kind == ProbeKind::Bubble) pr.at = r.choice<BubbleTarget>("at", BubbleTarget::Position);
  read_probe_position(r, s, pr);
  if (pr.kind == ProbeKind::Bubble) read_bubble_settings(r, pr);
  r.finish();
  return pr;
}

}  // namespace

void read_probes(TableReader& top, Scene& s) {
  std::vector<TableReader> entries = top.tables("probes", "must be an array of tables ([[probes]])");
  if (entries.empty()) return;  // no probes (an empty array is not an array of tables)
  if (!s.gas.enabled) top.fail("probes", "probes (gas pressure, bubbles) need an enabled [gas]");
  std::set<std::string> names;
  for (std::size_t k = 0; k < entries.size(); ++k) s.probes.push_back(read_probe(entries[k], s, k, names));
}

}  // namespace dpm
