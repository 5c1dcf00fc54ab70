mode: paper
radius95_moving_gain: 0
odometry:
  deskew_times: true
  verdict:
    second_start_m: 1
  ground:
    band: 0.3
