// SPDX-License-Identifier: BSD-3-Clause
#include "omav_inspection/inspection/potential_map.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "omav_inspection/common/refusals.h"
#include "omav_inspection/inspection/half_cell.h"

namespace omav_inspection {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kMaxSide_px = 4096;                        // ~200 MB of colour and value images at most
constexpr double kCosVertical = 0.98480775301220805936;  // cos(10 deg): a ceiling or floor beyond this
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);

// Where the face lies in the image.
struct Layout {
  double px_per_m = 0.0;  // [px/m] effective (pixels_per_m reduced to max_side_px)
  double u_left_m = 0.0;  // [m] u of the map's left edge
  double v_top_m = 0.0;   // [m] v of the map's top edge
  int map_cols = 0;       // [px]
  int map_rows = 0;       // [px]
  int panel_rows = 0;     // [px] the map or the colour bar, whichever is taller
};

Layout layoutFor(const std::vector<MapPoint>& points, const PotentialMapParams& p) {
  Vector2 lo = points.front().uv_m, hi = lo;
  for (const MapPoint& m : points) {
    lo = lo.cwiseMin(m.uv_m);
    hi = hi.cwiseMax(m.uv_m);
  }
  const double width_m = std::max(hi.x() - lo.x() + 2.0 * p.margin_m, p.min_height_m);
  const double height_m = std::max(hi.y() - lo.y() + 2.0 * p.margin_m, p.min_height_m);
  Layout l;
  l.px_per_m = std::min({p.pixels_per_m, (p.max_side_px - kPotentialMapColourBar_px) / width_m,
                         (p.max_side_px - kPotentialMapTitle_px) / height_m});
  l.u_left_m = 0.5 * (lo.x() + hi.x() - width_m);
  l.v_top_m = 0.5 * (lo.y() + hi.y() + height_m);
  l.map_cols = std::max(1, static_cast<int>(std::lround(width_m * l.px_per_m)));
  l.map_rows = std::max(1, static_cast<int>(std::lround(height_m * l.px_per_m)));
  l.panel_rows = std::max(l.map_rows, kPotentialMapMinPanel_px);
  return l;
}

// The map pixel (column, row) that contains the face point uv: u to the right, v up (rows flipped).
cv::Point pixelOf(const Layout& l, const Vector2& uv_m) {
  const int c = static_cast<int>(std::floor((uv_m.x() - l.u_left_m) * l.px_per_m));
  const int r = static_cast<int>(std::floor((l.v_top_m - uv_m.y()) * l.px_per_m));
  return {std::clamp(c, 0, l.map_cols - 1), std::clamp(r, 0, l.map_rows - 1)};
}

// Inverse-distance-weighted (Shepard) potential at uv: sum w_i V_i / sum w_i, w_i = 1 / d_i^power. The weights are
// scaled by the nearest point's (w_i = (d_min / d_i)^power <= 1), which changes nothing but never over/underflows.
double idwAt(const std::vector<MapPoint>& points, const Vector2& uv_m, double power) {
  double d2_min = std::numeric_limits<double>::infinity();
  for (const MapPoint& m : points) d2_min = std::min(d2_min, (m.uv_m - uv_m).squaredNorm());
  double sum_w = 0.0, sum_wv = 0.0;
  for (const MapPoint& m : points) {
    const double d2 = (m.uv_m - uv_m).squaredNorm();
    if (d2 == 0.0) return m.potential_mv;
    const double w = power == 2.0 ? d2_min / d2 : std::pow(d2_min / d2, 0.5 * power);
    sum_w += w;
    sum_wv += w * m.potential_mv;
  }
  return sum_wv / sum_w;
}

// The potential [mV] of every map pixel (CV_64F): IDW at the pixel centre, exactly the point's value in its pixel.
cv::Mat interpolate(const std::vector<MapPoint>& points, const Layout& l, double power) {
  cv::Mat mv(l.map_rows, l.map_cols, CV_64F);
  for (int r = 0; r < l.map_rows; ++r) {
    double* row = mv.ptr<double>(r);
    const double v = l.v_top_m - (r + 0.5) / l.px_per_m;
    for (int c = 0; c < l.map_cols; ++c) row[c] = idwAt(points, Vector2(l.u_left_m + (c + 0.5) / l.px_per_m, v), power);
  }
  for (const MapPoint& m : points) mv.at<double>(pixelOf(l, m.uv_m)) = m.potential_mv;
  return mv;
}

