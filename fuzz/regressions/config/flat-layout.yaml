mode: paper
voxel: 0.3
resolutions: [2.0, 1.0]
loops: false
