#pragma once
// The validated [[probes]] of a scene: gas pressure at fixed points, the
// bubble holding a point or the largest bubble in the bed, a series column
// each (docs/scenes.md). Host-only, no Kokkos.
#include <string>
#include <vector>

#include "core/scene/choices.hpp"

namespace dpm {

enum class ProbeKind { Pressure, Bubble };
template <>
struct Choices<ProbeKind> {
  static constexpr std::array<Choice<ProbeKind>, 2> all{
      {{ProbeKind::Pressure, "pressure"}, {ProbeKind::Bubble, "bubble"}}};
};

// kind = "bubble", key `at`: the bubble that holds the probe's position
// ("position"), or the largest bubble in the bed, wherever it is, leaving
// out the freeboard ("largest"; find_bubbles in core/gas/bubbles.hpp)
enum class BubbleTarget { Position, Largest };
template <>
struct Choices<BubbleTarget> {
  static constexpr std::array<Choice<BubbleTarget>, 2> all{
      {{BubbleTarget::Position, "position"}, {BubbleTarget::Largest, "largest"}}};
};

struct ProbeSpec {
  ProbeKind kind = ProbeKind::Pressure;
  std::string name;         // series column "p_<name>" (pressure) or "d_<name>" (bubble)
  double x = 0.0, y = 0.0;  // position; unused (0) with at = "largest"
  // kind = "bubble" (core/gas/bubbles.hpp): which bubble; cells with a void
  // fraction above `threshold` belong to a bubble; the summary prints the
  // diameter (with at = "largest" also the centre) at these times (s)
  BubbleTarget at = BubbleTarget::Position;
  double threshold = 0.8;
  std::vector<double> report_times;
  std::string column() const { return (kind == ProbeKind::Bubble ? "d_" : "p_") + name; }
};

}  // namespace dpm
