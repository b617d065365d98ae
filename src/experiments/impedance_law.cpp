// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/experiments/impedance_law.h"

namespace omav_inspection {

Vector6 impedanceLawDisplacement_B(const ImpedancePreset& preset, const Vector6& stiffness_B, const Matrix3& R_BT,
                                   const Wrench& tau_e_B) {
  Vector6 scaled_B;  // R^T M~^-1 R tau_e, per 3-vector
  for (int block = 0; block < 2; ++block) {
    const Vector3 tau = tau_e_B.segment<3>(3 * block);
    Vector3 inv_m;
    for (int i = 0; i < 3; ++i) inv_m[i] = 1.0 / preset.multipliers[3 * block + i];
    if (preset.frame == ImpedancePreset::Frame::kTool) {
      const Vector3 tau_T = R_BT.transpose() * tau;  // tool coordinates
      scaled_B.segment<3>(3 * block) = R_BT * inv_m.cwiseProduct(tau_T);
    } else {
      scaled_B.segment<3>(3 * block) = inv_m.cwiseProduct(tau);
    }
  }
  return scaled_B.cwiseQuotient(stiffness_B);  // Eq. (4) at rest: K~ x = (scaled wrench)
}

}  // namespace omav_inspection
