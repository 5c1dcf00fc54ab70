mode: paper
loop:
  attempt_spacing: 5
radius95_scale: 0.00675
fixed_sigma_t: 0.05
odometry:
  degenerate:
    r: 0.002
  ground:
    min_matches: 100
  deskew_times: true
  remap_degenerate: false
  paper:
    machine_time: false
radius95_moving_gain: 0.215
radius95_per_m: 0
