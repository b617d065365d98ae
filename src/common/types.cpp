// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/common/types.h"

namespace omav_inspection {

Vector3 rotationLog(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

}  // namespace omav_inspection
