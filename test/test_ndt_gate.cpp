// SPDX-License-Identifier: BSD-3-Clause
// NdtGate: a reading counts only at a measure step, in contact for min_contact_s, with finite, physical values.
// Contact states at 250 Hz (4 ms), as the wrench estimates come.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "omav_inspection/planning/ndt_gate.h"

namespace omav_inspection {
namespace {

constexpr double kDt = 0.004;

NdtGate::Params halfSecond() {
  NdtGate::Params p;
  p.min_contact_s = 0.5;
  return p;
}

// Contact from t = 10.0 s to 12.0 s (exclusive), out of contact from 9.0 s before and after, until 13 s; the ToF
// (every 44 ms) sees the surface 2 mm into the tip sphere in contact and 5 cm beyond it otherwise.
NdtGate contactFrom10To12() {
  NdtGate gate(halfSecond());
  for (int k = 0; k <= 1000; ++k) {
    const double t = 9.0 + k * kDt;
    const bool touching = t >= 10.0 - 1e-9 && t < 12.0 - 1e-9;
    gate.addContact(t, touching, t >= 10.0 ? 1.8 : 0.1);
    if (k % 11 == 0) gate.addSurface(t, true, touching ? -0.002 : 0.05);
  }
  return gate;
}

TEST(NdtGate, OnlyAReadingInContactLongEnoughAtAMeasureStepCounts) {
  const NdtGate gate = contactFrom10To12();
  // in contact for 0.8 s at 10.8 s, the measure step running since 10.2 s: accepted, with its contact time and push
  NdtGate::Decision d = gate.check(10.8, -120.0, 30.0, 10.2);
  EXPECT_EQ(d.verdict, NdtGate::Verdict::kAccepted);
  EXPECT_NEAR(d.contact_s, 0.8, 1e-6);
  EXPECT_DOUBLE_EQ(d.push_n, 1.8);
  EXPECT_DOUBLE_EQ(d.gap_m, -0.002);
  // 0.3 s into the contact: not yet (min_contact_s 0.5 here)
  EXPECT_EQ(gate.check(10.3, -120.0, 30.0, 10.2).verdict, NdtGate::Verdict::kSettling);
  EXPECT_NEAR(gate.check(10.3, -120.0, 30.0, 10.2).contact_s, 0.3, 1e-6);
  EXPECT_EQ(gate.check(10.5, -120.0, 30.0, 10.2).verdict, NdtGate::Verdict::kAccepted) << "exactly 0.5 s";
  // after the contact ended (12.0 s): out of contact, whatever the measure step says
  EXPECT_EQ(gate.check(12.2, -120.0, 30.0, 10.2).verdict, NdtGate::Verdict::kOutOfContact);
  EXPECT_DOUBLE_EQ(gate.check(12.2, -120.0, 30.0, 10.2).contact_s, 0.0);
  // before the contact (a reading in the air)
  EXPECT_EQ(gate.check(9.5, -120.0, 30.0, 9.0).verdict, NdtGate::Verdict::kOutOfContact);
  // no measure step, or a reading from before it began
  EXPECT_EQ(gate.check(10.8, -120.0, 30.0, -1.0).verdict, NdtGate::Verdict::kNotMeasuring);
  EXPECT_EQ(gate.check(10.8, -120.0, 30.0, 11.0).verdict, NdtGate::Verdict::kNotMeasuring);
  // a reading newer than the last contact state by more than kMaxGap_s (0.02 s) is not covered
  EXPECT_EQ(gate.check(13.1, -120.0, 30.0, 10.2).verdict, NdtGate::Verdict::kOutOfContact);
}

TEST(NdtGate, AbsurdReadingsAreInvalid) {
  const NdtGate gate = contactFrom10To12();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const double mv : {nan, inf, -2500.0, 2500.0})
    EXPECT_EQ(gate.check(10.8, mv, 30.0, 10.2).verdict, NdtGate::Verdict::kInvalid) << mv;
  for (const double kohm : {nan, -1.0, 2e5})
    EXPECT_EQ(gate.check(10.8, -120.0, kohm, 10.2).verdict, NdtGate::Verdict::kInvalid) << kohm;
  EXPECT_EQ(gate.check(nan, -120.0, 30.0, 10.2).verdict, NdtGate::Verdict::kInvalid);
}

// The contact breaks, but the detector (on a lagging estimate) still says contact: the ToF sees the tip off the
// surface, so the reading is refused; without a recent valid surface estimate it is refused too.
TEST(NdtGate, TheToFMustSeeTheTipOnTheSurface) {
  NdtGate gate(halfSecond());
  for (int k = 0; k <= 750; ++k) {  // 20.0 .. 23.0 s in contact by the detector
    const double t = 20.0 + k * kDt;
    gate.addContact(t, true, 1.8);
    if (k % 11 == 0 && t < 22.0) gate.addSurface(t, true, t < 21.5 ? -0.002 : 0.03);  // lifted 3 cm at 21.5 s
  }
  EXPECT_EQ(gate.check(21.0, -100.0, 30.0, 20.0).verdict, NdtGate::Verdict::kAccepted);
  const NdtGate::Decision off = gate.check(21.8, -100.0, 30.0, 20.0);
  EXPECT_EQ(off.verdict, NdtGate::Verdict::kOffSurface);
  EXPECT_DOUBLE_EQ(off.gap_m, 0.03);
  // the last surface estimate is at 21.98 s (k = 495): 0.1 s later none is recent enough
  EXPECT_EQ(gate.check(22.2, -100.0, 30.0, 20.0).verdict, NdtGate::Verdict::kNoSurface);
  // an invalid estimate does not count as the surface
  NdtGate blind(halfSecond());
  for (int k = 0; k <= 250; ++k) {
    blind.addContact(30.0 + k * kDt, true, 1.8);
    blind.addSurface(30.0 + k * kDt, false, -0.002);
  }
  EXPECT_EQ(blind.check(30.9, -100.0, 30.0, 30.0).verdict, NdtGate::Verdict::kNoSurface);
}

// A gap in the contact states (a stalled estimator) is not contact time: the contact starts over after it.
TEST(NdtGate, ASilenceStartsTheContactOver) {
  NdtGate gate(halfSecond());
  for (int k = 0; k < 100; ++k) gate.addContact(40.0 + k * kDt, true, 1.8);  // 40.0 .. 40.396 s
  for (int k = 0; k < 100; ++k) gate.addContact(41.0 + k * kDt, true, 1.8);  // silent 0.6 s, then 41.0 .. 41.396 s
  for (int k = 0; k < 100; ++k) gate.addSurface(40.0 + k * 0.02, true, 0.0);
  const NdtGate::Decision d = gate.check(41.3, -100.0, 30.0, 40.0);
  EXPECT_NEAR(d.contact_s, 0.3, 1e-6) << "from 41.0 s, not 40.0 s";
  EXPECT_EQ(d.verdict, NdtGate::Verdict::kSettling);
}

TEST(NdtGate, ContactStatesOutOfOrderAreIgnoredAndHistoryIsBounded) {
  NdtGate gate(halfSecond());
  for (int k = 0; k < 250; ++k) gate.addContact(20.0 + k * kDt, true, 2.0), gate.addSurface(20.0 + k * kDt, true, 0.0);
  gate.addContact(20.5, false, 0.0);  // older than the newest: ignored
  EXPECT_EQ(gate.check(20.99, -100.0, 30.0, 20.0).verdict, NdtGate::Verdict::kAccepted);
  // 6 s later the old states are gone: a reading at 21 s is not covered any more
  for (int k = 0; k < 1500; ++k) gate.addContact(27.0 + k * kDt, false, 0.0);
  EXPECT_EQ(gate.check(20.99, -100.0, 30.0, 20.0).verdict, NdtGate::Verdict::kOutOfContact);
}

TEST(NdtGate, ParamsAreValidated) {
  NdtGate::Params p;
  p.min_contact_s = -0.1;
  try {
    NdtGate gate(p);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ndt_gate.min_contact_s = -0.1"), std::string::npos) << e.what();
  }
  p = NdtGate::Params();
  p.max_resistance_kohm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(NdtGate{p}, std::invalid_argument);
  p = NdtGate::Params();
  p.max_gap_m = 0.5;
  EXPECT_THROW(NdtGate{p}, std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
