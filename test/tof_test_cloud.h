// SPDX-License-Identifier: BSD-3-Clause
// The ToF camera's organised cloud as the tests fake it: a pinhole of the given fields of view (perception.yaml's
// camera: 62 x 45 deg), depth(u, v) along each pixel's optical axis (NaN or Inf: no return), pixel centres at
// u + 0.5. Shared by rostest_surface_estimator and the fault suite's ToF cases.
#pragma once

#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

namespace omav_inspection::test {

constexpr double kTofFovX_rad = 62.0 * M_PI / 180.0, kTofFovY_rad = 45.0 * M_PI / 180.0;

inline sensor_msgs::PointCloud2 pinholeCloud(const ros::Time& stamp, const std::string& frame, int width, int height,
                                             const std::function<double(int, int)>& depth,
                                             double fov_x_rad = kTofFovX_rad, double fov_y_rad = kTofFovY_rad) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = stamp;
  c.header.frame_id = frame;
  sensor_msgs::PointCloud2Modifier modifier(c);
  modifier.setPointCloud2FieldsByString(1, "xyz");
  modifier.resize(static_cast<std::size_t>(width) * height);
  c.width = static_cast<std::uint32_t>(width);
  c.height = static_cast<std::uint32_t>(height);
  c.row_step = c.width * c.point_step;
  c.is_dense = false;
  if (width * height == 0) return c;
  const double fx = 0.5 * width / std::tan(0.5 * fov_x_rad), fy = 0.5 * height / std::tan(0.5 * fov_y_rad);
  sensor_msgs::PointCloud2Iterator<float> x(c, "x"), y(c, "y"), z(c, "z");
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u, ++x, ++y, ++z) {
      const double d = depth(u, v);
      *x = static_cast<float>(d * ((u + 0.5) - 0.5 * width) / fx);
      *y = static_cast<float>(d * ((v + 0.5) - 0.5 * height) / fy);
      *z = static_cast<float>(d);
    }
  return c;
}

}  // namespace omav_inspection::test
