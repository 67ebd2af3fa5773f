#pragma once
#include <Kokkos_Core.hpp>
// A separate Serial backend exists when Kokkos has Serial and its default
// execution space is something else (OpenMP, CUDA, ...).
#if defined(KOKKOS_ENABLE_SERIAL) &&                                                               \
    (defined(KOKKOS_ENABLE_OPENMP) || defined(KOKKOS_ENABLE_CUDA) || defined(KOKKOS_ENABLE_HIP) || \
     defined(KOKKOS_ENABLE_THREADS) || defined(KOKKOS_ENABLE_SYCL))
#define DPM_HAVE_SERIAL_BACKEND 1
#endif
