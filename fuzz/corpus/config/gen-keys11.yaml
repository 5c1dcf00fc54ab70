mode: default
odometry:
  paper:
    machine_time: false
  ground:
    iterations: 6
    min_matches: 100
    enabled: true
    ndt_ground_band: 0.25
  local_map_keyframes: 10
  ndt:
    residual_max_points: 1000
  verdict:
    second_start_deg: 5
fixed_sigma_t: 0.05
loop:
  max_distance: 15
  min_matched: 0.8
optimize_every: 10
