#pragma once
// A barrier for the threads of the parallel hard-sphere processor
// (kernels/hard_sphere/region_processor.hpp). Host code.
#include <atomic>
#include <chrono>
#include <thread>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace dpm {
// The barrier of the processor's team: threads that arrive early spin
// (with the CPU's pause hint) for up to kSpin, then yield. A segment holds
// tens of microseconds of work, so a wait is nearly always shorter than
// that. Kokkos' team barrier (its host spin-wait) yields after 2^12 rounds
// and sleeps from 2^13 on; beside other work a yield or a sleep hands the
// core to that work for a time slice while the other slab waits at the
// next barrier. Measured (2-D benchmark, 2 threads, docs/performance.md):
// parallel events 0.29-0.33 s with this barrier and 1.7-1.9 s with Kokkos'
// beside a niced CPU-bound process, 0.9-1.0 s and 27-33 s beside one at
// full priority; 5 % faster on an idle machine. Acquire/release:
// everything a thread wrote before wait() is visible to every thread after.
class SpinBarrier {
 public:
  explicit SpinBarrier(int threads) : threads_(threads) {}
  void wait() {
    const unsigned gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      return;
    }
    using Clock = std::chrono::steady_clock;
    const Clock::time_point t0 = Clock::now();
    bool spin = true;
    for (unsigned k = 1; generation_.load(std::memory_order_acquire) == gen; ++k) {
      if (spin) {
        pause();
        if ((k & 255u) == 0 && Clock::now() - t0 > kSpin) spin = false;
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  static constexpr std::chrono::microseconds kSpin{200};
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }
  const int threads_;
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
};

}  // namespace dpm
