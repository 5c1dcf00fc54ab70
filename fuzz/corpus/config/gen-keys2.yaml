odometry:
  ndt:
    num_threads: 1
    step_size: 0.1
  deskew_times: true
