# CellSupervisor parameters, SI units. Load into the supervisor's private namespace
# (cell.launch does). Docs: docs/cell.md.
output_root: ""                 # folder of the build folders; "" = cell.launch's output_root argument
bridge_action: /laam/rapid_bridge/execute     # RapidBridge ExecuteProgram action
assembler_ns: /laam/hand_eye_assembler        # HandEyeAssembler (~start, ~stop)
scan_topic: /laam/scan/cloud                  # assembled scans
planner_ns: /laam/correction_planner          # CorrectionPlanner (~plan_at)
height_map_topic: /laam/twin/height_map       # simulation only: the twin's surface
part_unit_scale: 0.001          # m per unit of goal STL files (CAD exports in mm)
default_part_size: [0.030, 0.030, 0.016]      # m, the paper's block (goal part_file empty)
scan_height: 0.095              # m, sensor origin above the part top (scanCONTROL 2950-50 mid-range 95 mm; paper: ~90 mm)
scan_margin: 0.008              # m, run-in / run-out beyond the part along each pass
scan_width: 0.040               # m, part width covered by one pass (laser line 50 mm at 95 mm, 5 mm overlap each side)
scan_speed: 0.02                # m/s, sensor speed along a pass (paper: 20 mm/s)
scan_wait: 20.0                 # s (wall), wait for the assembled cloud after a pass
connect_timeout: 20.0           # s (wall), wait for the bridge / planner / assembler to come up
program_timeout: 0.0            # s (wall) per program, 0 = no limit
measure_after_correction: true  # scan again after the correction layers to measure H_a,i
max_cycles: 100                 # count, safety limit; a goal needing more cycles is rejected
max_layers: 2000                # count, nominal layers one goal may ask for (total_height / layer_height)
parts_dir: ""                   # folder goal part files must lie in (symlinks resolved, must stay inside); "" = only the default block
max_part_file_size: 67108864    # bytes, largest goal part file (64 MiB)
hatch_spacing: 0.001            # m, nominal zigzag hatch (Table 1: 1 mm)
print_speed: 0.02               # m/s, nominal deposition speed (Table 1: 20 mm/s)
travel_speed: 0.05              # m/s, laser-off moves
min_on_length: 0.0              # m, shorter laser-on pieces of nominal layers are travelled with the laser off
hatch_angles: [0.0]             # rad, hatch direction per layer, cycled (one direction, as the twin was calibrated)
# Build strategy, read at every goal (defaults: the paper's method; config/strategy_tuned.yaml
# holds the set tuned on the twin, docs/experiment.md). The planner's strategy parameters
# (region_inset, end_trim, track_stride, alternate_hatch) are its own, live-tunable.
nominal_edge_inset: 0.0         # m, nominal hatch on the section shrunk by this (0: the paper)
nominal_track_stride: 1         # count, nominal lines in this many interleaved passes (1: the paper's zigzag)
correction_rounds: 1            # count, plan-correct-measure rounds per cycle (1: the paper)
final_fill_to_top: false        # last cycle: correction planes end at the part's final height (nearest layer)
final_peaks_below_top: false    # last cycle: only as many nominal layers as keep the peaks below the top
voxel_size: 0.0003              # m, voxel grid when measuring H_a after a correction (as the planner)
edge_margin: 0.001              # m, edge band left out of H_a and delta h (as the planner's edge_margin)
