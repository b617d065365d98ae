// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include "omav_inspection/sim/ndt_field.h"
#include "omav_inspection/sim/scene.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::refusal;
using test::sourcePath;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

CorrosionSpot spot(const std::string& name, const Vector3& centre, double potential_mv, double resistance_kohm) {
  CorrosionSpot s;
  s.name = name;
  s.centre_W_m = centre;
  s.radius_m = 0.04;
  s.falloff_m = 0.02;
  s.potential_mv = potential_mv;
  s.resistance_kohm = resistance_kohm;
  return s;
}

// Background -100 mV / 30 kOhm, one spot at the origin: -450 mV / 8 kOhm, radius 4 cm, falloff 2 cm.
NdtField oneSpot() {
  NdtField f;
  f.present = true;
  f.spots.push_back(spot("a", Vector3::Zero(), -450.0, 8.0));
  return f;
}

// The refusal of validate() for a two-spot field spoiled by `spoil`.
std::string refusalOf(const std::function<void(NdtField&)>& spoil) {
  NdtField f = oneSpot();
  f.spots.push_back(spot("b", Vector3(0.5, 0.0, 0.0), -300.0, 5.0));
  spoil(f);
  return refusal([&] { f.validate(); });
}

YAML::Node concreteBlockYaml() { return YAML::LoadFile(sourcePath("config/scenes/concrete_block.yaml")); }

TEST(NdtField, WeightIsARaisedCosineBand) {
  const CorrosionSpot s = spot("a", Vector3::Zero(), -450.0, 8.0);  // radius 0.04, falloff 0.02
  EXPECT_EQ(s.weight(0.0), 1.0);                                    // centre
  EXPECT_EQ(s.weight(0.04), 1.0);                                   // at the radius
  EXPECT_NEAR(s.weight(0.045), 0.8535533905932737, 1e-12);          // quarter band: 0.5 (1 + cos(pi / 4))
  EXPECT_NEAR(s.weight(0.05), 0.5, 1e-12);                          // mid-band: 0.5 (1 + cos(pi / 2))
  EXPECT_NEAR(s.weight(0.055), 0.1464466094067262, 1e-12);          // 0.5 (1 + cos(3 pi / 4))
  EXPECT_EQ(s.weight(0.06), 0.0);                                   // radius + falloff
  EXPECT_EQ(s.weight(1.0), 0.0);                                    // beyond
  // 3-D distance: (0.03, 0.04, 0) is 0.05 from the centre (3-4-5), mid-band; (0, 0.03, 0.04) too
  EXPECT_NEAR(s.weightAt(Vector3(0.03, 0.04, 0.0)), 0.5, 1e-12);
  EXPECT_NEAR(s.weightAt(Vector3(0.0, 0.03, 0.04)), 0.5, 1e-12);
  CorrosionSpot step = s;  // falloff 0: a step at the radius
  step.falloff_m = 0.0;
  EXPECT_EQ(step.weight(0.04), 1.0);
  EXPECT_EQ(step.weight(0.0400001), 0.0);
}

TEST(NdtField, ValuesBlendFromTheBackground) {
  const NdtField f = oneSpot();
  EXPECT_EQ(f.potentialAt_mv(Vector3::Zero()), -450.0);
  EXPECT_EQ(f.resistanceAt_kohm(Vector3::Zero()), 8.0);
  // mid-band (w = 0.5): -100 + 0.5 (-450 + 100) = -275 mV; 30 + 0.5 (8 - 30) = 19 kOhm
  EXPECT_NEAR(f.potentialAt_mv(Vector3(0.03, 0.04, 0.0)), -275.0, 1e-9);
  EXPECT_NEAR(f.resistanceAt_kohm(Vector3(0.03, 0.04, 0.0)), 19.0, 1e-9);
  EXPECT_EQ(f.potentialAt_mv(Vector3(0.1, 0.0, 0.0)), -100.0);
  EXPECT_EQ(f.resistanceAt_kohm(Vector3(0.1, 0.0, 0.0)), 30.0);
  const NdtField empty;  // no spots: the background everywhere
  EXPECT_EQ(empty.potentialAt_mv(Vector3::Zero()), -100.0);
  EXPECT_EQ(empty.resistanceAt_kohm(Vector3::Zero()), 30.0);
}

TEST(NdtField, TheMoreNegativeSpotWinsBothReadings) {
  // a: origin, -450 mV / 8 kOhm; b: x = 0.06, -300 mV / 2 kOhm (both radius 0.04, falloff 0.02)
  NdtField f = oneSpot();
  f.spots.push_back(spot("b", Vector3(0.06, 0.0, 0.0), -300.0, 2.0));
  for (int order = 0; order < 2; ++order) {
    // x = 0.03: inside both (w = 1): a (-450) wins; the resistance is a's 8, not the minimum 2
    EXPECT_EQ(f.potentialAt_mv(Vector3(0.03, 0.0, 0.0)), -450.0) << order;
    EXPECT_EQ(f.resistanceAt_kohm(Vector3(0.03, 0.0, 0.0)), 8.0) << order;
    // x = 0.05: a mid-band (-275 mV, 19 kOhm), b inside (-300 mV, 2 kOhm): b wins
    EXPECT_NEAR(f.potentialAt_mv(Vector3(0.05, 0.0, 0.0)), -300.0, 1e-9) << order;
    EXPECT_NEAR(f.resistanceAt_kohm(Vector3(0.05, 0.0, 0.0)), 2.0, 1e-9) << order;
    std::swap(f.spots[0], f.spots[1]);  // the order of the spots does not matter
  }
}

