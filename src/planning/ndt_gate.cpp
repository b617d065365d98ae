// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/planning/ndt_gate.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omav_inspection {

void NdtGate::Params::validate() const {
  std::ostringstream problems;
  const auto need = [&](bool ok, const char* field, double value, const char* rule) {
    if (!ok) problems << (problems.tellp() > 0 ? "; " : "") << "ndt_gate." << field << " = " << value << " " << rule;
  };
  need(std::isfinite(min_contact_s) && min_contact_s >= 0.0 && min_contact_s <= 5.0, "min_contact_s", min_contact_s,
       "must be in [0, 5] s (the gate keeps 5 s of contact states)");
  need(std::isfinite(max_abs_potential_mv) && max_abs_potential_mv > 0.0, "max_abs_potential_mv", max_abs_potential_mv,
       "must be > 0");
  need(std::isfinite(max_resistance_kohm) && max_resistance_kohm > 0.0, "max_resistance_kohm", max_resistance_kohm,
       "must be > 0");
  need(std::isfinite(max_gap_m) && max_gap_m > 0.0 && max_gap_m <= 0.1, "max_gap_m", max_gap_m,
       "must be in (0, 0.1] m");
  need(std::isfinite(max_surface_age_s) && max_surface_age_s > 0.0 && max_surface_age_s <= 1.0, "max_surface_age_s",
       max_surface_age_s, "must be in (0, 1] s");
  if (problems.tellp() > 0) throw std::invalid_argument(problems.str());
}

NdtGate::NdtGate(const Params& params) : params_(params) { params_.validate(); }

const char* NdtGate::verdictName(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kInvalid:
      return "invalid";
    case Verdict::kNotMeasuring:
      return "not_measuring";
    case Verdict::kSettling:
      return "settling";
    case Verdict::kOutOfContact:
      return "out_of_contact";
    case Verdict::kOffSurface:
      return "off_surface";
    case Verdict::kNoSurface:
      return "no_surface";
    case Verdict::kCount:
      break;
  }
  return "unknown";
}

void NdtGate::addContact(double t_s, bool in_contact, double push_n) {
  if (!std::isfinite(t_s) || (!history_.empty() && t_s <= history_.back().t_s)) return;
  if (!history_.empty() && t_s - history_.back().t_s > kMaxGap_s) since_s_ = -1.0;  // silence is not contact
  if (!in_contact)
    since_s_ = -1.0;
  else if (since_s_ < 0.0)
    since_s_ = t_s;
  history_.push_back({t_s, since_s_, std::isfinite(push_n) ? push_n : 0.0});
  while (!history_.empty() && history_.front().t_s < t_s - kHistory_s) history_.pop_front();
}

void NdtGate::addSurface(double t_s, bool valid, double gap_m) {
  if (!std::isfinite(t_s) || (!surfaces_.empty() && t_s <= surfaces_.back().t_s)) return;
  surfaces_.push_back({t_s, gap_m, valid && std::isfinite(gap_m)});
  while (!surfaces_.empty() && surfaces_.front().t_s < t_s - kHistory_s) surfaces_.pop_front();
}

// The ToF's word at t_s: the newest valid surface estimate at or before it, at most max_surface_age_s old.
NdtGate::Verdict NdtGate::surfaceVerdict(double t_s, double* gap_m) const {
  for (auto it = surfaces_.rbegin(); it != surfaces_.rend(); ++it) {
    if (it->t_s > t_s) continue;
    if (t_s - it->t_s > params_.max_surface_age_s) break;
    if (!it->valid) continue;
    *gap_m = it->gap_m;
    return it->gap_m <= params_.max_gap_m ? Verdict::kAccepted : Verdict::kOffSurface;
  }
  return Verdict::kNoSurface;
}

NdtGate::Decision NdtGate::check(double t_s, double potential_mv, double resistance_kohm,
                                 double measuring_since_s) const {
  Decision d;
  if (!(std::isfinite(t_s) && std::isfinite(potential_mv) && std::abs(potential_mv) <= params_.max_abs_potential_mv &&
        std::isfinite(resistance_kohm) && resistance_kohm >= 0.0 && resistance_kohm <= params_.max_resistance_kohm))
    return d;                 // kInvalid
  const State* at = nullptr;  // the newest state at or before t_s
  for (auto it = history_.rbegin(); it != history_.rend(); ++it)
    if (it->t_s <= t_s) {
      at = &*it;
      break;
    }
  const bool touching = at != nullptr && t_s - at->t_s <= kMaxGap_s && at->since_s >= 0.0;
  if (touching) {
    d.contact_s = t_s - at->since_s;
    d.push_n = at->push_n;
  }
  if (measuring_since_s < 0.0 || t_s < measuring_since_s)
    d.verdict = Verdict::kNotMeasuring;
  else if (!touching)
    d.verdict = Verdict::kOutOfContact;
  else if (d.contact_s + 1e-9 < params_.min_contact_s)
    d.verdict = Verdict::kSettling;
  else
    d.verdict = surfaceVerdict(t_s, &d.gap_m);
  return d;
}

}  // namespace omav_inspection
