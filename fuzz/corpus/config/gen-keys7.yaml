mode: default
odometry:
  paper:
    C_t: 1
    machine_time: false
  max_range: 100
  degenerate:
    t: 0.02
  verdict:
    max_median_residual_m: 0.5
  ndt:
    num_threads: 1
  first_resolutions: [2]
loop:
  min_travel: 30
