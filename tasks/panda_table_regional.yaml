# The same scene planned with the obstacle field SAMPLED ON THE MAP (eq. 4: computed once per
# scene and map, then a lookup per step), on a regional map of the postures this task needs.
# Make the map first: cortical train tasks/panda_table_regional.yaml --region  (about 20 s)
# Panda: from a low posture beside a table to a target just above its far half.
# The straight path of the hand crosses the table's near edge at finger height: with the
# obstacle field's weight at 0 the fingers hit the table; with it they pass above the edge.
# Obstacles are in the robot's base frame; rpy = fixed-axis roll, pitch, yaw [rad].
robot: ../robots/panda.yaml
map: ../maps/panda_table_region.npz   # a regional map: cortical train tasks/panda_table_regional.yaml --region
start: [0.0, -0.3, 0.0, -2.8, 0.0, 2.4, 0.785]   # hand at (0.36, 0, 0.29) m
target: {position: [0.6, 0.0, 0.40]}              # fingertips ~4 cm above the table top
duration: 3.0
dt: 0.01
virtual_target: straight   # this file shows the sampled field of the paper, not the navigation
fields:
  target: {weight: 1.0}
  obstacles: {weight: 0.3, margin: 0.05, evaluate: map}
obstacles:
  - {type: box, size: [0.4, 0.8, 0.04], position: [0.65, 0.0, 0.23], rpy: [0.0, 0.0, 0.0]}  # table top, z 0.21-0.25 m
