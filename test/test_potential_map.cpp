// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "omav_inspection/inspection/potential_map.h"
#include "test_helpers.h"

namespace omav_inspection {
namespace {

using test::near;
using test::refusal;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The mission of Section VI-E in miniature: 9 points in a row (numbers 1..9), u = -0.2 .. 0.2 m, v = 0; points 2
// and 3 corroded (< -350 mV), the others passive.
std::vector<MapPoint> ninePoints() {
  const double mv[9] = {-120, -430, -440, -130, -100, -100, -110, -100, -105};
  std::vector<MapPoint> points;
  for (int i = 0; i < 9; ++i) points.push_back({i + 1, Vector2(-0.2 + 0.05 * i, 0.0), mv[i]});
  return points;
}

// The colour the map should give `mv` with the default scale [-500, 0] mV, computed independently of the library:
// grey = 255 (0 - mV) / (0 - -500), one pixel of that grey through cv::COLORMAP_JET (-500 -> grey 255 -> red end).
cv::Vec3b expectedColour(double mv) {
  const long grey = std::lround(255.0 * (0.0 - mv) / 500.0);
  cv::Mat pixel(1, 1, CV_8U, cv::Scalar(static_cast<double>(grey))), colour;
  cv::applyColorMap(pixel, colour, cv::COLORMAP_JET);
  return colour.at<cv::Vec3b>(0, 0);
}

// Image pixel of the face point (u, v) of the nine-point map, by hand: the map's left edge is u = -0.2 - 0.04 m,
// its top v = +0.05 m (0.10 m tall, the minimum, centred on the row), 2000 px/m, below the title strip.
cv::Point nineImagePixel(double u, double v) {
  return {static_cast<int>(std::floor((u + 0.24) * 2000.0)),
          kPotentialMapTitle_px + static_cast<int>(std::floor((0.05 - v) * 2000.0))};
}

bool dark(const cv::Vec3b& c) { return c[0] < 60 && c[1] < 60 && c[2] < 60; }

std::string format(const cv::Vec3b& c) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "(%d, %d, %d)", c[0], c[1], c[2]);
  return buf;
}

TEST(PotentialMap, ImageSizeFollowsTheParams) {
  const cv::Mat image = renderPotentialMap(ninePoints());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.type(), CV_8UC3);
  // Width: (0.4 m of points + 2 x 0.04 m margin) x 2000 px/m = 960 px of map, plus the colour bar panel.
  EXPECT_EQ(image.cols, 960 + kPotentialMapColourBar_px);
  // Height: the map is 0.10 m (min_height_m) = 200 px, shorter than the colour bar panel.
  EXPECT_EQ(image.rows, kPotentialMapTitle_px + std::max(200, kPotentialMapMinPanel_px));
}

TEST(PotentialMap, PointsHaveExactlyTheirColour) {
  const std::vector<MapPoint> points = ninePoints();
  const cv::Mat image = renderPotentialMap(points);
  for (const MapPoint& m : points) {
    const cv::Vec3b got = image.at<cv::Vec3b>(nineImagePixel(m.uv_m.x(), m.uv_m.y()));
    EXPECT_EQ(got, expectedColour(m.potential_mv))
        << "point " << m.number << " (" << m.potential_mv << " mV): " << format(got);
  }
  // Point 2 (-430 mV, grey 219) is in the red family of JET, point 5 (-100 mV, grey 51) in the blue one.
  const cv::Vec3b corroded = image.at<cv::Vec3b>(nineImagePixel(-0.15, 0.0));
  const cv::Vec3b passive = image.at<cv::Vec3b>(nineImagePixel(0.0, 0.0));
  EXPECT_EQ(corroded, expectedColour(-430.0));
  EXPECT_EQ(passive, expectedColour(-100.0));
  EXPECT_GT(corroded[2], corroded[0] + 100) << format(corroded);
  EXPECT_GT(passive[0], passive[2] + 100) << format(passive);
  EXPECT_NE(corroded, passive);
}

TEST(PotentialMap, InterpolatesBetweenPoints) {
  // Two points 0.1 m apart: halfway, inverse-distance weights are equal, so the map shows their mean, -180 mV
  // (grey 91.8). The pixel centres are 0.25 mm off the midpoint: within one grey level.
  const std::vector<MapPoint> points = {{1, Vector2(-0.05, 0.0), -100.0}, {2, Vector2(0.05, 0.0), -260.0}};
  const cv::Mat image = renderPotentialMap(points);
  ASSERT_EQ(image.cols, 360 + kPotentialMapColourBar_px);  // (0.1 + 2 x 0.04) m x 2000 px/m
  const cv::Vec3b mid = image.at<cv::Vec3b>(kPotentialMapTitle_px + 100, 180);
  bool matched = false;
  for (double mv = -182.0; mv <= -178.0; mv += 1.0) matched |= mid == expectedColour(mv);
  EXPECT_TRUE(matched) << format(mid) << " vs " << format(expectedColour(-180.0));
}

