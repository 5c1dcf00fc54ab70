loop:
  target_neighbors: 2
  max_residual: 0.25
odometry:
  ndt:
    inlier_distance_m: 0.3
  ground:
    min_matches: 100
    huber: 0.05
  verdict:
    min_inlier_fraction: 0.6
  remap_degenerate: false
