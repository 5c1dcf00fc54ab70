mode: default
odometry:
  reinit_min_matched: 0.75
  local_map_keyframes: 7
