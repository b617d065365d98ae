// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/planning/contact_state.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {

void ContactDetectorParams::validate() const {
  std::ostringstream problems;
  const auto need = [&](bool ok, const char* field, double value, const char* rule) {
    if (!ok) problems << (problems.tellp() > 0 ? "; " : "") << "contact." << field << " = " << value << " " << rule;
  };
  need(std::isfinite(on_force_n) && on_force_n > 0.0, "on_force_n", on_force_n, "must be finite and > 0");
  need(std::isfinite(off_force_n) && off_force_n > 0.0, "off_force_n", off_force_n, "must be finite and > 0");
  // Without a gap the state would chatter on a push that hovers at the threshold.
  need(!(std::isfinite(on_force_n) && std::isfinite(off_force_n)) || off_force_n < on_force_n, "off_force_n",
       off_force_n, "must be < on_force_n (the hysteresis band)");
  need(on_samples >= 1 && on_samples <= 1000, "on_samples", on_samples, "must be in [1, 1000]");
  need(off_samples >= 1 && off_samples <= 1000, "off_samples", off_samples, "must be in [1, 1000]");
  if (problems.tellp() > 0) throw std::invalid_argument(problems.str());
}

ContactDetector::ContactDetector(const ContactDetectorParams& params) : params_(params) { params_.validate(); }

bool ContactDetector::update(const Wrench& tau_hat_B, const Vector3& z_t_B) {
  const double z_norm = z_t_B.norm();
  // A non-finite estimate (or a degenerate axis) is no evidence either way: neither the state nor the run moves.
  if (!tau_hat_B.allFinite() || !std::isfinite(z_norm) || z_norm < 1e-9) return in_contact_;
  // The surface pushes back against z_t: the external force on the vehicle points along -z_t, so the push is
  // -f . z_t (z_t normalised: the caller's axis need not be exactly unit). A pull away from the surface is < 0.
  push_n_ = -tau_hat_B.head<3>().dot(z_t_B) / z_norm;
  const bool beyond = in_contact_ ? push_n_ < params_.off_force_n : push_n_ > params_.on_force_n;
  run_ = beyond ? run_ + 1 : 0;
  if (in_contact_ && run_ >= params_.off_samples) {
    in_contact_ = false;
    ++exits_;
    run_ = 0;
  } else if (!in_contact_ && run_ >= params_.on_samples) {
    in_contact_ = true;
    ++entries_;
    run_ = 0;
  }
  return in_contact_;
}

void ContactDetector::reset() {
  in_contact_ = false;
  run_ = 0;
  push_n_ = 0.0;
  entries_ = exits_ = 0;
}

}  // namespace omav_inspection
