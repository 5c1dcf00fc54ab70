odometry:
  keyframe_distance: 3
  ground:
    gate: 0.1
    max_rms: 0.03
  paper:
    C_N: 0.01
  verdict:
    max_median_residual_m: 0.2
