// SPDX-License-Identifier: BSD-3-Clause
// The surface estimator on arbitrary organised clouds. The camera is perception.yaml's, its resolution cut to
// 32 x 24 px (the same field of view and tool geometry) so that a cloud fits a fuzzer input: 12 bytes of float
// x, y, z per pixel, row by row; a short input leaves the rest NaN (no return); the first byte sometimes makes
// the cloud the wrong size or unorganised. The seeds are planes at several distances and tilts, with holes.
// Invariants: never a crash; a valid fit is finite, its normal unit and toward the camera (n_t . z_t < 0), its
// distance within the estimator's range, with at least min_points points whose selection is finite and no larger
// than the cloud; an invalid one says why (not kOk); a malformed cloud is kInvalidInput.
#include <yaml-cpp/yaml.h>

#include "fuzz_input.h"
#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/perception/surface_estimator.h"
#include "omav_inspection/perception/surface_estimator_config.h"

using namespace omav_inspection;

namespace {

constexpr int kWidth = 32, kHeight = 24;

SurfaceEstimatorConfig config() {
  const VehicleModel vehicle = loadVehicleModel(fuzz::configPath("vehicle.yaml"));
  SurfaceEstimatorConfig c =
      surfaceEstimatorConfigFromYaml(YAML::LoadFile(fuzz::configPath("perception.yaml")), vehicle, "perception.yaml");
  c.camera.width_px = kWidth;
  c.camera.height_px = kHeight;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const SurfaceEstimatorConfig c = config();
  static SurfaceEstimator estimator(c.estimator, c.camera);
  fuzz::Input in(data, size);
  const std::uint8_t shape = in.byte();
  int width = kWidth, height = kHeight;
  if (shape % 16 == 1) width = 1 + in.byte() % 40;  // the wrong size
  if (shape % 16 == 2) height = 1;                  // unorganised
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.width = static_cast<std::uint32_t>(width);
  cloud.height = static_cast<std::uint32_t>(height);
  cloud.is_dense = false;
  cloud.points.resize(static_cast<std::size_t>(width) * height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (auto& p : cloud.points) {
    if (in.left() >= 12) {
      p.x = in.rawFloat(), p.y = in.rawFloat(), p.z = in.rawFloat();
    } else {
      p.x = p.y = p.z = nan;
    }
  }
  const SurfaceFit fit = estimator.estimate(cloud);
  const bool malformed = width != kWidth || height != kHeight;
  if (malformed) OMAV_FUZZ_CHECK(!fit.valid && fit.reason == SurfaceFit::Reason::kInvalidInput);
  if (!fit.valid) {
    OMAV_FUZZ_CHECK(fit.reason != SurfaceFit::Reason::kOk);
    return 0;
  }
  OMAV_FUZZ_CHECK(fit.reason == SurfaceFit::Reason::kOk);
  OMAV_FUZZ_CHECK(fit.contact_point_T.allFinite() && fit.mean_point_T.allFinite() && fit.normal_T.allFinite());
  OMAV_FUZZ_CHECK(std::abs(fit.normal_T.norm() - 1.0) < 1e-6);
  OMAV_FUZZ_CHECK(fit.normal_T.z() < 0.0);
  OMAV_FUZZ_CHECK(std::isfinite(fit.distance_m) && fit.distance_m <= c.estimator.max_range_m + 1e-9);
  OMAV_FUZZ_CHECK(fit.points >= c.estimator.min_points && fit.points <= width * height);
  OMAV_FUZZ_CHECK(std::isfinite(fit.residual_rms_m) && fit.residual_rms_m >= 0.0);
  OMAV_FUZZ_CHECK(estimator.selected().size() <= cloud.size());
  for (const auto& p : estimator.selected())
    OMAV_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  return 0;
}
