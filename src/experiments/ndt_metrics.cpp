// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/ndt_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omav_inspection/inspection/half_cell.h"

namespace omav_inspection {
namespace {

// The truth at a reading: the tip's touching point at the sample nearest t_s, the mean push over the window.
void truthAt(const std::vector<ContactSample>& truth, double t_s, double window_s, const VehicleModel& vehicle,
             NdtPointResult* row) {
  const ContactSample* nearest = nullptr;
  double sum = 0.0;
  int n = 0;
  for (const ContactSample& s : truth) {
    if (nearest == nullptr || std::abs(s.t_s - t_s) < std::abs(nearest->t_s - t_s)) nearest = &s;
    if (s.t_s > t_s - window_s && s.t_s <= t_s) sum += -s.contact_force_T.z(), ++n;
  }
  if (nearest == nullptr || std::abs(nearest->t_s - t_s) > 0.01) return;  // no truth at the reading
  const Matrix3 R_WB = nearest->q_WB.normalized().toRotationMatrix();
  row->true_point_W =
      nearest->p_W + R_WB * vehicle.toolTip_B() + vehicle.tool_tip_radius_m * (R_WB * vehicle.R_BT().col(2));
  row->true_contact = nearest->contact_force_T.norm() > 0.0;
  row->true_force_n = n > 0 ? sum / n : 0.0;
}

}  // namespace

NdtMetrics computeNdtMetrics(const std::vector<NdtReadingRecord>& readings, const std::vector<ContactSample>& truth,
                             const std::vector<Vector3>& planned_W, const std::vector<double>& law_force_n,
                             const std::vector<double>& expected_potential_mv, const Vector3& surface_normal_W,
                             const VehicleModel& vehicle, double force_window_s) {
  if (law_force_n.size() != planned_W.size() || expected_potential_mv.size() != planned_W.size())
    throw std::invalid_argument("computeNdtMetrics: " + std::to_string(planned_W.size()) + " points, " +
                                std::to_string(law_force_n.size()) + " law forces, " +
                                std::to_string(expected_potential_mv.size()) + " expected potentials");
  const Vector3 n = surface_normal_W.normalized();
  NdtMetrics m;
  m.points = static_cast<int>(planned_W.size());
  double force_sum = 0.0;
  for (std::size_t k = 0; k < planned_W.size(); ++k) {
    NdtPointResult row;
    row.number = static_cast<int>(k) + 1;
    row.planned_W = planned_W[k];
    row.law_force_n = law_force_n[k];
    const CorrosionClass expected = classifyHalfCell(expected_potential_mv[k]);
    row.expected_class = corrosionClassName(expected);
    m.corroded_expected += expected == CorrosionClass::kHigh;
    for (const NdtReadingRecord& r : readings)
      if (r.number == row.number) row.reading = r, row.measured = true;  // the last one of this number
    if (row.measured) {
      truthAt(truth, row.reading.t_s, force_window_s, vehicle, &row);
      const Vector3 e = row.true_point_W - row.planned_W;
      row.along_face_error_m = (e - e.dot(n) * n).norm();
      row.force_rel_error =
          row.law_force_n > 0.0 ? std::abs(row.true_force_n - row.law_force_n) / row.law_force_n : -1.0;
      CorrosionClass measured = CorrosionClass::kLow;
      const bool named = corrosionClassFromName(row.reading.corrosion_class, &measured);
      row.class_correct = named && ((measured == CorrosionClass::kHigh) == (expected == CorrosionClass::kHigh));
      ++m.measured;
      m.corroded_measured += named && measured == CorrosionClass::kHigh;
      m.classified_correctly += row.class_correct;
      m.readings_without_contact += !row.true_contact;
      force_sum += row.true_force_n;
      m.worst_force_rel_error = std::max(m.worst_force_rel_error, row.force_rel_error);
      m.worst_along_face_error_m = std::max(m.worst_along_face_error_m, row.along_face_error_m);
    }
    m.rows.push_back(row);
  }
  m.mean_true_force_n = m.measured > 0 ? force_sum / m.measured : 0.0;
  return m;
}

}  // namespace omav_inspection