// grey = saturate(255 (max - mV) / (max - min)) through COLORMAP_JET: max = dark blue, min = dark red.
cv::Mat colourOf(const cv::Mat& mv, const PotentialMapParams& p) {
  const double scale = -255.0 / (p.colour_max_mv - p.colour_min_mv);
  cv::Mat grey, bgr;
  mv.convertTo(grey, CV_8U, scale, -scale * p.colour_max_mv);
  cv::applyColorMap(grey, bgr, cv::COLORMAP_JET);
  return bgr;
}

// The level line of the interpolated field: the boundary of {mV < level}, without the image border, dashed or solid.
void drawContour(cv::Mat& map, const cv::Mat& mv, double level_mv, bool dashed) {
  const cv::Mat below = mv < level_mv;
  std::vector<std::vector<cv::Point>> chains;
  cv::findContours(below, chains, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  const auto inside = [&](const cv::Point& q) { return q.x > 0 && q.y > 0 && q.x < mv.cols - 1 && q.y < mv.rows - 1; };
  for (const std::vector<cv::Point>& chain : chains) {
    for (std::size_t i = 0; i < chain.size(); ++i) {
      const cv::Point& a = chain[i];
      const cv::Point& b = chain[(i + 1) % chain.size()];
      if (!inside(a) || !inside(b) || (dashed && (i / 8) % 2 == 1)) continue;
      cv::line(map, a, b, kBlack, 2, cv::LINE_AA);
    }
  }
}

// Black text with a white halo, readable on any colour of the map.
void putOutlined(cv::Mat& image, const std::string& text, cv::Point org, double scale) {
  cv::putText(image, text, org, kFont, scale, kWhite, 3, cv::LINE_AA);
  cv::putText(image, text, org, kFont, scale, kBlack, 1, cv::LINE_AA);
}

// Black text at `org`, its font shrunk (not below 0.3) to fit the image's width.
void putFitted(cv::Mat& image, const std::string& text, cv::Point org, double scale) {
  int baseline = 0;
  const int width = cv::getTextSize(text, kFont, scale, 1, &baseline).width;
  const int room = image.cols - org.x - 4;
  if (width > room) scale = std::max(0.3, scale * room / width);
  cv::putText(image, text, org, kFont, scale, kBlack, 1, cv::LINE_AA);
}

// Each point: a white ring outlined in black (its centre keeps the point's colour) and its number beside it.
void drawPoints(cv::Mat& map, const std::vector<MapPoint>& points, const Layout& l) {
  for (const MapPoint& m : points) {
    const cv::Point q = pixelOf(l, m.uv_m);
    cv::circle(map, q, 9, kBlack, 1, cv::LINE_AA);
    cv::circle(map, q, 7, kWhite, 3, cv::LINE_AA);
    cv::circle(map, q, 5, kBlack, 1, cv::LINE_AA);
    const std::string label = std::to_string(m.number);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(label, kFont, 0.5, 1, &baseline);
    cv::Point org(q.x + 11, q.y - 9);
    if (org.x + size.width >= map.cols) org.x = q.x - 11 - size.width;
    if (org.y - size.height < 0) org.y = q.y + 9 + size.height;
    putOutlined(map, label, org, 0.5);
  }
}

// 1, 2 or 5 times a power of ten, near `rough`.
double niceStep(double rough) {
  const double decade = std::pow(10.0, std::floor(std::log10(rough)));
  const double f = rough / decade;
  return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * decade;
}

std::string mvText(double mv) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.0f", std::round(mv) + 0.0);  // whole mV (the noise is several); + 0.0: no "-0"
  return buf;
}

