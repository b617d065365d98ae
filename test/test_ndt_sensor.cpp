// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omav_inspection/sim/ndt_sensor.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::refusal;
using test::sourcePath;

constexpr double kDt_s = 0.004;  // [s] 250 Hz samples

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Background -100 mV / 30 kOhm, one spot at the origin: -450 mV / 8 kOhm within 4 cm.
NdtField field() {
  NdtField f;
  f.present = true;
  CorrosionSpot s;
  s.name = "spot";
  f.spots.push_back(s);
  return f;
}

NdtSensorParams noiseless() {
  NdtSensorParams p;  // min 0.8 N, dwell 0.5 s, period 0.5 s, reference 1.5 N
  p.noise_potential_mv = 0.0;
  p.noise_resistance_kohm = 0.0;
  return p;
}

// Samples k = first .. last (t = k * 4 ms) at the origin with force(k); the sample indices that gave a reading.
std::vector<int> readingSamples(NdtSensor& sensor, int first, int last, const std::function<double(int)>& force) {
  std::vector<int> out;
  for (int k = first; k <= last; ++k) {
    if (sensor.update(k * kDt_s, Vector3::Zero(), force(k))) out.push_back(k);
  }
  return out;
}

struct Stats {
  double mean_mv = 0.0, std_mv = 0.0, mean_kohm = 0.0, std_kohm = 0.0;
};

// `n` readings pressed at the origin with `force_n`, dwell and period 0.05 s.
Stats stats(double force_n, int n, std::uint64_t seed) {
  NdtSensorParams p;  // the default noise: 4 mV, 0.5 kOhm at 1.5 N and above
  p.min_force_n = 0.5;
  p.dwell_s = 0.05;
  p.period_s = 0.05;
  NdtSensor sensor(p, field(), seed);
  std::vector<double> mv, kohm;
  for (int k = 0; static_cast<int>(mv.size()) < n; ++k) {
    if (const auto r = sensor.update(k * kDt_s, Vector3::Zero(), force_n)) {
      mv.push_back(r->potential_mv);
      kohm.push_back(r->resistance_kohm);
    }
  }
  Stats s;
  for (std::size_t i = 0; i < mv.size(); ++i) {
    s.mean_mv += mv[i] / n;
    s.mean_kohm += kohm[i] / n;
  }
  for (std::size_t i = 0; i < mv.size(); ++i) {
    s.std_mv += (mv[i] - s.mean_mv) * (mv[i] - s.mean_mv) / (n - 1);
    s.std_kohm += (kohm[i] - s.mean_kohm) * (kohm[i] - s.mean_kohm) / (n - 1);
  }
  s.std_mv = std::sqrt(s.std_mv);
  s.std_kohm = std::sqrt(s.std_kohm);
  return s;
}

TEST(NdtSensor, FirstReadingAfterTheDwellThenEveryPeriod) {
  NdtSensor sensor(noiseless(), field(), 1);
  // pressed with 1.5 N from t = 0: readings at 0.5, 1.0, 1.5, 2.0 s = samples 125, 250, 375, 500
  EXPECT_EQ(readingSamples(sensor, 0, 520, [](int) { return 1.5; }), (std::vector<int>{125, 250, 375, 500}));
  EXPECT_EQ(sensor.readings(), 4ul);
  // a contact starting at 0.2 s (sample 50) reads first at 0.7 s (sample 175)
  sensor.reset();
  EXPECT_EQ(sensor.readings(), 0ul);
  EXPECT_EQ(readingSamples(sensor, 0, 310, [](int k) { return k < 50 ? 0.0 : 1.5; }), (std::vector<int>{175, 300}));
}

TEST(NdtSensor, AReadingCarriesTheTrueValuesAndGroundTruth) {
  NdtSensor sensor(noiseless(), field(), 1);
  std::optional<NdtReading> r;
  for (int k = 0; k <= 125; ++k) r = sensor.update(k * kDt_s, Vector3(0.01, 0.0, 0.0), 2.0);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->t_s, 0.5, 1e-12);
  EXPECT_EQ(r->potential_mv, -450.0);  // 1 cm from the centre: inside the radius, no noise
  EXPECT_EQ(r->resistance_kohm, 8.0);
  EXPECT_EQ(r->force_n, 2.0);
  EXPECT_EQ(r->point_W, Vector3(0.01, 0.0, 0.0));
  // 10 cm away: the background
  for (int k = 126; k <= 250; ++k) r = sensor.update(k * kDt_s, Vector3(0.1, 0.0, 0.0), 2.0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->potential_mv, -100.0);
  EXPECT_EQ(r->resistance_kohm, 30.0);
}

