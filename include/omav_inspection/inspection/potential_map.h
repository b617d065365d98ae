// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "omav_inspection/common/types.h"

namespace omav_inspection {

// One half-cell potential measurement of the NDT mission (Section VI-E), in the inspected face's plane.
struct MapPoint {
  int number = 0;                  // [-] the point's number in the mission (1 = first), drawn beside it
  Vector2 uv_m = Vector2::Zero();  // [m] on the face: u along the face (horizontal), v up (see faceCoordinates())
  double potential_mv = 0.0;       // [mV vs CSE]
};

struct PotentialMapParams {
  double pixels_per_m = 2000.0;   // [px/m]
  double margin_m = 0.04;         // [m] around the points' bounding box
  double min_height_m = 0.10;     // [m] the map is at least this tall (a single row of points) and as wide (a column)
  double colour_min_mv = -500.0;  // [mV] colour scale: this and below = the "corroded" (dark red) end of the map
  double colour_max_mv = 0.0;     // [mV] this and above = the passive (dark blue) end
  double idw_power = 2.0;         // [-] inverse-distance weighting exponent of the interpolation between points
  int max_side_px = 2000;         // [px] neither side of the image larger (pixels_per_m is reduced to fit), >= 480
  void validate() const;          // throws std::invalid_argument naming the field and value
};

// Layout of the image: a title strip of kPotentialMapTitle_px rows on top; below it the face map from column 0
// (the points' bounding box plus margin_m on every side, at least min_height_m each way, at the effective
// pixels_per_m); right of the map the colour bar panel, kPotentialMapColourBar_px wide. The panel below the title
// is at least kPotentialMapMinPanel_px tall (room for the colour bar), and the image at least
// kPotentialMapMinWidth_px wide (room for the title); what a small map leaves over stays white.
constexpr int kPotentialMapTitle_px = 52;
constexpr int kPotentialMapColourBar_px = 140;
constexpr int kPotentialMapMinPanel_px = 220;
constexpr int kPotentialMapMinWidth_px = 480;

// The half-cell potential map of a face, drawn onboard, BGR8 (CV_8UC3):
// - each map pixel's potential is the inverse-distance-weighted mean of the points (Shepard interpolation,
//   weight 1 / d^idw_power, d from the pixel centre); the pixel that contains a point takes exactly its value;
// - colour: grey = saturate(255 (colour_max_mv - mV) / (colour_max_mv - colour_min_mv)) through
//   cv::COLORMAP_JET, i.e. JET reversed: colour_max_mv and above = dark blue (passive), colour_min_mv and
//   below = dark red (corroded);
// - the ASTM C876 boundaries as black contour lines of the interpolated field: -200 mV dashed, -350 mV solid
//   (also drawn across the colour bar);
// - each point: a white ring outlined in black (its centre keeps the point's own colour) and its number;
// - a colour bar with tick labels in mV on the right and a two-line title on top.
// u increases to the right, v upward (image rows are flipped). Zero points: a white image with the text
// "no measurements". Throws std::invalid_argument for invalid params or a non-finite value in a point (naming the
// point's number). Cost: one pass over points per pixel (<= max_side_px^2 pixels).
cv::Mat renderPotentialMap(const std::vector<MapPoint>& points,
                           const PotentialMapParams& params = PotentialMapParams());

// The face's plane coordinates [u, v] [m] of the world point p_W: origin at origin_W; u horizontal along the face,
// u = z_W x n normalised (n = normal_W normalised, pointing out of the face toward the vehicle, so u points to the
// right for a viewer facing the face); v = n x u (up for a vertical face). A normal within 10 deg of vertical (a
// ceiling or floor) uses u = x_W projected onto the face instead. Throws std::invalid_argument for a zero or
// non-finite normal, or a non-finite point or origin.
Vector2 faceCoordinates(const Vector3& p_W, const Vector3& origin_W, const Vector3& normal_W);

// Writes `image` as PNG to `path` (cv::imwrite). Throws std::runtime_error naming the path on failure (including an
// empty image or an OpenCV exception).
void writePng(const cv::Mat& image, const std::string& path);

}  // namespace omav_inspection
