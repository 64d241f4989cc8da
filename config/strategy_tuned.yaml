# Build strategy tuned on the deposition twin (docs/experiment.md, laam_experiment's "strategy"
# build; offline with the cell's RAPID motion, seed 1: 261.7 mm^3 against 1518.4 mm^3 with the
# paper's settings; on the simulated cell 291.6 / 296.9 mm^3; paper: 334.1 mm^3). Two parts, because the planner owns its parameters (live-tunable):
# supervisor: keys are /laam/supervisor parameters (read at each goal), planner: keys are the
# correction planner's dynamic_reconfigure parameters.
# laam_build --strategy FILE does both (scripts/demo.sh: its third build).
supervisor:
  hatch_angles: [0.0, 1.5707963267948966]   # rad: nominal layers alternate 0 / 90 deg
  nominal_edge_inset: 0.00085               # m: nominal hatch on the section shrunk (bead-width compensation)
  nominal_track_stride: 3                   # count: nominal lines in 3 interleaved passes
  correction_rounds: 1                      # count
  final_fill_to_top: true                   # last cycle filled to the final height (nearest layer)
  final_peaks_below_top: true              # last cycle: only as many nominal layers as keep the peaks below the top; correction fills the rest
planner:
  track_stride: 3                           # count: correction lines in 3 interleaved passes
  alternate_hatch: true                     # odd correction layers on the perpendicular hatch
  end_trim: 0.0005                          # m: correction tracks pulled back at both ends
  region_inset: 0.0                         # m
