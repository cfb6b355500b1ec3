# Panda bolted to a workbench (its base plate on the bench top, z = 0), reaching from 'ready'
# down into a bin on the bench beside it, gripper pointing down: over the bin's 20 cm rim,
# the fingertips between its walls, ~8 cm above its floor (the hand frame panda_hand is
# ~10 cm above the fingertips). The bench touches the base (left out of the collision
# queries: no posture moves it) and is an obstacle for every moving link.
robot: ../robots/panda.yaml
map: ../maps/panda.npz
start: ready
target: {position: [0.45, -0.35, 0.22], orientation: {rpy: [3.14159, 0.0, 0.0]}}  # fingertips ~10 cm lower
duration: 3.0
dt: 0.01
obstacles:   # boxes: size = full edge lengths [m]
  - {type: box, size: [1.4, 1.4, 0.05], position: [0.35, 0.0, -0.025]}    # bench top, z -0.05..0
  - {type: box, size: [0.30, 0.30, 0.02], position: [0.45, -0.35, 0.01]}  # bin floor
  - {type: box, size: [0.30, 0.02, 0.20], position: [0.45, -0.19, 0.10]}  # bin wall, +y
  - {type: box, size: [0.30, 0.02, 0.20], position: [0.45, -0.51, 0.10]}  # bin wall, -y
  - {type: box, size: [0.02, 0.30, 0.20], position: [0.29, -0.35, 0.10]}  # bin wall, near
  - {type: box, size: [0.02, 0.30, 0.20], position: [0.61, -0.35, 0.10]}  # bin wall, far
