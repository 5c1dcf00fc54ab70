loop:
  yaw_guesses_deg: [0, 15, -15]
  min_travel: 30
odometry:
  verdict:
    agree_m: 0.05
  resolutions: [2, 1]
  ground:
    iterations: 6
