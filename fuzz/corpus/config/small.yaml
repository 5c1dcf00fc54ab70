mode: paper
odometry:
  voxel: 0.3
  resolutions: [2.0, 1.0]
loop: {enabled: false}
