// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace omav_inspection {

// The ToF camera's random numbers (tof_raycaster.h): a stream per pixel and frame, so that a frame does not depend
// on the order in which, or the thread by which, its pixels are cast.

// SplitMix64's output function (Steele, Lea, Flood 2014): a bijective 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Marsaglia and Tsang's ziggurat for N(0, 1) (J. Stat. Softw. 5(8), 2000), 128 layers: layer i >= 1 spans
// |x| < x_i, f(x_i) <= y < f(x_{i-1}) with f(x) = exp(-x^2 / 2), x_0 = 0, x_127 = r; layer 0 is the base strip with
// the tail beyond r. Per layer: k[i] = (x_{i-1} / x_i) 2^31 (accepted without a test below it), w[i] = x_i / 2^31,
// f[i] = f(x_i).
struct Ziggurat {
  static constexpr double kR = 3.442619855899;       // x_127
  static constexpr double kV = 9.91256303526217e-3;  // the area of each layer
  std::array<std::uint32_t, 128> k{};
  std::array<double, 128> w{}, f{};
  Ziggurat() {
    const double m = 2147483648.0;                   // 2^31
    const double q = kV / std::exp(-0.5 * kR * kR);  // the base strip's width
    k[0] = static_cast<std::uint32_t>(kR / q * m);
    k[1] = 0;
    w[0] = q / m;
    w[127] = kR / m;
    f[0] = 1.0;
    f[127] = std::exp(-0.5 * kR * kR);
    double x = kR, x_above = kR;
    for (std::size_t i = 126; i >= 1; --i) {
      x = std::sqrt(-2.0 * std::log(kV / x + std::exp(-0.5 * x * x)));
      k[i + 1] = static_cast<std::uint32_t>(x / x_above * m);
      x_above = x;
      f[i] = std::exp(-0.5 * x * x);
      w[i] = x / m;
    }
  }
  static const Ziggurat& instance() {
    static const Ziggurat z;
    return z;
  }
};

// SplitMix64 from a given state: the random numbers of one pixel of one frame.
struct PixelStream {
  static constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;  // SplitMix64's increment
  std::uint64_t s;

  std::uint64_t next() { return mix64(s += kGolden); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }              // [0, 1)
  double uniformOpen() { return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
  double normal() {                                                                       // N(0, 1)
    const Ziggurat& z = Ziggurat::instance();
    for (;;) {
      const std::uint64_t bits = next();
      const std::size_t layer = bits & 127u;
      const auto u = static_cast<std::uint32_t>(bits >> 32);
      const auto hz = static_cast<std::int32_t>(u);         // signed: the side
      const std::uint32_t magnitude = hz < 0 ? 0u - u : u;  // |hz|, 2^31 for INT32_MIN
      const double x = static_cast<double>(hz) * z.w[layer];
      if (magnitude < z.k[layer]) return x;  // inside the layer's rectangle: about 99 %
      if (layer == 0) {                      // the tail beyond r (Marsaglia 1964)
        double a, b;
        do {
          a = -std::log(uniformOpen()) / Ziggurat::kR;
          b = -std::log(uniformOpen());
        } while (b + b < a * a);
        return hz > 0 ? Ziggurat::kR + a : -Ziggurat::kR - a;
      }
      if (z.f[layer] + uniform() * (z.f[layer - 1] - z.f[layer]) < std::exp(-0.5 * x * x)) return x;  // the wedge
    }
  }
};

}  // namespace omav_inspection
