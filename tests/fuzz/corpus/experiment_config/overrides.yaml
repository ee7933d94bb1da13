#set estimator.type=static_wrench
#set plant.pendulum.push.force=40
#set log.every=5
seed: 3
duration: 0.5
plant: {type: pendulum, pendulum: {kp: 2000.0}}
controller: {type: hold_posture}