TEST(NdtField, ConcreteBlockHasCorrosionAtPoints2And3Only) {
  const Scene s = loadScene(sourcePath("config/scenes/concrete_block.yaml"));
  const NdtField& f = s.ndt_field;
  ASSERT_TRUE(f.present);
  ASSERT_EQ(f.spots.size(), 1u);
  EXPECT_EQ(f.spots[0].name, "corrosion_spot");
  EXPECT_EQ(f.background_potential_mv, -100.0);
  EXPECT_EQ(f.background_resistance_kohm, 30.0);
  // The mission's 9 points on the face x = 1.0, z = 1.2: y = -0.20 ... +0.20 in 5 cm steps, each with +/- 1 cm
  // of position error along y and z.
  for (int point = 1; point <= 9; ++point) {
    const double y = -0.20 + 0.05 * (point - 1);
    const bool corroded = point == 2 || point == 3;
    for (double dy : {-0.01, 0.0, 0.01}) {
      for (double dz : {-0.01, 0.0, 0.01}) {
        const Vector3 p(1.0, y + dy, 1.2 + dz);
        const double mv = f.potentialAt_mv(p);
        if (corroded) {
          EXPECT_LE(mv, -350.0) << "point " << point << " dy " << dy << " dz " << dz;
        } else {
          EXPECT_GE(mv, -200.0) << "point " << point << " dy " << dy << " dz " << dz;
        }
      }
    }
  }
  // 2.5 cm from the centre, inside the radius: the full anomaly; points 1 and 4 (7.5 cm): the background
  EXPECT_EQ(f.potentialAt_mv(Vector3(1.0, -0.15, 1.2)), -450.0);
  EXPECT_EQ(f.resistanceAt_kohm(Vector3(1.0, -0.10, 1.2)), 8.0);
  EXPECT_EQ(f.potentialAt_mv(Vector3(1.0, -0.20, 1.2)), -100.0);
  EXPECT_EQ(f.resistanceAt_kohm(Vector3(1.0, -0.05, 1.2)), 30.0);
  // 1 cm of error toward the spot puts point 4 at 6.5 cm = radius + falloff: weight 0, still the background
  EXPECT_NEAR(f.potentialAt_mv(Vector3(1.0, -0.06, 1.2)), -100.0, 1e-9);
}

TEST(NdtField, AbsentBlockIsNotPresent) {
  const Scene s = loadScene(sourcePath("config/scenes/whiteboard.yaml"));
  EXPECT_FALSE(s.ndt_field.present);
  EXPECT_TRUE(s.ndt_field.spots.empty());
  YAML::Node root = concreteBlockYaml();
  root.remove("ndt_field");
  EXPECT_FALSE(sceneFromYaml(root).ndt_field.present);
}

TEST(NdtField, ValidateRefusesNamingTheFieldAndValue) {
  EXPECT_EQ(refusalOf([](NdtField&) {}), "");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[1].radius_m = -0.1; }),
            "scene: ndt_field.spots[1].radius_m = -0.1 is invalid: must be in (0, 1] m");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[0].radius_m = 1.5; }),
            "scene: ndt_field.spots[0].radius_m = 1.5 is invalid: must be in (0, 1] m");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[0].falloff_m = -0.01; }),
            "scene: ndt_field.spots[0].falloff_m = -0.01 is invalid: must be in [0, 1] m");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[0].falloff_m = 0.0; }), "");  // a step is allowed
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[1].potential_mv = -1200.0; }),
            "scene: ndt_field.spots[1].potential_mv = -1200 is invalid: must be in [-1000, 200] mV");
  EXPECT_TRUE(contains(refusalOf([](NdtField& f) { f.spots[0].potential_mv = -50.0; }),
                       "ndt_field.spots[0].potential_mv = -50 is invalid: must be below "
                       "ndt_field.background_potential_mv"));
  EXPECT_EQ(refusalOf([](NdtField& f) { f.background_potential_mv = 250.0; }),
            "scene: ndt_field.background_potential_mv = 250 is invalid: must be in [-1000, 200] mV");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.background_resistance_kohm = 0.0; }),
            "scene: ndt_field.background_resistance_kohm = 0 is invalid: must be in (0, 1e4] kOhm");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[1].resistance_kohm = 2e4; }),
            "scene: ndt_field.spots[1].resistance_kohm = 20000 is invalid: must be in (0, 1e4] kOhm");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[0].centre_W_m.y() = NAN; }),
            "scene: ndt_field.spots[0].centre_m[1] = nan is invalid: must be finite");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[1].name = "a"; }),
            "scene: ndt_field.spots[1].name 'a' must be non-empty and unique");
  EXPECT_EQ(refusalOf([](NdtField& f) { f.spots[0].name = ""; }),
            "scene: ndt_field.spots[0].name '' must be non-empty and unique");
  // every refusal at once
  EXPECT_EQ(refusalOf([](NdtField& f) {
              f.spots[0].radius_m = 0.0;
              f.spots[1].falloff_m = 2.0;
            }),
            "scene: ndt_field.spots[0].radius_m = 0 is invalid: must be in (0, 1] m; ndt_field.spots[1].falloff_m = 2 "
            "is invalid: must be in [0, 1] m");
}

