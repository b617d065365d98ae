// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omav_inspection/inspection/half_cell.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::refusal;

TEST(HalfCell, AstmC876BoundariesAreInTheUncertainBand) {
  EXPECT_EQ(kAstmLowAbove_mv, -200.0);
  EXPECT_EQ(kAstmHighBelow_mv, -350.0);
  EXPECT_EQ(classifyHalfCell(-200.0), CorrosionClass::kUncertain);
  EXPECT_EQ(classifyHalfCell(-350.0), CorrosionClass::kUncertain);
  EXPECT_EQ(classifyHalfCell(std::nextafter(-200.0, 0.0)), CorrosionClass::kLow);
  EXPECT_EQ(classifyHalfCell(std::nextafter(-350.0, -1000.0)), CorrosionClass::kHigh);
}

TEST(HalfCell, EachClass) {
  EXPECT_EQ(classifyHalfCell(-100.0), CorrosionClass::kLow);
  EXPECT_EQ(classifyHalfCell(0.0), CorrosionClass::kLow);
  EXPECT_EQ(classifyHalfCell(50.0), CorrosionClass::kLow);
  EXPECT_EQ(classifyHalfCell(-199.9), CorrosionClass::kLow);
  EXPECT_EQ(classifyHalfCell(-275.0), CorrosionClass::kUncertain);
  EXPECT_EQ(classifyHalfCell(-350.1), CorrosionClass::kHigh);
  EXPECT_EQ(classifyHalfCell(-430.0), CorrosionClass::kHigh);
  EXPECT_EQ(classifyHalfCell(-800.0), CorrosionClass::kHigh);
}

TEST(HalfCell, NamesRoundTrip) {
  EXPECT_STREQ(corrosionClassName(CorrosionClass::kLow), "low");
  EXPECT_STREQ(corrosionClassName(CorrosionClass::kUncertain), "uncertain");
  EXPECT_STREQ(corrosionClassName(CorrosionClass::kHigh), "high");
  for (const CorrosionClass c : {CorrosionClass::kLow, CorrosionClass::kUncertain, CorrosionClass::kHigh}) {
    CorrosionClass back = c == CorrosionClass::kLow ? CorrosionClass::kHigh : CorrosionClass::kLow;
    ASSERT_TRUE(corrosionClassFromName(corrosionClassName(c), &back)) << corrosionClassName(c);
    EXPECT_EQ(back, c);
  }
}

TEST(HalfCell, UnknownNameIsRefusedAndLeavesOutUntouched) {
  CorrosionClass out = CorrosionClass::kUncertain;
  for (const std::string name : {"", "Low", "HIGH", "medium", "low ", "uncertain\n"}) {
    EXPECT_FALSE(corrosionClassFromName(name, &out)) << "'" << name << "'";
    EXPECT_EQ(out, CorrosionClass::kUncertain);
  }
  EXPECT_FALSE(corrosionClassFromName("low", nullptr));
}

TEST(HalfCell, NonFinitePotentialThrows) {
  EXPECT_THROW(classifyHalfCell(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_NE(refusal([] { classifyHalfCell(std::nan("")); }).find("potential_mv_cse"), std::string::npos);
  EXPECT_THROW(classifyHalfCell(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(classifyHalfCell(-std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
