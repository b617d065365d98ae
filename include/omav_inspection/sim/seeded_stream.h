// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <cstdint>

namespace omav_inspection {

// A small deterministic random stream (SplitMix64) for the plant's per-object draws: one stream per
// (seed, purpose, index), so a rotor's or a rope's draw depends on nothing else, and the numbers are the same
// on every platform (unlike std::normal_distribution, whose algorithm the standard leaves open).
class SeededStream {
 public:
  // `purpose` separates the streams of one seed (e.g. thrust spread vs. rope tremor), `index` the objects.
  SeededStream(std::uint64_t seed, std::uint64_t purpose, std::uint64_t index = 0)
      : state_(seed ^ (purpose * 0xD1B54A32D192ED03ull) ^ ((index + 1) * 0x9E3779B97F4A7C15ull)) {
    next();  // decorrelate neighbouring seeds
  }

  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // [-] uniform in [0, 1): the top 53 bits
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // [-] standard normal, Box-Muller (one of the pair)
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t state_;
};

}  // namespace omav_inspection
