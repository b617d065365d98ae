// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/types.h"
#include "omav_inspection/control/impedance_presets.h"

namespace omav_inspection {

// What an experiment's checks compare against: the steady state of the desired closed loop, Eq. (4), once the
// wrench estimate has converged (v = 0, tau_hat = tau_e), computed from the numbers of the preset and the
// gains, not by the controller under test. In Eq. (6) the steady state is
//   K~ x = R^T M~^-1 R tau_e,
// per axis in base_link, with M~ = diag(multipliers) diagonal in the preset's frame: a base_link wrench has
// tool coordinates R_BT^T tau_e, is divided there by the multipliers and mapped back by R_BT (body frame:
// R = I). E.g. rope pull 3: 25 N / (5 x 72 N/m) = 0.069 m.
// stiffness_B = K~ = [K~_t; K~_r] [N/m; N m/rad]; returns x [m; rad] in base_link.
Vector6 impedanceLawDisplacement_B(const ImpedancePreset& preset, const Vector6& stiffness_B, const Matrix3& R_BT,
                                   const Wrench& tau_e_B);

}  // namespace omav_inspection
