mode: default
odometry:
  min_range: 1
  max_range: 100
  remove_ego: true
  ego_box_half: [2.5, 1.2, 2]
  voxel: 0.4
  vertical_correction_deg: 0
  deskew_azimuth: off
  deskew_times: true
  resolutions: [2, 1]
  first_resolutions: [8, 4, 2, 1]
  coarse_stride: 4
  reinit_min_matched: 0.75
  remove_moving: true
  remap_degenerate: true
  min_points: 100
  keyframe_distance: 3
  keyframe_angle_deg: 10
  local_map_keyframes: 7
  map_voxel: 0.4
  degenerate:
    t: 0.02
    r: 0.002
  ndt:
    neighbors: direct1
    transformation_epsilon: 0.001
    step_size: 0.1
    max_iterations: 35
    outlier_ratio: 0.55
    min_points_per_cell: 5
    min_eigen_ratio: 0.01
    num_threads: 2
    residual_max_points: 1000
    inlier_distance_m: 0.3
  ground:
    enabled: true
    cell: 2
    band: 0.3
    min_points: 6
    max_rms: 0.03
    max_slope_deg: 15
    gate: 0.1
    huber: 0.05
    iterations: 6
    min_matches: 100
    ndt_ground_band: 0.25
    ndt_ground_stride: 2
  paper:
    C_t: 1
    C_N: 0.01
    C_p: 1
    C_r: 0.05
    machine_time: false
  verdict:
    min_matched_fraction: 0.15
    second_start_m: 1
    second_start_deg: 5
    agree_m: 0.05
    agree_deg: 0.25
    min_conditioning: 0.001
    min_inlier_fraction: 0.3
    max_median_residual_m: 0.5
edge_model: paper
hessian_scale: 0.005
fixed_sigma_t: 0.05
fixed_sigma_r_deg: 0.2
optimize_every: 10
radius95_scale: 0.00675
radius95_per_m: 0.00333
radius95_floor_m: 0
radius95_moving_gain: 0.05
loop:
  enabled: true
  min_travel: 30
  max_distance: 15
  target_neighbors: 2
  max_residual: 0.25
  min_matched: 0.8
  attempt_spacing: 5
  resolutions: [4, 2, 1]
  yaw_guesses_deg: [0, 15, -15]
gnss:
  sigma_horizontal: 2
  sigma_vertical: 4
  max_gap: 0.5
  min_spread: 5
  up_sigma_deg: 5
