# Panda: sweep the hand from the right (-y) to the left (+y) past two pillars that stand on
# the straight path between start and target. Without the obstacle field the forearm and
# the hand run through the first pillar; with it the arm bends around them.
robot: ../robots/panda.yaml
map: ../maps/panda.npz
start: [-0.7, 0.2, 0.0, -2.0, 0.0, 2.2, 0.785]    # hand at (0.45, -0.38, 0.36) m
target: {position: [0.452, 0.381, 0.36]}
duration: 3.0
dt: 0.01
obstacles:   # cylinders: axis along z, length = full height [m]
  - {type: cylinder, radius: 0.03, length: 0.5, position: [0.45, -0.12, 0.25]}
  - {type: cylinder, radius: 0.03, length: 0.5, position: [0.45, 0.12, 0.25]}
