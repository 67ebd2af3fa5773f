// Reproducible random numbers and the particle size distributions
// (core/placement/particles.hpp).
#include <cmath>

#include "core/placement/particles.hpp"

namespace dpm {
// ---- Rng: MT19937-64 (Matsumoto & Nishimura), fully specified -------------
Rng::Rng(std::uint64_t seed) {
  s_[0] = seed;
  for (int i = 1; i < 312; ++i) s_[i] = 6364136223846793005ULL * (s_[i - 1] ^ (s_[i - 1] >> 62)) + i;
  i_ = 312;
}
std::uint64_t Rng::next() {
  static const std::uint64_t mag[2] = {0ULL, 0xB5026F5AA96619E9ULL};
  if (i_ >= 312) {
    for (int k = 0; k < 312; ++k) {
      std::uint64_t x = (s_[k] & 0xFFFFFFFF80000000ULL) | (s_[(k + 1) % 312] & 0x7FFFFFFFULL);
      s_[k] = s_[(k + 156) % 312] ^ (x >> 1) ^ mag[x & 1ULL];
    }
    i_ = 0;
  }
  std::uint64_t x = s_[i_++];
  x ^= (x >> 29) & 0x5555555555555555ULL;
  x ^= (x << 17) & 0x71D67FFFEDA60000ULL;
  x ^= (x << 37) & 0xFFF7EEE000000000ULL;
  x ^= (x >> 43);
  return x;
}
double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
double Rng::normal() {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::vector<double> draw_diameters(const SpeciesSpec& s, long count, Rng& rng) {
  std::vector<double> d(static_cast<size_t>(count), s.diameter);
  if (s.size_kind != SizeKind::Lognormal) return d;
  const double lnsg = std::log(1.0 + s.geometric_std / s.diameter);
  const double lo = s.diameter - s.geometric_std, hi = s.diameter + s.geometric_std;
  for (auto& x : d) {
    double v;
    do {
      v = s.diameter * std::exp(lnsg * rng.normal());  // eq 4.13
    } while (v < lo || v > hi);
    x = v;
  }
  return d;
}

}  // namespace dpm