TEST(PotentialMap, AstmContoursAreDrawnWhereTheFieldCrossesThem) {
  const cv::Mat image = renderPotentialMap(ninePoints());
  const int row = nineImagePixel(0.0, 0.0).y;
  // Between point 1 (-120) and point 2 (-430) the field crosses -200 and -350: black lines; between points 5 and 6
  // (both -100 mV) none. The 12 px next to each point hold its marker.
  int between_1_2 = 0, between_5_6 = 0;
  for (int c = nineImagePixel(-0.2, 0).x + 12; c < nineImagePixel(-0.15, 0).x - 12; ++c)
    between_1_2 += dark(image.at<cv::Vec3b>(row, c));
  for (int c = nineImagePixel(0.0, 0).x + 12; c < nineImagePixel(0.05, 0).x - 12; ++c)
    between_5_6 += dark(image.at<cv::Vec3b>(row, c));
  EXPECT_GE(between_1_2, 2);
  EXPECT_EQ(between_5_6, 0);
}

TEST(PotentialMap, ColourBarShowsBothEndsOfTheScale) {
  const cv::Mat image = renderPotentialMap(ninePoints());
  const cv::Mat bar = image(cv::Rect(960, 0, kPotentialMapColourBar_px, image.rows));
  const cv::Vec3b blue = expectedColour(0.0), red = expectedColour(-500.0);
  int blue_end = 0, red_end = 0;
  for (auto it = bar.begin<cv::Vec3b>(); it != bar.end<cv::Vec3b>(); ++it) {
    blue_end += *it == blue;
    red_end += *it == red;
  }
  EXPECT_GT(blue_end, 0);
  EXPECT_GT(red_end, 0);
}

TEST(PotentialMap, LargeFaceIsScaledDownToMaxSide) {
  PotentialMapParams params;
  params.max_side_px = 500;
  const cv::Mat image = renderPotentialMap(ninePoints(), params);
  // (500 - colour bar) px over 0.48 m: 750 px/m instead of 2000; the width is then exactly max_side_px.
  EXPECT_EQ(image.cols, 500);
  EXPECT_LE(image.rows, 500);
  const int col = static_cast<int>(std::floor((-0.15 + 0.24) * 750.0));
  const int row = kPotentialMapTitle_px + static_cast<int>(std::floor(0.05 * 750.0));
  EXPECT_EQ(image.at<cv::Vec3b>(row, col), expectedColour(-430.0));
}

TEST(PotentialMap, ZeroPointsGiveANoMeasurementsImage) {
  cv::Mat image;
  ASSERT_NO_THROW(image = renderPotentialMap({}));
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.type(), CV_8UC3);
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey < 100), 50);                // the text
  EXPECT_GT(cv::countNonZero(grey > 250), grey.total() / 2);  // blank otherwise
}

TEST(PotentialMap, NonFinitePointThrowsNamingItsNumber) {
  std::vector<MapPoint> points = ninePoints();
  points[6].potential_mv = std::numeric_limits<double>::quiet_NaN();
  const std::string why = refusal([&] { renderPotentialMap(points); });
  EXPECT_NE(why.find("point 7"), std::string::npos) << why;
  points = ninePoints();
  points[3].uv_m.y() = std::numeric_limits<double>::infinity();
  EXPECT_NE(refusal([&] { renderPotentialMap(points); }).find("point 4"), std::string::npos);
}

TEST(PotentialMap, ParamsValidateNamesTheField) {
  const auto refusalOf = [](void (*spoil)(PotentialMapParams&)) {
    PotentialMapParams p;
    spoil(p);
    return refusal([&] { p.validate(); });
  };
  EXPECT_EQ(refusal([] { PotentialMapParams().validate(); }), "");
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.pixels_per_m = 0.0; }).find("pixels_per_m = 0"), std::string::npos);
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.margin_m = -0.01; }).find("margin_m = -0.01"), std::string::npos);
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.min_height_m = 0.0; }).find("min_height_m"), std::string::npos);
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.colour_max_mv = -600.0; }).find("colour_max_mv = -600"),
            std::string::npos);
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.colour_min_mv = std::nan(""); }).find("colour_min_mv"),
            std::string::npos);
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.idw_power = 0.0; }).find("idw_power = 0"), std::string::npos);
  EXPECT_NE(refusalOf([](PotentialMapParams& p) { p.max_side_px = 100; }).find("max_side_px = 100"), std::string::npos);
  PotentialMapParams bad;
  bad.idw_power = -1.0;
  EXPECT_THROW(renderPotentialMap(ninePoints(), bad), std::invalid_argument);
}

