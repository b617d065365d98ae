// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "omav_inspection/common/types.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// Physical bounds on what the stack's inputs can be. Finite is not valid: a value outside these bounds is a
// sensor or software fault, and the estimator and the controller refuse it (their nodelets count it as a
// dropped message) instead of computing with it. The bounds are generous next to what the vehicle can do
// (4.75 kg, 120 N of thrust at most, see config/controller.yaml) so no real flight comes near them.
struct Envelope {
  double position_m = 1000.0;                  // [m] |p| of O_b (or a reference) from the world origin
  double speed_m_s = 20.0;                     // [m/s] |v| of O_b (or of a reference)
  double rate_rad_s = 35.0;                    // [rad/s] |omega|: the range of a 2000 deg/s gyro
  double acceleration_m_s2 = 50.0;             // [m/s^2] |a| of a reference
  double angular_acceleration_rad_s2 = 200.0;  // [rad/s^2] |alpha| of a reference
  double force_n = 500.0;                      // [N] |F| of a wrench estimate or applied wrench
  double torque_nm = 100.0;                    // [N m] |tau| of a wrench estimate or applied wrench
  // Throws std::invalid_argument naming every field that is not finite and > 0.
  void validate() const;

  bool position(const Vector3& p_W) const { return p_W.allFinite() && p_W.norm() <= position_m; }
  bool twist(const Vector3& v, const Vector3& omega) const {
    return v.allFinite() && omega.allFinite() && v.norm() <= speed_m_s && omega.norm() <= rate_rad_s;
  }
  bool acceleration(const Vector3& a, const Vector3& alpha) const {
    return a.allFinite() && alpha.allFinite() && a.norm() <= acceleration_m_s2 &&
           alpha.norm() <= angular_acceleration_rad_s2;
  }
  bool wrench(const Wrench& w) const {
    return w.allFinite() && w.head<3>().norm() <= force_n && w.tail<3>().norm() <= torque_nm;
  }
};

// Reads the `envelope` section of a controller config (config/controller.yaml), keys as the field names.
// Every missing or malformed key is reported in one std::invalid_argument naming `source`; validated.
Envelope envelopeFromYaml(const YAML::Node& root, const std::string& source = "");

}  // namespace omav_inspection
