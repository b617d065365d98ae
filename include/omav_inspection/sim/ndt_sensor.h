// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "omav_inspection/common/types.h"
#include "omav_inspection/sim/ndt_field.h"
#include "omav_inspection/sim/seeded_stream.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

class YamlReader;

// The simulated NDT contact electrode of the tool (Section VI-E): half-cell potential against a saturated
// Cu/CuSO4 electrode and electrical resistance to the reinforcement, read while the tip is pressed on the specimen.
struct NdtSensorParams {               // config/plant.yaml `ndt_sensor:`
  double min_force_n = 0.8;            // [N] the electrode reads only while pressed at least this hard (normal force)
  double dwell_s = 0.5;                // [s] and after this long in such contact (the electrode settles)
  double period_s = 0.5;               // [s] then one reading every period while the contact lasts
  double noise_potential_mv = 4.0;     // [mV] 1 sigma at reference_force_n and above
  double noise_resistance_kohm = 0.5;  // [kOhm] 1 sigma at reference_force_n and above
  // [N] below it the noise grows as reference_force_n / force (a lighter contact, a worse electrode coupling)
  double reference_force_n = 1.5;
  // All finite, forces and times > 0, noise >= 0, reference_force_n >= min_force_n, dwell_s <= 10 s, period_s in
  // [0.05, 10] s. Throws std::invalid_argument naming every field and value ("ndt_sensor.dwell_s = 0 ...").
  void validate() const;
};

// Reads the `ndt_sensor` block (`block` is its value; problems are reported as "ndt_sensor.<key>"). Every key
// required, unknown keys refused, every problem in one std::invalid_argument; the result is validated.
NdtSensorParams ndtSensorParamsFromYaml(const YAML::Node& block, const std::string& source = "");
// The same for a loader of the enclosing document (plantParamsFromYaml): reads the block `block` is at
// (YamlReader::at("ndt_sensor")), problems recorded in `block`'s list; no validation (the caller's checked()).
NdtSensorParams ndtSensorParamsFromYaml(YamlReader& block);

struct NdtReading {
  double t_s = 0.0;                   // [s] when taken
  double potential_mv = 0.0;          // [mV vs CSE], with noise
  double resistance_kohm = 0.0;       // [kOhm], with noise, never below kMinNdtResistance_kohm
  double force_n = 0.0;               // [N] the true normal force when taken (ground truth, for the recorder)
  Vector3 point_W = Vector3::Zero();  // [m] where the electrode touched (ground truth)
};

constexpr double kMinNdtResistance_kohm = 0.1;  // [kOhm] floor of a noisy resistance reading

class NdtSensor {
 public:
  // Validates both (std::invalid_argument). A field that is not `present` reads its passive background.
  NdtSensor(const NdtSensorParams& params, const NdtField& field, std::uint64_t seed);

  // One sample at t_s: where the tip touches and the normal force it presses with (<= 0 or NaN: no contact).
  // A contact is a run of samples with finite force >= min_force_n and a finite point; it starts at its first
  // sample t0. Readings at the first samples at or after t0 + dwell_s + k period_s (k = 0, 1, ...; 1 ns tolerance
  // for sampled time; a sample gap longer than period_s skips, it never bursts). Any other sample breaks the
  // contact and resets the dwell, as does a t_s that is not finite or not after the previous sample's.
  // A reading: the field's true values at point_W plus sigma * max(1, reference_force_n / force) * N(0, 1), one
  // normal each for potential then resistance, from SeededStream(seed, a purpose constant of this sensor's own).
  std::optional<NdtReading> update(double t_s, const Vector3& point_W, double normal_force_n);
  // Back to the state after construction: no contact, no readings, the noise stream restarted.
  void reset();
  unsigned long readings() const { return readings_; }  // since construction or reset()

 private:
  NdtSensorParams params_;
  NdtField field_;
  std::uint64_t seed_;
  SeededStream noise_;
  bool in_contact_ = false;
  double next_reading_s_ = 0.0;  // [s] due time of the next reading of the current contact
  double last_t_s_ = 0.0;        // [s] previous sample
  bool has_last_ = false;
  unsigned long readings_ = 0;
};

}  // namespace omav_inspection
