// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "omav_inspection/common/vehicle_model.h"
#include "omav_inspection/control/impedance_presets.h"
#include "test_helpers.h"

using omav_inspection::ImpedancePreset;
using omav_inspection::ImpedancePresetMap;
using omav_inspection::impedancePresetsFromYaml;
using omav_inspection::loadImpedancePresets;
using omav_inspection::selectPreset;
using omav_inspection::Vector6;
using omav_inspection::test::near;
using omav_inspection::test::refusal;
using omav_inspection::test::sourcePath;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Vector6 six(double a, double b, double c, double d, double e, double f) {
  Vector6 v;
  v << a, b, c, d, e, f;
  return v;
}

struct Row {
  const char* name;
  double pitch_deg;
  Vector6 multipliers;
  ImpedancePreset::Frame frame;
};

}  // namespace

// Table III, row by row, typed in from the paper.
TEST(ImpedancePresets, AllTenRowsOfTableThree) {
  using F = ImpedancePreset::Frame;
  const Row rows[] = {
      {"rope_pull_1", 90, six(0.25, 0.25, 1.0, 1.0, 1.0, 1.0), F::kBody},
      {"rope_pull_2", 90, six(0.1, 0.1, 1.0, 1.0, 1.0, 1.0), F::kBody},
      {"rope_pull_3", 90, six(5.0, 5.0, 1.0, 1.0, 1.0, 1.0), F::kBody},
      {"rope_pull_4", 90, six(5.0, 5.0, 5.0, 5.0, 5.0, 0.25), F::kBody},
      {"rope_pull_5", 90, six(5.0, 5.0, 5.0, 5.0, 5.0, 5.0), F::kBody},
      {"push_and_slide", 90, six(5.0, 5.0, 0.25, 5.0, 5.0, 5.0), F::kTool},
      {"tof_servoing", 30, six(5.0, 5.0, 0.5, 5.0, 5.0, 5.0), F::kTool},
      {"contact_ndt", 90, six(5.0, 5.0, 0.25, 5.0, 5.0, 5.0), F::kTool},
      {"force_eval_1", 90, six(5.0, 5.0, 0.25, 5.0, 5.0, 5.0), F::kTool},
      {"force_eval_2", 90, six(5.0, 5.0, 2.0, 5.0, 5.0, 5.0), F::kTool},
  };
  const ImpedancePresetMap presets = loadImpedancePresets(sourcePath("config/impedance_presets.yaml"));
  EXPECT_EQ(presets.size(), 10u);
  for (const Row& row : rows) {
    ASSERT_EQ(presets.count(row.name), 1u) << row.name;
    const ImpedancePreset& p = presets.at(row.name);
    EXPECT_EQ(p.name, row.name);
    EXPECT_NEAR(p.arm_pitch_rad, row.pitch_deg * kDeg, 1e-12) << row.name;
    EXPECT_TRUE(near(p.multipliers, row.multipliers, 0.0)) << row.name;
    EXPECT_EQ(p.frame, row.frame) << row.name;
    const ImpedancePreset selected = selectPreset(presets, row.name, row.pitch_deg * kDeg);
    EXPECT_EQ(selected.multipliers, p.multipliers);
  }
}

TEST(ImpedancePresets, ArmPitchMismatchIsRefusedNamingBoth) {
  const ImpedancePresetMap presets = loadImpedancePresets(sourcePath("config/impedance_presets.yaml"));
  const std::string what = refusal([&] { selectPreset(presets, "tof_servoing", 90.0 * kDeg); });
  EXPECT_NE(what.find("tof_servoing"), std::string::npos) << what;
  EXPECT_NE(what.find("arm_pitch_deg = 30"), std::string::npos) << what;
  EXPECT_NE(what.find("at 90 deg"), std::string::npos) << what;
  EXPECT_NE(refusal([&] { selectPreset(presets, "contact_ndt", 30.0 * kDeg); }), "");
  // Within 0.5 deg is the same arm; 0.6 deg is not.
  EXPECT_EQ(refusal([&] { selectPreset(presets, "contact_ndt", 90.4 * kDeg); }), "");
  EXPECT_NE(refusal([&] { selectPreset(presets, "contact_ndt", 89.4 * kDeg); }), "");
}

TEST(ImpedancePresets, UnknownNameIsRefusedListingTheKnownOnes) {
  const ImpedancePresetMap presets = loadImpedancePresets(sourcePath("config/impedance_presets.yaml"));
  const std::string what = refusal([&] { selectPreset(presets, "rope_pull_6", 90.0 * kDeg); });
  EXPECT_NE(what.find("rope_pull_6"), std::string::npos) << what;
  for (const auto& kv : presets) EXPECT_NE(what.find(kv.first), std::string::npos) << kv.first << " in " << what;
}