// A wall at x = 1 m facing -x (toward a vehicle at x < 1). By hand: u = z_W x n = z x (-x) = -(z x x) = -y, so u
// points along -y (to the right of a viewer at x < 1 looking along +x); v = n x u = (-x) x (-y) = x x y = +z.
// p - origin = (1, -0.1, 1.3) - (1, 0, 1.2) = (0, -0.1, 0.1): u = (-y).(0, -0.1, 0.1) = +0.1, v = z.(..) = +0.1.
TEST(FaceCoordinates, WallFacingMinusX) {
  const Vector3 origin(1.0, 0.0, 1.2), n(-1.0, 0.0, 0.0);
  EXPECT_TRUE(near(faceCoordinates(Vector3(1.0, -0.1, 1.3), origin, n), Vector2(0.1, 0.1), 1e-12));
  // The normal's length does not matter; a point off the face is projected onto it along n.
  EXPECT_TRUE(near(faceCoordinates(Vector3(1.0, -0.1, 1.3), origin, 5.0 * n), Vector2(0.1, 0.1), 1e-12));
  EXPECT_TRUE(near(faceCoordinates(Vector3(0.7, -0.1, 1.3), origin, n), Vector2(0.1, 0.1), 1e-12));
  EXPECT_TRUE(near(faceCoordinates(origin, origin, n), Vector2(0.0, 0.0), 1e-12));
}

// A ceiling facing down (n = -z) toward the vehicle below: u = x_W (its projection is itself), v = n x u =
// (-z) x x = -(z x x) = -y. p - origin = (0.3, 0.2, 0): u = 0.3, v = -0.2. Tilted 5 deg about y (still within
// 10 deg of vertical), n = (sin 5, 0, -cos 5): u = x projected = (cos 5, 0, sin 5), v = n x u = -y again.
TEST(FaceCoordinates, CeilingUsesProjectedX) {
  const Vector3 origin(0.5, 0.5, 2.5);
  EXPECT_TRUE(
      near(faceCoordinates(origin + Vector3(0.3, 0.2, 0.0), origin, Vector3(0, 0, -1)), Vector2(0.3, -0.2), 1e-12));
  const Vector3 n(std::sin(5 * kDeg), 0.0, -std::cos(5 * kDeg)), u(std::cos(5 * kDeg), 0.0, std::sin(5 * kDeg));
  EXPECT_TRUE(near(faceCoordinates(origin + 0.3 * u + Vector3(0, 0.2, 0), origin, n), Vector2(0.3, -0.2), 1e-12));
}

// Any normal: (u, v, n) is a right-handed orthonormal frame, so |uv| of a point in the face is its distance and a
// point along n maps to the origin.
TEST(FaceCoordinates, OrthonormalRightHandedFrame) {
  const Vector3 origin(0.2, -0.4, 1.0), n = Vector3(-0.6, 0.7, 0.3).normalized();
  EXPECT_TRUE(near(faceCoordinates(origin + 0.8 * n, origin, n), Vector2(0.0, 0.0), 1e-12));
  const Vector3 u = Vector3::UnitZ().cross(n).normalized(), v = n.cross(u);
  EXPECT_TRUE(near(u.cross(v), n, 1e-12));
  EXPECT_TRUE(near(faceCoordinates(origin + 0.3 * u - 0.2 * v + 0.5 * n, origin, n), Vector2(0.3, -0.2), 1e-12));
}

TEST(FaceCoordinates, BadNormalThrows) {
  const Vector3 o = Vector3::Zero();
  EXPECT_NE(refusal([&] { faceCoordinates(o, o, Vector3::Zero()); }).find("normal_W"), std::string::npos);
  EXPECT_THROW(faceCoordinates(o, o, Vector3(std::nan(""), 0, 0)), std::invalid_argument);
  EXPECT_THROW(faceCoordinates(o, o, Vector3(std::numeric_limits<double>::infinity(), 0, 0)), std::invalid_argument);
  EXPECT_THROW(faceCoordinates(Vector3(std::nan(""), 0, 0), o, Vector3::UnitX()), std::invalid_argument);
}

TEST(WritePng, WritesAFileThatReadsBack) {
  const cv::Mat image = renderPotentialMap(ninePoints());
  const std::string path = testing::TempDir() + "omav_potential_map_test.png";
  std::remove(path.c_str());
  writePng(image, path);
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty()) << path;
  EXPECT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);  // PNG is lossless
  std::remove(path.c_str());
}

TEST(WritePng, FailureNamesThePath) {
  const cv::Mat image = renderPotentialMap(ninePoints());
  const std::string missing_dir = testing::TempDir() + "no_such_directory_omav/map.png";
  try {
    writePng(image, missing_dir);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing_dir), std::string::npos) << e.what();
  }
  EXPECT_THROW(writePng(cv::Mat(), testing::TempDir() + "empty.png"), std::runtime_error);
  EXPECT_THROW(writePng(image, testing::TempDir() + "map.jpg"), std::runtime_error);
}

}  // namespace
}  // namespace omav_inspection
