// SPDX-License-Identifier: BSD-3-Clause
// Every YAML loader of the stack on arbitrary documents (the seeds: the files of config/, config/scenes/ and
// config/experiments/). A document yaml-cpp cannot parse is yaml-cpp's refusal and ends the input. Each document
// goes to one loader, chosen by a hash of its text (all 18 on every input cost 18 exceptions: 440 inputs/s under
// ASan), so every loader sees a mutation of every seed over a run. Invariants:
// each loader either returns a value that passes its own validate() or throws std::invalid_argument with a
// message; any other exception (a YAML::BadConversion that escaped, std::out_of_range, ...) or a crash is a
// finding.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <stdexcept>
#include <string>

#include "fuzz_input.h"
#include "omav_inspection/allocation/allocator.h"
#include "omav_inspection/common/envelope.h"
#include "omav_inspection/common/failsafe.h"
#include "omav_inspection/common/input_watchdog.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/control/impedance_controller.h"
#include "omav_inspection/control/impedance_presets.h"
#include "omav_inspection/control/setpoint_shaper.h"
#include "omav_inspection/estimation/wrench_estimator.h"
#include "omav_inspection/experiments/experiment.h"
#include "omav_inspection/perception/surface_estimator_config.h"
#include "omav_inspection/planning/mission.h"
#include "omav_inspection/sim/plant_params.h"
#include "omav_inspection/sim/scene.h"

using namespace omav_inspection;

namespace {

const VehicleModel& vehicle() {
  static const VehicleModel v = loadVehicleModel(fuzz::configPath("vehicle.yaml"));
  return v;
}

// Runs one loader: a value or std::invalid_argument with a message, nothing else.
template <typename F>
void refusesOrLoads(F&& load) {
  try {
    load();
  } catch (const std::invalid_argument& e) {
    OMAV_FUZZ_CHECK(e.what() != nullptr && e.what()[0] != '\0');
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;  // not YAML: yaml-cpp refuses it before any loader sees it
  }
  const std::string src = "fuzz.yaml";
  switch (std::hash<std::string>()(text) % 18) {
    case 0:
      refusesOrLoads([&] { vehicleModelFromYaml(root, src).validate(); });
      break;
    case 1:
      refusesOrLoads([&] { allocatorParamsFromYaml(root, src).validate(); });
      break;
    case 2:
      refusesOrLoads([&] { impedanceControllerParamsFromYaml(root, src).validate(); });
      break;
    case 3:
      refusesOrLoads([&] {
        for (const auto& [name, preset] : impedancePresetsFromYaml(root, src)) preset.validate();
      });
      break;
    case 4:
      refusesOrLoads([&] { wrenchEstimatorParamsFromYaml(root, src).validate(); });
      break;
    case 5:
      refusesOrLoads([&] { wrenchEstimatorParamsFromYaml(root, src, "fast").validate(); });
      break;
    case 6:
      refusesOrLoads([&] { envelopeFromYaml(root, src).validate(); });
      break;
    case 7:
      refusesOrLoads([&] { failsafeParamsFromYaml(root, src).validate(); });
      break;
    case 8:
      refusesOrLoads([&] { inputWatchdogParamsFromYaml(root, InputKind::kSample, src).validate(); });
      break;
    case 9:
      refusesOrLoads([&] { inputWatchdogParamsFromYaml(root, InputKind::kCommand, src).validate(); });
      break;
    case 10:
      refusesOrLoads([&] { setpointShaperParamsFromYaml(root, src); });
      break;
    case 11:
      refusesOrLoads([&] { surfacePlannerParamsFromYaml(root, src).validate(); });
      break;
    case 12:
      refusesOrLoads([&] { contactDetectorParamsFromYaml(root, src).validate(); });
      break;
    case 13:
      refusesOrLoads([&] { surfaceEstimatorConfigFromYaml(root, vehicle(), src); });
      break;
    case 14:
      refusesOrLoads([&] { plantParamsFromYaml(root, src).validateFor(vehicle()); });
      break;
    case 15:
      refusesOrLoads([&] { sceneFromYaml(root, src).validate(); });
      break;
    case 16:
      refusesOrLoads([&] { experimentFromYaml(root, src, vehicle().tool_length_m); });
      break;
    case 17:
      if (root.IsMap() && root["mission"]) refusesOrLoads([&] { missionFromYaml(root["mission"], src); });
      break;
  }
  return 0;
}
