// SPDX-License-Identifier: BSD-3-Clause
// What every fuzz target shares: the fuzzer's bytes read as the values a core class takes, and a check that
// stops the run with a message (libFuzzer saves the input that broke an invariant as a crash).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "omav_inspection/common/types.h"

namespace omav_inspection::fuzz {

// The configuration files of the stack (CMake passes the source tree's config/).
inline std::string configPath(const std::string& file) { return std::string(OMAV_CONFIG_DIR) + "/" + file; }

// Fails the run: the invariant, and where.
[[noreturn]] inline void fail(const char* what, const char* file, int line) {
  std::fprintf(stderr, "fuzz invariant broken at %s:%d: %s\n", file, line, what);
  std::abort();
}
#define OMAV_FUZZ_CHECK(cond) ((cond) ? (void)0 : ::omav_inspection::fuzz::fail(#cond, __FILE__, __LINE__))

// The bytes as a stream of values; past the end every read gives 0 (so any input is a complete one).
class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  std::size_t left() const { return empty() ? 0 : size_ - pos_; }

  std::uint8_t byte() { return empty() ? 0 : data_[pos_++]; }

  // Any double, NaN and Inf included: 8 raw bytes.
  double rawDouble() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(byte()) << (8 * i);
    double d;
    std::memcpy(&d, &bits, sizeof(d));
    return d;
  }
  float rawFloat() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) bits |= static_cast<std::uint32_t>(byte()) << (8 * i);
    float f;
    std::memcpy(&f, &bits, sizeof(f));
    return f;
  }
  // Mostly physical, sometimes absurd: a tag byte picks a value in [-scale, scale] (3/4 of the time), or a raw
  // double, or one of the edge values (0, +-Inf, NaN, +-1e308, the smallest denormal).
  double value(double scale) {
    const std::uint8_t tag = byte();
    if (tag < 192) {
      const std::uint16_t u = static_cast<std::uint16_t>(byte() | (byte() << 8));
      return scale * (static_cast<double>(u) / 32767.5 - 1.0);
    }
    if (tag < 224) return rawDouble();
    static const double kEdges[] = {0.0, INFINITY, -INFINITY, NAN, 1e308, -1e308, 4.9e-324, -0.0};
    return kEdges[tag % 8];
  }
  Vector3 vector3(double scale) { return Vector3(value(scale), value(scale), value(scale)); }
  Wrench wrench(double force_scale, double torque_scale) {
    Wrench w;
    w << value(force_scale), value(force_scale), value(force_scale), value(torque_scale), value(torque_scale),
        value(torque_scale);
    return w;
  }
  Quaternion quaternion() { return Quaternion(value(1.0), value(1.0), value(1.0), value(1.0)); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace omav_inspection::fuzz
