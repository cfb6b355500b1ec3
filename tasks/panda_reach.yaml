# Panda: reach a position in front of the robot from the 'ready' posture.
robot: ../robots/panda.yaml
map: ../maps/panda.npz
start: ready
target: {position: [0.45, 0.25, 0.35]}
duration: 2.0
dt: 0.01
