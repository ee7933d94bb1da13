plant: {type: pendulum}
controller: {type: hold_posture}