// The colour bar right of the map: colour_max_mv on top, ticks in mV, the ASTM C876 boundaries across it.
void drawColourBar(cv::Mat& canvas, const Layout& l, const PotentialMapParams& p) {
  const int x0 = l.map_cols + 18, w = 22;
  const int top = kPotentialMapTitle_px + 24, h = l.panel_rows - 36;
  const double span = p.colour_max_mv - p.colour_min_mv;
  const auto yOf = [&](double mv) {
    return top + static_cast<int>(std::lround((p.colour_max_mv - mv) / span * (h - 1)));
  };
  cv::Mat grey(h, 1, CV_8U), bar;
  for (int i = 0; i < h; ++i) grey.at<uchar>(i) = cv::saturate_cast<uchar>(255.0 * i / (h - 1));
  cv::applyColorMap(grey, bar, cv::COLORMAP_JET);
  cv::resize(bar, bar, cv::Size(w, h), 0, 0, cv::INTER_NEAREST);
  bar.copyTo(canvas(cv::Rect(x0, top, w, h)));
  cv::rectangle(canvas, cv::Rect(x0 - 1, top - 1, w + 2, h + 2), kBlack, 1);
  cv::putText(canvas, "mV CSE", cv::Point(x0 - 8, top - 9), kFont, 0.4, kBlack, 1, cv::LINE_AA);
  const double astm[] = {kAstmLowAbove_mv, kAstmHighBelow_mv};
  const double step = niceStep(span / 5.0);
  for (double k = std::ceil(p.colour_min_mv / step); k * step <= p.colour_max_mv + 1e-9 * step; k += 1.0) {
    const int y = yOf(k * step);
    cv::line(canvas, cv::Point(x0 + w, y), cv::Point(x0 + w + 4, y), kBlack, 1);
    bool crowded = false;  // an ASTM label takes this place
    for (const double a : astm) crowded |= a >= p.colour_min_mv && a <= p.colour_max_mv && std::abs(yOf(a) - y) < 12;
    if (!crowded) cv::putText(canvas, mvText(k * step), {x0 + w + 8, y + 5}, kFont, 0.4, kBlack, 1, cv::LINE_AA);
  }
  for (const double a : astm) {
    if (a < p.colour_min_mv || a > p.colour_max_mv) continue;
    const int y = yOf(a);
    const bool dashed = a == kAstmLowAbove_mv;
    for (int x = x0 - 5; x < x0 + w + 5; x += dashed ? 8 : 32) {
      cv::line(canvas, cv::Point(x, y), cv::Point(std::min(x + (dashed ? 4 : 32), x0 + w + 4), y), kBlack, 2);
    }
    cv::putText(canvas, mvText(a) + " ASTM", {x0 + w + 8, y + 5}, kFont, 0.4, kBlack, 1, cv::LINE_AA);
  }
}

void drawTitle(cv::Mat& canvas, const std::vector<MapPoint>& points) {
  int count[3] = {0, 0, 0};
  double lo = points.front().potential_mv, hi = lo;
  for (const MapPoint& m : points) {
    ++count[static_cast<int>(classifyHalfCell(m.potential_mv))];
    lo = std::min(lo, m.potential_mv);
    hi = std::max(hi, m.potential_mv);
  }
  const std::string n = std::to_string(points.size()) + (points.size() == 1 ? " point" : " points");
  putFitted(canvas, "Half-cell potential map: " + n + ", " + mvText(lo) + " .. " + mvText(hi) + " mV vs CSE",
            cv::Point(8, 20), 0.55);
  putFitted(canvas,
            "ASTM C876: " + std::to_string(count[2]) + " high (< -350, solid), " + std::to_string(count[1]) +
                " uncertain, " + std::to_string(count[0]) + " low (> -200, dashed)",
            cv::Point(8, 42), 0.45);
}

cv::Mat noMeasurements() {
  cv::Mat image(240, kPotentialMapMinWidth_px, CV_8UC3, kWhite);
  putFitted(image, "Half-cell potential map [mV vs CSE]", cv::Point(8, 20), 0.55);
  int baseline = 0;
  const cv::Size size = cv::getTextSize("no measurements", kFont, 0.8, 2, &baseline);
  cv::putText(image, "no measurements", cv::Point((image.cols - size.width) / 2, (image.rows + size.height) / 2), kFont,
              0.8, kBlack, 2, cv::LINE_AA);
  return image;
}

}  // namespace