TEST(NdtSensor, BrokenContactResetsTheDwell) {
  NdtSensor sensor(noiseless(), field(), 1);
  // pressed 0 .. 0.4 s, one sample off at 0.404 s (sample 101), pressed again from 0.408 s (102): 102 + 125 = 227
  EXPECT_EQ(readingSamples(sensor, 0, 360, [](int k) { return k == 101 ? 0.0 : 1.5; }), (std::vector<int>{227, 352}));
  // a sample below the minimum force, or NaN, breaks it as well
  sensor.reset();
  EXPECT_EQ(readingSamples(sensor, 0, 240, [](int k) { return k == 101 ? 0.79 : 1.5; }), (std::vector<int>{227}));
  sensor.reset();
  EXPECT_EQ(readingSamples(sensor, 0, 240, [](int k) { return k == 101 ? NAN : 1.5; }), (std::vector<int>{227}));
  // a broken contact during the periodic readings: readings at 125, broken at 200, again from 201: 326
  sensor.reset();
  EXPECT_EQ(readingSamples(sensor, 0, 330, [](int k) { return k == 200 ? -1.0 : 1.5; }), (std::vector<int>{125, 326}));
  // a sample not after the previous one breaks it too (0.4 s twice), the next sample starts a new dwell: 101 + 125
  sensor.reset();
  for (int k = 0; k <= 100; ++k) sensor.update(k * kDt_s, Vector3::Zero(), 1.5);
  EXPECT_FALSE(sensor.update(100 * kDt_s, Vector3::Zero(), 1.5));
  EXPECT_EQ(readingSamples(sensor, 101, 230, [](int) { return 1.5; }), (std::vector<int>{226}));
}

TEST(NdtSensor, BelowTheMinimumForceNothingIsRead) {
  NdtSensor sensor(noiseless(), field(), 1);
  EXPECT_TRUE(readingSamples(sensor, 0, 1250, [](int) { return 0.79; }).empty());  // 5 s just below 0.8 N
  EXPECT_EQ(sensor.readings(), 0ul);
  EXPECT_TRUE(readingSamples(sensor, 1251, 2500, [](int) { return 0.0; }).empty());
  // exactly the minimum reads: contact from sample 2501, first reading 125 samples later
  EXPECT_EQ(readingSamples(sensor, 2501, 2630, [](int) { return 0.8; }), (std::vector<int>{2626}));
  // a non-finite point is no contact
  sensor.reset();
  for (int k = 0; k <= 250; ++k) EXPECT_FALSE(sensor.update(k * kDt_s, Vector3(NAN, 0.0, 0.0), 1.5));
}

TEST(NdtSensor, NoiseGrowsBelowTheReferenceForce) {
  // 2000 readings, 1 sigma 4 mV / 0.5 kOhm at 1.5 N and above; the standard error of a std from 2000 samples is
  // std / sqrt(2 * 2000) = 1.6 %, so 10 % is 6 standard errors.
  const Stats at_reference = stats(1.5, 2000, 7);
  EXPECT_NEAR(at_reference.std_mv, 4.0, 0.4);
  EXPECT_NEAR(at_reference.std_kohm, 0.5, 0.05);
  EXPECT_NEAR(at_reference.mean_mv, -450.0, 0.3);  // 3 standard errors: 3 * 4 / sqrt(2000) = 0.27
  EXPECT_NEAR(at_reference.mean_kohm, 8.0, 0.04);
  const Stats harder = stats(3.0, 2000, 7);  // above the reference: no less noise
  EXPECT_NEAR(harder.std_mv, 4.0, 0.4);
  const Stats half = stats(0.75, 2000, 7);  // half the reference: sigma * 1.5 / 0.75 = twice
  EXPECT_NEAR(half.std_mv, 8.0, 0.8);
  EXPECT_NEAR(half.std_kohm, 1.0, 0.1);
}

TEST(NdtSensor, ReadingsAreDeterministicForASeed) {
  const auto run = [](NdtSensor& sensor) {
    std::vector<double> out;
    for (int k = 0; k <= 1000; ++k) {
      if (const auto r = sensor.update(k * kDt_s, Vector3::Zero(), 1.2)) {
        out.push_back(r->potential_mv);
        out.push_back(r->resistance_kohm);
      }
    }
    return out;
  };
  NdtSensor a(NdtSensorParams(), field(), 42), b(NdtSensorParams(), field(), 42), c(NdtSensorParams(), field(), 43);
  const std::vector<double> first = run(a);
  ASSERT_EQ(first.size(), 16u);  // 8 readings (0.5 .. 4.0 s), two values each
  EXPECT_EQ(run(b), first);
  EXPECT_NE(run(c), first);
  a.reset();  // the stream restarts
  EXPECT_EQ(run(a), first);
}

