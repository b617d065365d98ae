// SPDX-License-Identifier: BSD-3-Clause
// computeNdtMetrics on hand-made truth: the vehicle of config/vehicle.yaml at phi_t = 90 deg, level, so the tip
// sphere's centre is 0.55 m along x_b from O_b and its touching point 0.02 m further: O_b at x = 0.43 m touches the
// face x = 1.0 m. The numbers below follow from that by hand.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "omav_inspection/experiments/ndt_metrics.h"

namespace omav_inspection {
namespace {

VehicleModel vehicle() {
  VehicleModel v = loadVehicleModel(std::string(OMAV_SOURCE_DIR) + "/config/vehicle.yaml");
  v.tool_pitch_rad = M_PI / 2.0;
  return v;
}

// Truth every 4 ms from t0 to t1 with O_b at (0.43, y, 1.2) pressing with push_n (f_z = -push on the tool).
void press(std::vector<ContactSample>* truth, double t0, double t1, double y, double push_n) {
  for (double t = t0; t < t1; t += 0.004) {
    ContactSample s;
    s.t_s = t;
    s.p_W = Vector3(0.43, y, 1.2);
    s.contact_force_T = Vector3(0.0, 0.0, -push_n);
    truth->push_back(s);
  }
}

NdtReadingRecord reading(int number, double t, double mv, const std::string& cls) {
  NdtReadingRecord r;
  r.number = number;
  r.t_s = t;
  r.potential_mv = mv;
  r.corrosion_class = cls;
  return r;
}

TEST(NdtMetrics, TheTableAgainstTheTruth) {
  std::vector<ContactSample> truth;
  press(&truth, 1.0, 2.1, -0.15, 1.8);  // point 1 exactly where planned, 1.8 N
  press(&truth, 4.0, 5.1, 0.054, 2.0);  // point 2: 4 mm off along the face, 2.0 N
  press(&truth, 7.0, 8.1, 0.10, 0.0);   // point 3: in the air (no force: no contact)
  const std::vector<Vector3> planned = {Vector3(1.0, -0.15, 1.2), Vector3(1.0, 0.05, 1.2), Vector3(1.0, 0.10, 1.2),
                                        Vector3(1.0, 0.15, 1.2)};
  const std::vector<double> law = {1.8, 1.8, 1.8, 1.8};
  const std::vector<double> field = {-450.0, -100.0, -100.0, -100.0};  // high, low, low, low
  const std::vector<NdtReadingRecord> readings = {reading(1, 2.0, -440.0, "high"), reading(2, 5.0, -250.0, "uncertain"),
                                                  reading(3, 8.0, -400.0, "high")};
  const NdtMetrics m = computeNdtMetrics(readings, truth, planned, law, field, Vector3(-1.0, 0.0, 0.0), vehicle());
  ASSERT_EQ(m.rows.size(), 4u);
  EXPECT_EQ(m.points, 4);
  EXPECT_EQ(m.measured, 3) << "point 4 has no reading";
  EXPECT_FALSE(m.rows[3].measured);
  // point 1: touching at (1.0, -0.15, 1.2), 1.8 N over the 0.5 s window: no error
  EXPECT_NEAR(m.rows[0].true_point_W.x(), 1.0, 1e-9);
  EXPECT_NEAR(m.rows[0].along_face_error_m, 0.0, 1e-9);
  EXPECT_NEAR(m.rows[0].true_force_n, 1.8, 1e-9);
  EXPECT_TRUE(m.rows[0].class_correct);
  // point 2: 4 mm along y (in the face), 2.0 N: 0.2 / 1.8 = 11.1 % high; "uncertain" is not corroded, as the field
  EXPECT_NEAR(m.rows[1].along_face_error_m, 0.004, 1e-9);
  EXPECT_NEAR(m.rows[1].force_rel_error, 0.2 / 1.8, 1e-9);
  EXPECT_TRUE(m.rows[1].class_correct);
  // point 3: read with no true contact, and called corroded where the field is passive
  EXPECT_FALSE(m.rows[2].true_contact);
  EXPECT_FALSE(m.rows[2].class_correct);
  EXPECT_EQ(m.readings_without_contact, 1);
  EXPECT_EQ(m.classified_correctly, 2);
  EXPECT_EQ(m.corroded_measured, 2);
  EXPECT_EQ(m.corroded_expected, 1);
  EXPECT_NEAR(m.worst_force_rel_error, 1.0, 1e-9) << "point 3: 0 N against 1.8 N";
  EXPECT_NEAR(m.worst_along_face_error_m, 0.004, 1e-9);
  EXPECT_EQ(m.rows[1].expected_class, "low");
}

// The true push is the mean over the 0.5 s before the reading, and only the offset within the face plane is a
// position error: at 250 Hz (k x 4 ms), 1.0 N up to k = 424, 2.0 N from k = 425; the reading at 2.002 s averages
// k = 376 .. 500 (1.504 .. 2.000 s): 49 samples of 1.0 N and 76 of 2.0 N, (49 + 152) / 125 = 1.608 N. O_b 5 mm
// deeper (x = 0.435 m: the tip pressed into the face) and 3 mm high: the error along the face is the 3 mm.
TEST(NdtMetrics, TheForceWindowAndTheFacePlane) {
  std::vector<ContactSample> truth;
  for (int k = 300; k <= 520; ++k) {
    ContactSample s;
    s.t_s = k * 0.004;
    s.p_W = Vector3(0.435, 0.0, 1.203);
    s.contact_force_T = Vector3(0.0, 0.0, k < 425 ? -1.0 : -2.0);
    truth.push_back(s);
  }
  const NdtMetrics m = computeNdtMetrics({reading(1, 2.002, -100.0, "low")}, truth, {Vector3(1.0, 0.0, 1.2)}, {1.6},
                                         {-100.0}, Vector3(-1.0, 0.0, 0.0), vehicle());
  ASSERT_EQ(m.rows.size(), 1u);
  EXPECT_NEAR(m.rows[0].true_force_n, 201.0 / 125.0, 1e-9);
  EXPECT_NEAR(m.rows[0].along_face_error_m, 0.003, 1e-9);
  EXPECT_NEAR(m.rows[0].true_point_W.x(), 1.005, 1e-9) << "the normal offset is there, and not an error";
  // no truth within 10 ms of the reading: the point has no true contact
  const NdtMetrics none = computeNdtMetrics({reading(1, 5.0, -100.0, "low")}, truth, {Vector3(1.0, 0.0, 1.2)}, {1.6},
                                            {-100.0}, Vector3(-1.0, 0.0, 0.0), vehicle());
  EXPECT_FALSE(none.rows[0].true_contact);
  EXPECT_EQ(none.readings_without_contact, 1);
}

TEST(NdtMetrics, ListsOfDifferentLengthsAreRefused) {
  EXPECT_THROW(computeNdtMetrics({}, {}, {Vector3::Zero()}, {}, {-100.0}, -Vector3::UnitX(), vehicle()),
               std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
