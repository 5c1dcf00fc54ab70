mode: default
radius95_moving_gain: 0
gnss:
  max_gap: 0.5
