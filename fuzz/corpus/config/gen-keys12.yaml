loop:
  target_neighbors: 2
