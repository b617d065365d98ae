// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <deque>

namespace omav_inspection {

// Which NDT readings count (Section VI-E): only one taken at a measure step of the mission while the tool was in
// contact by two independent sensors: the contact detector on the wrench estimate (in contact for at least
// min_contact_s, without a gap in its states) and the ToF surface estimate (the surface within max_gap_m of the
// tip sphere along z_t). The detector alone lags a contact that breaks (the K_I = 1 estimate takes ~1.6 s to
// decay from 1.8 N below its 0.4 N off threshold); the ToF sees the tip lift off within a frame or two. The NDT
// sensor's own dwell is the instrument's; this is the vehicle's check that it touched, so a reading taken in the
// air (a sensor that reads noise, a contact that broke) is never recorded. ROS-free; the caller feeds every
// contact state and every surface estimate in stamp order and asks about each reading once its stamp is covered.
class NdtGate {
 public:
  struct Params {
    // [s] in contact at least this long when the reading was taken: the push has settled to the law's. Measured
    // on contact_ndt (K_I = 1): the true push overshoots to 2.5 N (law 1.8 N) while the estimate rises and settles
    // within 5 % about 1.5 s after the detector's entry; readings 1.4 s in were 25 % high.
    double min_contact_s = 2.0;
    double max_abs_potential_mv = 2000.0;  // [mV] a half-cell potential beyond this is not a reading
    double max_resistance_kohm = 1e5;      // [kOhm] nor a resistance beyond this (or below 0)
    double max_gap_m = 0.01;               // [m] the ToF's surface at most this far beyond the tip sphere
    double max_surface_age_s = 0.1;        // [s] the surface estimate used: the newest at or before the reading,
                                           // at most this old (4.5 frames at 45 Hz)
    void validate() const;                 // throws std::invalid_argument naming the field and value
  };
  // kSettling: in contact, not yet min_contact_s; kOutOfContact: the detector says no contact at the reading;
  // kOffSurface: the ToF puts the surface beyond max_gap_m; kNoSurface: no valid surface estimate recent enough.
  enum class Verdict { kAccepted, kInvalid, kNotMeasuring, kSettling, kOutOfContact, kOffSurface, kNoSurface, kCount };
  struct Decision {
    Verdict verdict = Verdict::kInvalid;
    double contact_s = 0.0;  // [s] how long the tool had been in contact at the reading (0: not in contact)
    double push_n = 0.0;     // [N] the detector's push at the reading
    double gap_m = NAN;      // [m] the ToF's surface beyond the tip sphere at the reading (NaN: not looked at)
  };

  explicit NdtGate(const Params& params);
  const Params& params() const { return params_; }

  // One contact state (each wrench estimate's), stamps increasing; an older or equal stamp is ignored. Kept for
  // kHistory_s. A gap of more than kMaxGap_s since the previous state starts the contact over (a stalled
  // estimator's silence is not contact time).
  void addContact(double t_s, bool in_contact, double push_n);
  // One surface estimate: valid or not, and gap_m = d_t - tip radius, the surface beyond the tip sphere along z_t
  // (< 0: pressed in). Stamps increasing; kept for kHistory_s.
  void addSurface(double t_s, bool valid, double gap_m);
  // A reading stamped t_s. measuring_since_s: when the current measure step began (its first update's odometry
  // stamp), < 0 if none is running; a reading stamped before it belongs to no measure step. Contact at the
  // reading: the newest contact state at or before t_s, at most kMaxGap_s older; the surface: the newest valid
  // estimate at or before t_s, at most max_surface_age_s older.
  Decision check(double t_s, double potential_mv, double resistance_kohm, double measuring_since_s) const;
  void reset() {
    history_.clear();
    surfaces_.clear();
    since_s_ = -1.0;
  }

  static const char* verdictName(Verdict v);
  static constexpr double kHistory_s = 5.0;  // [s]
  static constexpr double kMaxGap_s = 0.02;  // [s] 5 estimates at 250 Hz

 private:
  Verdict surfaceVerdict(double t_s, double* gap_m) const;
  struct State {
    double t_s, since_s, push_n;  // since_s < 0: out of contact
  };
  struct Surface {
    double t_s, gap_m;
    bool valid;
  };
  Params params_;
  std::deque<State> history_;
  std::deque<Surface> surfaces_;
  double since_s_ = -1.0;
};

}  // namespace omav_inspection