TEST(ImpedancePresets, NonPositiveMultiplierIsRefusedNamingTheField) {
  const char* yaml = R"(
presets:
  bad:
    arm_pitch_deg: 90.0
    frame: tool
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 0.0, I_xx: 5.0, I_yy: 5.0, I_zz: 5.0}
)";
  const std::string what = refusal([&] { impedancePresetsFromYaml(YAML::Load(yaml)); });
  EXPECT_NE(what.find("'bad'"), std::string::npos) << what;
  EXPECT_NE(what.find("multipliers.m_z = 0"), std::string::npos) << what;
  ImpedancePreset p;
  p.multipliers[5] = -1.0;
  EXPECT_NE(refusal([&] { p.validate(); }).find("multipliers.I_zz = -1"), std::string::npos);
}

TEST(ImpedancePresets, MalformedFileReportsEveryProblemAtOnce) {
  const char* yaml = R"(
presets:
  one:
    frame: sideways
    multipliers: {m_x: 5.0, m_y: 5.0, m_z: 0.25, I_xx: 5.0, I_yy: 5.0}
  two:
    arm_pitch_deg: ninety
    frame: body
    multipliers: {m_x: 1, m_y: 1, m_z: 1, I_xx: 1, I_yy: 1, I_zz: 1}
)";
  const std::string what = refusal([&] { impedancePresetsFromYaml(YAML::Load(yaml)); });
  EXPECT_NE(what.find("one.arm_pitch_deg"), std::string::npos) << what;
  EXPECT_NE(what.find("one.frame"), std::string::npos) << what;
  EXPECT_NE(what.find("one.multipliers.I_zz"), std::string::npos) << what;
  EXPECT_NE(what.find("two.arm_pitch_deg"), std::string::npos) << what;
  EXPECT_NE(refusal([] { loadImpedancePresets("/nonexistent/presets.yaml"); }).find("cannot read"), std::string::npos);
  EXPECT_NE(refusal([] { impedancePresetsFromYaml(YAML::Load("{}")); }), "");
  // a preset keyed by a list (the kind of key make fuzz found in the estimator's configurations)
  EXPECT_NE(refusal([] {
              impedancePresetsFromYaml(YAML::Load("{presets: {? [a, b] : {}}}"));
            }).find("presets has a key that is not a name"),
            std::string::npos);
}

// The law's push per metre along z_t, by hand (lawPushPerMetreAlongZt's comment: F / d = 1 / (z^T K^-1 M^-1 z)).
TEST(ImpedancePresets, LawPushPerMetreAlongTheToolAxisByHand) {
  using omav_inspection::lawPushPerMetreAlongZt;
  const auto presets =
      omav_inspection::loadImpedancePresets(std::string(OMAV_SOURCE_DIR) + "/config/impedance_presets.yaml");
  const omav_inspection::Vector3 k = omav_inspection::Vector3::Constant(72.0);
  const auto R = [](double pitch_deg) {  // z_t declined from -z_b toward +x_b by phi_t: (sin, 0, -cos)
    omav_inspection::VehicleModel v;
    v.tool_pitch_rad = pitch_deg * M_PI / 180.0;
    return v.R_BT();
  };
  // contact_ndt (tool, m_z 0.25) at 90 deg: 0.25 x 72
  EXPECT_NEAR(lawPushPerMetreAlongZt(presets.at("contact_ndt"), k, R(90.0)), 18.0, 1e-9);
  // tof_servoing (tool, m_z 0.5) at 30 deg: 0.5 x 72
  EXPECT_NEAR(lawPushPerMetreAlongZt(presets.at("tof_servoing"), k, R(30.0)), 36.0, 1e-9);
  // rope_pull_1 (body, m_x = m_y = 0.25, m_z 1) at 90 deg: z_t = x_b, 0.25 x 72
  EXPECT_NEAR(lawPushPerMetreAlongZt(presets.at("rope_pull_1"), k, R(90.0)), 18.0, 1e-9);
  // at 30 deg z_t = (0.5, 0, -0.866): z^T M^-1 z = 4 x 0.25 + 1 x 0.75 = 1.75, so 72 / 1.75
  EXPECT_NEAR(lawPushPerMetreAlongZt(presets.at("rope_pull_1"), k, R(30.0)), 72.0 / 1.75, 1e-9);
  // an anisotropic K~ (70, 72, 80) N/m at 90 deg: z_t = x_b sees 70: 0.25 x 70
  EXPECT_NEAR(lawPushPerMetreAlongZt(presets.at("contact_ndt"), omav_inspection::Vector3(70.0, 72.0, 80.0), R(90.0)),
              17.5, 1e-9);
}
