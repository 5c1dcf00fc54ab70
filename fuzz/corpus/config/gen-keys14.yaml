odometry:
  verdict:
    min_inlier_fraction: 0.3
  paper:
    C_N: 0.01
fixed_sigma_t: 0.05
