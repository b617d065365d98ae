# omav_inspection perception: the ToF camera as the stack knows it and the surface estimator's limits
# (Section IV-D). Loaded by omav_inspection::surfaceEstimatorConfigFromYaml (no ROS). "assumption" = not in
# the paper. The camera's position relative to the tool comes from vehicle.yaml (tof.offset_in_tool_axes_m).

camera:                            # pmd picoflexx (Section IV-D); must match the driver's camera_info
  width_px: 224                    # [px]
  height_px: 171                   # [px]
  fov_x_deg: 62.0                  # [deg] full horizontal field of view (x_tof = x_t)
  fov_y_deg: 45.0                  # [deg] full vertical field of view (y_tof = y_t)
  range_min_m: 0.1                 # [m] radial: nearer returns are NaN (picoflexx: 0.1-4 m)
  range_max_m: 4.0                 # [m] radial: farther returns are NaN; a surface beyond is not an edge
  tool_arm_radius_m: 0.012         # [m] the tool arm tube, seen along the axis behind the tip (assumption)

surface_estimator:                 # see perception/surface_estimator.h
  min_radius_m: 0.065               # [m] selection radius about the z_t axis at contact (assumption)
  radius_per_range: 0.15           # [m/m] growth with the distance ahead of the tip (assumption)
  max_radius_m: 0.55               # [m]
  tip_clearance_m: 0.005           # [m] margin about the tip sphere and the arm: their pixels are never used
  max_range_m: 3.2                 # [m] ahead of the tip; the issue's working range
  min_points: 30                   # [-] in the final fit
  max_residual_rms_m: 0.01         # [m] RMS point-to-plane distance of the final fit
  max_obliquity_deg: 70.0          # [deg] between -n_t and z_t
  trim_residual_sigma: 2.5         # [-] refit on points within this many RMS of the first plane
  max_curvature: 1.0               # [1/m] curvature beyond which the surface is not a plane (helper: must be >= 0.1)

input:                             # the cloud's stamp against the clock (dropped and counted otherwise)
  max_age_s: 0.2                   # [s] assumption: a 45 Hz camera frame older than this is stale
  max_future_s: 0.25               # [s] as the other inputs (controller.yaml inputs.max_future_s)
