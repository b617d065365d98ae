// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace omav_inspection {

// What a validate() collects: every invalid value of a parameter struct, so one std::invalid_argument names
// all of them with their values (as YamlReader does for missing keys):
//   "vehicle model: body.mass_kg = -1 is invalid: must be finite and > 0; tilt.rate_max_rad_s = 0 is invalid: ..."
// Usage: Refusals r("vehicle model"); r.positive("body.mass_kg", mass_kg); ...; r.throwIfAny();
class Refusals {
 public:
  explicit Refusals(std::string what) : what_(std::move(what)) {}

  void refuse(const std::string& field, double value, const std::string& why);
  void refuse(const std::string& field, const std::string& why);  // a refusal without a number
  void positive(const std::string& field, double value);          // finite and > 0
  void nonNegative(const std::string& field, double value);       // finite and >= 0
  void finite(const std::string& field, double value);
  // A nested struct's validate(): its refusal joins this list (without a leading "<what>: " of our own).
  void include(const std::function<void()>& validate);

  bool empty() const { return refusals_.empty(); }
  // Throws std::invalid_argument("<what>: <every refusal>; ...") if there is one.
  void throwIfAny() const;

 private:
  std::string what_;
  std::vector<std::string> refusals_;
};

}  // namespace omav_inspection
