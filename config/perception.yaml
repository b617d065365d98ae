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
  max_residual_rms_m: 0.01         # [m] RMS point-to-plane distance of the final fit beyond the camera's noise
  range_noise_rel: 0.01            # [-] 1 sigma range noise relative to the range (residual limit: max_residual_rms_m
                                   #     + this x range; band, slab, range margins of the edge test)
  max_obliquity_deg: 70.0          # [deg] between -n_t and z_t
  trim_residual_sigma: 2.5         # [-] refit on points within this many robust sigmas of the current fit
  trim_iterations: 1               # [-] plane refits before the one about the quadric, in [1, 20]
  max_curvature: 1.0               # [1/m] curvature beyond which the surface is not a plane (helper: must be >= 0.1)
  curvature_sigma: 3.0             # [-] standard errors of the curvature by which it must exceed max_curvature
  edge_sector_ratio: 0.5           # [-] a footprint sector seeing less than this x the footprint's share: edge
  edge_rim_ratio: 0.6              # [-] a 22.5 deg bin of the rim ring [0.7 r, r] seeing less than this x the
                                   #     ring's share: edge (edges detected out to 0.8 r from the axis)
  edge_step_chi2: 40.0             # [-] chi^2 (8 dof) of the sectors' mean residuals above which a second surface
                                   #     (a step) is inside the selection: edge
  min_inlier_fraction: 0.4         # [-] share of the footprint's pixels on the surface; below: residual

input:                             # the cloud's stamp against the clock (dropped and counted otherwise)
  max_age_s: 0.2                   # [s] assumption: a 45 Hz camera frame older than this is stale
  max_future_s: 0.25               # [s] as the other inputs (controller.yaml inputs.max_future_s)
