#pragma once
// Deterministic sums (docs/architecture.md, Determinism): values are summed in fixed blocks whose size
// does not depend on the thread count, and the block sums are combined on the
// host in index order. Same bits on Serial, 1 and 2 OpenMP threads, CUDA.
#include <Kokkos_Core.hpp>
#include <vector>

namespace dpm {

constexpr int kReduceBlock = 512;

// Sums each column of vals (N x K) deterministically. `blocks` holds the
// block sums; a caller that sums every step passes its own, kept from call
// to call (it is (re)allocated here when its shape does not fit).
template <class Space>
std::vector<double> block_column_sums(const Kokkos::View<double**, typename Space::memory_space>& vals,
                                      Kokkos::View<double**, typename Space::memory_space>& blocks) {
  const long n = static_cast<long>(vals.extent(0));
  const int K = static_cast<int>(vals.extent(1));
  const long nb = (n + kReduceBlock - 1) / kReduceBlock;
  if (static_cast<long>(blocks.extent(0)) != (nb > 0 ? nb : 1) || static_cast<int>(blocks.extent(1)) != K)
    blocks = Kokkos::View<double**, typename Space::memory_space>("dpm::reduce::blocks", nb > 0 ? nb : 1, K);
  Kokkos::parallel_for(
      "dpm::reduce::blocks", Kokkos::RangePolicy<Space>(0, nb), KOKKOS_LAMBDA(const long b) {
        const long lo = b * kReduceBlock;
        const long hi = lo + kReduceBlock < n ? lo + kReduceBlock : n;
        for (int k = 0; k < K; ++k) {
          double s = 0.0;
          for (long i = lo; i < hi; ++i) s += vals(i, k);
          blocks(b, k) = s;
        }
      });
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), blocks);
  std::vector<double> out(K, 0.0);
  for (long b = 0; b < nb; ++b)
    for (int k = 0; k < K; ++k) out[k] += h(b, k);
  return out;
}
template <class Space>
std::vector<double> block_column_sums(const Kokkos::View<double**, typename Space::memory_space>& vals) {
  Kokkos::View<double**, typename Space::memory_space> blocks;
  return block_column_sums<Space>(vals, blocks);
}

}  // namespace dpm