TEST(NdtField, SceneValidatesItsField) {
  Scene s = loadScene(sourcePath("config/scenes/concrete_block.yaml"));
  s.ndt_field.spots[0].radius_m = -0.1;
  EXPECT_EQ(refusal([&] { s.validate(); }),
            "scene: ndt_field.spots[0].radius_m = -0.1 is invalid: must be in (0, 1] m");
  s.ndt_field.present = false;  // not present: not checked
  EXPECT_EQ(refusal([&] { s.validate(); }), "");
  YAML::Node root = concreteBlockYaml();
  root["ndt_field"]["spots"][0]["radius_m"] = -0.1;
  EXPECT_EQ(refusal([&] { sceneFromYaml(root, "cb.yaml"); }),
            "scene (cb.yaml): ndt_field.spots[0].radius_m = -0.1 is invalid: must be in (0, 1] m");
}

TEST(NdtField, LoaderReportsEveryProblemAtOnce) {
  YAML::Node root = concreteBlockYaml();
  root["ndt_field"]["colour"] = "rust";               // unknown key in the block
  root["ndt_field"]["spots"][0]["radius"] = 0.04;     // unknown key in a spot (a typo of radius_m)
  root["ndt_field"]["spots"][0].remove("falloff_m");  // missing
  root["ndt_field"]["spots"][0]["centre_m"] = YAML::Load("[1.0, 0.0]");
  root["ndt_field"].remove("background_resistance_kohm");
  root["ground"].remove("friction");  // the rest of the scene in the same report
  EXPECT_EQ(refusal([&] { sceneFromYaml(root, "cb.yaml"); }),
            "scene (cb.yaml): missing or malformed keys: ground.friction (missing or not a number); ndt_field.colour "
            "(unknown key (not read by the loader)); ndt_field.background_resistance_kohm (missing or not a number); "
            "ndt_field.spots[0].radius (unknown key (not read by the loader)); ndt_field.spots[0].centre_m (needs a "
            "list of 3 numbers); ndt_field.spots[0].falloff_m (missing or not a number);");
  root = concreteBlockYaml();
  root["ndt_field"].remove("spots");  // required; [] would be a field without corrosion
  EXPECT_TRUE(contains(refusal([&] { sceneFromYaml(root); }), "ndt_field.spots (missing"));
  root["ndt_field"]["spots"] = YAML::Load("[]");
  EXPECT_TRUE(sceneFromYaml(root).ndt_field.spots.empty());
  root["ndt_field"] = "corroded";
  EXPECT_TRUE(contains(refusal([&] { sceneFromYaml(root); }), "ndt_field (must be a map)"));
}

TEST(NdtField, StandaloneLoaderReadsTheBlock) {
  const YAML::Node block = YAML::Load(
      "{background_potential_mv: -120, background_resistance_kohm: 40, spots: [{name: x, centre_m: [1, 2, 3], "
      "radius_m: 0.05, falloff_m: 0.01, potential_mv: -500, resistance_kohm: 6}]}");
  const NdtField f = ndtFieldFromYaml(block, "f.yaml");
  EXPECT_TRUE(f.present);
  EXPECT_EQ(f.background_potential_mv, -120.0);
  EXPECT_EQ(f.background_resistance_kohm, 40.0);
  ASSERT_EQ(f.spots.size(), 1u);
  EXPECT_EQ(f.spots[0].name, "x");
  EXPECT_EQ(f.spots[0].centre_W_m, Vector3(1.0, 2.0, 3.0));
  EXPECT_EQ(f.spots[0].radius_m, 0.05);
  EXPECT_EQ(f.spots[0].falloff_m, 0.01);
  EXPECT_EQ(f.spots[0].potential_mv, -500.0);
  EXPECT_EQ(f.spots[0].resistance_kohm, 6.0);
  YAML::Node bad = YAML::Clone(block);
  bad["spots"][0]["potential_mv"] = 300;
  EXPECT_EQ(refusal([&] { ndtFieldFromYaml(bad, "f.yaml"); }),
            "scene (f.yaml): ndt_field.spots[0].potential_mv = 300 is invalid: must be in [-1000, 200] mV");
  bad = YAML::Clone(block);
  bad["spots"][0]["size"] = 1;
  EXPECT_EQ(refusal([&] { ndtFieldFromYaml(bad, "f.yaml"); }),
            "scene (f.yaml): missing or malformed keys: ndt_field.spots[0].size (unknown key (not read by the "
            "loader));");
}

}  // namespace
}  // namespace omav_inspection
