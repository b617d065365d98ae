// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/refusals.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {

void Refusals::refuse(const std::string& field, double value, const std::string& why) {
  std::ostringstream s;
  s << field << " = " << value << " is invalid: " << why;
  refusals_.push_back(s.str());
}

void Refusals::refuse(const std::string& field, const std::string& why) { refusals_.push_back(field + " " + why); }

void Refusals::positive(const std::string& field, double value) {
  if (!std::isfinite(value) || value <= 0.0) refuse(field, value, "must be finite and > 0");
}

void Refusals::nonNegative(const std::string& field, double value) {
  if (!std::isfinite(value) || value < 0.0) refuse(field, value, "must be finite and >= 0");
}

void Refusals::finite(const std::string& field, double value) {
  if (!std::isfinite(value)) refuse(field, value, "must be finite");
}

void Refusals::include(const std::function<void()>& validate) {
  try {
    validate();
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what(), own = what_ + ": ";  // a refusal of our own kind: drop its prefix
    refusals_.push_back(message.compare(0, own.size(), own) == 0 ? message.substr(own.size()) : message);
  }
}

void Refusals::throwIfAny() const {
  if (refusals_.empty()) return;
  std::string msg = what_ + ":";
  for (std::size_t i = 0; i < refusals_.size(); ++i) msg += (i == 0 ? " " : "; ") + refusals_[i];
  throw std::invalid_argument(msg);
}

}  // namespace omav_inspection
