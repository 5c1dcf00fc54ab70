odometry:
  reinit_min_matched: 0.75
  degenerate:
    t: 0.02
  ndt:
    num_threads: 1
  ground:
    enabled: true
    ndt_ground_stride: 2
loop:
  enabled: true
  min_travel: 30
  resolutions: [4, 2, 1]
fixed_sigma_r_deg: 0.2
