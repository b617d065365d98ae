# The surface along the tool axis from the ToF cloud (Section IV-D), in the tool frame (origin at the tip,
# z_t along the arm toward the surface). Stamp: the cloud's.
Header header                       # frame_id "tool"
bool valid                          # false: do not act on it; `reason` says why
string reason                       # ok | invalid_input | too_few_points | residual | oblique | edge | curvature | out_of_range
geometry_msgs/Point contact_point   # [m] where the z_t axis meets the fitted plane
geometry_msgs/Point mean_point      # [m] C0_t: the mean of the selected points A0_t (the paper's contact point)
geometry_msgs/Vector3 normal        # [-] n_t, unit, flipped toward the camera (n_t . z_t < 0)
float64 distance                    # [m] d_t: tip to the contact point along z_t
uint32 points                       # [-] points of A0_t in the final fit
float64 residual_rms                # [m] RMS point-to-plane distance of the fit
float64 radius                      # [m] selection radius about the z_t axis
