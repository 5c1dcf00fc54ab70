mode: default
radius95_floor_m: 0.05
odometry:
  ground:
    min_matches: 100
    max_slope_deg: 15
  local_map_keyframes: 10
  verdict:
    max_median_residual_m: 0.5
loop:
  max_residual: 0.25
