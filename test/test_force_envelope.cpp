// SPDX-License-Identifier: BSD-3-Clause
// maxForceAlong against hand computations for the vehicle of config/vehicle.yaml: six groups at azimuths 30 + 60 g
// deg, each at most f_max = 20 N (2 rotors x 1e-5 N/(rad/s)^2 x 1000^2), mass 4.75 kg.
//  - straight up: all six groups vertical, 6 f_max - m g = 120 - 46.60 = 73.40 N;
//  - horizontal along x_b, level: the minimum-norm allocation gives each group its weight share m g / 6 = 7.766 N
//    vertically and a lateral force along its tangent e_t,g (azimuth + 90 deg) of (F / 3) (e_t,g . x_b) (the six
//    tangents sum to 3 I in the plane, and to no torque). The groups whose tangents lie along +-x_b (azimuths 90 and
//    270 deg) carry F / 3 and saturate first: sqrt((m g / 6)^2 + (F / 3)^2) = f_max, F = 3 sqrt(400 - 60.31) = 55.29 N.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "omav_inspection/allocation/force_envelope.h"

namespace omav_inspection {
namespace {

VehicleModel vehicle() { return loadVehicleModel(std::string(OMAV_SOURCE_DIR) + "/config/vehicle.yaml"); }

TEST(ForceEnvelope, UpIsSixGroupsAtFullThrustLessTheWeight) {
  const VehicleModel v = vehicle();
  const double weight = v.mass_kg * v.gravity_m_s2;
  EXPECT_NEAR(maxForceAlong(v, Vector3::UnitZ(), Vector3::UnitZ()), 6.0 * 20.0 - weight, 0.1);
}

TEST(ForceEnvelope, HorizontalIsLimitedByTheGroupsAlongIt) {
  const VehicleModel v = vehicle();
  const double share = v.mass_kg * v.gravity_m_s2 / 6.0;
  const double expected = 3.0 * std::sqrt(20.0 * 20.0 - share * share);
  EXPECT_NEAR(maxForceAlong(v, Vector3::UnitX(), Vector3::UnitZ()), expected, 0.1);
  EXPECT_NEAR(maxForceAlong(v, -Vector3::UnitX(), Vector3::UnitZ()), expected, 0.1) << "symmetric";
  // the 0.6 m set point of force_eval_2 (m*_z 2.0 x 72 N/m x 0.6 m = 86.4 N) is beyond it (issue 13)
  EXPECT_LT(maxForceAlong(v, Vector3::UnitX(), Vector3::UnitZ()), 86.4);
}

TEST(ForceEnvelope, DownIsSixGroupsInvertedPlusTheWeight) {
  // Pressing down along -z_b: the groups tilt over (their tilt is free) and point their thrust down; the net
  // m g - F reaches -6 f_max at F = 6 f_max + m g = 166.6 N
  const VehicleModel v = vehicle();
  EXPECT_NEAR(maxForceAlong(v, -Vector3::UnitZ(), Vector3::UnitZ()), 6.0 * 20.0 + v.mass_kg * v.gravity_m_s2, 0.1);
}

TEST(ForceEnvelope, AZeroDirectionIsRefused) {
  EXPECT_THROW(maxForceAlong(vehicle(), Vector3::Zero(), Vector3::UnitZ()), std::invalid_argument);
  EXPECT_THROW(maxForceAlong(vehicle(), Vector3(NAN, 0.0, 0.0), Vector3::UnitZ()), std::invalid_argument);
}

}  // namespace
}  // namespace omav_inspection
