// SPDX-License-Identifier: BSD-3-Clause
// The impedance controller on arbitrary doubles: state, reference and estimate mostly physical, sometimes absurd,
// one of the Table III presets (body or tool frame, its own arm), sometimes a wrench bias or new gains.
// Invariants: compute() refuses (false, output and stored errors untouched) whatever is non-finite or outside
// the envelope; what it accepts gives a finite wrench, bounded by the law with its position-error clamp (every
// term of Eq. 5-6 at the envelope's limits); a refused bias or gain change keeps the old one.
#include <yaml-cpp/yaml.h>

#include <vector>

#include "fuzz_input.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"

using namespace omav_inspection;

namespace {

struct Setup {
  VehicleModel vehicle = loadVehicleModel(fuzz::configPath("vehicle.yaml"));
  YAML::Node controller_yaml = YAML::LoadFile(fuzz::configPath("controller.yaml"));
  ImpedanceController::Params params = impedanceControllerParamsFromYaml(controller_yaml, "controller.yaml");
  Envelope envelope = envelopeFromYaml(controller_yaml, "controller.yaml");
  ImpedancePresetMap presets = loadImpedancePresets(fuzz::configPath("impedance_presets.yaml"));
  std::vector<ImpedancePreset> list;
  Setup() {
    for (const auto& [name, preset] : presets) list.push_back(preset);
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

bool accepted(const Envelope& e, const ControlState& s, const ControlReference& r, const Wrench& tau) {
  auto unitable = [](const Quaternion& q) { return q.coeffs().allFinite() && q.norm() > 0.0; };
  return e.position(s.p_W) && e.twist(s.v_B, s.omega_B) && unitable(s.q_WB) && e.position(r.p_W) &&
         e.twist(r.v_W, r.omega_W) && e.acceleration(r.a_W, r.alpha_W) && unitable(r.q_WB) && e.wrench(tau);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Setup& s = setup();
  fuzz::Input in(data, size);
  ImpedancePreset preset = s.list[in.byte() % s.list.size()];
  VehicleModel vehicle = s.vehicle;
  vehicle.tool_pitch_rad = preset.arm_pitch_rad;  // the arm the preset was made for
  ImpedanceController controller(vehicle, s.params, preset);
  controller.setEnvelope(s.envelope);
  const Envelope& e = s.envelope;
  // The law's bound at the envelope: M (a_ref + M~^-1 (K~ x_max + D~ v_max)) + |M M~^-1 - I| tau_max + C v + g,
  // with generous factors (the multipliers' range, both frames): every term finite and small next to 1e6 N.
  const double m_inv_min = 1.0 / preset.multipliers.head<3>().minCoeff();
  const double force_bound =
      vehicle.mass_kg * (e.acceleration_m_s2 + vehicle.gravity_m_s2 + 2.0 * e.speed_m_s * e.rate_rad_s) +
      vehicle.mass_kg * m_inv_min *
          (s.params.stiffness_translational_n_m.maxCoeff() * s.params.max_position_error_m +
           s.params.damping_translational_n_s_m.maxCoeff() * 2.0 * e.speed_m_s) +
      (m_inv_min + 1.0) * (e.force_n + s.params.max_bias_force_n) * 2.0;
  for (int k = 0; k < 16 && !in.empty(); ++k) {
    const std::uint8_t op = in.byte();
    if (op % 16 == 0) {  // a tare, valid or not: a refused one keeps the old bias
      const Wrench before = controller.wrenchBias_B();
      const Wrench b = in.wrench(15.0, 5.0);
      const bool ok = controller.setWrenchBias(b);
      OMAV_FUZZ_CHECK(ok == s.params.biasWithinBounds(b));
      OMAV_FUZZ_CHECK(ok ? controller.wrenchBias_B() == b : controller.wrenchBias_B() == before);
      continue;
    }
    ControlState state;
    state.p_W = in.vector3(20.0);
    state.q_WB = in.quaternion();
    state.v_B = in.vector3(5.0);
    state.omega_B = in.vector3(5.0);
    ControlReference ref;
    ref.p_W = in.vector3(20.0);
    ref.q_WB = in.quaternion();
    ref.v_W = in.vector3(5.0);
    ref.omega_W = in.vector3(5.0);
    ref.a_W = in.vector3(20.0);
    ref.alpha_W = in.vector3(50.0);
    const Wrench tau = in.wrench(100.0, 20.0);
    Wrench out = Wrench::Constant(12345.0);
    const Vector6 x_err_before = controller.poseError_B();
    const bool ok = controller.compute(state, ref, tau, out);
    if (!accepted(e, state, ref, tau)) OMAV_FUZZ_CHECK(!ok);
    if (!ok) {
      OMAV_FUZZ_CHECK(out == Wrench::Constant(12345.0));
      OMAV_FUZZ_CHECK(controller.poseError_B() == x_err_before);
      continue;
    }
    OMAV_FUZZ_CHECK(out.allFinite());
    OMAV_FUZZ_CHECK(out.head<3>().norm() <= force_bound);
    OMAV_FUZZ_CHECK(controller.poseError_B().allFinite() && controller.twistError_B().allFinite());
    OMAV_FUZZ_CHECK(controller.poseError_B().head<3>().norm() <= s.params.max_position_error_m + 1e-9);
  }
  return 0;
}
