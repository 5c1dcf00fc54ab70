radius95_moving_gain: 0.215
