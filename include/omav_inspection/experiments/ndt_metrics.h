// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/experiments/contact_metrics.h"

namespace omav_inspection {

// One accepted NDT point as the stack published it (ndt/points).
struct NdtReadingRecord {
  int number = 0;                        // [-] 1 = the mission's first measure step
  int attempt = 1;                       // [-]
  double t_s = 0.0;                      // [s] the reading's stamp
  Vector3 position_W = Vector3::Zero();  // [m] where the stack says the tip touched (onboard odometry)
  double estimated_force_n = 0.0;        // [N] the stack's push estimate
  double surface_gap_m = 0.0;            // [m] the ToF's surface beyond the tip sphere at the reading
  double potential_mv = 0.0;             // [mV vs CSE]
  double resistance_kohm = 0.0;          // [kOhm]
  std::string corrosion_class;           // the stack's ASTM C876 class
};

// What the evaluation says of one planned point.
struct NdtPointResult {
  int number = 0;
  bool measured = false;
  NdtReadingRecord reading;                // the last accepted reading of this number
  Vector3 planned_W = Vector3::Zero();     // [m] where the point was meant to be (the experiment file)
  Vector3 true_point_W = Vector3::Zero();  // [m] where the tip sphere touched (ground truth at the reading)
  double along_face_error_m = -1.0;        // [m] |true - planned| within the face plane
  double true_force_n = 0.0;               // [N] mean true normal force over force_window_s before the reading
  double law_force_n = 0.0;                // [N] the impedance law's push for its contact step (from the caller)
  double force_rel_error = -1.0;           // [-] |true - law| / law
  bool true_contact = false;               // the tip touched (ground truth) when the reading was taken
  std::string expected_class;              // the class of the scene's field at the planned point
  bool class_correct = false;              // corroded (ASTM high) exactly when the field is corroded there
};

struct NdtMetrics {
  int points = 0;    // planned
  int measured = 0;  // with an accepted reading
  int classified_correctly = 0;
  int corroded_measured = 0;         // measured points the stack classed ASTM high
  int corroded_expected = 0;         // planned points where the scene's field is ASTM high
  int readings_without_contact = 0;  // accepted readings taken with no true contact at the tip (must be 0)
  double worst_force_rel_error = -1.0;
  double mean_true_force_n = 0.0;
  double worst_along_face_error_m = -1.0;
  std::vector<NdtPointResult> rows;
};

// The NDT mission's table: each planned point (planned_W[k] = point k + 1, its law force law_force_n[k] and the
// scene field's potential there expected_potential_mv[k]) against the readings and the ground-truth contact
// samples (the tip's pose and the tool's contact force, experiments/contact_metrics.h). The true force is the mean
// push -f_z over the force_window_s before the reading (the dwell the reading took). Throws
// std::invalid_argument if the per-point lists differ in length.
NdtMetrics computeNdtMetrics(const std::vector<NdtReadingRecord>& readings, const std::vector<ContactSample>& truth,
                             const std::vector<Vector3>& planned_W, const std::vector<double>& law_force_n,
                             const std::vector<double>& expected_potential_mv, const Vector3& surface_normal_W,
                             const VehicleModel& vehicle, double force_window_s = 0.5);

}  // namespace omav_inspection
