odometry:
  verdict:
    min_conditioning: 0.001
    agree_m: 0.05
  paper:
    C_r: 0.05
  first_resolutions: [2]
  ground:
    max_rms: 0.03
    enabled: false
  ndt:
    inlier_distance_m: 0.3
  vertical_correction_deg: 0
gnss:
  max_gap: 0.5
  sigma_vertical: 4
edge_model: paper
