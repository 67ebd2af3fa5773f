#pragma once
// How the serial hard-sphere processor finds the next event
// (hard_sphere.event_search, kernels/hard_sphere/serial_processor.hpp): a
// calendar of time buckets (kernels/hard_sphere/key_calendar.hpp), a
// tournament tree (kernels/hard_sphere/key_tree.hpp) or a binary heap with
// lazy deletion. No Kokkos, so that host-only code (core/scene/) includes it.

namespace dpm {

enum class EventSearch { Tree, Heap, Calendar };

}  // namespace dpm
