// SPDX-License-Identifier: BSD-3-Clause
// The momentum observer on arbitrary sample sequences: up to 256 samples with mostly increasing stamps (sometimes
// repeated, backwards, a gap, NaN), attitudes, twists and applied wrenches mostly physical and sometimes absurd;
// K_I either the paper's or a fuzzed one within the validated range (K_I max_dt_s < 1), sometimes a reset.
// Invariants: update() refuses (false, estimate untouched) every non-finite input and every twist or applied
// wrench outside the envelope; after any sample the estimate is finite and within the envelope (a diverging
// observer restarts); the first sample after a reset or restart gives zero.
#include <yaml-cpp/yaml.h>

#include "fuzz_input.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/estimation/wrench_estimator.h"

using namespace omav_inspection;

namespace {

struct Setup {
  VehicleModel vehicle = loadVehicleModel(fuzz::configPath("vehicle.yaml"));
  YAML::Node yaml = YAML::LoadFile(fuzz::configPath("controller.yaml"));
  WrenchEstimator::Params params = wrenchEstimatorParamsFromYaml(yaml, "controller.yaml");
  Envelope envelope = envelopeFromYaml(yaml, "controller.yaml");
};

const Setup& setup() {
  static const Setup s;
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Setup& s = setup();
  fuzz::Input in(data, size);
  WrenchEstimator::Params params = s.params;
  if (in.byte() % 4 == 0)
    for (int i = 0; i < 6; ++i) params.gain_per_s[i] = 0.01 + 9.89 * (in.byte() / 255.0);  // [0.01, 9.9] 1/s
  WrenchEstimator estimator(s.vehicle, params);
  estimator.setEnvelope(s.envelope);
  const Envelope& e = s.envelope;
  double t_s = in.value(1e4);
  for (int k = 0; k < 256 && !in.empty(); ++k) {
    const std::uint8_t op = in.byte();
    if (op % 32 == 0) {
      estimator.reset();
      OMAV_FUZZ_CHECK(!estimator.initialized());
      OMAV_FUZZ_CHECK(estimator.estimate_B() == Wrench::Zero());
    }
    switch (op % 8) {  // the next stamp
      case 0:
        t_s = in.value(1e6);
        break;  // anything
      case 1:
        break;  // repeated
      case 2:
        t_s -= 0.004 * (1 + in.byte());
        break;  // backwards
      case 3:
        t_s += 0.1 * (1 + in.byte());
        break;  // a gap
      default:
        t_s += 0.004;
        break;  // the chain's 250 Hz
    }
    const Quaternion q = in.quaternion();
    Twist v;
    v << in.vector3(e.speed_m_s * 1.2), in.vector3(e.rate_rad_s * 1.2);
    const Wrench applied = in.wrench(e.force_n * 0.3, e.torque_nm * 0.3);
    const Wrench before = estimator.estimate_B();
    const bool was_initialized = estimator.initialized();
    const std::size_t restarts = estimator.restartCount();
    const bool ok = estimator.update(t_s, q, v, applied);
    const bool physical = std::isfinite(t_s) && q.coeffs().allFinite() && q.norm() > 0.0 &&
                          e.twist(v.head<3>(), v.tail<3>()) && e.wrench(applied);
    if (!physical) OMAV_FUZZ_CHECK(!ok);
    if (!ok) OMAV_FUZZ_CHECK(estimator.estimate_B() == before);
    const Wrench& w = estimator.estimate_B();
    OMAV_FUZZ_CHECK(w.allFinite());
    OMAV_FUZZ_CHECK(e.wrench(w));
    if (ok && (!was_initialized || estimator.restartCount() > restarts)) OMAV_FUZZ_CHECK(w == Wrench::Zero());
  }
  return 0;
}
