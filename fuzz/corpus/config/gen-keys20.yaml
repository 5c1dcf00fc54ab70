odometry:
  map_voxel: 0.4
  local_map_keyframes: 10
  ground:
    enabled: true
    ndt_ground_stride: 1
    max_range: 20
  verdict:
    min_inlier_fraction: 0.6
  remove_ego: true
  ndt:
    neighbors: radius
loop:
  enabled: true
