mode: default
odometry:
  ground:
    ndt_ground_band: 0
    iterations: 6
  verdict:
    second_start_deg: 5
  ndt:
    inlier_distance_m: 0.3
loop:
  min_matched: 0.8
optimize_every: 10
