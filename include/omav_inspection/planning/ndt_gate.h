// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>

namespace omav_inspection {

// Which NDT readings count (Section VI-E): only one taken while the tool was in contact, by the contact detector
// on the wrench estimate, for at least min_contact_s, at a measure step of the mission. The NDT sensor's own
// dwell is the instrument's; this is the vehicle's check that it touched, so a reading taken in the air (a
// sensor that reads noise, a contact that broke) is never recorded. ROS-free; the caller feeds every contact
// state in stamp order and asks about each reading once its stamp is covered.
class NdtGate {
 public:
  struct Params {
    // [s] in contact at least this long when the reading was taken: the push has settled to the law's. Measured
    // on contact_ndt (K_I = 1): the true push overshoots to 2.5 N (law 1.8 N) while the estimate rises and settles
    // within 5 % about 1.5 s after the detector's entry; readings 1.4 s in were 25 % high.
    double min_contact_s = 2.0;
    double max_abs_potential_mv = 2000.0;  // [mV] a half-cell potential beyond this is not a reading
    double max_resistance_kohm = 1e5;      // [kOhm] nor a resistance beyond this (or below 0)
    void validate() const;                 // throws std::invalid_argument naming the field and value
  };
  // kSettling: in contact, not yet min_contact_s; kOutOfContact: not in contact at the reading at all.
  enum class Verdict { kAccepted, kInvalid, kNotMeasuring, kSettling, kOutOfContact, kCount };
  struct Decision {
    Verdict verdict = Verdict::kInvalid;
    double contact_s = 0.0;  // [s] how long the tool had been in contact at the reading (0: not in contact)
    double push_n = 0.0;     // [N] the detector's push at the reading
  };

  explicit NdtGate(const Params& params);
  const Params& params() const { return params_; }

  // One contact state (each wrench estimate's), stamps increasing; an older or equal stamp is ignored. Kept for
  // kHistory_s.
  void addContact(double t_s, bool in_contact, double push_n);
  // A reading stamped t_s. measuring_since_s: when the current measure step began (its first update's odometry
  // stamp), < 0 if none is running; a reading stamped before it belongs to no measure step. Contact at the
  // reading: the newest contact state at or before t_s, at most kMaxGap_s older.
  Decision check(double t_s, double potential_mv, double resistance_kohm, double measuring_since_s) const;
  void reset() { history_.clear(); }

  static const char* verdictName(Verdict v);
  static constexpr double kHistory_s = 5.0;  // [s]
  static constexpr double kMaxGap_s = 0.02;  // [s] 5 estimates at 250 Hz

 private:
  struct State {
    double t_s, since_s, push_n;  // since_s < 0: out of contact
  };
  Params params_;
  std::deque<State> history_;
  double since_s_ = -1.0;
};

}  // namespace omav_inspection