void PotentialMapParams::validate() const {
  Refusals r("potential map params");
  r.positive("pixels_per_m", pixels_per_m);
  r.nonNegative("margin_m", margin_m);
  r.positive("min_height_m", min_height_m);
  r.finite("colour_min_mv", colour_min_mv);
  r.finite("colour_max_mv", colour_max_mv);
  if (std::isfinite(colour_min_mv) && std::isfinite(colour_max_mv) && !(colour_max_mv > colour_min_mv))
    r.refuse("colour_max_mv", colour_max_mv, "must be > colour_min_mv (" + mvText(colour_min_mv) + ")");
  r.positive("idw_power", idw_power);
  if (max_side_px < kPotentialMapMinWidth_px || max_side_px > kMaxSide_px)
    r.refuse("max_side_px", max_side_px, "must be in [480, 4096] (title, colour bar and a map; memory)");
  r.throwIfAny();
}

cv::Mat renderPotentialMap(const std::vector<MapPoint>& points, const PotentialMapParams& params) {
  params.validate();
  Refusals r("potential map");
  for (const MapPoint& m : points) {
    const std::string where = "point " + std::to_string(m.number) + ": ";
    r.finite(where + "uv_m[0]", m.uv_m.x());
    r.finite(where + "uv_m[1]", m.uv_m.y());
    r.finite(where + "potential_mv", m.potential_mv);
  }
  r.throwIfAny();
  if (points.empty()) return noMeasurements();

  const Layout l = layoutFor(points, params);
  const int cols = std::max(l.map_cols + kPotentialMapColourBar_px, kPotentialMapMinWidth_px);
  cv::Mat canvas(kPotentialMapTitle_px + l.panel_rows, cols, CV_8UC3, kWhite);
  const cv::Mat mv = interpolate(points, l, params.idw_power);
  cv::Mat map = canvas(cv::Rect(0, kPotentialMapTitle_px, l.map_cols, l.map_rows));
  colourOf(mv, params).copyTo(map);
  drawContour(map, mv, kAstmLowAbove_mv, true);
  drawContour(map, mv, kAstmHighBelow_mv, false);
  drawPoints(map, points, l);
  drawColourBar(canvas, l, params);
  drawTitle(canvas, points);
  return canvas;
}

Vector2 faceCoordinates(const Vector3& p_W, const Vector3& origin_W, const Vector3& normal_W) {
  Refusals r("face coordinates");
  for (int i = 0; i < 3; ++i) {
    r.finite("p_W[" + std::to_string(i) + "]", p_W[i]);
    r.finite("origin_W[" + std::to_string(i) + "]", origin_W[i]);
  }
  const double norm = normal_W.norm();
  if (!normal_W.allFinite() || !(norm > 1e-9)) r.refuse("|normal_W|", norm, "must be finite and > 0");
  r.throwIfAny();
  const Vector3 n = normal_W / norm;
  // u = z_W x n, horizontal along a wall; for a ceiling or floor, x_W projected onto the face.
  Vector3 u =
      std::abs(n.z()) > kCosVertical ? Vector3(Vector3::UnitX() - n.x() * n) : Vector3(Vector3::UnitZ().cross(n));
  u.normalize();
  const Vector3 v = n.cross(u);
  const Vector3 d = p_W - origin_W;
  return Vector2(u.dot(d), v.dot(d));
}

void writePng(const cv::Mat& image, const std::string& path) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::string why;
  if (image.empty()) {
    why = "the image is empty";
  } else if (ext != ".png") {
    why = "the path must end in .png (cv::imwrite picks the format by extension)";
  } else {
    try {
      if (!cv::imwrite(path, image)) why = "cv::imwrite failed (directory missing or not writable?)";
    } catch (const cv::Exception& e) {
      why = e.what();
    }
  }
  if (!why.empty()) throw std::runtime_error("potential map: cannot write PNG '" + path + "': " + why);
}

}  // namespace omav_inspection
