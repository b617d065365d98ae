// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

namespace omav_inspection {

// Interpretation of a half-cell (corrosion) potential of the rebar, the result of the NDT mission (Section VI-E of
// Bodie et al., RSS 2019), after ASTM C876 (Standard Test Method for Corrosion Potentials of Uncoated Reinforcing
// Steel in Concrete). Potentials are against a saturated copper/copper-sulfate reference electrode (CSE), in mV:
//   potential >  -200 mV           low:       greater than 90 % probability of no corrosion
//   -350 mV <= potential <= -200 mV uncertain: corrosion activity uncertain (both boundaries belong here)
//   potential <  -350 mV           high:      greater than 90 % probability of corrosion
// Concrete resistance/resistivity (the probe's other reading) is deliberately NOT classified here: no named source
// for its thresholds has been adopted for this project, so it is reported as measured, without a class.
enum class CorrosionClass { kLow, kUncertain, kHigh };

constexpr double kAstmLowAbove_mv = -200.0;   // [mV vs CSE] above this: low
constexpr double kAstmHighBelow_mv = -350.0;  // [mV vs CSE] below this: high

// The ASTM C876 class of a potential [mV vs CSE]. Throws std::invalid_argument for a non-finite potential (NaN
// or +-Inf: a faulty reading, never a class).
CorrosionClass classifyHalfCell(double potential_mv_cse);

// "low", "uncertain", "high".
const char* corrosionClassName(CorrosionClass c);

// The class named `name` (exactly as corrosionClassName() spells it). False (and *out untouched) for any other
// name or a null `out`.
bool corrosionClassFromName(const std::string& name, CorrosionClass* out);

}  // namespace omav_inspection
