odometry:
  paper:
    C_t: 1
  ground:
    enabled: true
    cell: 2
  ndt:
    step_size: 0.1
gnss:
  sigma_horizontal: 2
optimize_every: 10
loop:
  max_residual: 0.25
