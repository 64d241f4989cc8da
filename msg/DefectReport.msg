# What the correction planner found on one scan, and what it decided.
Header header               # frame_id: workpiece
int32 cycle                 # build cycle i, 1-based
uint32 points_input         # points received
uint32 points_non_finite    # NaN / inf dropped
uint32 points_filtered      # after voxel grid and outlier removal
uint32 points_inside        # filtered points inside the theoretical cross-section
float64 z_min               # m
float64 z_max               # m
float64 z_mean              # m
float64 z_top               # m, fill top: highest point with the top fraction (spatter) left out
float64 delta_h             # m, the delta h decided on: min(z_max, max top) - z_min, rim band excluded
float64 layer_height        # m, h
bool correct                # correction layers planned (delta_h > h; filled to the top: K > 0)
string decision             # one line: the decision and the numbers it was taken on
float64 above_top           # m, how far the surface rises above the top it may be filled to
float64 rim_band            # m, band along every boundary left out of delta h (edge_margin)
uint32 rim_points           # filtered points in the rim band
float64 rim_deviation       # m, how far the rim leaves the interior's z range
float64 unmeasured_distance # m, a place without a scan point this close is unmeasured
bool unmeasured_allowed     # true: the laser may be on over unmeasured places
float64 unmeasured_area     # m^2, unmeasured part of the cross-section
uint32 correction_layers    # K
float64[] layer_z_ref       # m, reference plane per correction layer
float64[] layer_region_area # m^2, deposition region per correction layer
float64 cross_section_area  # m^2
float64 volume_to_fill      # m^3, material to bring the surface up to z_max (estimate)
float64 volume_above_mean   # m^3
float64 time_filter         # s
float64 time_slice          # s
float64 time_dbscan         # s
float64 time_hull           # s
float64 time_region         # s
float64 time_toolpath       # s
float64 time_total          # s
string[] warnings
