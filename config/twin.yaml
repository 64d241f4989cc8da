# ProcessTwin (deposition twin) parameters, SI units. Load into the nodelet's private namespace.
# Model: docs/sensing_chain.md; calibration: docs/experiment.md ("The twin recalibrated on the
# paper's measure"). "fitted" = chosen so that the paper's open-loop build (Sec. 4.1) gives
# 1767.6 mm^3 on the paper's measure (the final scan inside the footprint) with its saddle;
# "calibrated" = fitted in an earlier session and kept.
frame_id: workpiece            # frame of the height map (part origin on the substrate top)
tcp_frame: laser_tcp           # frame followed from tf (nozzle focus; DESIGN.md)
robot_state_topic: /laam/robot/state   # laam_correction/RobotState, field laser_on
height_map_topic: /laam/twin/height_map
cloud_topic: /laam/twin/cloud
resolution: 0.0001             # m per height-map cell (issue 3: 0.1 mm)
x_min: -0.030                  # m, map extent in the workpiece frame (substrate area simulated)
x_max: 0.030                   # m
y_min: -0.030                  # m
y_max: 0.030                   # m
substrate_z: 0.0               # m, substrate top in workpiece (DESIGN.md: workpiece origin on it)
powder_mass_flow: 0.00012833   # kg/s = 7.7 g/min (paper Table 1)
density: 8190.0                # kg/m^3, Inconel 718 (8.19 g/cm^3, Special Metals datasheet)
catchment_efficiency: 0.586    # dimensionless, powder fraction melted in (fitted; the layers grow ~0.56 mm
                               # instead of the programmed 0.5 mm; coaxial DED of IN718: ~0.3-0.9)
beam_diameter: 0.002           # m, 1/e^2 diameter of the Gaussian melt-pool footprint (Table 1: 2 mm)
capture_window: 0.010          # m, no deposit when the surface is farther than this from the working plane
capture_depth: 0.002           # m, footprint cells lower than the surface under the TCP by more than this
                               # get nothing: powder missing a wall falls past it (0 = off)
pool_levelling_time: 0.1       # s, surface tension flattens the melt pool (beam-radius disc) with this
                               # time constant (~ the 0.1 s the pool spends over a point; 0 = off)
focus_offset: 0.0              # m, working plane = laser_tcp z - focus_offset (the TCP is the focus)
heat_gain: 1.6                 # 1/s, relative extra catchment per second of recent exposure nearby (calibrated)
heat_time_constant: 1.0        # s, decay of the heat index (calibrated; ~ cooling of a small Inconel block)
heat_radius: 0.002             # m, neighbourhood whose recent exposure heats the melt pool (2 tracks at 1 mm hatch)
flow_noise: 0.03               # dimensionless, 1-sigma relative powder-flow fluctuation (assumed, typical feeder +-3 %)
flow_noise_time: 0.5           # s, correlation time of the fluctuation (assumed)
seed: 1                        # flow-noise seed
nominal_center_x: 0.0          # m, nominal block for ~get_volume_error (paper: 30 x 30 mm)
nominal_center_y: 0.0          # m
nominal_size_x: 0.030          # m
nominal_size_y: 0.030          # m
nominal_height: 0.016          # m (32 layers x 0.5 mm)
tcp_source: joint_states       # joint_states (KDL forward kinematics, every sample) or tf (latest transform at sample_rate)
sample_rate: 250.0             # Hz, tcp_source tf only: TCP sampling from tf
joint_states_topic: /joint_states   # sensor_msgs/JointState (robot + positioner, controller clock); TCP by KDL from robot_description
robot_description: /robot_description   # parameter holding the URDF (chains root -> tcp_frame, root -> frame_id)
max_sample_gap: 0.1            # s, a joint-state gap longer than this with the laser on is warned about (chord deposit)
publish_rate: 5.0              # Hz, height map / cloud publication (only when changed)
cloud_stride: 5                # cells between points of the RViz cloud (0.5 mm)
# Offline open-loop simulation only (laam::MotionProfile, not read by the nodelet: on the cell the
# robot's real motion comes in through tf): acceleration 0.5 m/s^2, fine-point dwell 0.025 s (calibrated).
