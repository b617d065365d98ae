# Whether the tool touches the surface, from the wrench estimate along z_t with a threshold and hysteresis
# (controller.yaml `contact`). Stamp: the wrench estimate's (its odometry sample's).
Header header                       # frame_id "tool"
bool in_contact
float64 push_force                  # [N] -f_hat . z_t: the push of the tool against the surface (> 0 in contact)
uint32 entries                      # [-] contacts made since start
uint32 exits                        # [-] contacts left since start