TEST(NdtSensor, ResistanceNeverBelowTheFloor) {
  NdtField f = field();
  f.spots[0].resistance_kohm = 0.2;
  NdtSensorParams p;
  p.noise_resistance_kohm = 5.0;
  p.period_s = 0.05;
  NdtSensor sensor(p, f, 3);
  int floored = 0;
  for (int k = 0; k <= 5000; ++k) {
    if (const auto r = sensor.update(k * kDt_s, Vector3::Zero(), 1.5)) {
      EXPECT_GE(r->resistance_kohm, 0.1);
      floored += r->resistance_kohm == 0.1;
    }
  }
  // 391 readings (0.5 .. 20 s every 0.05 s); 0.2 + 5 N(0, 1) < 0.1 when N < -0.02: 49 % of them, about 190
  EXPECT_GT(floored, 100);
}

TEST(NdtSensor, InvalidParamsAreRefusedNamingTheField) {
  const auto refusalOf = [](const std::function<void(NdtSensorParams&)>& spoil) {
    NdtSensorParams p;
    spoil(p);
    return refusal([&] { NdtSensor(p, field(), 1); });
  };
  EXPECT_EQ(refusalOf([](NdtSensorParams&) {}), "");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.min_force_n = 0.0; }),
            "ndt sensor: ndt_sensor.min_force_n = 0 is invalid: must be finite and > 0");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.dwell_s = 11.0; }),
            "ndt sensor: ndt_sensor.dwell_s = 11 is invalid: must be in (0, 10] s");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.dwell_s = 0.0; }),
            "ndt sensor: ndt_sensor.dwell_s = 0 is invalid: must be in (0, 10] s");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.period_s = 0.01; }),
            "ndt sensor: ndt_sensor.period_s = 0.01 is invalid: must be in [0.05, 10] s");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.noise_potential_mv = -1.0; }),
            "ndt sensor: ndt_sensor.noise_potential_mv = -1 is invalid: must be finite and >= 0");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.noise_resistance_kohm = INFINITY; }),
            "ndt sensor: ndt_sensor.noise_resistance_kohm = inf is invalid: must be finite and >= 0");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) { p.reference_force_n = 0.5; }),
            "ndt sensor: ndt_sensor.reference_force_n = 0.5 is invalid: must be finite and >= ndt_sensor.min_force_n");
  EXPECT_EQ(refusalOf([](NdtSensorParams& p) {
              p.min_force_n = NAN;
              p.period_s = 20.0;
            }),
            "ndt sensor: ndt_sensor.min_force_n = nan is invalid: must be finite and > 0; ndt_sensor.period_s = 20 is "
            "invalid: must be in [0.05, 10] s");
  NdtField bad = field();  // the field is validated too
  bad.spots[0].radius_m = -0.1;
  EXPECT_EQ(refusal([&] { NdtSensor(NdtSensorParams(), bad, 1); }),
            "scene: ndt_field.spots[0].radius_m = -0.1 is invalid: must be in (0, 1] m");
  EXPECT_EQ(refusal([&] { NdtSensor(NdtSensorParams(), NdtField(), 1); }), "");  // no field: the background
}

TEST(NdtSensor, LoaderReadsPlantYamlAndRefusesUnknownKeys) {
  const YAML::Node block = YAML::LoadFile(sourcePath("config/plant.yaml"))["ndt_sensor"];
  const NdtSensorParams p = ndtSensorParamsFromYaml(block, "config/plant.yaml");
  EXPECT_EQ(p.min_force_n, 0.8);
  EXPECT_EQ(p.dwell_s, 0.5);
  EXPECT_EQ(p.period_s, 0.5);
  EXPECT_EQ(p.noise_potential_mv, 4.0);
  EXPECT_EQ(p.noise_resistance_kohm, 0.5);
  EXPECT_EQ(p.reference_force_n, 1.5);
  YAML::Node bad = YAML::Clone(block);
  bad["colour"] = "blue";
  bad.remove("dwell_s");
  bad["period_s"] = "often";
  EXPECT_EQ(refusal([&] { ndtSensorParamsFromYaml(bad, "p.yaml"); }),
            "ndt sensor (p.yaml): missing or malformed keys: ndt_sensor.colour (unknown key (not read by the "
            "loader)); ndt_sensor.dwell_s (missing or not a number); ndt_sensor.period_s (not a number: 'often');");
  bad = YAML::Clone(block);
  bad["period_s"] = 0.01;
  EXPECT_EQ(refusal([&] { ndtSensorParamsFromYaml(bad, "p.yaml"); }),
            "ndt sensor (p.yaml): ndt_sensor.period_s = 0.01 is invalid: must be in [0.05, 10] s");
  EXPECT_TRUE(contains(refusal([&] { ndtSensorParamsFromYaml(YAML::Load("[1, 2]"), "p.yaml"); }),
                       "ndt_sensor (must be a map)"));
}

}  // namespace
}  // namespace omav_inspection
