// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// When the tool touches: the push force along z_t, -f_t . z_t of the estimated external wrench (the surface
// pushes back against z_t), with a threshold and hysteresis (controller.yaml, `contact`).
struct ContactDetectorParams {
  double on_force_n = 1.0;   // [N] push above this for on_samples: in contact
  double off_force_n = 0.4;  // [N] push below this for off_samples: out of contact (< on_force_n)
  int on_samples = 5;        // [-] consecutive estimates (250 Hz: 20 ms)
  int off_samples = 25;      // [-] consecutive estimates (100 ms): a slide's chatter is not an exit
  void validate() const;     // throws std::invalid_argument naming the field and value
};

class ContactDetector {
 public:
  explicit ContactDetector(const ContactDetectorParams& params);  // validates

  // One wrench estimate in base_link [N, N m] with the tool axis z_t in base_link (normalised here); returns the
  // state after it. Entry: push > on_force_n for on_samples estimates in a row; exit: push < off_force_n for
  // off_samples in a row; an estimate short of the threshold restarts the run. A non-finite estimate (or a zero or
  // non-finite z_t) changes nothing, the run included, and returns the state as it was.
  bool update(const Wrench& tau_hat_B, const Vector3& z_t_B);
  bool inContact() const { return in_contact_; }
  double pushForce_n() const { return push_n_; }  // [N] of the last finite estimate
  unsigned long entries() const { return entries_; }
  unsigned long exits() const { return exits_; }
  void reset();

 private:
  ContactDetectorParams params_;
  bool in_contact_ = false;
  int run_ = 0;  // consecutive samples beyond the threshold that would change the state
  double push_n_ = 0.0;
  unsigned long entries_ = 0, exits_ = 0;
};

}  // namespace omav_inspection
