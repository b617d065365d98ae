// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/inspection/half_cell.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {

CorrosionClass classifyHalfCell(double potential_mv_cse) {
  if (!std::isfinite(potential_mv_cse)) {
    std::ostringstream s;
    s << "half-cell potential: potential_mv_cse = " << potential_mv_cse << " is invalid: must be finite";
    throw std::invalid_argument(s.str());
  }
  // ASTM C876: both boundary values are in the uncertain band.
  if (potential_mv_cse > kAstmLowAbove_mv) return CorrosionClass::kLow;
  if (potential_mv_cse < kAstmHighBelow_mv) return CorrosionClass::kHigh;
  return CorrosionClass::kUncertain;
}

const char* corrosionClassName(CorrosionClass c) {
  switch (c) {
    case CorrosionClass::kLow:
      return "low";
    case CorrosionClass::kUncertain:
      return "uncertain";
    case CorrosionClass::kHigh:
      return "high";
  }
  return "unknown";  // not reached for a valid enumerator
}

bool corrosionClassFromName(const std::string& name, CorrosionClass* out) {
  if (out == nullptr) return false;
  for (const CorrosionClass c : {CorrosionClass::kLow, CorrosionClass::kUncertain, CorrosionClass::kHigh}) {
    if (name == corrosionClassName(c)) {
      *out = c;
      return true;
    }
  }
  return false;
}

}  // namespace omav_inspection
