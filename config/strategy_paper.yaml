# The paper's method (Sec. 2.3, Table 1): one hatch direction, the zigzag in order, no trimming.
# The cell's defaults; load it to undo config/strategy_tuned.yaml (laam_build --strategy FILE).
supervisor:
  hatch_angles: [0.0]                       # rad
  nominal_edge_inset: 0.0                   # m
  nominal_track_stride: 1                   # count
  correction_rounds: 1                      # count
  final_fill_to_top: false
  final_peaks_below_top: false
planner:
  track_stride: 1                           # count
  alternate_hatch: false
  end_trim: 0.0                             # m
  region_inset: 0.0                         # m
