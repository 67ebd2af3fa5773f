#pragma once
// The drag law of the particle-gas coupling (gas.drag): Ergun for dense and
// Wen & Yu for dilute regions (thesis eqs 2.67-2.70), or the riser's eq 7.2
// (Richardson & Zaki). No Kokkos, so that host-only code (core/scene/)
// includes it.

namespace dpm {

enum class DragLaw { ErgunWenYu, RichardsonZaki };

}  // namespace dpm
