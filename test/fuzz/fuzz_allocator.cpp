// SPDX-License-Identifier: BSD-3-Clause
// The allocator on arbitrary doubles: a sequence of up to 16 allocations on one Allocator (its tilt state and
// unwinds carry over), each wrench, dt and up vector mostly physical and sometimes absurd (NaN, Inf, 1e308).
// Invariants, for every command: 12 rotor speeds finite within [idle, max] of vehicle.yaml, 6 tilts finite within
// the servo travel, no tilt moving further in one call than the servo can in max_dt_s, and the achieved wrench
// finite and within what the actuators can give (6 f_max of force, 6 f_max arm of torque, with 1 % slack).
// Half of the inputs declare a rotor failed before one of the allocations (issue 16): from then on it is commanded
// exactly 0 and every group's thrust stays within what its healthy rotors give.
#include <yaml-cpp/yaml.h>

#include <memory>

#include "fuzz_input.h"
#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/vehicle_model.h"

using namespace omav_inspection;

namespace {

struct Setup {
  VehicleModel vehicle = loadVehicleModel(fuzz::configPath("vehicle.yaml"));
  Allocator::Params params =
      allocatorParamsFromYaml(YAML::LoadFile(fuzz::configPath("controller.yaml")), "config/controller.yaml");
};

const Setup& setup() {
  static const Setup s;
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Setup& s = setup();
  fuzz::Input in(data, size);
  Allocator::Params params = s.params;
  params.rate_limit = in.byte() % 8 != 0;  // mostly as flown; sometimes the static mode of the tests
  Allocator allocator(s.vehicle, params);
  const VehicleModel& v = s.vehicle;
  const double f_max = v.groupThrustMax_n();
  TiltAngles previous = allocator.tilt();
  const int fail_before = in.byte() % 32;  // >= 16: no failure
  const int failed_rotor = in.byte() % kNumRotors;
  for (int k = 0; k < 16 && !in.empty(); ++k) {
    if (k == fail_before) {
      Allocator::RotorSet failed;
      failed.set(static_cast<std::size_t>(failed_rotor));
      allocator.setFailedRotors(failed);
    }
    const bool degraded = k >= fail_before;
    const Wrench w = in.wrench(150.0, 40.0);
    const double dt_s = in.value(0.2);
    const Vector3 up = in.vector3(1.0);
    const AllocationResult r = allocator.allocate(w, dt_s, up);
    const ActuatorState& c = r.command;
    OMAV_FUZZ_CHECK(c.rotor_speed_rad_s.allFinite() && c.tilt_rad.allFinite());
    for (int i = 0; i < kNumRotors; ++i) {
      if (degraded && i == failed_rotor) {
        OMAV_FUZZ_CHECK(c.rotor_speed_rad_s[i] == 0.0);
        continue;
      }
      OMAV_FUZZ_CHECK(c.rotor_speed_rad_s[i] >= v.rotor_speed_min_rad_s - 1e-9);
      OMAV_FUZZ_CHECK(c.rotor_speed_rad_s[i] <= v.rotor_speed_max_rad_s + 1e-9);
    }
    for (int g = 0; g < kNumGroups; ++g) {
      const double w0 = c.rotor_speed_rad_s[2 * g], w1 = c.rotor_speed_rad_s[2 * g + 1];
      const double thrust = v.thrust_coefficient_n_s2 * (w0 * w0 + w1 * w1);
      OMAV_FUZZ_CHECK(thrust <= allocator.groupThrustMax_n(g) * (1.0 + 1e-9));
    }
    OMAV_FUZZ_CHECK(c.tilt_rad.minCoeff() >= v.tilt_min_rad - 1e-9 && c.tilt_rad.maxCoeff() <= v.tilt_max_rad + 1e-9);
    if (params.rate_limit) {
      const double max_step = v.tilt_rate_max_rad_s * params.max_dt_s + 1e-9;
      OMAV_FUZZ_CHECK((c.tilt_rad - previous).cwiseAbs().maxCoeff() <= max_step);
    }
    OMAV_FUZZ_CHECK(r.achieved_B.allFinite());
    OMAV_FUZZ_CHECK(r.achieved_B.head<3>().norm() <= 6.0 * f_max * 1.01);
    OMAV_FUZZ_CHECK(r.achieved_B.tail<3>().norm() <= 6.0 * f_max * (v.arm_length_m + 0.2) * 1.01);
    OMAV_FUZZ_CHECK(allocator.tilt().allFinite());
    previous = c.tilt_rad;
  }
  return 0;
}
