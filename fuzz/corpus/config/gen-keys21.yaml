mode: paper
odometry:
  deskew_times: false
  resolutions: [2, 1]
  verdict:
    max_median_residual_m: 0.2
    second_start_deg: 5
  ground:
    ndt_ground_stride: 2
    huber: 0.05
  ndt:
    step_size: 0.1
  deskew_azimuth: off
loop:
  min_matched: 0.8
radius95_moving_gain: 0.215
