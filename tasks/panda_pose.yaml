# Panda: reach a full pose (position and orientation, gripper pointing down).
robot: ../robots/panda.yaml
map: ../maps/panda.npz
start: ready
target:
  position: [0.4, -0.2, 0.3]
  orientation: {rpy: [3.14159265, 0.0, 0.0]}
duration: 2.0
dt: 0.01
fields:
  target: {weight: 1.0, orientation_weight: 0.05}
restarts: 8
