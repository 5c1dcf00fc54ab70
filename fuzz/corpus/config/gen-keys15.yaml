mode: paper
odometry:
  ndt:
    outlier_ratio: 0.55
  verdict:
    second_start_deg: 5
  ground:
    min_points: 6
    max_range: 20
