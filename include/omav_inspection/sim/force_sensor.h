// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "omav_inspection/common/types.h"
#include "omav_inspection/sim/seeded_stream.h"

namespace YAML {
class Node;
}

namespace omav_inspection {

// The force sensor behind a wall of the force evaluation (Section VI-F: "a force sensor mounted on a wall"), a
// scene's `force_sensor: {surface, rate_hz, resolution_n, noise_n}` (the test rig is the scene's): the force the
// vehicle applies to the wall (PlantSim::forceOnSurface_W), sampled at rate_hz from the physics steps, with a sensor
// noise and the paper's resolution.
struct ForceSensorParams {
  std::string surface;        // the scene surface (SceneSurface::name) the sensor carries; empty: no sensor
  double rate_hz = 800.0;     // [Hz] the paper's sensor rate
  double resolution_n = 0.1;  // [N] the paper's resolution: each axis is rounded to a multiple of it
  double noise_n = 0.05;      // [N] 1 sigma per axis before the rounding (assumption: half the resolution)
  void validate() const;      // throws std::invalid_argument naming the field and value
};

// Reads the `force_sensor` block: every key required, unknown keys refused, every problem at once.
ForceSensorParams forceSensorParamsFromYaml(const YAML::Node& block, const std::string& source = "");
class YamlReader;
ForceSensorParams forceSensorParamsFromYaml(YamlReader& block);  // for an enclosing loader (sceneFromYaml)

// Sample k of the sensor is due at t = k / rate_hz; it is taken at the physics step nearest to that time (for
// 800 Hz from 2 kHz physics: steps 0, 3, 5, 8, 10, ... alternately 1.5 and 1.0 ms apart, on average 1.25 ms;
// the nearest step, not an interpolation: a real sensor's sample is one instant). Noise from a SeededStream of
// its own, then the rounding to resolution_n.
class ForceSensor {
 public:
  ForceSensor(const ForceSensorParams& params, double physics_dt_s, std::uint64_t seed);

  struct Sample {
    double t_s = 0.0;                   // [s] the physics step's time
    Vector3 force_W = Vector3::Zero();  // [N] as measured
  };
  // After physics step `step` (its time step * physics_dt_s) with the true force: a sample if one is due there.
  std::optional<Sample> afterStep(long step, const Vector3& true_force_W);
  long samples() const { return next_; }

 private:
  long dueStep(long k) const;  // the physics step nearest to sample k's time

  ForceSensorParams params_;
  double dt_s_;
  SeededStream noise_;
  long next_ = 0;  // the next sample's index
};

}  // namespace omav_inspection
