mode: default
gnss:
  min_spread: 5
loop:
  max_residual: 0.25
odometry:
  paper:
    machine_time: false
    C_r: 0.05
  deskew_azimuth: off
  ground:
    max_slope_deg: 15
  map_voxel: 0.4
  ndt:
    neighbors: direct1
